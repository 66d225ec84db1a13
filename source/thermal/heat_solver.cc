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

// The heat solver's construction, its common set-up, the properties, the
// fixed temperatures, the totals, the state and the dispatch to the
// schemes (explicit_scheme.cc, implicit_scheme.cc with the steady solve,
// prescribed_field.cc); the part's pieces in heat_pieces.cc,
// the split nodes in node_splitting.cc.

namespace fdem
{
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
  {
    number_part_nodes(tria, part);
    set_up(tria, boundaries, materials, density, mesh_boundary_ids);
  }

  unsigned int
  HeatSolver::local_node(const dealii::types::global_dof_index dof) const
  {
    return relevant_node[relevant.index_within_set(dof)];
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

  /// The schemes of 'heat/solver', by its values: the set-up of the time
  /// step after the common set-up, and one step of length k (steady: the
  /// implicit one; solve_steady() solves for the steady state).
  struct HeatSolver::Scheme
  {
    void (HeatSolver::*set_up)();
    void (HeatSolver::*step)(double);
  };

  const HeatSolver::Scheme &
  HeatSolver::scheme() const
  {
    using Type = Parameters::HeatSolverType;

    static const std::map<Type, Scheme> schemes = {
      {Type::explicit_nodal,
       {&HeatSolver::set_up_explicit, &HeatSolver::explicit_step}},
      {Type::implicit,
       {&HeatSolver::set_up_implicit, &HeatSolver::implicit_step}},
      {Type::steady,
       {&HeatSolver::set_up_implicit, &HeatSolver::implicit_step}},
      {Type::prescribed,
       {&HeatSolver::set_up_prescribed, &HeatSolver::prescribed_step}}};
    return schemes.at(prm.solver);
  }

  void
  HeatSolver::set_up(const dealii::Triangulation<3>                 &tria,
                     const std::vector<Parameters::ThermalBoundary> &boundaries,
                     const std::vector<Parameters::ThermalMaterial> &materials,
                     const std::vector<double>                      &density,
                     const std::vector<unsigned int> &mesh_boundary_ids)
  {
    const dealii::DoFHandler<3> &dh    = dof_handler;
    n_nodes                            = node_number.size();
    n_global_nodes                     = dh.n_dofs();
    n_tets                             = tria.n_active_cells();
    const std::vector<double> tet_area = set_up_tets(materials, density);
    set_up_factors(tria, materials);
    set_up_boundaries(boundaries, mesh_boundary_ids);
    set_up_work_tets();
    const std::vector<double> h_tet = check_boundary_values();
    set_up_stable_steps(tria, materials, density, tet_area, h_tet);
    set_up_initial_temperature();
    (this->*scheme().set_up)();
    n_sub_steps_initial = n_sub_steps;

    // the boundary values hold from the start
    apply_fixed_temperatures(0, false);
    // the others' nodes from their owners
    receive_temperatures();
    initial_temperature = temperature;
  }

  std::vector<double>
  HeatSolver::set_up_tets(
    const std::vector<Parameters::ThermalMaterial> &materials,
    const std::vector<double>                      &density)
  {
    const dealii::DoFHandler<3> &dh = dof_handler;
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
    return tet_area;
  }

  void
  HeatSolver::set_up_factors(
    const dealii::Triangulation<3>                 &tria,
    const std::vector<Parameters::ThermalMaterial> &materials)
  {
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
  }

  void
  HeatSolver::set_up_boundaries(
    const std::vector<Parameters::ThermalBoundary> &boundaries,
    const std::vector<unsigned int>                &mesh_boundary_ids)
  {
    const dealii::DoFHandler<3>                 &dh = dof_handler;
    std::vector<dealii::types::global_dof_index> dofs(4);
    // Boundary conditions.
    std::map<unsigned int, bool> ids_in_mesh;
    for (const auto id : mesh_boundary_ids)
      ids_in_mesh[id] = true;
    const double     step_length = prm.time_step > 0 ? prm.time_step : 0;
    std::vector<int> node_fixed(n_nodes, -1);
    // A part's tria has a boundary also where its ghost layer ends. The
    // faces of the mesh's boundary that matter to a part are those with a
    // node at its own tets: across each of their edges, the tets around
    // such a node are all in the part, so they are the mesh's (the ghost
    // layer's end has no such node). Other nodes' values come from their
    // owners.
    std::vector<char> at_own(n_nodes, 0);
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
  }

  void
  HeatSolver::set_up_work_tets()
  {
    build_node_entries();
    tet_heat.assign(4 * n_tets, 0.);
    // the tets this process computes: those with a vertex of its own tets
    // (every tet around its nodes, and the other side of every crack link
    // at them); the mesh's vertices do not change, so neither do they
    std::vector<char> mine(n_nodes, 0);
    for (unsigned int c = 4 * ranges.tet_begin; c < 4 * ranges.tet_end; ++c)
      mine[tet_nodes[c]] = 1;
    for (unsigned int t = 0; t < n_tets; ++t)
      if (mine[tet_nodes[4 * t]] || mine[tet_nodes[4 * t + 1]] ||
          mine[tet_nodes[4 * t + 2]] || mine[tet_nodes[4 * t + 3]])
        work_tets.push_back(t);
    build_pieces();
  }

  std::vector<double>
  HeatSolver::check_boundary_values() const
  {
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
    return h_tet;
  }

  void
  HeatSolver::set_up_initial_temperature()
  {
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
  }

  HeatSolver::~HeatSolver() = default;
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
    discard_implicit_matrix();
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
    const double left = prm.end_time - time;
    const double k    = left > 0 && left < dt * (1 + 1e-6) ? left : dt;
    if (variable_properties)
      update_properties();
    for (const auto n : own_nodes)
      T_before[n] = temperature[n];
    (this->*scheme().step)(k);
    last_step     = k;
    double change = 0;
    bool   bad    = false;
    for (const auto n : own_nodes)
      {
        change = std::max(change, std::abs(temperature[n] - T_before[n]));
        bad |= !std::isfinite(temperature[n]);
      }
    // one reduction: the fastest change, a bad value anywhere
    double both[2] = {change, bad ? 1. : 0.};
    check_mpi(
      MPI_Allreduce(MPI_IN_PLACE, both, 2, MPI_DOUBLE, MPI_MAX, ranges.comm),
      "the heat step's maximum");
    change     = both[0];
    bad        = both[1] > 0;
    rate       = change / k;
    not_finite = bad;
    if (variable_properties)
      for (const auto n : own_nodes)
        node_stored[n] += capacity[n] * (temperature[n] - T_before[n]);
    ++step;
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
    ranges.synchronize_blocks(v, K);
    t.min_temperature =
      dealii::Utilities::MPI::min(t.min_temperature, ranges.comm);
    t.max_temperature = ranges.max(t.max_temperature);
    double step_in    = 0;
    t.boundary        = heat_in;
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

  void
  HeatSolver::cell_fields(CellFields &fields) const
  {
    const unsigned int k = fields.add("heat_flux_x");
    fields.add("heat_flux_y");
    fields.add("heat_flux_z");
    for (unsigned int t = fields.first; t < fields.last; ++t)
      {
        const Vec3 q = heat_flux(t);
        for (unsigned int d = 0; d < 3; ++d)
          fields(k + d, t) = q[d];
      }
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
    if (!c.writing())
      not_finite = false;
    if (splitting)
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
    c.item("heat.time", time);
    c.item("heat.step", step);
    c.item("heat.heat_in", heat_in);
    c.item("heat.flow", flow);
    c.item("heat.last_step", last_step);
    c.item("heat.rate", rate);
    c.item("heat.iterations", iterations);
    // each process writes its own nodes' values at their numbers; read,
    // every node of the part
    const auto own =
      Checkpoint::Pieces::part(n_global_nodes,
                               std::vector<std::uint64_t>(node_number.begin(),
                                                          node_number.end()),
                               own_nodes);
    const auto per_node = [&](const char *name, std::vector<double> &v) {
      c.item(name, v, own, 1);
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
    if (!not_finite) // the step's reduction found none
      return;
    // the first own node: that of the lowest process
    collectively(ranges.comm, [this]() {
      for (const auto n : own_nodes)
        if (!std::isfinite(temperature[n]))
          report_not_finite(n);
    });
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
