#ifndef fdem_base_geometry_h
#define fdem_base_geometry_h

/**
 * @file
 * Small fixed-size vector and matrix algebra and the geometry of a
 * tetrahedron: plain inline functions on std::array, used by every module.
 */

#include <array>
#include <cmath>

/// The kernels of the time loop: inlined into their loops whatever the
/// optimiser's size limits (at -O2 gcc left them out of line, their results
/// going through memory). Inlining changes no floating-point result: no
/// contraction into FMA without an FMA target.
#if defined(__GNUC__)
#define FDEM_KERNEL inline __attribute__((always_inline))
#else
#define FDEM_KERNEL inline
#endif

namespace fdem
{
  using Vec3 = std::array<double, 3>;
  /// 3x3 matrix, row-major: m[3*i+j] = m_ij.
  using Mat3 = std::array<double, 9>;

  // sub, cross, dot and norm are templates on the number type so that the
  // kernels can run them on Lanes (base/lanes.h) too

  template <typename T>
  FDEM_KERNEL std::array<T, 3>
              sub(const T *a, const T *b)
  {
    return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}};
  }

  template <typename T>
  FDEM_KERNEL std::array<T, 3>
              cross(const std::array<T, 3> &a, const std::array<T, 3> &b)
  {
    return {{a[1] * b[2] - a[2] * b[1],
             a[2] * b[0] - a[0] * b[2],
             a[0] * b[1] - a[1] * b[0]}};
  }

  template <typename T>
  FDEM_KERNEL T
  dot(const std::array<T, 3> &a, const std::array<T, 3> &b)
  {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  }

  template <typename T>
  FDEM_KERNEL T
  norm(const std::array<T, 3> &a)
  {
    using std::sqrt;
    return sqrt(dot(a, a));
  }

  // so are the 3x3 matrix functions the tet kernels use

  template <typename T>
  FDEM_KERNEL T
  determinant(const std::array<T, 9> &m)
  {
    return m[0] * (m[4] * m[8] - m[5] * m[7]) -
           m[1] * (m[3] * m[8] - m[5] * m[6]) +
           m[2] * (m[3] * m[7] - m[4] * m[6]);
  }

  /// Inverse of a 3x3 matrix (the caller guarantees det != 0).
  template <typename T>
  FDEM_KERNEL std::array<T, 9>
              inverse(const std::array<T, 9> &m)
  {
    const T d = 1.0 / determinant(m);
    return {{(m[4] * m[8] - m[5] * m[7]) * d,
             (m[2] * m[7] - m[1] * m[8]) * d,
             (m[1] * m[5] - m[2] * m[4]) * d,
             (m[5] * m[6] - m[3] * m[8]) * d,
             (m[0] * m[8] - m[2] * m[6]) * d,
             (m[2] * m[3] - m[0] * m[5]) * d,
             (m[3] * m[7] - m[4] * m[6]) * d,
             (m[1] * m[6] - m[0] * m[7]) * d,
             (m[0] * m[4] - m[1] * m[3]) * d}};
  }

  template <typename T>
  FDEM_KERNEL std::array<T, 9>
              multiply(const std::array<T, 9> &a, const std::array<T, 9> &b)
  {
    std::array<T, 9> c;
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        c[3 * i + j] =
          a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    return c;
  }

  /// Edge matrix of a tet: column k-1 is x_k - x_0 (k = 1, 2, 3).
  template <typename T>
  FDEM_KERNEL std::array<T, 9>
              edge_matrix(const T *x)
  {
    std::array<T, 9> m;
    for (unsigned int k = 0; k < 3; ++k)
      for (unsigned int i = 0; i < 3; ++i)
        m[3 * i + k] = x[3 * (k + 1) + i] - x[i];
    return m;
  }

  /// Local vertices of the face of a tet opposite vertex o.
  constexpr unsigned int tet_face[4][3] = {{1, 2, 3},
                                           {0, 2, 3},
                                           {0, 1, 3},
                                           {0, 1, 2}};

  /// Normal of the face opposite vertex @p o of the tet x[12], pointing out
  /// of the tet, with length twice the face's area.
  inline Vec3
  outward_face_normal(const double *x, const unsigned int o)
  {
    const unsigned int *q = tet_face[o];
    Vec3                n =
      cross(sub(x + 3 * q[1], x + 3 * q[0]), sub(x + 3 * q[2], x + 3 * q[0]));
    if (dot(n, sub(x + 3 * q[0], x + 3 * o)) < 0)
      for (auto &c : n)
        c = -c;
    return n;
  }

  /// Signed volume of a tet with node coordinates x[12].
  template <typename T>
  FDEM_KERNEL T
  tet_volume(const T *x)
  {
    return determinant(edge_matrix(x)) / 6.0;
  }

} // namespace fdem

#endif
