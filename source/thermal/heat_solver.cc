#include <deal.II/base/index_set.h>
#include <deal.II/distributed/tria_base.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <fdem/base/mpi_tools.h>
#include <fdem/base/parameter_tools.h>
#include <fdem/thermal/heat_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

namespace fdem
{
  namespace
  {
    /// Index of entry (l, m) of a symmetric 4x4 matrix stored as 10 values.
    inline unsigned int
    sym4(const unsigned int l, const unsigned int m)
    {
      static const unsigned int idx[4][4] = {{0, 1, 2, 3},
                                             {1, 4, 5, 6},
                                             {2, 5, 7, 8},
                                             {3, 6, 8, 9}};
      return idx[l][m];
    }

    /// f(i) for the items of @p list (nullptr: 0 <= i < n, which the
    /// compiler can vectorise), threads sharing them if @p threads.
    template <typename F>
    inline void
    for_items(const std::uint32_t *list,
              const int            n,
              const bool           threads,
              const F             &f)
    {
      if (list)
        {
#pragma omp parallel for schedule(static) if (threads)
          for (int i = 0; i < n; ++i)
            f(list[i]);
        }
      else
        {
#pragma omp parallel for schedule(static) if (threads)
          for (int i = 0; i < n; ++i)
            f(static_cast<std::uint32_t>(i));
        }
    }
  } // namespace

  /// The objects of the implicit and steady solvers (Trilinos).
  struct HeatSolver::Implicit
  {
    dealii::SparsityPattern                                    sparsity;
    dealii::TrilinosWrappers::SparseMatrix                     matrix;
    dealii::TrilinosWrappers::MPI::Vector                      rhs, solution;
    dealii::AffineConstraints<double>                          constraints;
    std::unique_ptr<dealii::TrilinosWrappers::PreconditionAMG> amg;
    bool                matrix_steady = false;
    double              matrix_step   = -1;
    std::vector<double> matrix_h;
  };

  HeatSolver::HeatSolver(
    const dealii::Triangulation<3>                 &tria,
    const dealii::DoFHandler<3>                    &dh,
    const Parameters::Heat                         &heat,
    const std::vector<Parameters::ThermalBoundary> &boundaries,
    const std::vector<Parameters::ThermalMaterial> &materials,
    const std::vector<double>                      &density,
    const MPI_Comm                                  comm)
    : dof_handler(dh)
    , prm(heat)
    , ranges(tria.n_active_cells(), comm)
  {
    set_up(tria, boundaries, materials, density, nullptr);
  }

