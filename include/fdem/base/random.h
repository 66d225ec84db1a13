#ifndef fdem_base_random_h
#define fdem_base_random_h

/**
 * @file
 * Reproducible random numbers: the same values on every compiler, standard
 * library, thread count and process count. A draw is a pure function of a
 * seed, an item's number and a stream number (a counter-based generator
 * built on the SplitMix64 finaliser), so that no item's value depends on the
 * order in which items are visited. The standard library's distributions
 * are not used: their output is implementation-defined.
 */

#include <cmath>
#include <cstdint>

namespace fdem
{
  /// SplitMix64's finaliser: a bijective mix of the 64 bits of @p z.
  inline std::uint64_t
  mix64(std::uint64_t z)
  {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  /// Uniform in the open interval (0, 1) for item @p item of stream
  /// @p stream of seed @p seed (53 random bits, never 0 or 1).
  inline double
  uniform_draw(const std::uint64_t seed,
               const std::uint64_t item,
               const std::uint64_t stream)
  {
    const std::uint64_t z = mix64(mix64(mix64(seed) ^ stream) ^ item);
    return (static_cast<double>(z >> 11) + 0.5) * 0x1.0p-53;
  }

  /**
   * Weibull-distributed value of scale @p scale and modulus @p modulus by
   * inversion, F(x) = 1 - exp(-(x / scale)^modulus): the mean is
   * scale Gamma(1 + 1/modulus).
   */
  inline double
  weibull_draw(const double scale, const double modulus, const double u)
  {
    return scale * std::pow(-std::log1p(-u), 1. / modulus);
  }
} // namespace fdem

#endif
