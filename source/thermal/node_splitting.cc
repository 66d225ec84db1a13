#include <deal.II/distributed/tria_base.h>
#include <deal.II/grid/grid_tools.h>

#include <fdem/base/exceptions.h>
#include <fdem/thermal/heat_solver.h>

#include <algorithm>

// The splitting of the heat solver's thermal nodes where cracks hinder
// heat: the nodes of each tet corner, their numbers on a part of the mesh,
// and the arrays indexed by node after a split.

namespace fdem
{
  void
  HeatSolver::enable_splitting(
    const std::vector<std::uint32_t> &part_global_tet)
  {
    AssertThrow(part_global_tet.size() == n_tets, dealii::ExcInternalError());
    if (prm.solver != Parameters::HeatSolverType::explicit_nodal)
      throw InputError(
        "'coupling/cracks hinder heat = true' splits the thermal nodes where "
        "joints break, which only 'heat/solver = explicit' supports: choose "
        "the explicit solver or set it to false.");
    splitting                = true;
    n_vertex_nodes           = n_nodes;
    n_vertex_global          = n_global_nodes;
    global_tet               = part_global_tet;
    vertex_node              = tet_nodes;
    vertex_position          = node_position;
    vertex_initial           = initial_temperature;
    vertex_initial_condition = initial_condition;
    vertex_fixed_slot        = fixed_slot;
  }

  void
  HeatSolver::rebuild_topology()
  {
    n_nodes = 0;
    for (const auto n : tet_nodes)
      n_nodes = std::max<unsigned int>(n_nodes, n + 1);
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
    split_part(corner_root);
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
} // namespace fdem
