/**
 * @file
 * Steps 2 and 3 of ExplicitSolver::advance(): the joints (eq 11-12, Fig. 5:
 * kinematics, cohesive law, pair forces, work and breaks), joint_lanes
 * joints at a time on the elastic path or each joint alone, and the gather
 * of their pair forces onto the tets' nodes.
 */

#include <fdem/mechanics/explicit_solver.h>

#include "lane_kernels.h"

#include <algorithm>

#include <omp.h>

namespace fdem
{
#if defined(__AVX512F__)
  using internal::Eight;
#endif

  namespace
  {
    /// Each tet t0 <= t < t1 adds the pair forces of the intact joints on
    /// its faces to its nodes' forces @p f, face by face (the pairs' nodes
    /// 2 bits each in @p face_pair_vertices). With AVX-512 and @p in_lanes
    /// a tet's forces in two vectors, else one value at a time (the same
    /// bits: ExplicitSolver::compute_in_lanes()).
    void
    gather_faces([[maybe_unused]] const bool in_lanes,
                 const int                   t0,
                 const int                   t1,
                 double *__restrict const f,
                 const std::int32_t *__restrict const face_joint,
                 const std::uint8_t *__restrict const face_pair_vertices,
                 const FailureMode *__restrict const joint_state,
                 const double *__restrict const joint_force)
    {
      constexpr unsigned int S = FDEMModel::pair_group;
      // the joint on face fc of tet t (2 j + side) if it is intact, else -1
      const auto intact_joint = [&](const int t, const unsigned int fc) {
        const int code = face_joint[4 * t + fc];
        return code >= 0 && joint_state[code >> 1] == FailureMode::intact ?
                 code :
                 -1;
      };
#if defined(__AVX512F__)
      // the tet's 12 forces in two vectors; a face's 9 pair forces (value
      // k = 3 p + d of the pair group, 8 apart) permuted onto the
      // positions 3 v_p + d of its nodes and added there only (masked:
      // the face's 4th node keeps its bits)
      static_assert(S == 8, "a joint's 9 values 8 apart");
      struct Placement
      {
        __m512i  low, high; // source of positions 0-7 and 8-11
        __mmask8 low_mask, high_mask;
      };
      static const auto placement = [] {
        std::array<Placement, 64> table{};
        for (unsigned int w = 0; w < 64; ++w)
          {
            long long low[8] = {}, high[8] = {};
            unsigned  lm = 0, hm = 0;
            for (unsigned int p = 0; p < 3; ++p)
              for (unsigned int d = 0; d < 3; ++d)
                {
                  const unsigned int k      = 3 * ((w >> (2 * p)) & 3) + d;
                  const long long    source = 3 * p + d; // 8: the broadcast
                  if (k < 8)
                    low[k] = source, lm |= 1u << k;
                  else
                    high[k - 8] = source, hm |= 1u << (k - 8);
                }
            table[w] = {_mm512_loadu_si512(low),
                        _mm512_loadu_si512(high),
                        static_cast<__mmask8>(lm),
                        static_cast<__mmask8>(hm)};
          }
        return table;
      }();
      for (int t = t0; in_lanes && t < t1; ++t)
        {
          double *const ft   = f + 12 * std::size_t(t);
          __m512d       low  = _mm512_loadu_pd(ft);
          __m512d       high = _mm512_maskz_loadu_pd(0x0F, ft + 8);
          for (unsigned int fc = 0; fc < 4; ++fc)
            {
              const int code = intact_joint(t, fc);
              if (code < 0)
                continue;
              const unsigned int j = code >> 1, side = code & 1;
              const double      *fj = joint_force + FDEMModel::pair_value(j, 0);
              const __m512d      sign = _mm512_set1_pd(side == 0 ? 1. : -1.);
              const __m512d      g    = _mm512_setr_pd(fj[0],
                                               fj[S],
                                               fj[2 * S],
                                               fj[3 * S],
                                               fj[4 * S],
                                               fj[5 * S],
                                               fj[6 * S],
                                               fj[7 * S]);
              const __m512d      g8   = _mm512_set1_pd(fj[S * 8]);
              const Placement   &at = placement[face_pair_vertices[4 * t + fc]];
              low                   = _mm512_mask_add_pd(
                low,
                at.low_mask,
                low,
                _mm512_mul_pd(sign, _mm512_permutex2var_pd(g, at.low, g8)));
              high = _mm512_mask_add_pd(
                high,
                at.high_mask,
                high,
                _mm512_mul_pd(sign, _mm512_permutex2var_pd(g, at.high, g8)));
            }
          _mm512_storeu_pd(ft, low);
          _mm512_mask_storeu_pd(ft + 8, 0x0F, high);
        }
      if (in_lanes)
        return;
#endif
      for (int t = t0; t < t1; ++t)
        for (unsigned int fc = 0; fc < 4; ++fc)
          {
            const int code = intact_joint(t, fc);
            if (code < 0)
              continue;
            const unsigned int j = code >> 1, side = code & 1;
            const double       sign = side == 0 ? 1. : -1.;
            const double      *fj   = joint_force + FDEMModel::pair_value(j, 0);
            const unsigned int vertices = face_pair_vertices[4 * t + fc];
            for (unsigned int p = 0; p < 3; ++p)
              {
                const unsigned int n = 4 * t + ((vertices >> (2 * p)) & 3);
                f[3 * n] += sign * fj[S * (3 * p)];
                f[3 * n + 1] += sign * fj[S * (3 * p + 1)];
                f[3 * n + 2] += sign * fj[S * (3 * p + 2)];
              }
          }
    }

