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
    bool p = true;
    for (int l = 0; l < W; ++l)
      p = p && a.v[l] > 0;
    return p;
  }
} // namespace fdem

#endif