  HeatSolver::HeatSolver(
    const dealii::Triangulation<3>                 &tria,
    const dealii::DoFHandler<3>                    &dh,
    const Parameters::Heat                         &heat,
    const std::vector<Parameters::ThermalBoundary> &boundaries,
    const std::vector<Parameters::ThermalMaterial> &materials,
    const std::vector<double>                      &density,
    const TetRanges                                &part,
    const std::vector<unsigned int>                &mesh_boundary_ids)
    : dof_handler(dh)
    , prm(heat)
    , ranges(part)
    , on_part(true)
  {
    // The part's nodes: its locally relevant DoFs. deal.II numbers them
    // by its own rule for the owner of a DoF between processes; the heat
    // numbers them as the whole mesh's DoFs on one process (by their first
    // tet, then its corners), which the sums, the exchange and the
    // checkpoints need: a node is its first tet's owner's.
    dealii::DoFTools::extract_locally_relevant_dofs(dh, relevant);
    if (dh.n_dofs() > std::numeric_limits<std::uint32_t>::max())
      throw InputError("The mesh has more than 2^32 temperature nodes, more "
                       "than the heat's exchange numbers: use a coarser "
                       "mesh.");
    const unsigned int n_rel                          = relevant.n_elements(),
                       nt                             = tria.n_active_cells();
    constexpr std::uint64_t                      none = ~std::uint64_t(0);
    std::vector<std::uint32_t>                   corner(4 * nt);
    std::vector<dealii::types::global_dof_index> dofs(4);
    for (const auto &cell : dh.active_cell_iterators())
      {
        cell->get_dof_indices(dofs);
        for (unsigned int v = 0; v < 4; ++v)
          corner[4 * cell->active_cell_index() + v] =
            relevant.index_within_set(dofs[v]);
      }
    // each own node numbered at its first tet, after the processes before
    std::vector<std::uint32_t> first(n_rel, ~0u);
    for (unsigned int c = 0; c < 4 * nt; ++c)
      first[corner[c]] = std::min(first[corner[c]], c / 4);
    std::vector<std::uint64_t> global(n_rel, none);
    std::uint64_t              n_own = 0;
    for (unsigned int c = 4 * part.tet_begin; c < 4 * part.tet_end; ++c)
      if (first[corner[c]] == c / 4 && global[corner[c]] == none)
        global[corner[c]] = n_own++;
    const auto [offset, total] = part.offset_and_total(n_own);
    for (auto &g : global)
      if (g != none)
        g += offset;
    first_own_number = n_own ? offset : dh.n_dofs();
    // the owners send their tets' numbers to the ghosts' copies: first
    // those they own (which gives every node of an own tet its number:
    // its first tet is in the part), then all
    std::vector<std::uint64_t> of_corner(4 * nt);
    for (unsigned int round = 0; round < 2; ++round)
      {
        for (unsigned int c = 0; c < 4 * nt; ++c)
          of_corner[c] = global[corner[c]];
        send_corners_to_ghosts(of_corner, none);
        for (unsigned int c = 0; c < 4 * nt; ++c)
          if (of_corner[c] != none)
            global[corner[c]] = of_corner[c];
      }
    for (const auto g : global)
      AssertThrow(g != none && total == dh.n_dofs(),
                  dealii::ExcMessage("The heat's nodes on a part: a node "
                                     "has no number of the whole mesh."));
    // local nodes in the order of their numbers
    std::vector<std::uint32_t> order(n_rel);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](const auto a, const auto b) {
      return global[a] < global[b];
    });
    relevant_node.resize(n_rel);
    node_number.resize(n_rel);
    for (unsigned int k = 0; k < n_rel; ++k)
      {
        relevant_node[order[k]] = k;
        node_number[k]          = global[order[k]];
      }
    set_up(tria, boundaries, materials, density, &mesh_boundary_ids);
  }

  unsigned int
  HeatSolver::local_node(const dealii::types::global_dof_index dof) const
  {
    return on_part ? relevant_node[relevant.index_within_set(dof)] : dof;
  }

  unsigned int
  HeatSolver::node_of_number(const std::uint64_t number) const
  {
    const auto i =
      std::lower_bound(node_number.begin(), node_number.end(), number);
    AssertThrow(i != node_number.end() && *i == number,
                dealii::ExcInternalError());
    return i - node_number.begin();
  }

  void
  HeatSolver::set_up(const dealii::Triangulation<3>                 &tria,
                     const std::vector<Parameters::ThermalBoundary> &boundaries,
                     const std::vector<Parameters::ThermalMaterial> &materials,
                     const std::vector<double>                      &density,
                     const std::vector<unsigned int> *mesh_boundary_ids)
  {
    const dealii::DoFHandler<3> &dh = dof_handler;
    n_nodes        = on_part ? node_number.size() : dh.n_dofs();
    n_global_nodes = dh.n_dofs();
    n_tets         = tria.n_active_cells();
    tet_nodes.resize(4 * n_tets);
    node_position.assign(3 * n_nodes, 0.);
    conductance.resize(n_tets);
    conductivity.resize(n_tets);
    gradients.resize(n_tets);
    volume.resize(n_tets);
    capacity.assign(n_nodes, 0.);
    tet_capacity.resize(n_tets);

    std::vector<dealii::types::global_dof_index> dofs(4);
    std::vector<double> tet_area(n_tets, 0.); // surface area, for eq 23
    for (const auto &cell : dh.active_cell_iterators())
      {
        const unsigned int t = cell->active_cell_index();
        cell->get_dof_indices(dofs);
        for (auto &d : dofs)
          d = local_node(d);
        double x[12];
        for (unsigned int v = 0; v < 4; ++v)
          {
            tet_nodes[4 * t + v] = dofs[v];
            for (unsigned int d = 0; d < 3; ++d)
              {
                x[3 * v + d]                   = cell->vertex(v)[d];
                node_position[3 * dofs[v] + d] = cell->vertex(v)[d];
              }
          }
        const auto &mat = materials[cell->material_id()];
        Mat3        k   = {{0, 0, 0, 0, 0, 0, 0, 0, 0}};
        if (mat.conductivity_tensor.empty())
          k[0] = k[4] = k[8] = mat.thermal_conductivity;
        else
          {
            const auto &c = mat.conductivity_tensor; // xx yy zz xy yz xz
            k = {{c[0], c[3], c[5], c[3], c[1], c[4], c[5], c[4], c[2]}};
          }
        conductivity[t] = k;
        const double V  = tet_volume(x);
        volume[t]       = V;
        // grad N_l: rows of the inverse edge matrix, grad N_0 = -sum
        const Mat3 Dinv = inverse(edge_matrix(x));
        auto      &g    = gradients[t];
        for (unsigned int d = 0; d < 3; ++d)
          {
            g[3 + d] = Dinv[d];
            g[6 + d] = Dinv[3 + d];
            g[9 + d] = Dinv[6 + d];
            g[d]     = -(Dinv[d] + Dinv[3 + d] + Dinv[6 + d]);
          }
        // K_lm = V grad N_l . k grad N_m; eq 17-18 written as a matrix
        for (unsigned int l = 0; l < 4; ++l)
          for (unsigned int m = l; m < 4; ++m)
            {
              double s = 0;
              for (unsigned int i = 0; i < 3; ++i)
                for (unsigned int j = 0; j < 3; ++j)
                  s += g[3 * l + i] * k[3 * i + j] * g[3 * m + j];
              conductance[t][sym4(l, m)] = V * s;
            }
        tet_capacity[t] =
          density[cell->material_id()] * mat.specific_heat * V / 4.;
        for (unsigned int v = 0; v < 4; ++v)
          capacity[dofs[v]] += tet_capacity[t];
        for (unsigned int f = 0; f < 4; ++f)
          tet_area[t] += cell->face(f)->measure();
      }

    // k(T), C_p(T): the factors of the materials that have them
    k_factor.resize(materials.size());
    c_factor.resize(materials.size());
    for (unsigned int m = 0; m < materials.size(); ++m)
      {
        const std::string s = "material " + std::to_string(m);
        auto              k =
          std::make_unique<TemperatureFactor>(materials[m].conductivity_factor,
                                              s + "/conductivity factor");
        auto c =
          std::make_unique<TemperatureFactor>(materials[m].specific_heat_factor,
                                              s + "/specific heat factor");
        if (!k->is_one())
          k_factor[m] = std::move(k);
        if (!c->is_one())
          c_factor[m] = std::move(c);
      }
    tet_material.resize(n_tets);
    for (const auto &cell : tria.active_cell_iterators())
      {
        const auto m                            = cell->material_id();
        tet_material[cell->active_cell_index()] = m;
        variable_properties |= k_factor[m] || c_factor[m];
      }
    if (variable_properties)
      {
        if (prm.solver == Parameters::HeatSolverType::steady)
          throw InputError(
            "A material's 'conductivity factor' or 'specific heat factor' "
            "depends on the temperature, which 'heat/solver = steady' (one "
            "linear solve) does not iterate on: use the explicit or the "
            "implicit solver to the steady state, or constant factors.");
        conductance0  = conductance;
        conductivity0 = conductivity;
        tet_capacity0 = tet_capacity;
      }

    // Boundary conditions.
    std::map<unsigned int, bool> ids_in_mesh;
    if (mesh_boundary_ids)
      for (const auto id : *mesh_boundary_ids)
        ids_in_mesh[id] = true;
    else
      for (const auto &cell : tria.active_cell_iterators())
        for (unsigned int f = 0; f < 4; ++f)
          if (cell->at_boundary(f))
            ids_in_mesh[cell->face(f)->boundary_id()] = true;
    const double     step_length = prm.time_step > 0 ? prm.time_step : 0;
    std::vector<int> node_fixed(n_nodes, -1);
    // A part's tria has a boundary also where its ghost layer ends. The
    // faces of the mesh's boundary that matter to a part are those with a
    // node at its own tets: across each of their edges, the tets around
    // such a node are all in the part, so they are the mesh's (the ghost
    // layer's end has no such node). Other nodes' values come from their
    // owners.
    std::vector<char> at_own(n_nodes, !on_part);
    if (on_part)
      for (unsigned int c = 4 * ranges.tet_begin; c < 4 * ranges.tet_end; ++c)
        at_own[tet_nodes[c]] = 1;
    for (unsigned int b = 0; b < boundaries.size(); ++b)
      {
        const auto &bc  = boundaries[b];
        const auto name = "thermal boundary conditions/bc " + std::to_string(b);
        bc_type.push_back(
          bc.boundary_id < 0 ? Parameters::ThermalBoundaryType::none : bc.type);
        bc_function.emplace_back();
        if (bc_type.back() == Parameters::ThermalBoundaryType::none)
          continue;
        require_boundary_id_in_mesh(ids_in_mesh, bc.boundary_id, name);
        bc_function.back() =
          std::make_unique<TimeFunction>(bc.function,
                                         bc.n_function_components(),
                                         name + "/function",
                                         step_length);
        for (const auto &cell : dh.active_cell_iterators())
          for (unsigned int f = 0; f < 4; ++f)
            if (cell->at_boundary(f) &&
                cell->face(f)->boundary_id() ==
                  static_cast<unsigned int>(bc.boundary_id))
              {
                cell->get_dof_indices(dofs);
                for (auto &d : dofs)
                  d = local_node(d);
                Face face;
                face.tet  = cell->active_cell_index();
                face.area = cell->face(f)->measure();
                face.bc   = b;
                for (unsigned int k = 0; k < 3; ++k)
                  {
                    const auto gv = cell->face(f)->vertex_index(k);
                    for (unsigned int v = 0; v < 4; ++v)
                      if (cell->vertex_index(v) == gv)
                        {
                          face.local[k] = v;
                          face.nodes[k] = dofs[v];
                        }
                  }
                if (!at_own[face.nodes[0]] && !at_own[face.nodes[1]] &&
                    !at_own[face.nodes[2]])
                  continue;
                const auto c = cell->face(f)->center();
                for (unsigned int d = 0; d < 3; ++d)
                  face.centre[d] = c[d];
                if (bc.type == Parameters::ThermalBoundaryType::temperature)
                  for (const auto n : face.nodes)
                    node_fixed[n] = b; // a later slot wins
                else
                  faces.push_back(face);
              }
      }
    std::stable_sort(faces.begin(),
                     faces.end(),
                     [](const Face &a, const Face &b) {
                       return a.tet < b.tet;
                     });
    face_start.assign(n_tets + 1, 0);
    for (const auto &face : faces)
      ++face_start[face.tet + 1];
    for (unsigned int t = 0; t < n_tets; ++t)
      face_start[t + 1] += face_start[t];
    for (unsigned int n = 0; n < n_nodes; ++n)
      if (node_fixed[n] >= 0)
        {
          fixed_nodes.push_back(n);
          fixed_bc.push_back(node_fixed[n]);
        }
    fixed_slot = std::move(node_fixed);

    build_node_entries();
    tet_heat.assign(4 * n_tets, 0.);
    // the tets this process computes: those with a vertex of its own tets
    // (every tet around its nodes, and the other side of every crack link
    // at them); the mesh's vertices do not change, so neither do they
    pieces = on_part || (ranges.distributed() &&
                         prm.solver != Parameters::HeatSolverType::prescribed);
    if (pieces)
      {
        std::vector<char> mine(n_nodes, 0);
        for (unsigned int c = 4 * ranges.tet_begin; c < 4 * ranges.tet_end; ++c)
          mine[tet_nodes[c]] = 1;
        for (unsigned int t = 0; t < n_tets; ++t)
          if (mine[tet_nodes[4 * t]] || mine[tet_nodes[4 * t + 1]] ||
              mine[tet_nodes[4 * t + 2]] || mine[tet_nodes[4 * t + 3]])
            work_tets.push_back(t);
      }
    else
      for (unsigned int t = 0; t < n_tets; ++t)
        work_tets.push_back(t);
    build_pieces();

    // The boundary functions must be finite where they act, from t = 0
    // (a part's faces are its own: refused on every process alike).
    std::vector<double> h_tet(n_tets, 0.);
    collectively<InputError>(ranges.comm, [&]() {
      for (const auto &face : faces)
        bc_function[face.bc]->require_finite_at(face.centre, 0);
      for (unsigned int i = 0; i < fixed_nodes.size(); ++i)
        bc_function[fixed_bc[i]]->require_finite_at(
          &node_position[3 * fixed_nodes[i]], 0);
      for (const auto &face : faces)
        if (bc_type[face.bc] == Parameters::ThermalBoundaryType::convection)
          {
            const double h = bc_function[face.bc]->value(face.centre, 0, 0);
            if (h < 0)
              throw InputError(
                "Thermal boundary condition bc " + std::to_string(face.bc) +
                ": the heat transfer coefficient h must be >= 0.");
            h_tet[face.tet] = std::max(h_tet[face.tet], h);
          }
    });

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
        if (on_part && !ranges.owns_tet(t))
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
    if (on_part) // the smallest of the whole mesh
      paper_critical_step = -ranges.max(-paper_critical_step);

    // Initial temperature (the prescribed field at t = 0 for that solver).
    const bool given = prm.solver == Parameters::HeatSolverType::prescribed;
    if (given)
      prescribed =
        std::make_unique<TimeFunction>(prm.prescribed,
                                       1,
                                       "heat/prescribed temperature");
    const TimeFunction  initial(prm.initial_temperature,
                               1,
                               "heat/initial temperature");
    const TimeFunction &start = given ? *prescribed : initial;
    temperature.resize(n_nodes);
    collectively<InputError>(ranges.comm, [&]() {
      for (unsigned int n = 0; n < n_nodes; ++n)
        {
          temperature[n] = start.value(&node_position[3 * n], 0, 0);
          if (!std::isfinite(temperature[n]))
            start.require_finite_at(&node_position[3 * n], 0);
        }
    });
    initial_condition = temperature;

    if (given)
      {
        for (unsigned int b = 0; b < boundaries.size(); ++b)
          if (boundaries[b].boundary_id >= 0 &&
              boundaries[b].type != Parameters::ThermalBoundaryType::none)
            throw InputError(
              "Subsection 'thermal boundary conditions/bc " +
              std::to_string(b) +
              "' sets a condition, but 'heat/solver = prescribed' solves no "
              "heat equation: remove the thermal boundary conditions or "
              "choose another solver.");
        dt = prm.time_step;
        if (!(std::ceil(prm.end_time / dt) < 1e11))
          throw InputError("Parameters 'heat/end time' and 'heat/time step': "
                           "about " +
                           std::to_string(prm.end_time / dt) +
                           " steps; that would not end: use a larger step.");
      }
    else if (prm.solver == Parameters::HeatSolverType::explicit_nodal)
      {
        dt =
          prm.time_step > 0 ? prm.time_step : prm.safety_factor * critical_step;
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
            const double n =
              std::ceil(dt / (prm.safety_factor * critical_step));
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
    else
      {
        dt = prm.time_step;
        if (prm.solver == Parameters::HeatSolverType::implicit &&
            !(std::ceil(prm.end_time / dt) < 1e11))
          throw InputError("Parameters 'heat/end time' and 'heat/time step': "
                           "about " +
                           std::to_string(prm.end_time / dt) +
                           " implicit steps; that would not end: use a "
                           "larger step.");
        implicit = std::make_unique<Implicit>();
        auto &im = *implicit;
        if (on_part)
          {
            // the rows of its own nodes, in the nodes' numbers: every tet
            // at them is in the part
            const dealii::types::global_dof_index N = dh.n_dofs();
            dealii::IndexSet                      rows(N), part_nodes(N);
            for (const auto n : own_nodes)
              rows.add_index(node_number[n]);
            part_nodes.add_indices(node_number.begin(), node_number.end());
            rows.compress();
            part_nodes.compress();
            dealii::DynamicSparsityPattern dsp(N, N, part_nodes);
            for (unsigned int t = 0; t < n_tets; ++t)
              for (unsigned int l = 0; l < 4; ++l)
                for (unsigned int m = 0; m < 4; ++m)
                  dsp.add(node_number[tet_nodes[4 * t + l]],
                          node_number[tet_nodes[4 * t + m]]);
            im.matrix.reinit(rows, rows, dsp, ranges.comm);
            im.rhs.reinit(rows, ranges.comm);
            im.solution.reinit(rows, ranges.comm);
          }
        else
          {
            dealii::DynamicSparsityPattern dsp(n_nodes);
            dealii::DoFTools::make_sparsity_pattern(dh, dsp);
            set_up_matrix(dsp);
          }
      }
    n_sub_steps_initial = n_sub_steps;

    // the boundary values hold from the start
    apply_fixed_temperatures(0, false);
    if (on_part) // the others' nodes from their owners
      receive_temperatures();
    initial_temperature = temperature;
  }

  HeatSolver::~HeatSolver() = default;

  void
  HeatSolver::set_up_matrix(const dealii::DynamicSparsityPattern &dsp)
  {
    auto &im = *implicit;
    if (ranges.distributed())
      {
        // each process its rows of Trilinos' distributed matrix (the
        // whole pattern is here: it takes its rows from it)
        dealii::IndexSet rows(n_nodes);
        rows.add_indices(own_nodes.begin(), own_nodes.end());
        rows.compress();
        im.matrix.reinit(rows, rows, dsp, ranges.comm);
        im.rhs.reinit(rows, ranges.comm);
        im.solution.reinit(rows, ranges.comm);
      }
    else
      {
        im.sparsity.copy_from(dsp);
        im.matrix.reinit(im.sparsity);
        const dealii::IndexSet all_dofs = dealii::complete_index_set(n_nodes);
        im.rhs.reinit(all_dofs, MPI_COMM_SELF);
        im.solution.reinit(all_dofs, MPI_COMM_SELF);
      }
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
    if (pieces)
      lambda = ranges.max(lambda);
    return 2. / lambda;
  }

  void
  HeatSolver::enable_splitting(
    const std::vector<std::uint32_t> *const part_global_tet)
  {
    AssertThrow(on_part == (part_global_tet != nullptr) &&
                  (!on_part || part_global_tet->size() == n_tets),
                dealii::ExcInternalError());
    if (prm.solver != Parameters::HeatSolverType::explicit_nodal)
      throw InputError(
        "'coupling/cracks hinder heat = true' splits the thermal nodes where "
        "joints break, which only 'heat/solver = explicit' supports: choose "
        "the explicit solver or set it to false.");
    splitting       = true;
    n_vertex_nodes  = n_nodes;
    n_vertex_global = n_global_nodes;
    if (part_global_tet)
      global_tet = *part_global_tet;
    vertex_node              = tet_nodes;
    vertex_position          = node_position;
    vertex_initial           = initial_temperature;
    vertex_initial_condition = initial_condition;
    vertex_fixed_slot        = fixed_slot;
  }

  void
  HeatSolver::build_node_entries()
  {
    // CSR of node -> per-tet heat entries (in tet order: deterministic)
    node_entry_start.assign(n_nodes + 1, 0);
    for (const auto n : tet_nodes)
      ++node_entry_start[n + 1];
    for (unsigned int n = 0; n < n_nodes; ++n)
      node_entry_start[n + 1] += node_entry_start[n];
    node_entries.resize(4 * n_tets);
    std::vector<std::uint32_t> fill(node_entry_start.begin(),
                                    node_entry_start.end() - 1);
    for (unsigned int e = 0; e < 4 * n_tets; ++e)
      node_entries[fill[tet_nodes[e]]++] = e;
    node_heat.assign(n_nodes, 0.);
  }

  void
  HeatSolver::sum_capacities(const bool work_only)
  {
    capacity.assign(n_nodes, 0.);
    const auto add = [this](const unsigned int t) {
      for (unsigned int v = 0; v < 4; ++v)
        capacity[tet_nodes[4 * t + v]] += tet_capacity[t];
    };
    if (work_only)
      for (const auto t : work_tets)
        add(t);
    else
      for (unsigned int t = 0; t < n_tets; ++t)
        add(t);
  }

  void
  HeatSolver::build_pieces()
  {
    own_nodes.clear();
    own_faces.clear();
    own_fixed.clear();
    own_boundary_nodes.clear();
    gather_order.clear();
    node_in.resize(n_nodes, 0.);
    node_step_in.resize(n_nodes, 0.);
    node_across.resize(n_nodes, 0.);
    node_stored.resize(n_nodes, 0.);
    T_before.resize(n_nodes, 0.);
    node_block.assign(n_nodes, ~0u);
    for (std::size_t c = 0; c < tet_nodes.size(); ++c)
      if (node_block[tet_nodes[c]] == ~0u)
        node_block[tet_nodes[c]] = ranges.block_of(c / 4);
    if (!pieces)
      {
        own_node.assign(n_nodes, 1);
        for (unsigned int n = 0; n < n_nodes; ++n)
          own_nodes.push_back(n);
        for (unsigned int i = 0; i < faces.size(); ++i)
          own_faces.push_back(i);
        for (unsigned int i = 0; i < fixed_nodes.size(); ++i)
          own_fixed.push_back(i);
        list_boundary_nodes();
        return;
      }
    const std::vector<unsigned int> owner = node_owners();
    nodes_by_owner(owner, own_nodes, gather_order);
    own_node.assign(n_nodes, 0);
    for (const auto n : own_nodes)
      own_node[n] = 1;
    for (unsigned int i = 0; i < faces.size(); ++i)
      {
        const auto &nd = faces[i].nodes;
        if (own_node[nd[0]] || own_node[nd[1]] || own_node[nd[2]])
          own_faces.push_back(i);
      }
    for (unsigned int i = 0; i < fixed_nodes.size(); ++i)
      if (own_node[fixed_nodes[i]])
        own_fixed.push_back(i);
    list_boundary_nodes();

    // the others' nodes of the work tets, by owner; each owner is told
    // which of its nodes to send (one all-to-all of counts, then lists)
    const unsigned int P = ranges.n_ranks;
    std::vector<char>  needed(n_nodes, 0);
    for (const auto t : work_tets)
      for (unsigned int v = 0; v < 4; ++v)
        needed[tet_nodes[4 * t + v]] = 1;
    std::vector<std::vector<std::uint32_t>> receive(P);
    for (unsigned int n = 0; n < n_nodes; ++n)
      if (needed[n] && !own_node[n])
        receive[owner[n]].push_back(n);
    // (a part's nodes are asked for by their numbers in the whole mesh)
    const auto number = [this](std::vector<std::vector<std::uint32_t>> &lists,
                               const bool to_number) {
      if (on_part)
        for (auto &list : lists)
          for (auto &n : list)
            n = to_number ? number_of(n) : node_of_number(n);
    };
    number(receive, true);
    auto send =
      ranges.all_to_all(receive, 14, "the set-up of the heat's exchange");
    number(receive, false);
    number(send, false);
    temperature_halo          = Halo();
    temperature_halo.per_item = 1;
    temperature_halo.tag      = 15;
    temperature_halo.comm     = ranges.comm;
    for (unsigned int r = 0; r < P; ++r)
      if (!send[r].empty() || !receive[r].empty())
        temperature_halo.add(r, std::move(send[r]), std::move(receive[r]));
  }

  std::vector<unsigned int>
  HeatSolver::node_owners() const
  {
    // a node is owned by the owner of its first tet (its corners in order)
    const unsigned int        none = ~0u;
    std::vector<unsigned int> owner(n_nodes, none);
    if (on_part && split())
      {
        // a node at a vertex of an own tet has all its corners here, its
        // first is the whole mesh's; the others' come from their tets'
        // owners (a node is at some tet's corner here)
        std::vector<std::uint64_t> of_corner(tet_nodes.size(), none);
        const std::vector<char>    complete = own_tets_vertices();
        for (std::size_t c = 0; c < tet_nodes.size(); ++c)
          if (complete[vertex_node[c]])
            {
              auto &o = owner[tet_nodes[c]];
              if (o == none)
                o = ranges.owner(c / 4);
              of_corner[c] = o;
            }
        send_corners_to_ghosts(of_corner, none);
        for (std::size_t c = 0; c < tet_nodes.size(); ++c)
          if (of_corner[c] != none)
            owner[tet_nodes[c]] = of_corner[c];
        for (const auto o : owner)
          AssertThrow(o != none,
                      dealii::ExcMessage("A split thermal node of a part "
                                         "has no owner."));
        return owner;
      }
    if (on_part)
      {
        // the numbers of each process's own nodes are one range, in
        // process order: the first number of each (the last one's end, if
        // it has none)
        const std::uint64_t        first = first_own_number;
        std::vector<std::uint64_t> starts(ranges.n_ranks);
        check_mpi(MPI_Allgather(&first,
                                1,
                                MPI_UINT64_T,
                                starts.data(),
                                1,
                                MPI_UINT64_T,
                                ranges.comm),
                  "the heat nodes' owners");
        for (unsigned int r = ranges.n_ranks - 1; r > 0; --r)
          starts[r - 1] = std::min(starts[r - 1], starts[r]);
        for (unsigned int n = 0; n < n_nodes; ++n)
          owner[n] =
            std::upper_bound(starts.begin(), starts.end(), node_number[n]) -
            starts.begin() - 1;
        return owner;
      }
    for (std::size_t c = 0; c < tet_nodes.size(); ++c)
      if (owner[tet_nodes[c]] == none)
        owner[tet_nodes[c]] = ranges.owner(c / 4);
    return owner;
  }

  void
  HeatSolver::nodes_by_owner(const std::vector<unsigned int> &owner,
                             std::vector<std::uint32_t>      &own,
                             std::vector<std::uint32_t>      &order) const
  {
    std::vector<std::vector<std::uint32_t>> by_owner(ranges.n_ranks);
    for (unsigned int n = 0; n < n_nodes; ++n)
      by_owner[owner[n]].push_back(n);
    own = by_owner[ranges.rank];
    order.clear();
    for (const auto &list : by_owner)
      order.insert(order.end(), list.begin(), list.end());
  }

  template <typename Pack, typename Unpack>
  void
  HeatSolver::gather_nodes(const std::vector<std::uint32_t> &own,
                           const std::vector<std::uint32_t> &order,
                           const unsigned int                per_node,
                           const Pack                       &pack,
                           const Unpack                     &unpack) const
  {
    std::vector<double> mine(per_node * own.size());
    for (std::size_t k = 0; k < own.size(); ++k)
      pack(own[k], &mine[per_node * k]);
    const std::vector<double> all = ranges.all_gather(mine);
    for (std::size_t k = 0; k < order.size(); ++k)
      unpack(order[k], &all[per_node * k]);
  }

  void
  HeatSolver::list_boundary_nodes()
  {
    std::vector<char> on(n_nodes, 0);
    for (const auto i : own_faces)
      for (const auto n : faces[i].nodes)
        on[n] = own_node[n];
    for (const auto i : own_fixed)
      on[fixed_nodes[i]] = 1;
    for (unsigned int n = 0; n < n_nodes; ++n)
      if (on[n])
        own_boundary_nodes.push_back(n);
  }

  void
  HeatSolver::synchronize()
  {
    if (!pieces || in_sync || on_part)
      return;
    // per own node: T and the counters, in node order; then every
    // process's, unpacked in the gather order
    std::vector<double> *const fields[5] = {
      &temperature, &node_in, &node_step_in, &node_across, &node_stored};
    const unsigned int m = variable_properties ? 5 : 4;
    gather_nodes(
      own_nodes,
      gather_order,
      m,
      [&](const std::uint32_t n, double *v) {
        for (unsigned int i = 0; i < m; ++i)
          v[i] = (*fields[i])[n];
      },
      [&](const std::uint32_t n, const double *v) {
        for (unsigned int i = 0; i < m; ++i)
          (*fields[i])[n] = v[i];
      });
    if (variable_properties)
      {
        // the conductivities of the last update (the fluxes of the
        // output), each tet's from the owner of its range
        ranges.synchronize_per_tet(tet_k_factor, 1);
        for (unsigned int t = 0; t < n_tets; ++t)
          for (unsigned int i = 0; i < 9; ++i)
            conductivity[t][i] = tet_k_factor[t] * conductivity0[t][i];
      }
    in_sync = true;
  }

  void
  HeatSolver::require_sync(const char *what) const
  {
    if (!in_sync && !on_part) // (a part is never made whole)
      throw std::logic_error(std::string("HeatSolver::") + what +
                             " needs synchronize() after the last step");
  }

  void
  HeatSolver::rebuild_topology()
  {
    n_nodes = 0;
    for (const auto n : tet_nodes)
      n_nodes = std::max<unsigned int>(n_nodes, n + 1);
    if (!on_part)
      n_global_nodes = n_nodes;
    // the mesh vertex of each node
    std::vector<std::uint32_t> origin(n_nodes);
    for (std::size_t c = 0; c < tet_nodes.size(); ++c)
      origin[tet_nodes[c]] = vertex_node[c];
    node_position.resize(3 * n_nodes);
    initial_temperature.resize(n_nodes);
    initial_condition.resize(n_nodes);
    fixed_slot.resize(n_nodes);
    for (unsigned int n = 0; n < n_nodes; ++n)
      {
        for (unsigned int d = 0; d < 3; ++d)
          node_position[3 * n + d] = vertex_position[3 * origin[n] + d];
        initial_temperature[n] = vertex_initial[origin[n]];
        initial_condition[n]   = vertex_initial_condition[origin[n]];
        fixed_slot[n]          = vertex_fixed_slot[origin[n]];
      }
    sum_capacities();
    fixed_nodes.clear();
    fixed_bc.clear();
    for (unsigned int n = 0; n < n_nodes; ++n)
      if (fixed_slot[n] >= 0)
        {
          fixed_nodes.push_back(n);
          fixed_bc.push_back(fixed_slot[n]);
        }
    for (auto &face : faces)
      for (unsigned int k = 0; k < 3; ++k)
        face.nodes[k] = tet_nodes[4 * face.tet + face.local[k]];
    build_node_entries();
    build_pieces();
  }

  void
  HeatSolver::split_nodes(const std::vector<std::uint32_t> &corner_root,
                          const std::vector<CrackLink>     &bound)
  {
    AssertThrow(splitting && corner_root.size() == tet_nodes.size(),
                dealii::ExcInternalError());
    if (on_part)
      {
        split_part(corner_root);
        crack_bound = bound;
        set_sub_steps();
        return;
      }
    // group (its root, a corner of it) -> node; the first group of a node
    // in corner order keeps its number. A group lies in one node: the
    // groups only split as joints break, and a node is one group or the
    // piece of one.
    constexpr std::uint32_t    none = ~0u;
    std::vector<std::uint32_t> piece(tet_nodes.size(), none),
      piece_of(tet_nodes.size(), none);
    std::vector<char>          kept(n_nodes, 0);
    std::vector<std::uint32_t> nodes(tet_nodes.size());
    std::uint32_t              next = n_nodes;
    for (std::size_t c = 0; c < tet_nodes.size(); ++c)
      {
        const std::uint32_t n = tet_nodes[c], r = corner_root[c];
        AssertThrow(r < piece.size(), dealii::ExcInternalError());
        if (piece[r] != none)
          {
            AssertThrow(piece_of[r] == n, dealii::ExcInternalError());
            nodes[c] = piece[r];
          }
        else
          {
            nodes[c]    = kept[n] ? next++ : n;
            kept[n]     = 1;
            piece[r]    = nodes[c];
            piece_of[r] = n;
          }
      }
    if (next > n_nodes)
      {
        // each piece starts at the temperature of the node it came from
        temperature.resize(next);
        for (std::size_t c = 0; c < nodes.size(); ++c)
          temperature[nodes[c]] = temperature[tet_nodes[c]];
        tet_nodes = std::move(nodes);
        rebuild_topology();
      }
    crack_bound = bound;
    set_sub_steps();
  }

  std::vector<char>
  HeatSolver::own_tets_vertices() const
  {
    std::vector<char> at(n_vertex_nodes, 0);
    for (unsigned int c = 4 * ranges.tet_begin; c < 4 * ranges.tet_end; ++c)
      at[vertex_node[c]] = 1;
    return at;
  }

  void
  HeatSolver::split_part(const std::vector<std::uint32_t> &corner_root)
  {
    // the whole model's split (split_nodes) at the mesh vertices of the
    // own tets, whose tets are all here, in the same corner order (the
    // part's tets are in the order of their global ids)
    constexpr std::uint64_t    none     = ~std::uint64_t(0);
    constexpr std::uint32_t    no       = ~0u;
    const std::size_t          nc       = tet_nodes.size();
    const std::vector<char>    complete = own_tets_vertices();
    std::vector<std::uint64_t> number(nc, none);
    // per root, the first corner of its group; per corner, its group's
    std::vector<std::uint32_t> group_first(nc, no), first_of(nc, no);
    std::vector<char>          kept(n_nodes, 0);
    std::vector<std::uint32_t> fresh; // new pieces that start at own tets
    for (std::size_t c = 0; c < nc; ++c)
      if (complete[vertex_node[c]])
        {
          const std::uint32_t n = tet_nodes[c], r = corner_root[c];
          AssertThrow(r < nc, dealii::ExcInternalError());
          if (group_first[r] == no)
            {
              group_first[r] = c;
              if (!kept[n]) // the node's first group keeps its number
                {
                  kept[n]   = 1;
                  number[c] = node_number[n];
                }
              else if (ranges.owns_tet(c / 4))
                fresh.push_back(c);
              // (else a piece that an earlier process numbers)
            }
          else
            AssertThrow(tet_nodes[group_first[r]] == n,
                        dealii::ExcInternalError());
          first_of[c] = group_first[r];
        }
    // the new pieces after the whole mesh's nodes, in corner order:
    // process after process, each in its own tets' order
    const auto [offset, total] = ranges.offset_and_total(fresh.size());
    if (total == 0)
      return;
    for (std::size_t k = 0; k < fresh.size(); ++k)
      number[fresh[k]] = n_global_nodes + offset + k;
    const auto from_first = [&]() {
      for (std::size_t c = 0; c < nc; ++c)
        if (first_of[c] != no && number[first_of[c]] != none)
          number[c] = number[first_of[c]];
    };
    // a piece that starts at another process's tet has its number from
    // that owner; then every corner's comes from its tet's owner
    from_first();
    send_corners_to_ghosts(number, none);
    from_first();
    send_corners_to_ghosts(number, none);
    n_global_nodes += total;
    take_node_numbers(number);
  }

  void
  HeatSolver::send_corners_to_ghosts(std::vector<std::uint64_t> &per_corner,
                                     const std::uint64_t         none) const
  {
    using Cell = dealii::DoFHandler<3>::active_cell_iterator;
    if (!dynamic_cast<const dealii::parallel::TriangulationBase<3> *>(
          &dof_handler.get_triangulation()))
      return; // (one process: no ghosts)
    dealii::GridTools::exchange_cell_data_to_ghosts<
      std::array<std::uint64_t, 4>,
      dealii::DoFHandler<3>>(
      dof_handler,
      [&](const Cell &cell)
        -> dealii::std_cxx17::optional<std::array<std::uint64_t, 4>> {
        const unsigned int           t = cell->active_cell_index();
        std::array<std::uint64_t, 4> a;
        std::copy_n(&per_corner[4 * t], 4, a.begin());
        return a;
      },
      [&](const Cell &cell, const std::array<std::uint64_t, 4> &a) {
        const unsigned int t = cell->active_cell_index();
        for (unsigned int v = 0; v < 4; ++v)
          if (a[v] != none)
            per_corner[4 * t + v] = a[v];
      });
  }

  void
  HeatSolver::take_node_numbers(const std::vector<std::uint64_t> &number)
  {
    AssertThrow(number.size() == tet_nodes.size(), dealii::ExcInternalError());
    std::vector<std::uint64_t> numbers(number);
    std::sort(numbers.begin(), numbers.end());
    numbers.erase(std::unique(numbers.begin(), numbers.end()), numbers.end());
    AssertThrow(numbers.back() < n_global_nodes,
                dealii::ExcMessage("A thermal node of a part has no number "
                                   "of the whole mesh."));
    const std::vector<std::uint64_t> old_number = std::move(node_number);
    node_number                                 = std::move(numbers);
    std::vector<std::uint32_t> nodes(tet_nodes.size());
    for (std::size_t c = 0; c < nodes.size(); ++c)
      nodes[c] = node_of_number(number[c]);
    // each piece at its node's temperature; the counters stay with the
    // numbers
    const unsigned int               m = node_number.size();
    std::vector<double>              T(m, 0.);
    std::vector<double> *const       counters[4] = {&node_in,
                                                    &node_step_in,
                                                    &node_across,
                                                    &node_stored};
    std::vector<std::vector<double>> kept(4, std::vector<double>(m, 0.));
    for (std::size_t c = 0; c < nodes.size(); ++c)
      {
        const auto o = tet_nodes[c], n = nodes[c];
        T[n] = temperature[o];
        if (old_number[o] == number[c])
          for (unsigned int i = 0; i < 4; ++i)
            kept[i][n] = (*counters[i])[o];
      }
    temperature = std::move(T);
    for (unsigned int i = 0; i < 4; ++i)
      *counters[i] = std::move(kept[i]);
    tet_nodes = std::move(nodes);
    rebuild_topology();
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

  void
  HeatSolver::update_properties()
  {
    const double *T = temperature.data();
    tet_k_factor.resize(n_tets, 1.);
    // k(T) or C_p(T) may fail at one process's tets alone
    collectively(ranges.comm, [&]() {
      for (const auto t : work_tets)
        {
          const std::uint32_t *nd = &tet_nodes[4 * t];
          const double Tm = 0.25 * (T[nd[0]] + T[nd[1]] + T[nd[2]] + T[nd[3]]);
          const auto   m  = tet_material[t];
          const double fk = k_factor[m] ? (*k_factor[m])(Tm) : 1.;
          const double fc = c_factor[m] ? (*c_factor[m])(Tm) : 1.;
          tet_k_factor[t] = fk;
          for (unsigned int i = 0; i < 10; ++i)
            conductance[t][i] = fk * conductance0[t][i];
          for (unsigned int i = 0; i < 9; ++i)
            conductivity[t][i] = fk * conductivity0[t][i];
          tet_capacity[t] = fc * tet_capacity0[t];
        }
    });
    sum_capacities(true);
    if (implicit)
      implicit->amg.reset(); // the matrix changes: rebuild it
    set_sub_steps();
  }

  void
  HeatSolver::apply_fixed_temperatures(const double t, const bool in_step)
  {
    const auto fix = [&](const unsigned int i) {
      const unsigned int n = fixed_nodes[i];
      const double       T =
        bc_function[fixed_bc[i]]->value(&node_position[3 * n], t, 0);
      if (in_step)
        node_step_in[n] += capacity[n] * (T - temperature[n]);
      temperature[n] = T;
    };
    if (in_step)
      for (const auto i : own_fixed)
        fix(i);
    else
      for (unsigned int i = 0; i < fixed_nodes.size(); ++i)
        fix(i);
  }

  void
  HeatSolver::advance()
  {
    // the last step ends on the end time (stretched by up to 1e-6 rather
    // than leaving a sliver of a step for the round-off of the time sum)
    const double left        = prm.end_time - time;
    const double k           = left > 0 && left < dt * (1 + 1e-6) ? left : dt;
    const double heat_before = heat_in;
    const bool   explicit_scheme =
      !prescribed && prm.solver == Parameters::HeatSolverType::explicit_nodal;
    if (variable_properties)
      update_properties();
    if (pieces)
      for (const auto n : own_nodes)
        T_before[n] = temperature[n];
    else
      std::copy(temperature.begin(), temperature.end(), T_before.begin());
    if (prescribed)
      {
        // the field of the next time; the heat it takes counts as entered
        time += k;
        // (on a part: every node takes the field, the own nodes add their
        // heat to the sum of the processes before them, in node order)
        const auto take = [&](const unsigned int n, double &sum) {
          const double T = prescribed->value(&node_position[3 * n], time, 0);
          sum += capacity[n] * (T - temperature[n]);
          temperature[n] = T;
        };
        if (on_part)
          {
            heat_in        = ranges.sum_in_process_order(1, [&](double *sum) {
              if (ranges.rank == 0)
                sum[0] = heat_in;
              for (const auto n : own_nodes)
                take(n, sum[0]);
            })[0];
            double ignored = 0;
            for (unsigned int n = 0; n < n_nodes; ++n)
              if (!own_node[n])
                take(n, ignored);
          }
        else
          for (unsigned int n = 0; n < n_nodes; ++n)
            take(n, heat_in);
      }
    else if (explicit_scheme)
      {
        in_sync = !pieces;
        for (const auto n : own_boundary_nodes)
          node_step_in[n] = 0;
        for (unsigned int s = 0; s < n_sub_steps; ++s)
          explicit_step(k / n_sub_steps);
        for (const auto n : own_boundary_nodes)
          node_in[n] += node_step_in[n];
      }
    else
      assemble_and_solve(prm.theta, k, false);
    if (!explicit_scheme)
      flow = (heat_in - heat_before) / k;
    last_step     = k;
    double change = 0;
    bool   bad    = false;
    if (pieces)
      for (const auto n : own_nodes)
        {
          change = std::max(change, std::abs(temperature[n] - T_before[n]));
          bad |= !std::isfinite(temperature[n]);
        }
    else // check_finite() looks at every node
      for (unsigned int n = 0; n < n_nodes; ++n)
        change = std::max(change, std::abs(temperature[n] - T_before[n]));
    if (pieces) // one reduction: the fastest change, a bad value anywhere
      {
        double both[2] = {change, bad ? 1. : 0.};
        check_mpi(MPI_Allreduce(
                    MPI_IN_PLACE, both, 2, MPI_DOUBLE, MPI_MAX, ranges.comm),
                  "the heat step's maximum");
        change = both[0];
        bad    = both[1] > 0;
      }
    rate       = change / k;
    not_finite = bad;
    if (variable_properties)
      for (const auto n : own_nodes)
        node_stored[n] += capacity[n] * (temperature[n] - T_before[n]);
    ++step;
    if (not_finite) // check_finite() names the node on every process
      synchronize();
  }

  void
  HeatSolver::explicit_step(const double h)
  {
    // below this size a step is too short to pay for a parallel region
    constexpr int parallel_threshold = 20000;
    const int     nw = work_tets.size(), no = own_nodes.size();
    const bool    threads = static_cast<int>(n_tets) > parallel_threshold;
    double *const T       = temperature.data();

    // on one process every tet and node, in order
    const std::uint32_t *tets  = pieces ? work_tets.data() : nullptr;
    const std::uint32_t *nodes = pieces ? own_nodes.data() : nullptr;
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
          if (!pieces || own_node[n])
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
    if (pieces)
      receive_temperatures();
  }

  void
  HeatSolver::receive_temperatures()
  {
    // the other processes' nodes of the work tets, from their owners
    double *const T = temperature.data();
    temperature_halo.start([T](const unsigned int n, double *p) { *p = T[n]; },
                           "the heat's exchange");
    temperature_halo.finish([T](const unsigned int n,
                                const double      *p) { T[n] = *p; },
                            "the heat's exchange");
  }

  void
  HeatSolver::assemble_and_solve(const double theta,
                                 const double k_step,
                                 const bool   steady)
  {
    auto        &im    = *implicit;
    const double t_new = steady ? time : time + k_step;
    in_sync            = !pieces; // each process its own nodes and ring

    // (the matrix's rows and columns: the nodes' numbers)
    const auto number = [this](const unsigned int n) { return number_of(n); };
    im.constraints.clear();
    for (unsigned int i = 0; i < fixed_nodes.size(); ++i)
      {
        const unsigned int n = fixed_nodes[i];
        im.constraints.add_line(number(n));
        im.constraints.set_inhomogeneity(
          number(n),
          bc_function[fixed_bc[i]]->value(&node_position[3 * n], t_new, 0));
      }
    im.constraints.close();

    // The matrix (and its AMG hierarchy) is rebuilt only when it changes:
    // another kind of solve, another step, or a convection coefficient
    // that depends on time. Otherwise only the right-hand side is assembled.
    std::vector<double> h_now;
    for (const auto &face : faces)
      if (bc_type[face.bc] == Parameters::ThermalBoundaryType::convection)
        h_now.push_back(bc_function[face.bc]->value(face.centre, t_new, 0));
    bool rebuild = !im.amg || im.matrix_steady != steady ||
                   im.matrix_step != k_step || im.matrix_h != h_now;
    if (on_part) // (each part has its faces; the rebuild is collective)
      rebuild = ranges.max(int(rebuild)) != 0;
    if (rebuild)
      {
        im.matrix        = 0;
        im.matrix_steady = steady;
        im.matrix_step   = k_step;
        im.matrix_h      = h_now;
      }
    im.rhs = 0;
    dealii::FullMatrix<double>                   A(4, 4);
    dealii::Vector<double>                       b(4);
    std::vector<dealii::types::global_dof_index> dofs(4);
    const std::vector<double>                    T_old = temperature;

    // The system of tet t, with the temperatures T0 at the start of the step
    // (the flux and convection terms of its boundary faces included).
    const auto local_system = [&](const unsigned int t) {
      A = 0;
      b = 0;
      double Tl[4];
      for (unsigned int l = 0; l < 4; ++l)
        {
          dofs[l] = number(tet_nodes[4 * t + l]);
          Tl[l]   = T_old[tet_nodes[4 * t + l]];
        }
      for (unsigned int l = 0; l < 4; ++l)
        for (unsigned int m = 0; m < 4; ++m)
          {
            const double K = conductance[t][sym4(l, m)];
            A(l, m)        = steady ? K : theta * K;
            if (!steady)
              b(l) -= (1 - theta) * K * Tl[m];
          }
      for (unsigned int i = face_start[t]; i < face_start[t + 1]; ++i)
        {
          const Face         &face = faces[i];
          const TimeFunction &fun  = *bc_function[face.bc];
          const bool          conv =
            bc_type[face.bc] == Parameters::ThermalBoundaryType::convection;
          for (unsigned int k = 0; k < 3; ++k)
            {
              const unsigned int l  = face.local[k];
              const double       a3 = face.area / 3.;
              if (conv)
                {
                  const double h1 = fun.value(face.centre, t_new, 0);
                  const double T1 = fun.value(face.centre, t_new, 1);
                  if (steady)
                    {
                      A(l, l) += h1 * a3;
                      b(l) += h1 * T1 * a3;
                    }
                  else
                    {
                      const double h0 = fun.value(face.centre, time, 0);
                      const double T0 = fun.value(face.centre, time, 1);
                      A(l, l) += theta * h1 * a3;
                      b(l) += theta * h1 * T1 * a3 +
                              (1 - theta) * h0 * (T0 - Tl[l]) * a3;
                    }
                }
              else
                b(l) +=
                  (steady ? fun.value(face.centre, t_new, 0) :
                            theta * fun.value(face.centre, t_new, 0) +
                              (1 - theta) * fun.value(face.centre, time, 0)) *
                  a3;
            }
        }
      if (!steady)
        for (unsigned int l = 0; l < 4; ++l)
          {
            // the tet's own share rho C_p V / 4 of the lumped capacity
            const double c = tet_capacity[t];
            A(l, l) += c / k_step;
            b(l) += c / k_step * Tl[l];
          }
    };

    // each tet assembled once: by the owner of its range
    for (unsigned int t   = pieces ? ranges.tet_begin : 0,
                      end = pieces ? ranges.tet_end : n_tets;
         t < end;
         ++t)
      {
        local_system(t);
        if (rebuild)
          im.constraints.distribute_local_to_global(
            A, b, dofs, im.matrix, im.rhs);
        else // A is needed for the inhomogeneities of fixed temperatures
          im.constraints.distribute_local_to_global(b, dofs, im.rhs, A);
      }
    im.rhs.compress(dealii::VectorOperation::add);
    if (rebuild)
      {
        im.matrix.compress(dealii::VectorOperation::add);
        dealii::TrilinosWrappers::PreconditionAMG::AdditionalData data;
        data.elliptic              = true;
        data.higher_order_elements = false;
        data.smoother_sweeps       = 2;
        data.aggregation_threshold = 0.02;
        im.amg = std::make_unique<dealii::TrilinosWrappers::PreconditionAMG>();
        im.amg->initialize(im.matrix, data);
      }

    if (pieces)
      {
        for (const auto n : own_nodes)
          im.solution[number(n)] = temperature[n];
        im.solution.compress(dealii::VectorOperation::insert);
      }
    else
      for (unsigned int n = 0; n < n_nodes; ++n)
        im.solution[n] = temperature[n];
    dealii::SolverControl                                   control(10000,
                                  prm.solver_tolerance * im.rhs.l2_norm() +
                                    1e-300);
    dealii::SolverCG<dealii::TrilinosWrappers::MPI::Vector> cg(control);
    try
      {
        cg.solve(im.matrix, im.solution, im.rhs, *im.amg);
      }
    catch (const std::exception &e)
      {
        throw InstabilityError("The heat solve did not converge: " +
                               deal_ii_message(e));
      }
    im.constraints.distribute(im.solution);
    iterations = control.last_step();
    if (pieces) // its own nodes, and the others' of its work tets
      {
        for (const auto n : own_nodes)
          temperature[n] = im.solution[number(n)];
        receive_temperatures();
      }
    else
      for (unsigned int n = 0; n < n_nodes; ++n)
        temperature[n] = im.solution[n];

    // The heat flow into the body over the step, per boundary condition
    // (W): the flux and convection terms of the scheme, and at the fixed
    // nodes their reactions, the residuals A T - b of their unconstrained
    // rows. Sum C dT = k (sum of the flows) is the discrete heat balance.
    // Each node's terms are its owner's (with processes, the own faces' own
    // nodes and the residuals of the own fixed nodes, from the work tets);
    // the processes' sums are added in process order.
    bc_flow.assign(bc_type.size(), 0.);
    for (const auto i : own_faces)
      {
        const Face         &face = faces[i];
        const TimeFunction &fun  = *bc_function[face.bc];
        const bool          conv =
          bc_type[face.bc] == Parameters::ThermalBoundaryType::convection;
        const double a3 = face.area / 3.;
        for (const auto n : face.nodes)
          if (own_node[n])
            {
              const double q1 =
                conv ? fun.value(face.centre, t_new, 0) *
                         (fun.value(face.centre, t_new, 1) - temperature[n]) :
                       fun.value(face.centre, t_new, 0);
              const double q0 =
                steady ? 0 :
                conv   ? fun.value(face.centre, time, 0) *
                         (fun.value(face.centre, time, 1) - T_old[n]) :
                       fun.value(face.centre, time, 0);
              bc_flow[face.bc] +=
                a3 * (steady ? q1 : theta * q1 + (1 - theta) * q0);
            }
      }
    if (!fixed_nodes.empty())
      {
        const auto &slot = fixed_slot;
        for (const auto t : work_tets)
          {
            const std::uint32_t *nd = &tet_nodes[4 * t];
            if (slot[nd[0]] < 0 && slot[nd[1]] < 0 && slot[nd[2]] < 0 &&
                slot[nd[3]] < 0)
              continue;
            local_system(t);
            for (unsigned int l = 0; l < 4; ++l)
              if (slot[nd[l]] >= 0 && own_node[nd[l]])
                {
                  double r = -b(l);
                  for (unsigned int m = 0; m < 4; ++m)
                    r += A(l, m) * temperature[nd[m]];
                  bc_flow[slot[nd[l]]] += r;
                }
          }
      }
    if (pieces)
      {
        const std::vector<double> all = ranges.all_gather(bc_flow);
        std::fill(bc_flow.begin(), bc_flow.end(), 0.);
        for (std::size_t i = 0; i < all.size(); ++i)
          bc_flow[i % bc_flow.size()] += all[i];
      }
    flow = 0;
    for (const double q : bc_flow)
      flow += q;
    if (!steady)
      {
        heat_in += k_step * flow;
        time += k_step;
      }
  }

  unsigned int
  HeatSolver::solve_steady()
  {
    if (!implicit)
      throw InputError("The steady solve needs 'heat/solver = steady'.");
    assemble_and_solve(1, 0, true);
    return iterations;
  }

  HeatSolver::Totals
  HeatSolver::totals() const
  {
    // per block of each node's first tet, its own nodes in node order
    constexpr unsigned int K  = 4;
    const unsigned int     nb = ranges.block_range.back();
    std::vector<double>    v(K * nb, 0.);
    Totals                 t;
    t.min_temperature = std::numeric_limits<double>::infinity();
    t.max_temperature = -t.min_temperature;
    for (const auto n : own_nodes)
      {
        double *o = &v[K * node_block[n]];
        o[0] += variable_properties ?
                  node_stored[n] :
                  capacity[n] * (temperature[n] - initial_temperature[n]);
        o[1] += node_in[n];
        o[2] += node_step_in[n];
        o[3] += node_across[n];
        t.min_temperature = std::min(t.min_temperature, temperature[n]);
        t.max_temperature = std::max(t.max_temperature, temperature[n]);
      }
    if (pieces)
      {
        ranges.synchronize_blocks(v, K);
        t.min_temperature =
          dealii::Utilities::MPI::min(t.min_temperature, ranges.comm);
        t.max_temperature = ranges.max(t.max_temperature);
      }
    double step_in = 0;
    t.boundary     = heat_in;
    for (unsigned int g = 0; g < nb; ++g)
      {
        t.stored += v[K * g];
        t.boundary += v[K * g + 1];
        step_in += v[K * g + 2];
        t.crack += v[K * g + 3];
      }
    if (prescribed || prm.solver != Parameters::HeatSolverType::explicit_nodal)
      t.flow = flow;
    else
      t.flow = last_step > 0 ? step_in / last_step : 0;
    return t;
  }

  double
  HeatSolver::stored_heat() const
  {
    return totals().stored;
  }

  double
  HeatSolver::boundary_heat() const
  {
    return totals().boundary;
  }

  double
  HeatSolver::boundary_flow() const
  {
    return totals().flow;
  }

  double
  HeatSolver::crack_heat() const
  {
    return totals().crack;
  }

  Vec3
  HeatSolver::heat_flux(const unsigned int t) const
  {
    Vec3 grad = {{0, 0, 0}};
    for (unsigned int l = 0; l < 4; ++l)
      for (unsigned int d = 0; d < 3; ++d)
        grad[d] += temperature[tet_nodes[4 * t + l]] * gradients[t][3 * l + d];
    Vec3 q;
    for (unsigned int i = 0; i < 3; ++i)
      q[i] = -(conductivity[t][3 * i] * grad[0] +
               conductivity[t][3 * i + 1] * grad[1] +
               conductivity[t][3 * i + 2] * grad[2]);
    return q;
  }

  double
  HeatSolver::temperature_in_tet(const unsigned int           t,
                                 const std::array<double, 4> &lambda) const
  {
    double T = 0;
    for (unsigned int l = 0; l < 4; ++l)
      T += lambda[l] * temperature[tet_nodes[4 * t + l]];
    return T;
  }

  void
  HeatSolver::state(Checkpoint &c)
  {
    if (c.in_pieces()) // the own part: synchronize() makes it whole
      {
        if (c.reading())
          {
            in_sync    = !pieces;
            not_finite = false;
          }
      }
    else if (c.writing())
      require_sync("state()");
    else // every process reads the whole state
      {
        in_sync    = true;
        not_finite = false;
      }
    if (splitting && on_part)
      {
        // the whole model's node of each corner, each process its own
        // tets' corners
        const unsigned int         nc = tet_nodes.size();
        std::vector<std::uint64_t> whole(nc);
        for (unsigned int c = 0; c < nc; ++c)
          whole[c] = 4 * std::uint64_t(global_tet[c / 4]) + c % 4;
        std::vector<std::uint32_t> own(4 * (ranges.tet_end - ranges.tet_begin));
        std::iota(own.begin(), own.end(), 4 * ranges.tet_begin);
        const auto corners =
          Checkpoint::Pieces::part(4 * std::uint64_t(ranges.tet_range.back()),
                                   std::move(whole),
                                   own);
        std::vector<std::uint32_t> numbers(nc);
        for (unsigned int c = 0; c < nc; ++c)
          numbers[c] = node_number[tet_nodes[c]];
        c.item("heat.tet_nodes", numbers, corners, 1);
        if (!c.writing())
          {
            // the largest number is some part's
            std::uint64_t largest = 0;
            for (const auto n : numbers)
              largest = std::max<std::uint64_t>(largest, n);
            check_mpi(
              MPI_Allreduce(
                MPI_IN_PLACE, &largest, 1, MPI_UINT64_T, MPI_MAX, ranges.comm),
              "the checkpoint's thermal nodes");
            n_global_nodes = largest + 1;
            take_node_numbers(
              std::vector<std::uint64_t>(numbers.begin(), numbers.end()));
          }
      }
    else if (splitting)
      {
        c.item("heat.tet_nodes", tet_nodes);
        if (!c.writing())
          rebuild_topology();
      }
    c.item("heat.time", time);
    c.item("heat.step", step);
    c.item("heat.heat_in", heat_in);
    c.item("heat.flow", flow);
    c.item("heat.last_step", last_step);
    c.item("heat.rate", rate);
    c.item("heat.iterations", iterations);
    // in pieces (the explicit scheme on several processes), each process
    // writes its own nodes' values
    // (a part: its own nodes at their numbers; read, every node of the part)
    const auto own =
      on_part ?
        Checkpoint::Pieces::part(n_global_nodes,
                                 std::vector<std::uint64_t>(node_number.begin(),
                                                            node_number.end()),
                                 own_nodes) :
        Checkpoint::Pieces::of(temperature.size(), own_nodes);
    const auto per_node = [&](const char *name, std::vector<double> &v) {
      if (pieces)
        c.item(name, v, own, 1);
      else
        c.item(name, v);
    };
    per_node("heat.temperature", temperature);
    per_node("heat.boundary_heat_per_node", node_in);
    per_node("heat.last_step_heat_per_node", node_step_in);
    if (variable_properties)
      per_node("heat.stored_heat_per_node", node_stored);
    if (splitting)
      per_node("heat.crack_heat_per_node", node_across);
  }
  void
  HeatSolver::check_finite() const
  {
    if (pieces && !not_finite) // the step's reduction found none
      return;
    if (on_part) // the first own node: that of the lowest process
      return collectively(ranges.comm, [this]() {
        for (const auto n : own_nodes)
          if (!std::isfinite(temperature[n]))
            report_not_finite(n);
      });
    std::size_t n = 0;
    while (n < temperature.size() && std::isfinite(temperature[n]))
      ++n;
    if (n == temperature.size())
      return;
    report_not_finite(n);
  }

  void
  HeatSolver::report_not_finite(const unsigned int n) const
  {
    // the conditions that act on the node, by their slots
    std::set<unsigned int> slots;
    for (std::size_t i = 0; i < fixed_nodes.size(); ++i)
      if (fixed_nodes[i] == n)
        slots.insert(fixed_bc[i]);
    for (const auto &face : faces)
      for (const auto node : face.nodes)
        if (node == n)
          slots.insert(face.bc);
    std::ostringstream s;
    s << "The temperature is not finite (" << temperature[n] << ") at node "
      << number_of(n) << " (x = " << node_position[3 * n] << ", "
      << node_position[3 * n + 1] << ", " << node_position[3 * n + 2]
      << ") after heat step " << step << " (t = " << time << " s)";
    if (slots.empty())
      s << "; no boundary condition acts there: check 'heat/initial "
           "temperature', the materials' thermal entries and the step.";
    else
      {
        s << "; the boundary conditions on it:";
        for (const auto b : slots)
          s << " 'thermal boundary conditions/bc " << b << "/function'";
        s << " (a function that is infinite or undefined there, e.g. a "
             "division by zero or sqrt of a negative number?).";
      }
    throw InstabilityError(s.str());
  }
} // namespace fdem
