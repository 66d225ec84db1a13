#ifndef fdem_base_wall_clock_h
#define fdem_base_wall_clock_h

#include <chrono>

namespace fdem
{
  /// The wall time in seconds of a steady clock (from an arbitrary origin:
  /// for differences, the time a piece of work took).
  inline double
  wall_seconds()
  {
    return std::chrono::duration<double>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
  }
} // namespace fdem

#endif
