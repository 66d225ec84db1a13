#ifndef fdem_mechanics_lane_kernels_h
#define fdem_mechanics_lane_kernels_h

/**
 * @file
 * Helpers of the step's lanes (base/lanes.h) shared by the tets' and the
 * joints' passes of ExplicitSolver::advance(): with AVX-512 the transposes
 * of rows of 4 values to 8 lanes and back, and the test of L elements
 * sharing one material or law slot. Inline kernels (FDEM_KERNEL) of the
 * source files of mechanics/, not part of the library's interface.
 */

#include <fdem/base/geometry.h>
#include <fdem/base/lanes.h>

#include <cstdint>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace fdem
{
  namespace internal
  {
#if defined(__AVX512F__)
    // Rows of 4 doubles to lanes and back with AVX-512 (shuffles of the
    // vector extension: unpacks and two-source permutes), instead of one
    // insert per double.
    using Quad  = double __attribute__((vector_size(32)));
    using Eight = Lanes<8>::Vector;

    /// 4 values at each of @p row[0 .. 7] (the first 3 where @p mask is 7;
    /// the 4th is then 0 and nothing past the 3rd is read) as 4 vectors of
    /// 8 lanes: @p column[c] holds value c of every row.
    FDEM_KERNEL void
    rows_to_lanes(const double *const row[8],
                  Eight               column[4],
                  const __mmask8      mask = 0xF)
    {
      Eight a[4]; // rows l and l + 4
      for (int l = 0; l < 4; ++l)
        {
          const Quad lo = (Quad)_mm256_maskz_loadu_pd(mask, row[l]),
                     hi = (Quad)_mm256_maskz_loadu_pd(mask, row[l + 4]);
          a[l] = __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7);
        }
      // rows 0 1 (2 3) interleaved: values 0 and 2, values 1 and 3
      const Eight
        l01 = __builtin_shufflevector(a[0], a[1], 0, 8, 2, 10, 4, 12, 6, 14),
        h01 = __builtin_shufflevector(a[0], a[1], 1, 9, 3, 11, 5, 13, 7, 15),
        l23 = __builtin_shufflevector(a[2], a[3], 0, 8, 2, 10, 4, 12, 6, 14),
        h23 = __builtin_shufflevector(a[2], a[3], 1, 9, 3, 11, 5, 13, 7, 15);
      column[0] = __builtin_shufflevector(l01, l23, 0, 1, 8, 9, 4, 5, 12, 13);
      column[1] = __builtin_shufflevector(h01, h23, 0, 1, 8, 9, 4, 5, 12, 13);
      column[2] = __builtin_shufflevector(l01, l23, 2, 3, 10, 11, 6, 7, 14, 15);
      column[3] = __builtin_shufflevector(h01, h23, 2, 3, 10, 11, 6, 7, 14, 15);
    }

    /// The inverse of rows_to_lanes(): lane l of @p column[0 .. 3] to the 4
    /// values at @p row[l].
    FDEM_KERNEL void
    lanes_to_rows(const Eight column[4], double *const row[8])
    {
      const Eight l01 = __builtin_shufflevector(
                    column[0], column[1], 0, 8, 2, 10, 4, 12, 6, 14),
                  h01 = __builtin_shufflevector(
                    column[0], column[1], 1, 9, 3, 11, 5, 13, 7, 15),
                  l23 = __builtin_shufflevector(
                    column[2], column[3], 0, 8, 2, 10, 4, 12, 6, 14),
                  h23 = __builtin_shufflevector(
                    column[2], column[3], 1, 9, 3, 11, 5, 13, 7, 15);
      // rows 0 and 2, 4 and 6, 1 and 3, 5 and 7
      const Eight r[4] = {
        __builtin_shufflevector(l01, l23, 0, 1, 8, 9, 2, 3, 10, 11),
        __builtin_shufflevector(l01, l23, 4, 5, 12, 13, 6, 7, 14, 15),
        __builtin_shufflevector(h01, h23, 0, 1, 8, 9, 2, 3, 10, 11),
        __builtin_shufflevector(h01, h23, 4, 5, 12, 13, 6, 7, 14, 15)};
      const int first[4] = {0, 4, 1, 5};
      for (int i = 0; i < 4; ++i)
        {
          const Quad lo = __builtin_shufflevector(r[i], r[i], 0, 1, 2, 3),
                     hi = __builtin_shufflevector(r[i], r[i], 4, 5, 6, 7);
          __builtin_memcpy(row[first[i]], &lo, sizeof(Quad));
          __builtin_memcpy(row[first[i] + 2], &hi, sizeof(Quad));
        }
    }
#endif

    /// Whether the L <= 8 bytes from @p p (L elements' materials or law
    /// slots) are all p[0]: one compare of 64 bits.
    template <int L>
    FDEM_KERNEL bool
    same_bytes(const std::uint8_t *const p)
    {
      static_assert(L <= 8, "L bytes in 64 bits");
      std::uint64_t b = 0;
      __builtin_memcpy(&b, p, L);
      constexpr std::uint64_t ones = 0x0101010101010101ull >> (64 - 8 * L);
      return b == ones * p[0];
    }
  } // namespace internal
} // namespace fdem

#endif