    /// The elastic step's inputs of the L intact joints @p j, one joint per
    /// lane: their laws' penalty, friction and softening at no damage, their
    /// strengths (the law's or the joint's Weibull draws), sizes and last
    /// normal stresses, as vectors where they are @p consecutive (and one
    /// law if they share it); false, having read no more, if one of them
    /// is not intact or has damage or a plastic length.
    template <int L>
    FDEM_KERNEL bool
    read_elastic_joints(const FDEMModel             &model,
                        const std::vector<JointLaw> &joint_laws,
                        const unsigned int          *j,
                        const bool                   consecutive,
                        Lanes<L>                    &penalty,
                        Lanes<L>                    &h,
                        Lanes<L>                    &f_t,
                        Lanes<L>                    &c,
                        Lanes<L>                    &tan_phi,
                        Lanes<L>                    &z,
                        Lanes<L>                    &sigma_before)
    {
      using T         = Lanes<L>;
      using V         = typename T::Vector;
      const auto load = [&j](const std::vector<double> &a, T &to) {
        __builtin_memcpy(&to.v, &a[j[0]], sizeof(V));
      };
      // lane l's law (its strengths the law's; Weibull draws are read below)
      const auto lane_law = [&](const int l) {
        const JointLaw &law = joint_laws[model.joint_material[j[l]]];
        penalty[l]          = law.penalty;
        tan_phi[l]          = law.tan_friction;
        z[l]                = softening(law.law, 0.0);
        f_t[l]              = law.tensile_strength;
        c[l]                = law.cohesion;
      };
      const bool own = model.sampled_strengths;
      if (consecutive)
        {
          // the same values as one lane at a time (below), read as
          // vectors, and one law if the joints share it
          std::uint64_t states[L / 8 + (L % 8 != 0)] = {};
          __builtin_memcpy(states, &model.joint_state[j[0]], L);
          for (const auto s : states)
            if (s != 0) // FailureMode::intact is 0
              return false;
          T damage, length;
          load(model.joint_damage, damage);
          load(model.joint_plastic_length, length);
          if (!((damage == 0.) & (length == 0.)).all())
            return false;
          if (internal::same_bytes<L>(&model.joint_material[j[0]]))
            {
              const JointLaw &law = joint_laws[model.joint_material[j[0]]];
              penalty             = law.penalty;
              tan_phi             = law.tan_friction;
              z                   = softening(law.law, 0.0);
              f_t                 = law.tensile_strength;
              c                   = law.cohesion;
            }
          else
            for (int l = 0; l < L; ++l)
              lane_law(l);
          if (own)
            {
              load(model.joint_tensile_strength, f_t);
              load(model.joint_cohesion, c);
            }
          load(model.joint_size, h);
          load(model.joint_normal_stress, sigma_before);
        }
      else
        {
          for (int l = 0; l < L; ++l)
            if (model.joint_state[j[l]] != FailureMode::intact ||
                model.joint_damage[j[l]] != 0 ||
                model.joint_plastic_length[j[l]] != 0)
              return false;
          for (int l = 0; l < L; ++l)
            {
              lane_law(l);
              if (own)
                {
                  f_t[l] = model.joint_tensile_strength[j[l]];
                  c[l]   = model.joint_cohesion[j[l]];
                }
              h[l]            = model.joint_size[j[l]];
              sigma_before[l] = model.joint_normal_stress[j[l]];
            }
        }
      return true;
    }

