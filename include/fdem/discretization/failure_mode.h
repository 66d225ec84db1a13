#ifndef fdem_discretization_failure_mode_h
#define fdem_discretization_failure_mode_h

/**
 * @file
 * The state a joint is in: intact, or broken and by which mode.
 */

#include <cstdint>

namespace fdem
{
  /// Failure modes a broken joint is recorded with.
  enum class FailureMode : unsigned char
  {
    intact       = 0,
    mode_I       = 1,
    mode_II      = 2,
    mode_I_II    = 3,
    pre_existing = 4 ///< broken from the start (a given fracture)
  };
} // namespace fdem

#endif
