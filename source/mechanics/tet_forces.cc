/**
 * @file
 * Step 1 of ExplicitSolver::advance(): the tets' forces (eq 9-10, with the
 * thermal stress of eq 25) and gravity, tet_lanes tets at a time on
 * Lanes (base/lanes.h) or each tet alone.
 */

#include <fdem/mechanics/explicit_solver.h>

#include "lane_kernels.h"

#include <algorithm>

namespace fdem
{
#if defined(__AVX512F__)
  using internal::Eight;
#endif

  void
  ExplicitSolver::compute_tet_forces()
  {
    const Partition &P  = *parts;
    const int        t0 = P.tet_begin, t1 = P.tet_end;
    tet_block_work.resize(P.n_blocks(), 0.);
#pragma omp parallel
    {
      // each thread one stretch of blocks, as long as its speed allows
      // (ThreadShares); the same stretches for the gather and the update
      const ThreadShares::Stretch s =
        tet_shares.begin_stretch(P.block_begin(), P.block_end());
      for (int blk = s.begin; blk < s.end; ++blk)
        {
          double    power = 0;
          const int end   = std::min(t1, P.block_first_tet(blk + 1));
          int       t     = std::max(t0, P.block_first_tet(blk));
          // tet_lanes tets at a time where they agree on being viscous
          for (; in_lanes && t + tet_lanes <= end; t += tet_lanes)
            if (!advance_tets(t, power))
              for (int l = 0; l < tet_lanes; ++l)
                power += advance_tet(t + l);
          for (; t < end; ++t)
            power += advance_tet(t);
          tet_block_work[blk] += power * dt;
        }
      tet_shares.end_stretch(s);
    }
  }

  double
  ExplicitSolver::advance_tet(const unsigned int t)
  {
    const double *xt = model.x.data() + 12 * t;
    double        p_visc;
    Mat3          T = tet_stress(xt,
                        model.v.data() + 12 * t,
                        model.reference_inverse[t],
                        material_of(t),
                        false,
                        &p_visc);
    add_thermal_stress(t, T);
    double ft[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    add_tet_forces(xt, T, ft);
    double       *f  = model.f.data() + 12 * t;
    const double *mg = model.mass.data() + 4 * t; // gravity: physical mass
    for (unsigned int i = 0; i < 4; ++i)
      for (unsigned int d = 0; d < 3; ++d)
        f[3 * i + d] = ft[3 * i + d] + mg[i] * gravity[d];
    return p_visc * tet_volume(xt);
  }

  bool
  ExplicitSolver::advance_tets(const unsigned int t, double &power)
  {
    constexpr int L = tet_lanes;
    using T         = Lanes<L>;
    TetMaterialOf<T> mat;
    T                x[12], v[12];
    std::array<T, 9> R;
    // one material and no temperature-dependent moduli (the common case):
    // its constants in every lane, the values material_of() gives each
    if (modulus_factor.empty() && internal::same_bytes<L>(&model.material[t]))
      {
        const TetMaterial &m = tet_materials[model.material[t]];
        mat.two_mu_lame      = m.two_mu_lame;
        mat.three_kappa      = m.three_kappa;
        mat.viscosity        = m.viscosity;
      }
    else
      for (int l = 0; l < L; ++l)
        {
          const TetMaterial m = material_of(t + l);
          mat.two_mu_lame[l]  = m.two_mu_lame;
          mat.three_kappa[l]  = m.three_kappa;
          mat.viscosity[l]    = m.viscosity;
          if ((m.viscosity > 0) != (mat.viscosity[0] > 0))
            return false;
        }
#if defined(__AVX512F__)
    if constexpr (L == 8)
      {
        // the tets' 12 positions, 12 velocities and 9 entries of R, 4 at a
        // time, to lanes
        const auto to_lanes = [t](const double      *a,
                                  const unsigned int per_tet,
                                  const unsigned int k0,
                                  T                 *out) {
          const double *row[8];
          for (int l = 0; l < 8; ++l)
            row[l] = a + per_tet * (t + l) + k0;
          Eight c[4];
          internal::rows_to_lanes(row, c);
          for (unsigned int i = 0; i < 4; ++i)
            out[i].v = c[i];
        };
        for (unsigned int k0 = 0; k0 < 12; k0 += 4)
          {
            to_lanes(model.x.data(), 12, k0, x + k0);
            to_lanes(model.v.data(), 12, k0, v + k0);
          }
        static_assert(sizeof(Mat3) == 9 * sizeof(double), "9 per tet");
        const double *r = model.reference_inverse[0].data();
        to_lanes(r, 9, 0, R.data());
        to_lanes(r, 9, 4, R.data() + 4);
        // entry 8 of the 8 tets, 9 values apart: one gather
        const __m512i every_ninth =
          _mm512_set_epi64(63, 54, 45, 36, 27, 18, 9, 0);
        R[8].v = (Eight)_mm512_mask_i64gather_pd(
          _mm512_setzero_pd(), 0xFF, every_ninth, r + 9 * t + 8, 8);
      }
    else
#endif
      for (int l = 0; l < L; ++l)
        {
          const double *xt = model.x.data() + 12 * (t + l);
          const double *vt = model.v.data() + 12 * (t + l);
          for (unsigned int k = 0; k < 12; ++k)
            {
              x[k][l] = xt[k];
              v[k][l] = vt[k];
            }
          for (unsigned int k = 0; k < 9; ++k)
            R[k][l] = model.reference_inverse[t + l][k];
        }
    T                p_visc;
    std::array<T, 9> S = tet_stress(x, v, R, mat, false, &p_visc);
    if (!thermal_stress_of_tet.empty())
      {
        // the L tets' thermal stresses, read as one vector
        T s;
        __builtin_memcpy(&s.v, &thermal_stress_of_tet[t], sizeof(s.v));
        S[0] += s;
        S[4] += s;
        S[8] += s;
      }
    T ft[12];
    for (auto &c : ft)
      c = 0.;
    add_tet_forces(x, S, ft);
    const T work = p_visc * tet_volume(x);
#if defined(__AVX512F__)
    if constexpr (L == 8)
      {
        // with gravity on each node's physical mass, as below; to the rows
        // of the tets' forces, 4 values at a time
        const double *mass[8];
        for (int l = 0; l < L; ++l)
          {
            power += work[l];
            mass[l] = model.mass.data() + 4 * (t + l);
          }
        Eight m[4];
        internal::rows_to_lanes(mass, m);
        T out[12];
        for (unsigned int i = 0; i < 4; ++i)
          for (unsigned int d = 0; d < 3; ++d)
            out[3 * i + d] = ft[3 * i + d] + T(m[i]) * gravity[d];
        for (unsigned int k0 = 0; k0 < 12; k0 += 4)
          {
            double *row[8];
            for (int l = 0; l < L; ++l)
              row[l] = model.f.data() + 12 * (t + l) + k0;
            const Eight c[4] = {out[k0].v,
                                out[k0 + 1].v,
                                out[k0 + 2].v,
                                out[k0 + 3].v};
            internal::lanes_to_rows(c, row);
          }
        return true;
      }
#endif
    for (int l = 0; l < L; ++l)
      {
        power += work[l];
        double       *f  = model.f.data() + 12 * (t + l);
        const double *mg = model.mass.data() + 4 * (t + l);
        for (unsigned int i = 0; i < 4; ++i)
          for (unsigned int d = 0; d < 3; ++d)
            f[3 * i + d] = ft[3 * i + d][l] + mg[i] * gravity[d];
      }
    return true;
  }
} // namespace fdem