    /// The plastic slips @p slip_pl of the L joints @p j and the positions
    /// @p x of their nodes (faces a and b: @p xa, @p xb), with AVX-512 by
    /// shuffles.
    template <int L>
    FDEM_KERNEL void
    read_joint_slips_and_nodes(const FDEMModel            &model,
                               const unsigned int         *j,
                               const double               *x,
                               [[maybe_unused]] const bool consecutive,
                               Lanes<L> (&slip_pl)[2],
                               Lanes<L> (&xa)[3][3],
                               Lanes<L> (&xb)[3][3])
    {
#if defined(__AVX512F__)
      if (consecutive)
        {
          // the 8 joints' (s_0, s_1) pairs as two vectors, split into s_0
          // and s_1 (on this path they are 0: a plastic slip comes with a
          // plastic length; read all the same, for the bits of -0)
          static_assert(L == 8, "8 lanes with AVX-512");
          Eight lo, hi;
          __builtin_memcpy(&lo, &model.joint_plastic_slip[2 * j[0]], 64);
          __builtin_memcpy(&hi, &model.joint_plastic_slip[2 * j[0] + 8], 64);
          slip_pl[0].v =
            __builtin_shufflevector(lo, hi, 0, 2, 4, 6, 8, 10, 12, 14);
          slip_pl[1].v =
            __builtin_shufflevector(lo, hi, 1, 3, 5, 7, 9, 11, 13, 15);
        }
      else
#endif
        for (int l = 0; l < L; ++l)
          {
            slip_pl[0][l] = model.joint_plastic_slip[2 * j[l]];
            slip_pl[1][l] = model.joint_plastic_slip[2 * j[l] + 1];
          }
#if defined(__AVX512F__)
      if constexpr (L == 8)
        for (unsigned int p = 0; p < 6; ++p)
          {
            // node p (of faces a and b) of the 8 joints: x, y, z of each
            // to lanes
            const double *row[8];
            for (int l = 0; l < 8; ++l)
              row[l] = x + 3 * model.joint_nodes[j[l]][p];
            Eight c[4];
            internal::rows_to_lanes(row, c, 0x7);
            auto &n = p < 3 ? xa[p] : xb[p - 3];
            for (unsigned int d = 0; d < 3; ++d)
              n[d].v = c[d];
          }
      else
#endif
        for (int l = 0; l < L; ++l)
          {
            const auto &jn = model.joint_nodes[j[l]];
            for (unsigned int p = 0; p < 3; ++p)
              for (unsigned int d = 0; d < 3; ++d)
                {
                  xa[p][d][l] = x[3 * jn[p] + d];
                  xb[p][d][l] = x[3 * jn[3 + p] + d];
                }
          }
    }

