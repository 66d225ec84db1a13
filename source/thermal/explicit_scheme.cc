#include <fdem/base/exceptions.h>
#include <fdem/thermal/heat_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

// The paper's explicit nodal scheme of the heat solver (sec. 3.2-3.3): its
// stable step, the time step and sub-steps, and the steps.

namespace fdem
{
  namespace
  {
    /// f(i) for the items of @p list (nullptr: 0 <= i < n, which the
    /// compiler can vectorise), threads sharing them if @p threads.
    template <typename F>
    inline void
    for_items(const std::uint32_t *list,
              const int            n,
              const bool           threads,
              const F             &f)
    {
#pragma omp parallel for schedule(static) if (threads)
      for (int i = 0; i < n; ++i)
        f(list[i]);
    }
  } // namespace

  void
  HeatSolver::set_up_stable_steps(
    const dealii::Triangulation<3>                 &tria,
    const std::vector<Parameters::ThermalMaterial> &materials,
    const std::vector<double>                      &density,
    const std::vector<double>                      &tet_area,
    const std::vector<double>                      &h_tet)
  {
    // Stable explicit step: Gershgorin bound of C^{-1} (K + H).
    critical_step       = gershgorin_step({});
    const double lambda = 2. / critical_step;
    if (!std::isfinite(lambda) || !(critical_step > 0))
      {
        std::ostringstream m;
        m << "The stable step of the heat solver is " << critical_step
          << " s: the materials' 'thermal conductivity' / ('density' * "
             "'specific heat'), or a convection coefficient, are out of "
             "range for this mesh; check the values of the materials and "
             "of 'thermal boundary conditions'.";
        throw InputError(m.str());
      }

    // eq 23 with m = 1: [kappa / L_c^2 + h / (rho C_p L_c)]^{-1}, L_c = V/S
    paper_critical_step = std::numeric_limits<double>::max();
    for (const auto &cell : tria.active_cell_iterators())
      {
        const unsigned int t = cell->active_cell_index();
        if (!ranges.owns_tet(t))
          continue;
        const auto  &mat  = materials[cell->material_id()];
        const double rc   = density[cell->material_id()] * mat.specific_heat;
        const double kmax = std::max(
          {conductivity[t][0], conductivity[t][4], conductivity[t][8]});
        const double L = volume[t] / tet_area[t];
        paper_critical_step =
          std::min(paper_critical_step,
                   1. / (kmax / rc / (L * L) + h_tet[t] / (rc * L)));
      }
    // the smallest of the whole mesh
    paper_critical_step = -ranges.max(-paper_critical_step);
  }

  void
  HeatSolver::set_up_explicit()
  {
    dt = prm.time_step > 0 ? prm.time_step : prm.safety_factor * critical_step;
    if (dt > critical_step)
      {
        if (!prm.sub_stepping)
          {
            std::ostringstream s;
            s << "Parameter 'heat/time step' = " << dt
              << " s is above the stable limit " << critical_step
              << " s of the explicit heat solver (eq 23 gives "
              << paper_critical_step
              << " s): lower it, set 'heat/sub-stepping = true', or use "
                 "'heat/solver = implicit'.";
            throw InputError(s.str());
          }
        const double n = std::ceil(dt / (prm.safety_factor * critical_step));
        if (!(n < 1e9))
          {
            std::ostringstream s;
            s << "Parameter 'heat/time step' = " << dt << " s needs " << n
              << " explicit sub-steps of the stable limit " << critical_step
              << " s each: lower the step or use 'heat/solver = "
                 "implicit'.";
            throw InputError(s.str());
          }
        n_sub_steps = static_cast<unsigned int>(n);
      }
    // the steps to the end time, sub-steps included
    const double n_steps =
      std::ceil(prm.end_time / dt) * static_cast<double>(n_sub_steps);
    if (!(n_steps < 1e11))
      {
        std::ostringstream s;
        s << "The explicit heat solver would take about " << n_steps
          << " steps to 'heat/end time' = " << prm.end_time
          << " s with a stable step of " << critical_step
          << " s: that would not end; use 'heat/solver = implicit' "
             "with a larger step, or shorten the end time.";
        throw InputError(s.str());
      }
  }

  void
  HeatSolver::explicit_step(const double k)
  {
    for (const auto n : own_boundary_nodes)
      node_step_in[n] = 0;
    for (unsigned int s = 0; s < n_sub_steps; ++s)
      explicit_sub_step(k / n_sub_steps);
    for (const auto n : own_boundary_nodes)
      node_in[n] += node_step_in[n];
  }

