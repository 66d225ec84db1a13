#ifndef fdem_base_lanes_h
#define fdem_base_lanes_h

/**
 * @file
 * Lanes<W>: W doubles computed side by side, one element (a joint, a tet)
 * per lane. The kernels of the time loop are templates on their number
 * type; instantiated with Lanes<W> they evaluate W elements at once, so the
 * long dependency chains of one element (a square root, then divisions by
 * it) overlap with those of the others, and each operation is one or a few
 * SIMD instructions (GCC's and Clang's vector extension). Every lane does the
 * same IEEE operations in the same order as the double version: the result
 * of each element is bitwise the one of the scalar kernel (no contraction
 * into FMA without an FMA target, no reassociation).
 */

#include <fdem/base/geometry.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#if defined(__AVX512DQ__)
#include <immintrin.h>
#endif

namespace fdem
{
  /// The vector types of GCC's (and Clang's) vector extension for W
  /// doubles, and the masks of their comparisons (-1 where true, 0 where
  /// false); W = 2, 4, 8.
  template <int W>
  struct LaneVector;
#define FDEM_LANE_VECTOR(W)                                     \
  template <>                                                   \
  struct LaneVector<W>                                          \
  {                                                             \
    typedef double    type __attribute__((vector_size(8 * W))); \
    typedef long long mask __attribute__((vector_size(8 * W))); \
  };
  FDEM_LANE_VECTOR(2)
  FDEM_LANE_VECTOR(4)
  FDEM_LANE_VECTOR(8)
#undef FDEM_LANE_VECTOR

  template <int W>
  struct Lanes
  {
    /// W doubles as one value of the vector extension: the compiler keeps
    /// it in registers and maps each operation to the target's SIMD
    /// instructions (two or four of them where a register is narrower than
    /// W doubles), element by element.
    using Vector = typename LaneVector<W>::type;
    using Mask   = typename LaneVector<W>::mask;
    static_assert(sizeof(long long) == sizeof(double), "64-bit masks");

    Vector v;

    Lanes() = default;
    FDEM_KERNEL
    Lanes(const Vector a)
      : v(a)
    {
    }
    /// every lane set to @p a (a - 0 is a, also for -0 and NaN)
    FDEM_KERNEL
    Lanes(const double a)
      : v(a - Vector{})
    {
    }
    FDEM_KERNEL double &
    operator[](const int l)
    {
      return v[l];
    }
    FDEM_KERNEL double
    operator[](const int l) const
    {
      return v[l];
    }
  };

  /// The result of a comparison of lanes, lane by lane.
  template <int W>
  struct LaneMask
  {
    typename Lanes<W>::Mask v;

    /// true if the comparison held in every lane
    FDEM_KERNEL bool
    all() const
    {
#if defined(__AVX512DQ__)
      // the lanes' top bits as one mask register (a lane is 0 or -1)
      if constexpr (W == 8)
        return _mm512_movepi64_mask(reinterpret_cast<__m512i>(v)) == 0xFF;
#endif
      bool a = true;
      for (int l = 0; l < W; ++l)
        a = a && v[l] != 0;
      return a;
    }
  };

#define FDEM_LANES_OPERATOR(OP)                                          \
  template <int W>                                                       \
  FDEM_KERNEL Lanes<W> operator OP(const Lanes<W> &a, const Lanes<W> &b) \
  {                                                                      \
    return Lanes<W>(a.v OP b.v);                                         \
  }                                                                      \
  template <int W>                                                       \
  FDEM_KERNEL Lanes<W> operator OP(const Lanes<W> &a, const double b)    \
  {                                                                      \
    return Lanes<W>(a.v OP b);                                           \
  }                                                                      \
  template <int W>                                                       \
  FDEM_KERNEL Lanes<W> operator OP(const double a, const Lanes<W> &b)    \
  {                                                                      \
    return Lanes<W>(a OP b.v);                                           \
  }                                                                      \
  template <int W>                                                       \
  FDEM_KERNEL Lanes<W> &operator OP##=(Lanes<W> &a, const Lanes<W> &b)   \
  {                                                                      \
    a.v = a.v OP b.v;                                                    \
    return a;                                                            \
  }

