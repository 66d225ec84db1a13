#ifndef fdem_mechanics_tet_kernels_h
#define fdem_mechanics_tet_kernels_h

/**
 * @file
 * The kernels of a constant-strain tetrahedron: strain and stress (eq 9),
 * thermal stress (eq 25), nodal forces (eq 10); inline functions that the
 * time loop calls over flat arrays and the unit tests call directly.
 * Equation numbers refer to the paper the code implements (Yan et al.,
 * "A 3D thermal cracking model for rock based on the combined
 * finite-discrete element method").
 */

#include <fdem/base/geometry.h>
#include <fdem/base/lanes.h>

#include <cmath>

namespace fdem
{
  /// E = (F F^T - I) / 2 of a deformation gradient F.
  template <typename T>
  FDEM_KERNEL std::array<T, 9>
              green_strain(const std::array<T, 9> &F)
  {
    std::array<T, 9> e;
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        e[3 * i + j] =
          0.5 * (F[3 * i] * F[3 * j] + F[3 * i + 1] * F[3 * j + 1] +
                 F[3 * i + 2] * F[3 * j + 2] - (i == j ? 1. : 0.));
    return e;
  }

  /**
   * Green-St. Venant strain of the current frame of a tet,
   * E = (F F^T - I) / 2 with F = [x_k - x_0] [X_k - X_0]^{-1}.
   */
  template <typename T>
  FDEM_KERNEL std::array<T, 9>
              tet_strain(const T *x, const std::array<T, 9> &reference_inverse)
  {
    return green_strain(multiply(edge_matrix(x), reference_inverse));
  }

  /// Elastic constants of a tet as eq 9 uses them.
  template <typename T>
  struct TetMaterialOf
  {
    T two_mu_lame; ///< E/(1+nu): factor of the deviatoric strain
    T three_kappa; ///< E/(1-2nu): factor of the volumetric strain
    T viscosity;   ///< mu of eq 9 (Pa s)
  };

  using TetMaterial = TetMaterialOf<double>;

  /**
   * Cauchy stress of a constant-strain tet, eq 9 of the paper:
   * T = |det F|^{-2/3} [E/(1+nu) E_d + E/(1-2nu) E_s + 2 mu D].
   *
   * The strain is the Green-St. Venant strain of the current frame,
   * E = (F F^T - I)/2, split into its deviatoric (E_d) and volumetric (E_s)
   * parts; in the small-strain limit T is the stress of linear elasticity,
   * and a rigid rotation leaves E = 0, so the stress is objective. D is the
   * symmetric part of the velocity gradient L = dF/dt F^{-1}.
   *
   * @param x current node coordinates (4 nodes x 3)
   * @param v current node velocities (4 nodes x 3)
   * @param reference_inverse inverse of the initial edge matrix
   * @param elastic_only when true the viscous term is left out (energies)
   * @param viscous_power if given, receives the power per unit current
   *        volume dissipated by the viscous term, T_visc : D (W/m^3)
   */
  template <typename T>
  FDEM_KERNEL std::array<T, 9>
              tet_stress(const T                *x,
                         const T                *v,
                         const std::array<T, 9> &reference_inverse,
                         const TetMaterialOf<T> &mat,
                         const bool              elastic_only  = false,
                         T                      *viscous_power = nullptr)
  {
    const std::array<T, 9> F   = multiply(edge_matrix(x), reference_inverse);
    const T                J   = determinant(F);
    const std::array<T, 9> e   = green_strain(F);
    const T                vol = (e[0] + e[4] + e[8]) / 3.0;

    std::array<T, 9> S;
    for (unsigned int k = 0; k < 9; ++k)
      S[k] = mat.two_mu_lame * e[k];
    const T diag = (mat.three_kappa - mat.two_mu_lame) * vol;
    S[0] += diag;
    S[4] += diag;
    S[8] += diag;

    const T scale = 1.0 / cube_root(J * J);
    if (viscous_power)
      *viscous_power = 0.;
    // (lanes of tets agree on whether they are viscous: the caller's part)
    if (!elastic_only && positive(mat.viscosity))
      {
        const std::array<T, 9> L =
          multiply(multiply(edge_matrix(v), reference_inverse), inverse(F));
        T DD = 0.; // 2 D : D
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            {
              const T d2 = L[3 * i + j] + L[3 * j + i]; // 2 D_ij
              S[3 * i + j] += mat.viscosity * d2;
              DD += 0.5 * d2 * d2;
            }
        if (viscous_power)
          *viscous_power = scale * mat.viscosity * DD;
      }

    for (auto &s : S)
      s = s * scale;
    return S;
  }

  /**
   * Thermal stress of eq 25, Delta sigma_ij = -delta_ij E/(1-2nu) alpha
   * Delta T: the diagonal value added to the stress of a tet whose mean
   * temperature is Delta T above the reference. Applied through eq 10, this
   * gives the nodal forces of eq 26.
   */
  FDEM_KERNEL double
  thermal_stress(const TetMaterial &mat, const double alpha, const double dT)
  {
    return -mat.three_kappa * alpha * dT;
  }

  /**
   * Nodal forces of a constant-strain tet under the Cauchy stress T, eq 10:
   * f^(l) = T n^(l) S^(l) / 3, n^(l) S^(l) being the outward area vector of
   * the face opposite node l in the current configuration. With the edge
   * vectors c_k = x_k - x_0, the face opposite node 1 has the area vector
   * -(c_2 x c_3)/2, and so on cyclically; node 0 takes minus the sum.
   * The forces are added to f[12].
   */
  template <typename T>
  FDEM_KERNEL void
  add_tet_forces(const T *x, const std::array<T, 9> &S, T *f)
  {
    const std::array<T, 3> c1 = sub(x + 3, x), c2 = sub(x + 6, x),
                           c3   = sub(x + 9, x);
    const std::array<T, 3> a[3] = {cross(c2, c3), cross(c3, c1), cross(c1, c2)};
    for (unsigned int k = 0; k < 3; ++k)
      for (unsigned int i = 0; i < 3; ++i)
        {
          const T fi = -(S[3 * i] * a[k][0] + S[3 * i + 1] * a[k][1] +
                         S[3 * i + 2] * a[k][2]) /
                       6.0;
          f[3 * (k + 1) + i] += fi;
          f[i] -= fi;
        }
  }

} // namespace fdem

#endif