  void
  HeatSolver::explicit_sub_step(const double h)
  {
    // below this size a step is too short to pay for a parallel region
    constexpr int parallel_threshold = 20000;
    const int     nw = work_tets.size(), no = own_nodes.size();
    const bool    threads = static_cast<int>(n_tets) > parallel_threshold;
    double *const T       = temperature.data();

    // the tets this process computes and its own nodes
    const std::uint32_t *tets  = work_tets.data();
    const std::uint32_t *nodes = own_nodes.data();
    const std::uint32_t *tn    = tet_nodes.data();
    const auto          *K     = conductance.data();
    double *const        tq    = tet_heat.data();
    double *const        nq    = node_heat.data();

    // eq 16-18: heat flowing into each node of each tet
    for_items(tets, nw, threads, [=](const std::uint32_t t) {
      const std::uint32_t *nd    = tn + 4 * t;
      const double         Tl[4] = {T[nd[0]], T[nd[1]], T[nd[2]], T[nd[3]]};
      const auto          &Kt    = K[t];
      for (unsigned int l = 0; l < 4; ++l)
        tq[4 * t + l] = -(Kt[sym4(l, 0)] * Tl[0] + Kt[sym4(l, 1)] * Tl[1] +
                          Kt[sym4(l, 2)] * Tl[2] + Kt[sym4(l, 3)] * Tl[3]);
    });
    // eq 19: the sum over the tets around each node, in a fixed order
    const std::uint32_t *start = node_entry_start.data(),
                        *entry = node_entries.data();
    for_items(nodes, no, threads, [=](const std::uint32_t n) {
      double q = 0;
      for (std::uint32_t e = start[n]; e < start[n + 1]; ++e)
        q += tq[entry[e]];
      nq[n] = q;
    });
    // eq 21-22: convection, and prescribed flux (few faces: serial)
    for (const auto i : own_faces)
      {
        const Face         &face = faces[i];
        const TimeFunction &fun  = *bc_function[face.bc];
        const bool          conv =
          bc_type[face.bc] == Parameters::ThermalBoundaryType::convection;
        // h and T_ambient (or the flux) at the face centre, once per face
        const double v0 = fun.value(face.centre, time, 0);
        const double v1 = conv ? fun.value(face.centre, time, 1) : 0;
        for (const auto n : face.nodes)
          if (own_node[n])
            {
              const double q = (conv ? v0 * (v1 - T[n]) : v0) * face.area / 3.;
              node_heat[n] += q;
              node_step_in[n] += q * h;
            }
      }
    // across cracks: the links between nodes that split (serial, in order)
    for (const auto &l : crack_links)
      {
        const std::uint32_t a = tet_nodes[l.corner_a],
                            b = tet_nodes[l.corner_b];
        if (a == b || !(own_node[a] || own_node[b]))
          continue;
        const double q = l.conductance * (T[b] - T[a]);
        if (own_node[a])
          {
            node_heat[a] += q;
            node_across[a] -= q * h;
          }
        if (own_node[b])
          node_heat[b] -= q;
      }
    // eq 20
    const double *C = capacity.data();
    for_items(nodes, no, threads, [=](const std::uint32_t n) {
      T[n] += h * nq[n] / C[n];
    });
    time += h;
    apply_fixed_temperatures(time, true);
    receive_temperatures();
  }

  double
  HeatSolver::gershgorin_step(const std::vector<CrackLink> &bound) const
  {
    // the rows of this process's nodes (each in the one order), then the
    // largest over the processes
    std::vector<double> row(n_nodes, 0.);
    for (const auto t : work_tets)
      for (unsigned int l = 0; l < 4; ++l)
        for (unsigned int m = 0; m < 4; ++m)
          row[tet_nodes[4 * t + l]] += std::abs(conductance[t][sym4(l, m)]);
    for (const auto i : own_faces)
      if (const auto &face = faces[i];
          bc_type[face.bc] == Parameters::ThermalBoundaryType::convection)
        {
          const double h = bc_function[face.bc]->value(face.centre, 0, 0);
          for (const auto n : face.nodes)
            row[n] += h * face.area / 3.;
        }
    // a link adds G on the diagonal and -G off it in both rows
    for (const auto &l : bound)
      {
        const auto a = tet_nodes[l.corner_a], b = tet_nodes[l.corner_b];
        if (a == b)
          continue;
        row[a] += 2 * l.conductance;
        row[b] += 2 * l.conductance;
      }
    double lambda = 0;
    for (const auto n : own_nodes)
      lambda = std::max(lambda, row[n] / capacity[n]);
    lambda = ranges.max(lambda);
    return 2. / lambda;
  }

  void
  HeatSolver::set_sub_steps()
  {
    if (prm.solver != Parameters::HeatSolverType::explicit_nodal)
      return;
    const double limit = gershgorin_step(crack_bound);
    if (!(limit > 0) || !std::isfinite(limit))
      throw InstabilityError(
        "The stable step of the heat solver is " + std::to_string(limit) +
        " s with the cracks' conductance and the conductivity and specific "
        "heat at the temperatures now: check 'coupling/crack conductance' "
        "and the materials' 'conductivity factor' and 'specific heat "
        "factor'.");
    unsigned int n = n_sub_steps_initial;
    if (dt / n > limit)
      {
        const double need = std::ceil(dt / (prm.safety_factor * limit));
        if (!(need < 1e9))
          throw InstabilityError(
            "The heat solver would need " + std::to_string(need) +
            " explicit sub-steps per step (split nodes, crack conductance, "
            "k(T) / C_p(T)): lower 'coupling/crack conductance' or the heat "
            "step, or check the materials' factors.");
        n = std::max(n, static_cast<unsigned int>(need));
      }
    n_sub_steps = n;
  }
} // namespace fdem
