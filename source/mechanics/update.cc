/**
 * @file
 * Step 6 of ExplicitSolver::advance(): the central-difference update with
 * mass damping (eq 1, 13) of this process's nodes, 8 nodes at a time with
 * AVX-512 or each node alone.
 */

#include <fdem/mechanics/explicit_solver.h>

#include <algorithm>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace fdem
{
  namespace
  {
    /// The central-difference update with mass damping (eq 1, 13) of nodes
    /// n0 <= n < n1; returns the damping power eta m v_mid . v_mid of these
    /// nodes, summed node by node and component by component. With AVX-512
    /// 8 nodes (24 values) at a time, each value the operations of the
    /// one-node loop below (the node's 1 / m and eta m put in its 3 lanes
    /// by permutes); only the power's chain of additions stays scalar, in
    /// the same order. Without @p in_lanes every node alone (the same bits:
    /// ExplicitSolver::compute_in_lanes()).
    double
    update_nodes([[maybe_unused]] const bool in_lanes,
                 const int                   n0,
                 const int                   n1,
                 double *__restrict const x,
                 double *__restrict const v,
                 const double *__restrict const f,
                 const double *__restrict const m,
                 const double c1,
                 const double c2,
                 const double eta,
                 const double dt)
    {
      double power = 0;
      int    n     = n0;
#if defined(__AVX512F__)
      // node of each of the 24 values of 8 nodes, per vector of 8 values
      const __m512i of_value[3] = {_mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2),
                                   _mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5),
                                   _mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7)};
      const __m512d C1 = _mm512_set1_pd(c1), C2 = _mm512_set1_pd(c2),
                    ETA = _mm512_set1_pd(eta), DT = _mm512_set1_pd(dt),
                    HALF = _mm512_set1_pd(0.5);
      for (; in_lanes && n + 8 <= n1; n += 8)
        {
          const __m512d      mass = _mm512_loadu_pd(m + n);
          const __m512d      im   = _mm512_div_pd(C2, mass);
          const __m512d      em   = _mm512_mul_pd(ETA, mass);
          alignas(64) double term[24];
          for (int i = 0; i < 3; ++i)
            {
              const std::size_t k     = 3 * std::size_t(n) + 8 * i;
              const __m512d     v_old = _mm512_loadu_pd(v + k);
              const __m512d     v_new =
                _mm512_add_pd(_mm512_mul_pd(C1, v_old),
                              _mm512_mul_pd(_mm512_maskz_permutexvar_pd(
                                              0xFF, of_value[i], im),
                                            _mm512_loadu_pd(f + k)));
              _mm512_storeu_pd(v + k, v_new);
              const __m512d v_mid =
                _mm512_mul_pd(HALF, _mm512_add_pd(v_old, v_new));
              _mm512_store_pd(
                term + 8 * i,
                _mm512_mul_pd(_mm512_mul_pd(_mm512_maskz_permutexvar_pd(
                                              0xFF, of_value[i], em),
                                            v_mid),
                              v_mid));
              _mm512_storeu_pd(x + k,
                               _mm512_add_pd(_mm512_loadu_pd(x + k),
                                             _mm512_mul_pd(DT, v_new)));
            }
          for (int i = 0; i < 24; ++i)
            power += term[i];
        }
#endif
      for (; n < n1; ++n)
        {
          const double im = c2 / m[n];
          for (unsigned int d = 0; d < 3; ++d)
            {
              const double v_old = v[3 * n + d];
              v[3 * n + d]       = c1 * v_old + im * f[3 * n + d];
              const double v_mid = 0.5 * (v_old + v[3 * n + d]);
              power += eta * m[n] * v_mid * v_mid;
              x[3 * n + d] += dt * v[3 * n + d];
            }
        }
      return power;
    }
  } // namespace

  void
  ExplicitSolver::central_difference_update(const double *const m)
  {
    double *const    x  = model.x.data();
    double *const    v  = model.v.data();
    double *const    f  = model.f.data();
    const Partition &P  = *parts;
    const int        n0 = P.node_begin(), n1 = P.node_end();
    const double     a  = 0.5 * mass_damping * dt;
    const double     c1 = (1 - a) / (1 + a), c2 = dt / (1 + a);
    node_block_work.resize(P.n_blocks(), 0.);
#pragma omp parallel
    {
      // block k of nodes is the nodes of block k of tets
      const ThreadShares::Stretch s =
        tet_shares.begin_stretch(P.block_begin(), P.block_end());
      for (int blk = s.begin; blk < s.end; ++blk)
        {
          const double power =
            update_nodes(in_lanes,
                         std::max(n0, 4 * P.block_first_tet(blk)),
                         std::min(n1, 4 * P.block_first_tet(blk + 1)),
                         x,
                         v,
                         f,
                         m,
                         c1,
                         c2,
                         mass_damping,
                         dt);
          node_block_work[blk] += power * dt;
        }
      tet_shares.end_stretch(s);
    }
  }
} // namespace fdem
