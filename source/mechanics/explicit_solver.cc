#include <fdem/base/exceptions.h>
#include <fdem/base/random.h>
#include <fdem/discretization/local_model.h>
#include <fdem/mechanics/explicit_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include <omp.h>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace fdem
{
#if defined(__AVX512F__)
  namespace
  {
    // Rows of 4 doubles to lanes and back with AVX-512 (shuffles of the
    // vector extension: unpacks and two-source permutes), instead of one
    // insert per double.
    using Quad  = double __attribute__((vector_size(32)));
    using Eight = Lanes<8>::Vector;

    /// 4 values at each of @p row[0 .. 7] (the first 3 where @p mask is 7;
    /// the 4th is then 0 and nothing past the 3rd is read) as 4 vectors of
    /// 8 lanes: @p column[c] holds value c of every row.
    inline void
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
    inline void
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
  } // namespace
#endif

  namespace
  {
    /// Whether the L <= 8 bytes from @p p (L elements' materials or law
    /// slots) are all p[0]: one compare of 64 bits.
    template <int L>
    inline bool
    same_bytes(const std::uint8_t *const p)
    {
      static_assert(L <= 8, "L bytes in 64 bits");
      std::uint64_t b = 0;
      __builtin_memcpy(&b, p, L);
      constexpr std::uint64_t ones = 0x0101010101010101ull >> (64 - 8 * L);
      return b == ones * p[0];
    }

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
  } // namespace

  ExplicitSolver::ExplicitSolver(
    FDEMModel                                         &m,
    const Parameters::Time                            &time_stepping,
    const Parameters::Mechanics                       &mechanics,
    const std::vector<Parameters::MechanicalMaterial> &materials,
    const std::vector<double>                         &density,
    const std::vector<Parameters::Boundary>           &boundaries,
    std::unique_ptr<ContactSolver>                     contact,
    const Parameters::GrainBoundary                   *grain_boundary,
    const MPI_Comm                                     comm,
    const LocalModel                                  *part)
    : model(m)
    , mass_damping(mechanics.mass_damping)
    , contact_solver(std::move(contact))
  {
    if (part && &part->model != &model)
      throw std::logic_error(
        "ExplicitSolver: a part's solver on another model");
    parts = part ? std::make_unique<Partition>(*part, comm) :
                   std::make_unique<Partition>(model, comm);
    for (const auto &mat : materials)
      {
        tet_materials.push_back(mat.tet_material());
        joint_laws.push_back(mat.joint_law(mechanics.softening_law));
        modulus_varies |= mat.modulus_factor != "1";
      }
    for (const auto &mat : materials)
      weibull_modulus.push_back(mat.weibull_modulus);
    if (!model.grain.empty())
      {
        // slots n_materials + m: the grain boundaries next to material m
        if (!grain_boundary)
          throw InputError("A grain structure needs the grain boundaries' "
                           "law (subsection 'grains').");
        for (const auto &mat : materials)
          {
            joint_laws.push_back(
              grain_boundary->joint_law(mat, mechanics.softening_law));
            weibull_modulus.push_back(grain_boundary->weibull_modulus);
          }
      }
    strength_seed = mechanics.strength_seed;
    assign_joint_strengths();
    for (unsigned int d = 0; d < 3; ++d)
      gravity[d] = mechanics.gravity[d];
    // joints broken from the start (FDEMModel::assign_materials; a part
    // of the mesh counts the joints it owns, summed over the processes)
    {
      unsigned long pre = 0;
      if (parts->is_part())
        {
          for (const unsigned int j : parts->own_joints())
            pre += model.joint_state[j] == FailureMode::pre_existing;
          pre = dealii::Utilities::MPI::sum(pre, comm);
        }
      else
        for (unsigned int j = 0; j < model.n_joints; ++j)
          pre += model.joint_state[j] == FailureMode::pre_existing;
      broken_count[static_cast<unsigned int>(FailureMode::pre_existing)] += pre;
    }

    // the gather's node of each pair: a node of the tet itself (4 t + v)
    face_pair_vertices.assign(4 * model.n_tets, 0);
    for (unsigned int t = 0; t < model.n_tets; ++t)
      for (unsigned int fc = 0; fc < 4; ++fc)
        if (const int code = model.face_joint[4 * t + fc]; code >= 0)
          for (unsigned int p = 0; p < 3; ++p)
            {
              const unsigned int v =
                model.joint_nodes[code >> 1][3 * (code & 1) + p] - 4 * t;
              if (v >= 4)
                throw std::logic_error("a joint's node outside its tet");
              face_pair_vertices[4 * t + fc] |= v << (2 * p);
            }

    bcs = std::make_unique<BoundaryConditions>(
      model, boundaries, materials, part ? &part->boundary_ids : nullptr);
    if (contact_solver)
      contact_solver->set_partition(model, parts.get());
    tet_block_work.assign(parts->n_blocks(), 0.);
    node_block_work.assign(tet_block_work.size(), 0.);
    thermal_block_work.assign(tet_block_work.size(), 0.);
    scaling_block_work.assign(tet_block_work.size(), 0.);

    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (unsigned int n = 0; n < model.n_nodes; ++n)
      for (unsigned int d = 0; d < 3; ++d)
        {
          lo[d] = std::min(lo[d], model.X0[3 * n + d]);
          hi[d] = std::max(hi[d], model.X0[3 * n + d]);
        }
    if (part) // the whole mesh's box
      for (unsigned int d = 0; d < 3; ++d)
        {
          lo[d] = dealii::Utilities::MPI::min(lo[d], comm);
          hi[d] = dealii::Utilities::MPI::max(hi[d], comm);
        }
    domain_size = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) +
                            (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                            (hi[2] - lo[2]) * (hi[2] - lo[2]));

    mass_scaling = mechanics.mass_scaling;
    if (mass_scaling && !contact_solver)
      throw InputError("Parameter 'mechanics/mass scaling' = true needs "
                       "contact ('contact/enable' = true): without contact "
                       "the step is the tets' and joints' anyway.");
    safety_factor = time_stepping.safety_factor;
    compute_stable_time_step(materials, density);
    set_time_step(time_stepping.time_step > 0 ?
                    time_stepping.time_step :
                    time_stepping.safety_factor * critical_step);
    if (mass_scaling)
      {
        scaled_mass = model.mass;
        update_mass_scaling();
      }
  }

  double
  ExplicitSolver::added_mass_fraction() const
  {
    return mass_scaling ? added_fraction : 0;
  }

  void
  ExplicitSolver::update_mass_scaling()
  {
    // A free face (on the boundary or across a broken joint) of a contact
    // candidate can touch: its contact stiffness goes to its nodes (once;
    // a face keeps it). A node whose limit 2 / omega (sqrt(1 + xi^2) - xi)
    // falls below dt / safety gets the mass M' = M omega^2 / omega'^2 with
    // omega'^2 = 1 / (dc^2 / 4 + dc r), dc = dt / safety, r = mu / M: the
    // frequency whose limit is dc. Its momentum is kept; the kinetic
    // energy that costs is counted as damping work.
    seen_detections = contact_solver->statistics.detections;
    std::vector<unsigned int> changed;
    auto                      mark = [&](const unsigned int t) {
      for (unsigned int o = 0; o < 4; ++o)
        {
          const int code = model.face_joint[4 * t + o];
          if (face_touching[4 * t + o] ||
              (code >= 0 &&
               model.joint_state[code >> 1] == FailureMode::intact))
            continue;
          face_touching[4 * t + o] = 1;
          const double kc = contact_solver->face_stiffness(model, t, o);
          for (const unsigned int i : tet_face[o])
            {
              node_omega2[4 * t + i] += 2 * kc / model.mass[4 * t + i];
              changed.push_back(4 * t + i);
            }
        }
    };
    // the candidates' tets in the order of the pairs (with processes
    // collective: the same order as on one process; a part: its own tets)
    for (const auto t : contact_solver->pair_tets_in_order())
      mark(t);
    const double dc = dt / safety_factor;
    for (const unsigned int n : changed)
      {
        const double target = 1. / (0.25 * dc * dc + dc * node_xi_rate[n]);
        const double needed = model.mass[n] * node_omega2[n] / target;
        if (needed <= scaled_mass[n])
          continue;
        // the velocity and the work are the node's owner's to change
        if (parts->owns_node(n))
          {
            double      *v  = &model.v[3 * n];
            double       v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
            const double r  = scaled_mass[n] / needed;
            scaling_block_work[parts->block_of(n / 4)] +=
              0.5 * scaled_mass[n] * v2 * (1 - r);
            for (unsigned int d = 0; d < 3; ++d)
              v[d] *= r;
          }
        scaled_mass[n] = needed;
      }
    find_added_mass();
  }

  void
  ExplicitSolver::find_added_mass()
  {
    // over the nodes in order (a part: its own, after those of the
    // processes before it; collective)
    const Partition &P = *parts;
    const auto       add =
      [&](const unsigned int n0, const unsigned int n1, double *sum) {
        for (unsigned int n = n0; n < n1; ++n)
          {
            sum[0] += scaled_mass[n] - model.mass[n];
            sum[1] += model.mass[n];
          }
      };
    double sum[2] = {0, 0};
    if (P.is_part())
      {
        const auto s = P.sum_in_process_order(2, [&](double *s) {
          add(P.node_begin(), P.node_end(), s);
        });
        std::copy_n(s.begin(), 2, sum);
      }
    else
      add(0, model.n_nodes, sum);
    added_fraction = sum[0] / sum[1];
  }

  ExplicitSolver::~ExplicitSolver() = default;

  double
  ExplicitSolver::damped_limit(const double omega2, const double xi_rate)
  {
    const double w  = std::sqrt(omega2);
    const double xi = w * xi_rate;
    return 2. / w * (std::sqrt(1 + xi * xi) - xi);
  }

  double
  ExplicitSolver::node_stable_step(const unsigned int n) const
  {
    // omega^2 goes as 1 / M: the bound with the dynamic mass
    return damped_limit(node_omega2[n] * model.mass[n] / scaled_mass[n],
                        node_xi_rate[n]);
  }

  void
  ExplicitSolver::assign_joint_strengths()
  {
    // each joint's strengths: its law's, or Weibull draws of that scale
    // (a function of the seed and the joint's number alone)
    model.joint_tensile_strength.resize(model.n_joints);
    model.joint_cohesion.resize(model.n_joints);
    model.sampled_strengths = false;
    for (unsigned int j = 0; j < model.n_joints; ++j)
      {
        const unsigned int slot = model.joint_material[j];
        const unsigned int g    = parts->global_joint(j);
        const JointLaw    &law  = joint_laws.at(slot);
        const double       m    = weibull_modulus[slot];
        model.sampled_strengths |= m > 0;
        model.joint_tensile_strength[j] =
          m > 0 ? weibull_draw(law.tensile_strength,
                               m,
                               uniform_draw(strength_seed, g, 3)) :
                  law.tensile_strength;
        model.joint_cohesion[j] =
          m > 0 ?
            weibull_draw(law.cohesion, m, uniform_draw(strength_seed, g, 4)) :
            law.cohesion;
      }
  }

  void
  ExplicitSolver::compute_stable_time_step(
    const std::vector<Parameters::MechanicalMaterial> &materials,
    const std::vector<double>                         &density)
  {
    // Gershgorin-type bound of the highest frequency at each node: the tet's
    // own highest mode (2 c_p / h_min) plus 2 k / m for each joint spring
    // k = (p_f / h) A / 3 on the node; viscous damping lowers the limit to
    // (2 / omega)(sqrt(1 + xi^2) - xi) with xi = omega mu / M.
    std::vector<double> omega2(model.n_nodes, 0.);
    std::vector<double> xi_rate(model.n_nodes, 0.); // mu / M per node
    for (unsigned int t = 0; t < model.n_tets; ++t)
      {
        const auto   &mat  = materials[model.material[t]];
        const double  rho  = density[model.material[t]];
        const double *x    = &model.X0[12 * t];
        double        amax = 0;
        for (unsigned int o = 0; o < 4; ++o)
          amax = std::max(amax, 0.5 * norm(outward_face_normal(x, o)));
        const double h  = 3 * model.volume0[t] / amax;
        const double cp = std::sqrt(mat.p_wave_modulus() / rho);
        for (unsigned int i = 0; i < 4; ++i)
          {
            omega2[4 * t + i]  = 4 * cp * cp / (h * h);
            xi_rate[4 * t + i] = mat.viscous_damping / mat.p_wave_modulus();
          }
      }
    for (unsigned int j = 0; j < model.n_joints; ++j)
      {
        const double k = joint_laws[model.joint_material[j]].penalty /
                         model.joint_size[j] * model.joint_area0[j] / 3.;
        for (unsigned int n : model.joint_nodes[j])
          omega2[n] += 2 * k / model.mass[n];
      }
    if (contact_solver && !mass_scaling)
      contact_solver->add_stiffness(model, omega2);
    if (mass_scaling)
      {
        node_omega2  = omega2;
        node_xi_rate = xi_rate;
        face_touching.assign(4 * model.n_tets, 0);
      }
    // a part of the mesh: its own nodes (a ghost's node may lack joints
    // here), the smallest over the processes
    const bool         part = parts->is_part();
    const unsigned int n0   = part ? parts->node_begin() : 0,
                       n1   = part ? parts->node_end() : model.n_nodes;
    critical_step           = std::numeric_limits<double>::max();
    for (unsigned int n = n0; n < n1; ++n)
      critical_step =
        std::min(critical_step, damped_limit(omega2[n], xi_rate[n]));
    if (part)
      critical_step = dealii::Utilities::MPI::min(critical_step, parts->comm);
    if (!(critical_step > 0) || !std::isfinite(critical_step))
      {
        std::ostringstream s;
        s << "The stable step of the mechanics is " << critical_step
          << " s: the materials' 'density', \"young's modulus\", 'fracture "
             "penalty' or 'viscous damping' are out of range for this mesh "
             "(smallest element height "
          << model.min_height << " m); check the values of the materials.";
        throw InputError(s.str());
      }
  }

  void
  ExplicitSolver::set_time_step(const double new_dt)
  {
    if (!(new_dt > 0) || new_dt > critical_step)
      {
        std::ostringstream s;
        s << "Parameter 'time/time step' = " << new_dt
          << " s is above the stable limit " << critical_step
          << " s of this mesh and these materials (P-wave speed, smallest "
             "element height, fracture penalty): set 0 for the automatic "
             "step or a value below the limit.";
        throw InputError(s.str());
      }
    dt = new_dt;
  }

  Mat3
  ExplicitSolver::stress(const unsigned int t) const
  {
    Mat3 T = tet_stress(&model.x[12 * t],
                        &model.v[12 * t],
                        model.reference_inverse[t],
                        material_of(t));
    add_thermal_stress(t, T);
    return T;
  }

  std::vector<Mat3>
  ExplicitSolver::recovered_stress() const
  {
    // Each node's group (its root) sums V S over the tets with a node in
    // it, in tet order. In pieces a process computes the groups of its own
    // nodes: their tets are its own and the others' tets at the same mesh
    // vertices, whose stresses its owners send (stress_halo); summed in
    // the same order, the values are the bits of the whole state's.
    const Partition &P      = *parts;
    const bool       pieces = P.distributed() && !in_sync;
    if (pieces && !pending_events.empty())
      throw std::logic_error("ExplicitSolver::recovered_stress() in pieces "
                             "needs the breaks merged (synchronize_breaks())");
    const std::vector<std::uint32_t> root = model.bonded_roots();
    std::vector<Mat3>   sum(model.n_nodes, Mat3{{0, 0, 0, 0, 0, 0, 0, 0, 0}});
    std::vector<double> weight(model.n_nodes, 0.);
    const auto          add = [&](const unsigned int t, const Mat3 &S) {
      const double V = model.volume0[t];
      for (unsigned int v = 0; v < 4; ++v)
        {
          const auto r = root[4 * t + v];
          for (unsigned int k = 0; k < 9; ++k)
            sum[r][k] += V * S[k];
          weight[r] += V;
        }
    };
    if (!pieces)
      for (unsigned int t = 0; t < model.n_tets; ++t)
        add(t, stress(t));
    else
      {
        if (!stress_halo)
          stress_halo = std::make_unique<Partition::Halo>(P.vertex_halo(9, 17));
        std::vector<std::pair<std::uint32_t, Mat3>> others;
        stress_halo->start(
          [this](const unsigned int t, double *p) {
            const Mat3 S = stress(t);
            std::copy(S.begin(), S.end(), p);
          },
          "the recovered stress");
        stress_halo->finish(
          [&others](const unsigned int t, const double *p) {
            Mat3 S;
            std::copy_n(p, 9, S.begin());
            others.emplace_back(t, S);
          },
          "the recovered stress");
        std::sort(others.begin(),
                  others.end(),
                  [](const auto &a, const auto &b) {
                    return a.first < b.first;
                  });
        // in tet order: the others' below this process's range, its own,
        // the others' above
        auto g = others.begin();
        for (; g != others.end() && g->first < P.tet_begin; ++g)
          add(g->first, g->second);
        for (unsigned int t = P.tet_begin; t < P.tet_end; ++t)
          add(t, stress(t));
        for (; g != others.end(); ++g)
          add(g->first, g->second);
      }
    std::vector<Mat3>  out(model.n_nodes, Mat3{{0, 0, 0, 0, 0, 0, 0, 0, 0}});
    const unsigned int n0 = pieces ? P.node_begin() : 0,
                       n1 = pieces ? P.node_end() : model.n_nodes;
    for (unsigned int n = n0; n < n1; ++n)
      for (unsigned int k = 0; k < 9; ++k)
        out[n][k] = sum[root[n]][k] / weight[root[n]];
    return out;
  }

  void
  ExplicitSolver::set_thermal_stress(const std::vector<double> &s)
  {
    // the work of the load so far, then the new load from this volume on
    // (this process's tets: the work per block of them); one volume per tet
    const Partition &P      = *parts;
    const bool       loaded = !thermal_stress_of_tet.empty();
    const int        t0 = P.tet_begin, t1 = P.tet_end;
    volume_at_load.resize(model.n_tets);
#pragma omp parallel for schedule(static)
    for (int blk = P.block_begin(); blk < int(P.block_end()); ++blk)
      {
        double w = 0;
        for (int t = std::max(t0, P.block_first_tet(blk));
             t < std::min(t1, P.block_first_tet(blk + 1));
             ++t)
          {
            const double V = std::abs(tet_volume(&model.x[12 * t]));
            if (loaded)
              w -= thermal_load_work(t, V);
            volume_at_load[t] = V;
          }
        thermal_block_work[blk] += w;
      }
    thermal_stress_of_tet = s;
  }

  void
  ExplicitSolver::set_modulus_factor(const std::vector<double> &f)
  {
    const Partition &P = *parts;
    for (unsigned int t = P.tet_begin; t < P.tet_end; ++t)
      {
        const double old = modulus_factor.empty() ? 1. : modulus_factor[t];
        if (f[t] == old)
          continue;
        // strain energy density at E (factor 1) at the present strain
        const double *x   = &model.x[12 * t];
        const Mat3    T   = tet_stress(x,
                                  &model.v[12 * t],
                                  model.reference_inverse[t],
                                  tet_materials[model.material[t]],
                                  true);
        const Mat3    eps = tet_strain(x, model.reference_inverse[t]);
        double        w   = 0;
        for (unsigned int k = 0; k < 9; ++k)
          w += 0.5 * T[k] * eps[k];
        thermal_block_work[P.block_of(t)] +=
          (f[t] - old) * w * model.volume0[t];
      }
    modulus_factor = f;
  }

  std::vector<double>
  ExplicitSolver::thermal_work_since_load(const unsigned int t0,
                                          const unsigned int t1) const
  {
    // per block of Partition::block tets from t0 (a block boundary)
    std::vector<double> w((t1 - t0 + Partition::block - 1) / Partition::block,
                          0.);
    if (thermal_stress_of_tet.empty())
      return w;
    for (unsigned int t = t0; t < t1; ++t)
      w[(t - t0) / Partition::block] -=
        thermal_load_work(t, std::abs(tet_volume(&model.x[12 * t])));
    return w;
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
    if (modulus_factor.empty() && same_bytes<L>(&model.material[t]))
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
          rows_to_lanes(row, c);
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
        rows_to_lanes(mass, m);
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
            lanes_to_rows(c, row);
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

  template <bool diagnostics>
  bool
  ExplicitSolver::advance_elastic_joints(const unsigned int *j, const double *x)
  {
    constexpr int L = joint_lanes;
    using T         = Lanes<L>;
    using V         = typename T::Vector;
    // L consecutive joints from a multiple of L (one process: always)
    const bool consecutive = j[0] % L == 0 && j[L - 1] == j[0] + L - 1;
    const auto load        = [&j](const std::vector<double> &a, T &to) {
      __builtin_memcpy(&to.v, &a[j[0]], sizeof(V));
    };
    T xa[3][3], xb[3][3];
    T penalty, h, f_t, c, tan_phi, z, slip_pl[2], sigma_before;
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
        // the same values as one lane at a time (below), read as vectors,
        // and one law if the joints share it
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
        if (same_bytes<L>(&model.joint_material[j[0]]))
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
          // node p (of faces a and b) of the 8 joints: x, y, z of each to
          // lanes
          const double *row[8];
          for (int l = 0; l < 8; ++l)
            row[l] = x + 3 * model.joint_nodes[j[l]][p];
          Eight c[4];
          rows_to_lanes(row, c, 0x7);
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
        return true;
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
              work += 0.5 * (fp[p][d][l] + fj[i]) * (jk.delta[p][d][l] - dj[i]);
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
    return true;
  }

  void
  ExplicitSolver::advance()
  {
    double     t_last = omp_get_wtime();
    const auto passed = [&](const Pass p) {
      const double now = omp_get_wtime();
      pass_seconds[p] += now - t_last;
      t_last = now;
    };
    double *const       x  = model.x.data();
    double *const       v  = model.v.data();
    double *const       f  = model.f.data();
    const double *const m  = dynamic_mass();
    const Partition    &P  = *parts;
    const int           t0 = P.tet_begin, t1 = P.tet_end;
    const int           n0 = P.node_begin(), n1 = P.node_end();
    if (P.distributed())
      in_sync = false;

    // 0. The positions of the ghost tets (the other side of the joints
    //    between two processes) travel while the tets' forces are computed.
    if (P.distributed())
      parts->start_ghost_exchange(x);

    // 1. Tet forces (eq 9-10) and gravity: each tet writes its own 4 nodes.
    //    The viscous work is kept per block of tets, so that its total does
    //    not depend on the number of threads or processes.
    tet_block_work.resize(P.n_blocks(), 0.);
    tet_shares.team_of(omp_get_max_threads());
    joint_shares.team_of(omp_get_max_threads());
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
    if (P.distributed())
      parts->finish_ghost_exchange(x);
    passed(tets_pass);

    // 2. Joints (eq 11-12, Fig. 5): each joint writes its own force buffer;
    //    with processes, the joints with a tet here (those between two
    //    processes on both, with the same bits), breaks reported by the
    //    joint's owner.
    const int   n_threads = omp_get_max_threads();
    const bool  all       = !P.distributed();
    const int   nj        = all ? model.n_joints : P.joints.size();
    const auto *jlist     = P.joints.data();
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

    passed(joints_pass);

    // 3. Each tet gathers the forces of the joints on its faces.
    gather_joint_forces(t0, t1);
    passed(gather_pass);

    // 4. Contact between tets that broke apart (eq 2-8). With processes,
    //    the breaks of all (and so every joint's state) are merged now; a
    //    process holds the pairs with a tet of its own and computes their
    //    forces (ContactSolver::set_partition).
    bool broke = false;
    if (contact_solver)
      {
        broke = merge_events();
        contact_solver->add_forces(model, dt, broke);
        // before the update: the new candidates' faces need their mass now
        if (mass_scaling &&
            contact_solver->statistics.detections != seen_detections)
          update_mass_scaling();
      }
    else if (all)
      merge_events();

    // 5. Tractions and pressures on boundary faces (few: serial).
    bcs->add_loads(model, time, dt, P);
    passed(contact_pass);

    // 6. Central-difference update with mass damping (eq 1, 13); the work
    //    of the damping force eta m v (at the mid-step velocity) per block.
    const double a  = 0.5 * mass_damping * dt;
    const double c1 = (1 - a) / (1 + a), c2 = dt / (1 + a);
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

    passed(update_pass);
    bcs->apply_constraints(model, time, dt, m, P);
    if (contact_solver)
      {
        contact_solver->synchronize_pairs(model);
        contact_solver->finish_step(model, dt);
      }
    passed(constraints_pass);
    tet_shares.after_step();
    joint_shares.after_step();
    time += dt;
    ++step;
  }

  std::array<double, ExplicitSolver::n_passes>
  ExplicitSolver::pass_bytes() const
  {
    const Partition &P = *parts;
    // an array of n items of T, read (r = 1) or read and written (r = 2)
    const auto size = [](const auto &a, const double n, const double r) {
      return r * n * sizeof(a[0]) / 1.;
    };
    const double tets   = P.tet_end - P.tet_begin;
    const double nodes  = 4 * tets;
    const double joints = P.distributed() ? P.joints.size() : model.n_joints;
    const auto  &m      = model;
    std::array<double, n_passes> b{};
    // x and v read, f written; R, the masses (gravity), the material
    b[tets_pass] =
      size(m.x, 3 * nodes, 1) + size(m.v, 3 * nodes, 1) +
      size(m.f, 3 * nodes, 1) + size(m.reference_inverse, tets, 1) +
      size(m.mass, nodes, 1) + size(m.material, tets, 1) +
      size(thermal_stress_of_tet, thermal_stress_of_tet.empty() ? 0 : tets, 1) +
      size(modulus_factor, modulus_factor.empty() ? 0 : tets, 1);
    // the joints' state, nodes and positions (each position once), their
    // pair forces, deltas, work and normal stress read and written (tau,
    // o and s written only with record_joint_diagnostics())
    b[joints_pass] =
      size(m.joint_state, joints, 1) + size(m.joint_damage, joints, 1) +
      size(m.joint_plastic_length, joints, 1) +
      size(m.joint_material, joints, 1) + size(m.joint_size, joints, 1) +
      size(m.joint_plastic_slip, 2 * joints, 1) +
      size(m.joint_nodes, joints, 1) + size(m.x, 3 * nodes, 1) +
      (m.sampled_strengths ? size(m.joint_tensile_strength, joints, 1) +
                               size(m.joint_cohesion, joints, 1) :
                             0.) +
      size(m.joint_force, 9 * joints, 2) + size(m.joint_delta, 9 * joints, 2) +
      size(m.joint_work, joints, 2) + size(m.joint_normal_stress, joints, 2) +
      (joint_diagnostics ?
         size(m.joint_shear_stress, joints, 1) +
           size(m.joint_opening, joints, 1) + size(m.joint_slip, joints, 1) :
         0.);
    // the tets' faces, their joints' state and pair forces (each once),
    // f read and written
    b[gather_pass] =
      size(m.face_joint, 4 * tets, 1) + size(face_pair_vertices, 4 * tets, 1) +
      size(m.joint_state, joints, 1) + size(m.joint_force, 9 * joints, 1) +
      size(m.f, 3 * nodes, 2);
    // x and v read and written, f and the masses read
    b[update_pass] = size(m.x, 3 * nodes, 2) + size(m.v, 3 * nodes, 2) +
                     size(m.f, 3 * nodes, 1) + size(m.mass, nodes, 1);
    return b;
  }

  bool
  ExplicitSolver::merge_events()
  {
    std::vector<BreakEvent> merged;
    if (!parts->distributed())
      merged.swap(pending_events);
    else
      {
        // every process's breaks, as 11 numbers each
        std::vector<double> mine;
        for (const auto &e : pending_events)
          mine.insert(mine.end(),
                      {static_cast<double>(e.step),
                       static_cast<double>(e.coupled_step),
                       e.time,
                       static_cast<double>(parts->global_joint(e.joint)),
                       static_cast<double>(e.mode),
                       e.position[0],
                       e.position[1],
                       e.position[2],
                       e.handed_to_contact,
                       e.tensile_strength,
                       static_cast<double>(e.grain_boundary)});
        pending_events.clear();
        const std::vector<double> all = parts->all_gather(mine);
        for (std::size_t i = 0; i + 11 <= all.size(); i += 11)
          merged.push_back(
            {static_cast<unsigned long>(all[i]),
             static_cast<unsigned long>(all[i + 1]),
             all[i + 2],
             static_cast<unsigned int>(all[i + 3]),
             static_cast<FailureMode>(static_cast<int>(all[i + 4])),
             {{all[i + 5], all[i + 6], all[i + 7]}},
             all[i + 8],
             all[i + 9],
             all[i + 10] != 0});
        // the order of one process: by step, then by joint
        std::stable_sort(merged.begin(),
                         merged.end(),
                         [](const BreakEvent &a, const BreakEvent &b) {
                           return a.step != b.step ? a.step < b.step :
                                                     a.joint < b.joint;
                         });
      }
    for (auto &e : merged)
      {
        // a joint broken on another process breaks in this copy too (a
        // part of the mesh: if it has the joint; the event keeps the
        // global number)
        if (parts->distributed())
          {
            if (const int j = parts->local_joint(e.joint); j >= 0)
              model.joint_state[j] = e.mode;
          }
        else
          model.joint_state[e.joint] = e.mode;
        events.push_back(e);
        handed_to_contact += e.handed_to_contact;
        ++broken_count[static_cast<unsigned int>(e.mode)];
      }
    return !merged.empty();
  }

  void
  ExplicitSolver::synchronize()
  {
    const Partition &P = *parts;
    if (!P.distributed() || in_sync)
      return;
    if (P.is_part())
      throw std::logic_error("ExplicitSolver::synchronize(): a part of the "
                             "mesh cannot be made whole");
    P.synchronize_nodes(model);
    P.synchronize_joints(model);
    if (!damage_seen.empty())
      P.synchronize_joint_values(damage_seen);
    merge_events();
    if (contact_solver)
      contact_solver->synchronize();
    bcs->synchronize(P);
    if (!volume_at_load.empty())
      P.synchronize_per_tet(volume_at_load, 1);
    // the thermal load of each tet is set by its owner (ThermalLoad)
    if (!thermal_stress_of_tet.empty())
      P.synchronize_per_tet(thermal_stress_of_tet, 1);
    if (!modulus_factor.empty())
      P.synchronize_per_tet(modulus_factor, 1);
    // the per-block work: each block's from its own process (the others 0)
    constexpr unsigned int B  = Partition::block;
    const unsigned int     nb = tet_block_work.size();
    std::vector<double>    w;
    const auto             blocks = {&tet_block_work,
                                     &node_block_work,
                                     &thermal_block_work,
                                     &scaling_block_work};
    for (const auto *a : blocks)
      for (unsigned int b = 0; b < nb; ++b)
        w.push_back(P.owns_tet(b * B) ? (*a)[b] : 0.);
    P.sum(w);
    unsigned int k = 0;
    for (auto *a : blocks)
      for (unsigned int b = 0; b < nb; ++b)
        (*a)[b] = w[k++];
    in_sync = true;
  }

  void
  ExplicitSolver::synchronize_breaks()
  {
    if (!parts->distributed() || in_sync)
      return;
    merge_events(); // the damage stays with the joints' processes
  }

  void
  ExplicitSolver::require_sync(const char *what) const
  {
    if (!in_sync)
      throw std::logic_error(std::string("ExplicitSolver::") + what +
                             " needs synchronize() after the last step");
  }

  Energies
  ExplicitSolver::energies(ContactStatistics *contact) const
  {
    // Each process adds up its own blocks of 64 tets (their nodes, the
    // joints of their tet a, the pairs of their tet a); the blocks' values
    // travel (a few per block) and are added in block order: the same bits
    // for any number of processes, and no need of the whole state.
    const Partition   &P      = *parts;
    const unsigned int nb     = tet_block_work.size();
    constexpr unsigned k_mech = 9;
    const unsigned int k_contact =
      contact_solver ? ContactSolver::values_per_block : 0;
    const unsigned int  K  = k_mech + k_contact;
    const unsigned int  b0 = P.block_begin(), b1 = P.block_end();
    std::vector<double> v(K * nb, 0.);
    // the joints' plastic slip below turns with the positions of both sides
    update_ghosts();
    const auto at = [&](const unsigned int t) { return &v[K * P.block_of(t)]; };
    const unsigned int t0 = P.tet_begin, t1 = P.tet_end;
    for (unsigned int n = 4 * t0; n < 4 * t1; ++n)
      {
        double       *o = at(n / 4);
        const double *u = &model.v[3 * n];
        o[0] +=
          0.5 * dynamic_mass()[n] * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        for (unsigned int d = 0; d < 3; ++d)
          o[1] += model.mass[n] * gravity[d] *
                  (model.x[3 * n + d] - model.X0[3 * n + d]);
      }
    for (unsigned int t = t0; t < t1; ++t)
      {
        const double *x   = &model.x[12 * t];
        const Mat3    T   = tet_stress(x,
                                  &model.v[12 * t],
                                  model.reference_inverse[t],
                                  material_of(t),
                                  true);
        const Mat3    eps = tet_strain(x, model.reference_inverse[t]);
        double        w   = 0;
        for (unsigned int k = 0; k < 9; ++k)
          w += 0.5 * T[k] * eps[k];
        at(t)[2] += w * model.volume0[t];
      }
    for (const unsigned int j : P.own_joints())
      {
        double      *o       = at(model.joint_tets[2 * j]);
        const double elastic = joint_elastic_energy(j);
        o[3] += elastic;
        o[4] += model.joint_work[j] - elastic;
      }
    const auto since = thermal_work_since_load(P.block_first_tet(b0), t1);
    for (unsigned int g = b0; g < b1; ++g)
      {
        double *o = &v[K * g];
        o[5]      = scaling_block_work[g];
        o[6]      = tet_block_work[g];
        o[7]      = node_block_work[g];
        o[8]      = thermal_block_work[g] + since[g - b0];
      }
    if (contact_solver)
      contact_solver->block_values(b0, b1, &v[K * b0 + k_mech], K);
    P.synchronize_blocks(v, K);

    Energies e;
    // damping: the mass scaling's blocks, then the tets', then the nodes'
    for (const unsigned int k : {5u, 6u, 7u})
      for (unsigned int g = 0; g < nb; ++g)
        e.damping += v[K * g + k];
    for (unsigned int g = 0; g < nb; ++g)
      {
        const double *o = &v[K * g];
        e.kinetic += o[0];
        e.gravity_work += o[1];
        e.strain += o[2];
        e.joint_elastic += o[3];
        e.joint_dissipated += o[4];
        e.thermal_work += o[8];
      }
    bcs->synchronize(P); // (nothing on one process)
    e.boundary_work = bcs->work();
    if (contact_solver)
      {
        const auto t = contact_solver->totals(&v[k_mech], K);
        e.contact    = t.normal_energy + handed_to_contact;
        e.friction   = t.friction_dissipation;
        if (contact)
          *contact = t.statistics;
      }
    return e;
  }

  bool
  ExplicitSolver::damage_grew()
  {
    const Partition &P = *parts;
    damage_seen.resize(model.n_joints, 0.);
    int grew = 0;
    for (const unsigned int j : P.own_joints())
      {
        grew |= model.joint_damage[j] != damage_seen[j];
        damage_seen[j] = model.joint_damage[j];
      }
    return P.max(grew) != 0;
  }

  unsigned int
  ExplicitSolver::softening_joints() const
  {
    const Partition &P         = *parts;
    unsigned int     softening = 0;
    for (const unsigned int j : P.own_joints())
      softening += model.joint_damage[j] > 0 &&
                   model.joint_state[j] == FailureMode::intact;
    return P.distributed() ? dealii::Utilities::MPI::sum(softening, P.comm) :
                             softening;
  }

  void
  ExplicitSolver::update_ghosts() const
  {
    // after a step the ghost tets' positions are one update behind (they
    // travel before the joints of a step)
    if (parts->distributed() && !in_sync)
      {
        parts->start_ghost_exchange(model.x.data());
        parts->finish_ghost_exchange(model.x.data());
      }
  }

  std::vector<double>
  ExplicitSolver::crack_faces() const
  {
    const Partition &P      = *parts;
    const bool       pieces = P.distributed() && !in_sync;
    update_ghosts();
    std::vector<double>       mine;
    std::vector<unsigned int> owner;
    const auto                add = [&](const unsigned int j) {
      for (unsigned int k = 0; k < 3; ++k)
        for (unsigned int d = 0; d < 3; ++d)
          mine.push_back(0.5 * (model.x[3 * model.joint_node(j, 0, k) + d] +
                                model.x[3 * model.joint_node(j, 1, k) + d]));
    };
    // each break's from the process that has its joint with side a of its
    // own (a part of the mesh may lack the joint: one reduction names
    // that process for all)
    for (const auto &e : events)
      {
        const int  j    = P.local_joint(e.joint);
        const bool here = j >= 0 && (!pieces || P.owns_joint(j));
        owner.push_back(here ? P.rank : 0);
        if (here)
          add(j);
      }
    if (!pieces)
      return mine;
    check_mpi(MPI_Allreduce(MPI_IN_PLACE,
                            owner.data(),
                            owner.size(),
                            MPI_UNSIGNED,
                            MPI_MAX,
                            P.comm),
              "the cracks' owners");
    return P.gather_in_order(owner, 9, mine);
  }

  double
  ExplicitSolver::joint_elastic_energy(const unsigned int j) const
  {
    // recoverable energy of the secant pair springs:
    // 1/2 f . (delta - s_pl), the plastic slip being in the joint's plane
    if (model.joint_state[j] != FailureMode::intact)
      return 0;
    double elastic = 0;
    Vec3   sp{{0, 0, 0}};
    if (model.joint_plastic_length[j] > 0)
      {
        const auto   &jn    = model.joint_nodes[j];
        const double *x     = model.x.data();
        const double *xa[3] = {x + 3 * jn[0], x + 3 * jn[1], x + 3 * jn[2]};
        const double *xb[3] = {x + 3 * jn[3], x + 3 * jn[4], x + 3 * jn[5]};
        JointState    st;
        st.plastic_slip[0] = model.joint_plastic_slip[2 * j];
        st.plastic_slip[1] = model.joint_plastic_slip[2 * j + 1];
        sp                 = plastic_slip_vector(joint_kinematics(xa, xb), st);
      }
    for (unsigned int p = 0; p < 3; ++p)
      for (unsigned int d = 0; d < 3; ++d)
        elastic +=
          0.5 * model.joint_force[FDEMModel::pair_value(j, 3 * p + d)] *
          (model.joint_delta[FDEMModel::pair_value(j, 3 * p + d)] - sp[d]);
    // past the tensile peak the normal stress holds z f_t down to
    // o_p at a fixed D: the recoverable energy is
    // z (f_t o_p / 2 + f_t (o - o_p)), not the secant z f_t o / 2
    const JointLaw &law = joint_laws[model.joint_material[j]];
    const double    f_t = model.joint_tensile_strength[j];
    const double    o   = model.joint_opening[j];
    const double    o_p = f_t * model.joint_size[j] / law.penalty;
    if (o > o_p)
      elastic += 0.5 * softening(law.law, model.joint_damage[j]) * f_t *
                 (o - o_p) * model.joint_area0[j];
    return elastic;
  }

  void
  ExplicitSolver::check_stability()
  {
    // with processes, each looks at its own nodes (the whole state when it
    // is here); the first coordinate that ran away, and whether it moved
    // too far or is not finite, by two reductions: the same message on all
    const bool         pieces = parts->distributed() && !in_sync;
    const unsigned int i0     = pieces ? 3 * parts->node_begin() : 0,
                       i1 = pieces ? 3 * parts->node_end() : 3 * model.n_nodes;
    if (pieces)
      {
        if (parts->max(int(ran_away(i0, i1))) == 0)
          return;
      }
    else if (!ran_away(i0, i1))
      return;
    const auto gone = [&](const unsigned int i) {
      const double u = model.x[i] - model.X0[i];
      return !std::isfinite(u) || !std::isfinite(model.v[i]) ||
             std::abs(u) > 10 * domain_size;
    };
    unsigned int first = ~0u;
    for (unsigned int i = i0; i < i1 && first == ~0u; ++i)
      if (gone(i))
        first = i;
    int far = first != ~0u && std::isfinite(model.x[first] - model.X0[first]);
    // the coordinate's number in the whole model (a part's own nodes are
    // the global ones less 4 own_shift)
    constexpr std::uint64_t none  = ~std::uint64_t(0);
    const std::int64_t      shift = 12 * std::int64_t(parts->own_shift);
    std::uint64_t           g     = first == ~0u ? none : first + shift;
    if (pieces)
      {
        check_mpi(MPI_Allreduce(
                    MPI_IN_PLACE, &g, 1, MPI_UINT64_T, MPI_MIN, parts->comm),
                  "the stability check");
        far = g != none && std::int64_t(g) >= i0 + shift &&
                  std::int64_t(g) < i1 + shift ?
                far :
                0;
        far = parts->max(far);
      }
    if (g == none) // at exactly 10 domain sizes: not yet
      return;
    std::ostringstream s;
    s << "The run became unstable at step " << step << " (t = " << time
      << " s): node " << g / 3
      << (far ? " moved more than 10 domain sizes" : " has a NaN/inf state");
    std::string bad = bcs->non_finite_function(model, time);
    if (pieces) // each process looks at its own faces: the lowest
      {         // process's finding for all
        const unsigned int n = parts->n_ranks,
                           r = dealii::Utilities::MPI::min(
                             bad.empty() ? n : parts->rank, parts->comm);
        bad =
          r == n ? "" : dealii::Utilities::MPI::broadcast(parts->comm, bad, r);
      }
    if (!bad.empty())
      s << ": parameter '" << bad
        << "' is not finite at this time where it acts (a division "
           "by zero, or log or sqrt outside their range?).";
    else
      s << ". Lower 'time/time step' or 'time/safety factor', or "
           "check the loads and boundary conditions.";
    throw InstabilityError(s.str());
  }

  bool
  ExplicitSolver::ran_away(const unsigned int i0, const unsigned int i1) const
  {
    // one pass without branches (so that it vectorises): a NaN fails
    // every comparison, so "not below the limit" catches NaN, inf and the
    // too far alike
    const double *x = model.x.data(), *X0 = model.X0.data(),
                 *v       = model.v.data();
    const double     far  = 10 * domain_size;
    constexpr double huge = std::numeric_limits<double>::max();
    // in the blocks of the update and with its schedule, so that each
    // thread reads the nodes it has just moved (in its own cache)
    constexpr int B   = 3 * 4 * Partition::block;
    int           bad = 0;
    // (clang-format 14 misreads the reduction clauses and the rest of the
    // file)
    // clang-format off
#pragma omp parallel reduction(+:bad)
    // clang-format on
    {
      const ThreadShares::Stretch s =
        tet_shares.begin_stretch(0, (int(i1 - i0) + B - 1) / B);
      for (int blk = s.begin; blk < s.end; ++blk)
        {
          const int e = std::min<int>(i1, i0 + (blk + 1) * B);
          int       b = 0;
          // clang-format off
#pragma omp simd reduction(+:b)
          // clang-format on
          for (int i = i0 + blk * B; i < e; ++i)
            b += !(std::abs(x[i] - X0[i]) <= far) | !(std::abs(v[i]) <= huge);
          bad += b;
        }
    }
    return bad != 0;
  }

  void
  ExplicitSolver::state(Checkpoint &c)
  {
    if (c.in_pieces())
      {
        // the own part only: synchronize() makes it whole after reading
        // (the breaks are merged whenever such a checkpoint is taken)
        if (c.reading())
          {
            in_sync = !parts->distributed();
            pending_events.clear();
          }
      }
    else if (c.reading())
      {
        // a whole file (a resume; on parts also the last good state): every
        // process reads the whole state, a part of the mesh its items
        in_sync = !(parts->is_part() && parts->distributed());
        pending_events.clear();
      }
    else
      require_sync("state()");
    // written in pieces, each process its own nodes, joints, tets and
    // blocks of tets (the breaks are merged: every process has them all)
    // (a part of the mesh: the own items at their places in the whole
    // entries, every item of the part read from there)
    const Partition &P     = *parts;
    const bool       whole = !P.is_part();
    const auto       nodes =
      whole ?
              Checkpoint::Pieces::range(model.n_nodes, P.node_begin(), P.node_end()) :
              P.part_nodes();
    const auto own_joints =
      whole ? Checkpoint::Pieces::of(model.n_joints, P.own_joints()) :
              P.part_joints();
    const auto tets =
      whole ? Checkpoint::Pieces::range(model.n_tets, P.tet_begin, P.tet_end) :
              P.part_tets();
    const auto blocks = P.own_blocks();
    // an array per tet or block, or empty
    // (an array not in use is written as an empty whole entry; read, it
    // comes back empty)
    const auto item = [&c](const char               *name,
                           std::vector<double>      &v,
                           const Checkpoint::Pieces &p) {
      if (v.empty() && c.writing())
        c.item(name, v);
      else
        c.item(name, v, p, 1);
    };
    model.state(c, nodes, own_joints);
    c.item("mechanics.time", time);
    c.item("mechanics.step", step);
    c.item("mechanics.coupled_step", coupled_step);
    c.item("mechanics.broken_count", broken_count);
    item("mechanics.thermal_stress", thermal_stress_of_tet, tets);
    if (modulus_varies)
      item("mechanics.modulus_factor", modulus_factor, tets);
    item("mechanics.thermal_work", thermal_block_work, blocks);
    item("mechanics.volume_at_load", volume_at_load, tets);
    item("mechanics.damping_work.tets", tet_block_work, blocks);
    item("mechanics.damping_work.nodes", node_block_work, blocks);
    item("mechanics.damping_work.mass_scaling_blocks",
         scaling_block_work,
         blocks);
    c.item("mechanics.handed_to_contact", handed_to_contact);
    damage_seen.resize(model.n_joints, 0.);
    c.item("mechanics.damage_seen", damage_seen, own_joints, 1);
    // the breaks so far, field by field
    std::vector<std::uint64_t> steps, coupled_steps;
    std::vector<std::uint32_t> joints;
    std::vector<std::uint8_t>  modes, grain_boundaries;
    std::vector<double>        times, positions, handed, strengths;
    for (const auto &e : events)
      {
        strengths.push_back(e.tensile_strength);
        grain_boundaries.push_back(e.grain_boundary);
        steps.push_back(e.step);
        coupled_steps.push_back(e.coupled_step);
        joints.push_back(e.joint);
        modes.push_back(static_cast<std::uint8_t>(e.mode));
        times.push_back(e.time);
        positions.insert(positions.end(), e.position.begin(), e.position.end());
        handed.push_back(e.handed_to_contact);
      }
    c.item("mechanics.events.step", steps);
    c.item("mechanics.events.coupled_step", coupled_steps);
    c.item("mechanics.events.joint", joints);
    c.item("mechanics.events.mode", modes);
    c.item("mechanics.events.time", times);
    c.item("mechanics.events.position", positions);
    c.item("mechanics.events.handed_to_contact", handed);
    // (a part of the mesh may not hold a break's joint)
    c.item("mechanics.events.tensile_strength", strengths);
    c.item("mechanics.events.grain_boundary", grain_boundaries);
    if (c.reading())
      {
        events.resize(steps.size());
        for (std::size_t i = 0; i < events.size(); ++i)
          events[i] = {
            steps[i],
            coupled_steps[i],
            times[i],
            joints[i],
            static_cast<FailureMode>(modes[i]),
            {{positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]}},
            handed[i],
            strengths[i],
            grain_boundaries[i] != 0};
      }
    if (mass_scaling)
      {
        // (a part: its own nodes' and tets' at their places in the whole
        // entries)
        if (whole)
          {
            c.item("mechanics.scaled_mass", scaled_mass);
            c.item("mechanics.node_omega2", node_omega2);
            c.item("mechanics.face_touching", face_touching);
          }
        else
          {
            c.item("mechanics.scaled_mass", scaled_mass, nodes, 1);
            c.item("mechanics.node_omega2", node_omega2, nodes, 1);
            c.item("mechanics.face_touching", face_touching, tets, 4);
          }
        std::uint64_t seen = seen_detections;
        c.item("mechanics.seen_detections", seen);
        seen_detections = seen;
        if (c.reading())
          find_added_mass();
      }
    bcs->state(c, P);
    if (contact_solver)
      contact_solver->state(c, model);
  }
} // namespace fdem