  FDEM_LANES_OPERATOR(+)
  FDEM_LANES_OPERATOR(-)
  FDEM_LANES_OPERATOR(*)
  FDEM_LANES_OPERATOR(/)
#undef FDEM_LANES_OPERATOR

  template <int W>
  FDEM_KERNEL Lanes<W>
              operator-(const Lanes<W> &a)
  {
    return Lanes<W>(-a.v);
  }

  template <int W>
  FDEM_KERNEL LaneMask<W>
              operator<(const Lanes<W> &a, const double b)
  {
    return LaneMask<W>{a.v < b};
  }

  template <int W>
  FDEM_KERNEL LaneMask<W>
              operator<=(const Lanes<W> &a, const Lanes<W> &b)
  {
    return LaneMask<W>{a.v <= b.v};
  }

  template <int W>
  FDEM_KERNEL LaneMask<W>
              operator==(const Lanes<W> &a, const double b)
  {
    return LaneMask<W>{a.v == b};
  }

  /// both comparisons held, lane by lane
  template <int W>
  FDEM_KERNEL LaneMask<W>
              operator&(const LaneMask<W> &a, const LaneMask<W> &b)
  {
    return LaneMask<W>{a.v & b.v};
  }

  /// c ? a : b, lane by lane
  template <int W>
  FDEM_KERNEL Lanes<W>
              select(const LaneMask<W> &c, const Lanes<W> &a, const Lanes<W> &b)
  {
    return Lanes<W>(c.v ? a.v : b.v);
  }

  // functions of the lanes, lane by lane: sqrt and cbrt; min and max make
  // the choice of std::min (b < a ? b : a) and std::max (a < b ? b : a),
  // also in a tie and with a NaN
  template <int W>
  FDEM_KERNEL Lanes<W>
              min(const Lanes<W> &a, const Lanes<W> &b)
  {
    return Lanes<W>(b.v < a.v ? b.v : a.v);
  }

  template <int W>
  FDEM_KERNEL Lanes<W>
              max(const Lanes<W> &a, const Lanes<W> &b)
  {
    return Lanes<W>(a.v < b.v ? b.v : a.v);
  }

#define FDEM_LANES_FUNCTION(NAME, F)           \
  template <int W>                             \
  FDEM_KERNEL Lanes<W> NAME(const Lanes<W> &a) \
  {                                            \
    Lanes<W> r;                                \
    for (int l = 0; l < W; ++l)                \
      r.v[l] = F(a.v[l]);                      \
    return r;                                  \
  }

  FDEM_LANES_FUNCTION(sqrt, std::sqrt)
  FDEM_LANES_FUNCTION(cbrt, std::cbrt)
#undef FDEM_LANES_FUNCTION

  /**
   * The cube root by the method of GNU libm's `cbrt` (sysdeps/ieee754/dbl-64):
   * |x| = m 2^e with m in [0.5, 1); a degree-6 polynomial in m as the first
   * guess u; one Halley step u (u^3 + 2 m) / (2 u^3 + m); times 2^(r/3) for
   * the remainder r = e - 3 q (C's truncating division) and 2^q; the sign of
   * x. Each operation is the one of that code in its order, so a normal,
   * finite x gets the bits of glibc's cbrt (test kernels.cube_root); zero,
   * subnormal, infinite and NaN x go to std::cbrt. One formula for doubles
   * and lanes: the time loop's tets need no library call per lane, and a
   * lane has the bits of the double version.
   */
  namespace internal
  {
    /// 2^(r/3) for r = -2 .. 2, as glibc's table (1/cbrt(2)^2 .. cbrt(2)^2)
    constexpr double cbrt2     = 1.2599210498948731648;
    constexpr double sqr_cbrt2 = 1.5874010519681994748;

