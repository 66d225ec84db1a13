// The preamble of a mesh-level test: a .prm text read and checked, a
// Simulator on it with its screen output kept, set up (mesh, model, solvers).
#ifndef fdem_tests_test_case_h
#define fdem_tests_test_case_h

#include <fdem/simulator/simulator.h>

#include <sstream>
#include <string>

namespace fdem
{
  /// The screen output, a member that the Simulator base is constructed with.
  struct TestLog
  {
    std::ostringstream screen;
  };

  /// A set-up Simulator of the parameter text @p prm (relative paths from
  /// @p directory); the screen output is in screen.
  struct TestCase : TestLog, Simulator
  {
    explicit TestCase(const std::string &prm,
                      const std::string &directory = ".")
      : Simulator(Parameters::All::from_string(prm, directory), screen)
    {
      setup();
    }

    /// A set-up Simulator of @p parameters (read from a file of
    /// tests/inputs/, say).
    explicit TestCase(const Parameters::All &parameters)
      : Simulator(parameters, screen)
    {
      setup();
    }
  };
} // namespace fdem

#endif
