#ifndef fdem_base_exceptions_h
#define fdem_base_exceptions_h

#include <stdexcept>
#include <string>

namespace fdem
{
  /**
   * Thrown for input the program refuses: the message names the parameter
   * and the fix. main() prints it and exits with code 1.
   */
  class InputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Thrown when a run becomes unstable (NaN or runaway motion); exit code 2.
  class InstabilityError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Thrown when a run stopped on SIGTERM or SIGINT after writing its
  /// checkpoint; exit code 4.
  class StoppedBySignal : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// The part of a deal.II exception's message a user needs (no stack trace).
  std::string
  deal_ii_message(const std::exception &e);

  /// The same for the text of a deal.II exception message.
  std::string
  clean_message(const std::string &what);
} // namespace fdem

#endif