    /// The elastic step's results of the L joints @p j: their pair forces
    /// @p fp and deltas, work, normal stress and with @p diagnostics their
    /// shear stress, opening and slip; as vectors where they are
    /// @p consecutive, each lane the operations of the loop over the
    /// joints.
    template <bool diagnostics, int L>
    FDEM_KERNEL void
    store_elastic_joints(FDEMModel                         &model,
                         const unsigned int                *j,
                         const bool                         consecutive,
                         const Lanes<L>                     fp[3][3],
                         const JointKinematicsOf<Lanes<L>> &jk,
                         const Lanes<L>                    &normal_stress,
                         const Lanes<L>                    &shear_stress)
    {
      using T                  = Lanes<L>;
      using V                  = typename T::Vector;
      constexpr unsigned int S = FDEMModel::pair_group;
      static_assert(S % L == 0, "a group holds whole lanes of joints");
      if (consecutive)
        {
          // L consecutive joints in one group (the common case): their
          // values as vectors, each lane the operations of the loop below
          double *F = &model.joint_force[FDEMModel::pair_value(j[0], 0)];
          double *D = &model.joint_delta[FDEMModel::pair_value(j[0], 0)];
          T       work(0.);
          for (unsigned int p = 0; p < 3; ++p)
            for (unsigned int d = 0; d < 3; ++d)
              {
                const unsigned int i = S * (3 * p + d);
                T                  f_old, d_old;
                __builtin_memcpy(&f_old.v, F + i, sizeof(V));
                __builtin_memcpy(&d_old.v, D + i, sizeof(V));
                work += 0.5 * (fp[p][d] + f_old) * (jk.delta[p][d] - d_old);
                __builtin_memcpy(F + i, &fp[p][d].v, sizeof(V));
                __builtin_memcpy(D + i, &jk.delta[p][d].v, sizeof(V));
              }
          const auto store = [&j](std::vector<double> &a, const T &value) {
            __builtin_memcpy(&a[j[0]], &value.v, sizeof(V));
          };
          T w;
          __builtin_memcpy(&w.v, &model.joint_work[j[0]], sizeof(V));
          store(model.joint_work, w + (work - 0.)); // - handed, as below
          store(model.joint_normal_stress, normal_stress);
          if constexpr (diagnostics)
            {
              store(model.joint_shear_stress, shear_stress);
              store(model.joint_opening, jk.opening);
              store(model.joint_slip, jk.slip);
            }
          return;
        }
      for (int l = 0; l < L; ++l)
        {
          double *fj   = &model.joint_force[FDEMModel::pair_value(j[l], 0)];
          double *dj   = &model.joint_delta[FDEMModel::pair_value(j[l], 0)];
          double  work = 0;
          for (unsigned int p = 0; p < 3; ++p)
            for (unsigned int d = 0; d < 3; ++d)
              {
                const unsigned int i = S * (3 * p + d);
                work +=
                  0.5 * (fp[p][d][l] + fj[i]) * (jk.delta[p][d][l] - dj[i]);
                fj[i] = fp[p][d][l];
                dj[i] = jk.delta[p][d][l];
              }
          const double handed = 0; // as advance_joint: none, nothing broke
          model.joint_work[j[l]] += work - handed;
          model.joint_normal_stress[j[l]] = normal_stress[l];
          if constexpr (diagnostics)
            {
              model.joint_shear_stress[j[l]] = shear_stress[l];
              model.joint_opening[j[l]]      = jk.opening[l];
              model.joint_slip[j[l]]         = jk.slip[l];
            }
        }
    }
  } // namespace

  void
  ExplicitSolver::compute_joint_forces()
  {
    const Partition    &P         = *parts;
    const double *const x         = model.x.data();
    const int           n_threads = omp_get_max_threads();
    const bool          all       = !P.distributed();
    const int           nj        = P.n_computed_joints();
    const auto         *jlist     = P.joints.data();
    thread_events.resize(n_threads);
#pragma omp parallel
    {
      auto &my_events = thread_events[omp_get_thread_num()];
      my_events.clear();
      constexpr int               L = joint_lanes;
      const ThreadShares::Stretch s =
        joint_shares.begin_stretch(0, (nj + L - 1) / L);
      const int ie = std::min(nj, s.end * L);
      for (int i0 = s.begin * L, i1; i0 < ie; i0 = i1)
        {
          // L joints at a time; a run of consecutive joints of the list
          // (a process's own joints) that starts off a multiple of L
          // first takes the joints up to one alone, so that the rest of
          // the run is read and written as vectors (each joint's bits do
          // not depend on its group)
          i1                       = std::min(ie, i0 + L);
          const unsigned int first = all ? i0 : jlist[i0];
          if (!all && first % L != 0 && i0 + 1 < ie &&
              jlist[i0 + 1] == first + 1)
            i1 = std::min<int>(i1, i0 + L - first % L);
          unsigned int j[L];
          for (int i = i0; i < i1; ++i)
            j[i - i0] = all ? i : jlist[i];
          // the side-b nodes of the joints a few lanes ahead, on their way
          // from memory while these are computed (no effect on any value):
          // the 12 positions of that tet, two lines (side a's tets come in
          // order); the tet from the joint's node b0 (= 4 b + v), whose
          // line of joint_nodes these joints read anyway, not joint_tets
          constexpr int ahead = 2 * L;
          for (int i = i0 + ahead; i < std::min(nj, i1 + ahead); ++i)
            {
              const double *xb =
                x + 12 * (model.joint_nodes[all ? i : jlist[i]][3] / 4);
              __builtin_prefetch(xb);
              __builtin_prefetch(xb + 8);
            }
          if (in_lanes && i1 - i0 == L &&
              (joint_diagnostics ? advance_elastic_joints<true>(j, x) :
                                   advance_elastic_joints<false>(j, x)))
            continue;
          for (int l = 0; l < i1 - i0; ++l)
            if (model.joint_state[j[l]] == FailureMode::intact)
              advance_joint(j[l], x, all || P.owns_joint(j[l]), my_events);
        }
      joint_shares.end_stretch(s);
    }
    // thread i holds the i-th stretch of joints, so the concatenation is
    // in joint order whatever the number of threads and their shares
    for (auto &te : thread_events)
      pending_events.insert(pending_events.end(), te.begin(), te.end());
  }