    /// the first guess and the Halley step on m in [0.5, 1), times @p f
    template <typename T>
    FDEM_KERNEL T
    cube_root_of_mantissa(const T &m, const T &f)
    {
      const T u = 0.354895765043919860 +
                  (1.50819193781584896 +
                   (-2.11499494167371287 +
                    (2.44693122563534430 +
                     (-1.83469277483613086 +
                      (0.784932344976639262 - 0.145263899385486377 * m) * m) *
                       m) *
                      m) *
                     m) *
                    m;
      const T t2 = u * u * u;
      return u * (t2 + 2.0 * m) / (2.0 * t2 + m) * f;
    }
  } // namespace internal

  FDEM_KERNEL double
  cube_root(const double x)
  {
    std::uint64_t bits;
    __builtin_memcpy(&bits, &x, sizeof(double));
    const int biased = static_cast<int>((bits >> 52) & 0x7ff);
    if (biased == 0 || biased == 0x7ff)
      return std::cbrt(x);
    const std::uint64_t mbits =
      (bits & 0x000fffffffffffffULL) | 0x3fe0000000000000ULL;
    double m;
    __builtin_memcpy(&m, &mbits, sizeof(double));
    const int               e = biased - 1022, q = e / 3, r = e % 3;
    static constexpr double f[5] = {1.0 / internal::sqr_cbrt2,
                                    1.0 / internal::cbrt2,
                                    1.0,
                                    internal::cbrt2,
                                    internal::sqr_cbrt2};
    const double            y    = internal::cube_root_of_mantissa(m, f[2 + r]);
    // 2^q (|q| <= 341: a normal power of two), so the product is exact
    const std::uint64_t pbits = static_cast<std::uint64_t>(q + 1023) << 52;
    double              p;
    __builtin_memcpy(&p, &pbits, sizeof(double));
    return (x > 0.0 ? y : -y) * p;
  }

  template <int W>
  FDEM_KERNEL Lanes<W>
              cube_root(const Lanes<W> &x)
  {
    using V = typename Lanes<W>::Vector;
    using M = typename Lanes<W>::Mask;
    M bits;
    __builtin_memcpy(&bits, &x.v, sizeof(V));
    const M biased = (bits >> 52) & 0x7ff;
    if (!LaneMask<W>{(biased != 0) & (biased != 0x7ff)}.all())
      {
        Lanes<W> r;
        for (int l = 0; l < W; ++l)
          r.v[l] = cube_root(x.v[l]);
        return r;
      }
    const M mbits = (bits & 0x000fffffffffffffLL) | 0x3fe0000000000000LL;
    V       m;
    __builtin_memcpy(&m, &mbits, sizeof(V));
    const M e = biased - 1022;
    // C's truncating e / 3 and e % 3 (|e| <= 1024: the division of the
    // doubles, truncated, is exact for these)
    const M q = __builtin_convertvector(__builtin_convertvector(e, V) / 3.0, M);
    const M r = e - 3 * q;
    const V f = r == -2 ? V{} + 1.0 / internal::sqr_cbrt2 :
                r == -1 ? V{} + 1.0 / internal::cbrt2 :
                r == 0  ? V{} + 1.0 :
                r == 1  ? V{} + internal::cbrt2 :
                          V{} + internal::sqr_cbrt2;
    const Lanes<W> y =
      internal::cube_root_of_mantissa(Lanes<W>(m), Lanes<W>(f));
    const M pbits = (q + 1023) << 52;
    V       p;
    __builtin_memcpy(&p, &pbits, sizeof(V));
    return Lanes<W>((x.v > 0.0 ? y.v : -y.v) * p);
  }

  // the same names for plain doubles, so that a kernel template reads the
  // same for both
  FDEM_KERNEL double
  min(const double a, const double b)
  {
    return std::min(a, b);
  }

  FDEM_KERNEL double
  max(const double a, const double b)
  {
    return std::max(a, b);
  }

  FDEM_KERNEL double
  select(const bool c, const double a, const double b)
  {
    return c ? a : b;
  }

  /// a > 0 (in every lane: the callers hand lanes that agree)
  FDEM_KERNEL bool
  positive(const double a)
  {
    return a > 0;
  }

  template <int W>
  FDEM_KERNEL bool
  positive(const Lanes<W> &a)
  {
    return LaneMask<W>{a.v > 0.}.all();
  }
} // namespace fdem

#endif
