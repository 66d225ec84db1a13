#ifndef fdem_base_lanes_h
#define fdem_base_lanes_h

/**
 * @file
 * Lanes<W>: W doubles computed side by side, one element (a joint, a tet)
 * per lane. The kernels of the time loop are templates on their number
 * type; instantiated with Lanes<W> they evaluate W elements at once, so the
 * long dependency chains of one element (a square root, then divisions by
 * it) overlap with those of the others, and the element-wise loops below
 * become SIMD instructions where the target has them. Every lane does the
 * same IEEE operations in the same order as the double version: the result
 * of each element is bitwise the one of the scalar kernel (no contraction
 * into FMA without an FMA target, no reassociation).
 */

#include <fdem/base/geometry.h>

#include <algorithm>
#include <cmath>

namespace fdem
{
  template <int W>
  struct Lanes
  {
    double v[W];

    Lanes() = default;
    /// every lane set to @p a
    FDEM_KERNEL
    Lanes(const double a)
    {
      for (int l = 0; l < W; ++l)
        v[l] = a;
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
    bool v[W];

    /// true if the comparison held in every lane
    FDEM_KERNEL bool
    all() const
    {
      bool a = true;
      for (int l = 0; l < W; ++l)
        a = a && v[l];
      return a;
    }
  };

#define FDEM_LANES_OPERATOR(OP)                                          \
  template <int W>                                                       \
  FDEM_KERNEL Lanes<W> operator OP(const Lanes<W> &a, const Lanes<W> &b) \
  {                                                                      \
    Lanes<W> r;                                                          \
    for (int l = 0; l < W; ++l)                                          \
      r.v[l] = a.v[l] OP b.v[l];                                         \
    return r;                                                            \
  }                                                                      \
  template <int W>                                                       \
  FDEM_KERNEL Lanes<W> operator OP(const Lanes<W> &a, const double b)    \
  {                                                                      \
    Lanes<W> r;                                                          \
    for (int l = 0; l < W; ++l)                                          \
      r.v[l] = a.v[l] OP b;                                              \
    return r;                                                            \
  }                                                                      \
  template <int W>                                                       \
  FDEM_KERNEL Lanes<W> operator OP(const double a, const Lanes<W> &b)    \
  {                                                                      \
    Lanes<W> r;                                                          \
    for (int l = 0; l < W; ++l)                                          \
      r.v[l] = a OP b.v[l];                                              \
    return r;                                                            \
  }                                                                      \
  template <int W>                                                       \
  FDEM_KERNEL Lanes<W> &operator OP##=(Lanes<W> &a, const Lanes<W> &b)   \
  {                                                                      \
    for (int l = 0; l < W; ++l)                                          \
      a.v[l] = a.v[l] OP b.v[l];                                         \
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
    Lanes<W> r;
    for (int l = 0; l < W; ++l)
      r.v[l] = -a.v[l];
    return r;
  }

  template <int W>
  FDEM_KERNEL LaneMask<W>
              operator<(const Lanes<W> &a, const double b)
  {
    LaneMask<W> r;
    for (int l = 0; l < W; ++l)
      r.v[l] = a.v[l] < b;
    return r;
  }

  template <int W>
  FDEM_KERNEL LaneMask<W>
              operator<=(const Lanes<W> &a, const Lanes<W> &b)
  {
    LaneMask<W> r;
    for (int l = 0; l < W; ++l)
      r.v[l] = a.v[l] <= b.v[l];
    return r;
  }

  // functions of the lanes, lane by lane: sqrt, cbrt, and std::min /
  // std::max (the same choice as for doubles in a tie)
#define FDEM_LANES_FUNCTION(NAME, F)           \
  template <int W>                             \
  FDEM_KERNEL Lanes<W> NAME(const Lanes<W> &a) \
  {                                            \
    Lanes<W> r;                                \
    for (int l = 0; l < W; ++l)                \
      r.v[l] = F(a.v[l]);                      \
    return r;                                  \
  }
#define FDEM_LANES_FUNCTION2(NAME, F)                             \
  template <int W>                                                \
  FDEM_KERNEL Lanes<W> NAME(const Lanes<W> &a, const Lanes<W> &b) \
  {                                                               \
    Lanes<W> r;                                                   \
    for (int l = 0; l < W; ++l)                                   \
      r.v[l] = F(a.v[l], b.v[l]);                                 \
    return r;                                                     \
  }

  FDEM_LANES_FUNCTION(sqrt, std::sqrt)
  FDEM_LANES_FUNCTION(cbrt, std::cbrt)
  FDEM_LANES_FUNCTION2(min, std::min)
  FDEM_LANES_FUNCTION2(max, std::max)
#undef FDEM_LANES_FUNCTION
#undef FDEM_LANES_FUNCTION2

  /// c ? a : b, lane by lane
  template <int W>
  FDEM_KERNEL Lanes<W>
              select(const LaneMask<W> &c, const Lanes<W> &a, const Lanes<W> &b)
  {
    Lanes<W> r;
    for (int l = 0; l < W; ++l)
      r.v[l] = c.v[l] ? a.v[l] : b.v[l];
    return r;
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
    bool p = true;
    for (int l = 0; l < W; ++l)
      p = p && a.v[l] > 0;
    return p;
  }
} // namespace fdem

#endif
