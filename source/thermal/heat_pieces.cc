#include <deal.II/base/index_set.h>
#include <deal.II/dofs/dof_tools.h>

#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>
#include <fdem/thermal/heat_solver.h>

#include <algorithm>
#include <limits>
#include <numeric>

// The heat solver on its part of the mesh: the part's node numbers, which
// nodes, tets and faces each process computes, and the halo of the
// temperatures.

namespace fdem
{
  void
  HeatSolver::number_part_nodes(const dealii::Triangulation<3> &tria,
                                const TetRanges                &part)
  {
    const dealii::DoFHandler<3> &dh = dof_handler;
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
  }

  void
  HeatSolver::build_pieces()
  {
    own_nodes.clear();
    own_faces.clear();
    own_fixed.clear();
    own_boundary_nodes.clear();
    node_in.resize(n_nodes, 0.);
    node_step_in.resize(n_nodes, 0.);
    node_across.resize(n_nodes, 0.);
    node_stored.resize(n_nodes, 0.);
    T_before.resize(n_nodes, 0.);
    node_block.assign(n_nodes, ~0u);
    for (std::size_t c = 0; c < tet_nodes.size(); ++c)
      if (node_block[tet_nodes[c]] == ~0u)
        node_block[tet_nodes[c]] = ranges.block_of(c / 4);
    const std::vector<unsigned int> owner = node_owners();
    nodes_by_owner(owner, own_nodes);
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
    if (split())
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
    // the numbers of each process's own nodes are one range, in
    // process order: the first number of each (the last one's end, if
    // it has none)
    const std::uint64_t        first = first_own_number;
    std::vector<std::uint64_t> starts(ranges.n_ranks);
    check_mpi(
      MPI_Allgather(
        &first, 1, MPI_UINT64_T, starts.data(), 1, MPI_UINT64_T, ranges.comm),
      "the heat nodes' owners");
    for (unsigned int r = ranges.n_ranks - 1; r > 0; --r)
      starts[r - 1] = std::min(starts[r - 1], starts[r]);
    for (unsigned int n = 0; n < n_nodes; ++n)
      owner[n] =
        std::upper_bound(starts.begin(), starts.end(), node_number[n]) -
        starts.begin() - 1;
    return owner;
  }

  void
  HeatSolver::nodes_by_owner(const std::vector<unsigned int> &owner,
                             std::vector<std::uint32_t>      &own) const
  {
    own.clear();
    for (unsigned int n = 0; n < n_nodes; ++n)
      if (owner[n] == ranges.rank)
        own.push_back(n);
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
} // namespace fdem
