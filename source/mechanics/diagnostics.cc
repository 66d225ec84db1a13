/**
 * @file
 * What ExplicitSolver reads off the state without stepping it: the tets'
 * stress and the recovered nodal stress, the energies and the thermal
 * load's work, the joints' damage and the crack faces, the stability
 * check, and the bytes of the step's passes.
 */

#include <deal.II/base/symmetric_tensor.h>

#include <fdem/base/exceptions.h>
#include <fdem/mechanics/explicit_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace fdem
{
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

  void
  stress_components(const Mat3 &T, double out[7])
  {
    dealii::SymmetricTensor<2, 3> s;
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = i; j < 3; ++j)
        s[i][j] = 0.5 * (T[3 * i + j] + T[3 * j + i]);
    out[0] = s[0][0];
    out[1] = s[1][1];
    out[2] = s[2][2];
    out[3] = s[0][1];
    out[4] = s[1][2];
    out[5] = s[0][2];
    out[6] = dealii::eigenvalues(s)[0];
  }

  std::vector<std::string>
  stress_component_names(const std::string &prefix)
  {
    std::vector<std::string> names;
    for (const char *c : {"xx", "yy", "zz", "xy", "yz", "xz"})
      names.push_back(prefix + "stress_" + c);
    names.push_back(prefix + "max_principal_stress");
    return names;
  }

  void
  ExplicitSolver::cell_fields(CellFields &fields) const
  {
    const unsigned int k = fields.values.size(); // the first of the seven
    for (const auto &name : stress_component_names(""))
      fields.add(name);
    const unsigned int material = fields.add("material_id"),
                       damage   = fields.add("joint_damage"),
                       grain =
                         model.grain.empty() ? 0 : fields.add("grain_id"),
                       weakest = model.sampled_strengths ?
                                   fields.add("weakest_joint_tensile_strength") :
                                   0;
    for (unsigned int t = fields.first; t < fields.last; ++t)
      {
        double s[7];
        stress_components(stress(t), s);
        for (unsigned int i = 0; i < 7; ++i)
          fields(k + i, t) = s[i];
        fields(material, t) = model.material[t];
        double dmax = 0, f_min = 0;
        for (unsigned int fc = 0; fc < 4; ++fc)
          if (const int code = model.face_joint[4 * t + fc]; code >= 0)
            {
              dmax = std::max(dmax, model.joint_damage[code >> 1]);
              const double f = model.joint_tensile_strength[code >> 1];
              f_min          = f_min == 0 ? f : std::min(f_min, f);
            }
        fields(damage, t) = dmax;
        if (!model.grain.empty())
          fields(grain, t) = model.grain[t];
        if (model.sampled_strengths)
          fields(weakest, t) = f_min;
      }
  }

  std::vector<Mat3>
  ExplicitSolver::recovered_stress() const
  {
    // Each node's group (its root) sums V S over the tets with a node in
    // it, in tet order. A process computes the groups of its own nodes:
    // their tets are its own and the others' tets at the same mesh
    // vertices, whose stresses their owners send (stress_halo); summed in
    // the same order, the values are the bits of one process's.
    const Partition &P = *parts;
    if (!pending_events.empty())
      throw std::logic_error("ExplicitSolver::recovered_stress() needs the "
                             "breaks merged (synchronize_breaks())");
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
    std::vector<Mat3>  out(model.n_nodes, Mat3{{0, 0, 0, 0, 0, 0, 0, 0, 0}});
    for (unsigned int n = P.node_begin(); n < P.node_end(); ++n)
      for (unsigned int k = 0; k < 9; ++k)
        out[n][k] = sum[root[n]][k] / weight[root[n]];
    return out;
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
    const double joints = P.n_computed_joints();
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
    e.boundary_work = bcs->work(P);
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
    return P.sum(softening);
  }

  void
  ExplicitSolver::update_ghosts() const
  {
    // after a step the ghost tets' positions are one update behind (they
    // travel before the joints of a step)
    parts->start_ghost_exchange(model.x.data());
    parts->finish_ghost_exchange(model.x.data());
  }

  std::vector<double>
  ExplicitSolver::crack_faces() const
  {
    const Partition &P = *parts;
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
    // own (a process's part may lack the joint: one reduction names that
    // process for all)
    for (const auto &e : events)
      {
        const int  j    = P.local_joint(e.joint);
        const bool here = j >= 0 && P.owns_joint(j);
        owner.push_back(here ? P.rank : 0);
        if (here)
          add(j);
      }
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
    // each process looks at its own nodes; the first coordinate that ran
    // away, and whether it moved too far or is not finite, by two
    // reductions: the same message on all
    const unsigned int i0 = 3 * parts->node_begin(),
                       i1 = 3 * parts->node_end();
    if (parts->max(int(ran_away(i0, i1))) == 0)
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
    check_mpi(
      MPI_Allreduce(MPI_IN_PLACE, &g, 1, MPI_UINT64_T, MPI_MIN, parts->comm),
      "the stability check");
    far = g != none && std::int64_t(g) >= i0 + shift &&
              std::int64_t(g) < i1 + shift ?
            far :
            0;
    far = parts->max(far);
    if (g == none) // at exactly 10 domain sizes: not yet
      return;
    std::ostringstream s;
    s << "The run became unstable at step " << step << " (t = " << time
      << " s): node " << g / 3
      << (far ? " moved more than 10 domain sizes" : " has a NaN/inf state");
    std::string bad = bcs->non_finite_function(model, time);
    // each process looks at its own faces: the lowest process's finding
    // for all
    const unsigned int n = parts->n_ranks,
                       r = parts->min(bad.empty() ? n : parts->rank);
    bad = r == n ? "" : dealii::Utilities::MPI::broadcast(parts->comm, bad, r);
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
} // namespace fdem
