#include <fdem/base/exceptions.h>
#include <fdem/base/random.h>
#include <fdem/discretization/local_model.h>
#include <fdem/mechanics/explicit_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <omp.h>

namespace fdem
{
  ExplicitSolver::ExplicitSolver(
    LocalModel                                        &local,
    const Parameters::Time                            &time_stepping,
    const Parameters::Mechanics                       &mechanics,
    const std::vector<Parameters::MechanicalMaterial> &materials,
    const std::vector<double>                         &density,
    const std::vector<Parameters::Boundary>           &boundaries,
    std::unique_ptr<ContactSolver>                     contact,
    const Parameters::GrainBoundary                   *grain_boundary,
    const MPI_Comm                                     comm)
    : model(local.model)
    , mass_damping(mechanics.mass_damping)
    , contact_solver(std::move(contact))
  {
    parts = std::make_unique<Partition>(local, comm);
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
    // joints broken from the start (FDEMModel::assign_materials): each
    // process counts the joints it owns, summed over the processes
    {
      unsigned long pre = 0;
      for (const unsigned int j : parts->own_joints())
        pre += model.joint_state[j] == FailureMode::pre_existing;
      pre = dealii::Utilities::MPI::sum(pre, comm);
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
      model, boundaries, materials, local.boundary_ids);
    if (contact_solver)
      contact_solver->set_partition(model, *parts);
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
    for (unsigned int d = 0; d < 3; ++d) // the whole mesh's box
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
    // collective: its own tets, in the order of one process)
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
    // over the nodes in order: each process its own, after those of the
    // processes before it (collective)
    const Partition &P   = *parts;
    const auto       sum = P.sum_in_process_order(2, [&](double *s) {
      for (unsigned int n = P.node_begin(); n < P.node_end(); ++n)
        {
          s[0] += scaled_mass[n] - model.mass[n];
          s[1] += model.mass[n];
        }
    });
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
    // each process its own nodes (a ghost's node may lack joints here),
    // the smallest over the processes
    critical_step = std::numeric_limits<double>::max();
    for (unsigned int n = parts->node_begin(); n < parts->node_end(); ++n)
      critical_step =
        std::min(critical_step, damped_limit(omega2[n], xi_rate[n]));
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

  void
  ExplicitSolver::advance()
  {
    double     t_last = omp_get_wtime();
    const auto passed = [&](const Pass p) {
      const double now = omp_get_wtime();
      pass_seconds[p] += now - t_last;
      t_last = now;
    };
    double *const       x = model.x.data();
    const double *const m = dynamic_mass();
    Partition          &P = *parts;

    // 0. The positions of the ghost tets (the other side of the joints
    //    between two processes) travel while the tets' forces are computed.
    P.start_ghost_exchange(x);

    // 1. Tet forces (eq 9-10) and gravity: each tet writes its own 4 nodes.
    //    The viscous work is kept per block of tets, so that its total does
    //    not depend on the number of threads or processes.
    tet_shares.team_of(omp_get_max_threads());
    joint_shares.team_of(omp_get_max_threads());
    compute_tet_forces();
    P.finish_ghost_exchange(x);
    passed(tets_pass);

    // 2. Joints (eq 11-12, Fig. 5): each joint writes its own force buffer;
    //    with processes, the joints with a tet here (those between two
    //    processes on both, with the same bits), breaks reported by the
    //    joint's owner.
    compute_joint_forces();
    passed(joints_pass);

    // 3. Each tet gathers the forces of the joints on its faces.
    gather_joint_forces(P.tet_begin, P.tet_end);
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
    else if (!P.distributed())
      merge_events();

    // 5. Tractions and pressures on boundary faces (few: serial).
    bcs->add_loads(model, time, dt, P);
    passed(contact_pass);

    // 6. Central-difference update with mass damping (eq 1, 13); the work
    //    of the damping force eta m v (at the mid-step velocity) per block.
    central_difference_update(m);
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
        // a joint broken on another process breaks in this copy too, if
        // the part has it (the event keeps the global number)
        if (const int j = parts->local_joint(e.joint); j >= 0)
          model.joint_state[j] = e.mode;
        events.push_back(e);
        handed_to_contact += e.handed_to_contact;
        ++broken_count[static_cast<unsigned int>(e.mode)];
      }
    return !merged.empty();
  }

  void
  ExplicitSolver::synchronize_breaks()
  {
    if (parts->distributed()) // (one process merges them at each step)
      merge_events();         // the damage stays with the joints' processes
  }

  void
  ExplicitSolver::state(Checkpoint &c)
  {
    // (the breaks are merged whenever a checkpoint is taken)
    if (c.reading())
      pending_events.clear();
    // each process writes its own nodes, joints, tets and blocks of tets
    // at their places in the whole entries, and reads every item of its
    // part from there (the breaks are merged: every process has them all)
    const Partition &P          = *parts;
    const auto       nodes      = P.part_nodes();
    const auto       own_joints = P.part_joints();
    const auto       tets       = P.part_tets();
    const auto       blocks     = P.own_blocks();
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
        c.item("mechanics.scaled_mass", scaled_mass, nodes, 1);
        c.item("mechanics.node_omega2", node_omega2, nodes, 1);
        c.item("mechanics.face_touching", face_touching, tets, 4);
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