  void
  ExplicitSolver::advance_joint(const unsigned int       j,
                                const double            *x,
                                const bool               report,
                                std::vector<BreakEvent> &events)
  {
    const bool            sampled = model.sampled_strengths;
    const auto           &jn      = model.joint_nodes[j];
    const double         *xa[3] = {x + 3 * jn[0], x + 3 * jn[1], x + 3 * jn[2]};
    const double         *xb[3] = {x + 3 * jn[3], x + 3 * jn[4], x + 3 * jn[5]};
    const JointKinematics jk    = joint_kinematics(xa, xb);
    // the slot's law, with the joint's own strengths where they are
    // Weibull draws (a copy only then)
    const JointLaw &slot_law = joint_laws[model.joint_material[j]];
    JointLaw        own;
    if (sampled)
      {
        own                  = slot_law;
        own.tensile_strength = model.joint_tensile_strength[j];
        own.cohesion         = model.joint_cohesion[j];
      }
    const JointLaw &law = sampled ? own : slot_law;
    const double    h   = model.joint_size[j];
    JointState      before;
    before.damage          = model.joint_damage[j];
    before.plastic_slip[0] = model.joint_plastic_slip[2 * j];
    before.plastic_slip[1] = model.joint_plastic_slip[2 * j + 1];
    before.plastic_length  = model.joint_plastic_length[j];
    const JointResponse r  = joint_cohesive_law(
      jk.opening, jk.slip_local, h, before, model.joint_normal_stress[j], law);
    const Vec3 sp = r.state.plastic_length > 0 ?
                      plastic_slip_vector(jk, r.state) :
                      Vec3{{0, 0, 0}};
    // pair forces of the secant law and the work done on the joint:
    // trapezoidal, per node pair, from the last step's state
    const double k = law.penalty / h;
    // value k of the joint's pair forces and deltas: fj[S * k], dj[S * k]
    constexpr unsigned int S  = FDEMModel::pair_group;
    double                *fj = &model.joint_force[FDEMModel::pair_value(j, 0)];
    double                *dj = &model.joint_delta[FDEMModel::pair_value(j, 0)];
    const bool             gone = r.broken != FailureMode::intact;
    double                 work = 0;
    // a joint that breaks in compression hands its elastic energy to
    // the contact across it (whose penalty there equals the joint's
    // stiffness): that part is not dissipated
    double handed = 0;
    if (gone && jk.opening < 0 && contact_solver)
      for (unsigned int p = 0; p < 3; ++p)
        for (unsigned int d = 0; d < 3; ++d)
          handed += 0.5 * fj[S * (3 * p + d)] * (dj[S * (3 * p + d)] - sp[d]);
    for (unsigned int p = 0; p < 3; ++p)
      {
        const Vec3 fp =
          gone ? Vec3{{0, 0, 0}} : joint_pair_force(jk, r, sp, k, p);
        for (unsigned int d = 0; d < 3; ++d)
          {
            const unsigned int i = S * (3 * p + d);
            work += 0.5 * (fp[d] + fj[i]) * (jk.delta[p][d] - dj[i]);
            fj[i] = fp[d];
            dj[i] = jk.delta[p][d];
          }
      }
    model.joint_work[j] += work - handed;
    model.joint_damage[j]               = r.state.damage;
    model.joint_plastic_slip[2 * j]     = r.state.plastic_slip[0];
    model.joint_plastic_slip[2 * j + 1] = r.state.plastic_slip[1];
    model.joint_plastic_length[j]       = r.state.plastic_length;
    model.joint_normal_stress[j]        = r.normal_stress;
    model.joint_shear_stress[j]         = r.shear_stress;
    model.joint_opening[j]              = jk.opening;
    model.joint_slip[j]                 = jk.slip;
    if (gone)
      {
        model.joint_state[j] = r.broken;
        if (!report)
          return;
        Vec3 c;
        for (unsigned int d = 0; d < 3; ++d)
          c[d] =
            (xa[0][d] + xa[1][d] + xa[2][d] + xb[0][d] + xb[1][d] + xb[2][d]) /
            6.;
        events.push_back({step + 1,
                          coupled_step,
                          time + dt,
                          static_cast<unsigned int>(j),
                          r.broken,
                          c,
                          handed,
                          model.joint_tensile_strength[j],
                          model.grain_boundary(j)});
      }
  }

  template <bool diagnostics>
  bool
  ExplicitSolver::advance_elastic_joints(const unsigned int *j, const double *x)
  {
    constexpr int L = joint_lanes;
    using T         = Lanes<L>;
    // L consecutive joints from a multiple of L (one process: always)
    const bool consecutive = j[0] % L == 0 && j[L - 1] == j[0] + L - 1;
    T          xa[3][3], xb[3][3];
    T          penalty, h, f_t, c, tan_phi, z, slip_pl[2], sigma_before;
    if (!read_elastic_joints<L>(model,
                                joint_laws,
                                j,
                                consecutive,
                                penalty,
                                h,
                                f_t,
                                c,
                                tan_phi,
                                z,
                                sigma_before))
      return false;
    read_joint_slips_and_nodes<L>(model, j, x, consecutive, slip_pl, xa, xb);
    const JointKinematicsOf<T>  jk = joint_kinematics_of<T>(xa, xb);
    const JointElasticLimits<T> lim =
      joint_elastic_limits(penalty, h, f_t, c, tan_phi, sigma_before);
    const T &k = lim.k, &o_p = lim.o_p, &s_p = lim.s_p;
    const T  sigma_trial = k * jk.opening;
    const T  se[2]       = {jk.slip_local[0] - slip_pl[0],
                            jk.slip_local[1] - slip_pl[1]};
    const T  se_n        = sqrt(se[0] * se[0] + se[1] * se[1]);
    if (!(jk.opening <= o_p).all() || !(se_n <= s_p).all())
      return false;

    // inside the elastic range: the fast path of joint_cohesive_law
    const T rotation = z * o_p / o_p;
    T       normal_stress, shear_traction[2], shear_stress;
    joint_tractions(jk.opening,
                    sigma_trial,
                    f_t,
                    z,
                    k,
                    se,
                    se_n,
                    s_p,
                    normal_stress,
                    shear_traction,
                    shear_stress);
    const std::array<T, 3> no_slip = {{T(0.), T(0.), T(0.)}};
    T                      fp[3][3];
    for (unsigned int p = 0; p < 3; ++p)
      {
        const std::array<T, 3> f =
          joint_pair_force_of(jk, normal_stress, rotation, z, no_slip, k, p);
        for (unsigned int d = 0; d < 3; ++d)
          fp[p][d] = f[d];
      }
    store_elastic_joints<diagnostics, L>(
      model, j, consecutive, fp, jk, normal_stress, shear_stress);
    return true;
  }

  void
  ExplicitSolver::gather_joint_forces(const int t0, const int t1)
  {
#pragma omp parallel
    {
      // the tets' blocks as in the tets' loop (the same thread's nodes)
      const ThreadShares::Stretch s =
        tet_shares.begin_stretch(parts->block_begin(), parts->block_end());
      gather_faces(in_lanes,
                   std::max(t0, parts->block_first_tet(s.begin)),
                   std::min(t1, parts->block_first_tet(s.end)),
                   model.f.data(),
                   model.face_joint.data(),
                   face_pair_vertices.data(),
                   model.joint_state.data(),
                   model.joint_force.data());
      tet_shares.end_stretch(s);
    }
  }
} // namespace fdem
