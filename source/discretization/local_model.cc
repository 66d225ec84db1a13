#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria_description.h>

#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>
#include <fdem/discretization/local_model.h>
#include <fdem/discretization/partition.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

namespace fdem
{
  namespace
  {
    /// The owners (TetRanges of its tets) as the subdomain ids of @p tria.
    void
    set_owners(dealii::Triangulation<3> &tria, const MPI_Comm comm)
    {
      const TetRanges ranges(tria.n_active_cells(), comm);
      for (const auto &cell : tria.active_cell_iterators())
        cell->set_subdomain_id(ranges.owner(cell->active_cell_index()));
    }
  } // namespace

  LocalModel::LocalModel(const dealii::Triangulation<3> &serial,
                         const MPI_Comm                  comm)
  {
    // the owners as subdomain ids of a copy of the serial mesh's cells
    // (the description reads them there), then this process's part
    dealii::Triangulation<3> partitioned;
    partitioned.copy_triangulation(serial);
    set_owners(partitioned, comm);
    const auto description = dealii::TriangulationDescription::Utilities::
      create_description_from_triangulation(partitioned, comm);
    partitioned.clear();
    build(description, comm, true);
  }

  LocalModel::LocalModel(
    const std::function<void(dealii::Triangulation<3> &)> &make_mesh,
    const MPI_Comm                                         comm,
    const unsigned int                                     group_size,
    const bool                                             with_model)
  {
    // the serial mesh on the first process of each group only; a mesh
    // that fails there, or more processes than its blocks, stop every
    // process alike (InputError) before the parts travel
    const unsigned int n     = n_processes(comm);
    const unsigned int group = group_size == 0 ? n : std::min(group_size, n);
    dealii::Triangulation<3> serial;
    collectively<InputError>(comm, [&]() {
      if (this_process(comm) % group == 0)
        make_mesh(serial);
    });
    const std::uint64_t n_tets =
      dealii::Utilities::MPI::broadcast(comm,
                                        std::uint64_t(serial.n_active_cells()),
                                        0);
    if (n_tets > std::numeric_limits<std::uint32_t>::max())
      throw InputError("The mesh has " + std::to_string(n_tets) +
                       " tets, more than the 2^32 - 1 the tets' numbers "
                       "can hold: use a coarser mesh.");
    (void)TetRanges(n_tets, comm); // refuses more processes than blocks
    const auto description = dealii::TriangulationDescription::Utilities::
      create_description_from_triangulation_in_groups<3, 3>(
        [&serial](dealii::Triangulation<3> &tria) { tria = std::move(serial); },
        [](dealii::Triangulation<3> &tria,
           const MPI_Comm           &c,
           const unsigned int) { set_owners(tria, c); },
        comm,
        group);
    build(description, comm, with_model);
  }

  TetRanges
  LocalModel::tet_ranges(const MPI_Comm comm) const
  {
    TetRanges r(n_global_tets, comm);
    r.own_shift = int(r.tet_begin) - int(own_begin);
    r.tet_begin = own_begin;
    r.tet_end   = own_end;
    r.tet_owner = &tet_owner;
    return r;
  }

  void
  LocalModel::build(
    const dealii::TriangulationDescription::Description<3, 3> &description,
    const MPI_Comm                                             comm,
    const bool                                                 with_model)
  {
    triangulation =
      std::make_unique<dealii::parallel::fullydistributed::Triangulation<3>>(
        comm);
    triangulation->create_triangulation(description);
    n_global_tets = triangulation->n_global_active_cells();
    const TetRanges ranges(n_global_tets, comm);

    // per-tet nodes: the DoFs of a discontinuous linear vector element
    if (with_model)
      {
        fe =
          std::make_unique<dealii::FESystem<3>>(dealii::FE_SimplexDGP<3>(1), 3);
        dof_handler = std::make_unique<dealii::DoFHandler<3>>(*triangulation);
        dof_handler->distribute_dofs(*fe);
        // a degenerate or inverted tet is refused on every process alike
        // (the message names its number in the part)
        collectively<InputError>(comm, [&]() {
          model.build(*triangulation, *dof_handler);
        });
      }

    // the tets' global ids: the serial mesh's cell numbers (one coarse
    // level, so a cell's coarse id is its number there)
    const unsigned int n_tets = triangulation->n_active_cells();
    global_tet.assign(n_tets, 0);
    tet_owner.assign(n_tets, 0);
    own_begin = n_tets;
    for (const auto &cell : triangulation->active_cell_iterators())
      {
        const unsigned int t = cell->active_cell_index();
        global_tet[t]        = cell->id().get_coarse_cell_id();
        tet_owner[t]         = cell->subdomain_id();
        if (cell->is_locally_owned())
          {
            own_begin = std::min(own_begin, t);
            own_end   = std::max(own_end, t + 1);
          }
      }
    for (unsigned int t = 1; t < n_tets; ++t)
      if (global_tet[t] <= global_tet[t - 1])
        throw std::logic_error("LocalModel: the tets are not in the order "
                               "of their global ids");
    if (own_end - own_begin != ranges.tet_end - ranges.tet_begin ||
        (own_end > own_begin && global_tet[own_begin] != ranges.tet_begin))
      throw std::logic_error("LocalModel: the own tets are not the range of "
                             "the tets' ranges");

    // the outer faces' ids of all processes (those of the own tets)
    {
      std::vector<unsigned int> mine;
      for (const auto &cell : triangulation->active_cell_iterators())
        if (cell->is_locally_owned())
          for (unsigned int f = 0; f < 4; ++f)
            if (const auto id = cell->face(f)->boundary_id();
                cell->at_boundary(f) &&
                std::find(mine.begin(), mine.end(), id) == mine.end())
              mine.push_back(id);
      for (const auto &ids : dealii::Utilities::MPI::all_gather(comm, mine))
        boundary_ids.insert(boundary_ids.end(), ids.begin(), ids.end());
      std::sort(boundary_ids.begin(), boundary_ids.end());
      boundary_ids.erase(std::unique(boundary_ids.begin(), boundary_ids.end()),
                         boundary_ids.end());
    }

    if (!with_model)
      return;

    // Each own tet's first joint and the faces on which it is tet a (the
    // neighbour's global id the larger), then the same for the ghosts from
    // their owners: a joint's global id is its tet a's first joint plus
    // the joints of tet a's faces before its own.
    std::vector<std::uint64_t> first(model.n_tets, 0);
    std::vector<std::uint8_t>  upper(model.n_tets, 0);
    std::uint64_t              own_joints = 0;
    for (const auto &cell : triangulation->active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const unsigned int t = cell->active_cell_index();
          for (unsigned int f = 0; f < 4; ++f)
            if (!cell->at_boundary(f) &&
                global_tet[cell->neighbor(f)->active_cell_index()] >
                  global_tet[t])
              upper[t] |= 1u << f;
          first[t] = own_joints;
          own_joints += __builtin_popcount(upper[t]);
        }
    std::uint64_t offset = 0;
    MPI_Exscan(&own_joints, &offset, 1, MPI_UINT64_T, MPI_SUM, comm);
    if (this_process(comm) == 0)
      offset = 0; // MPI_Exscan leaves process 0's result undefined
    for (unsigned int t = own_begin; t < own_end; ++t)
      first[t] += offset;
    const std::uint64_t total = dealii::Utilities::MPI::sum(own_joints, comm);
    if (total > std::numeric_limits<std::uint32_t>::max())
      throw InputError("The mesh has " + std::to_string(total) +
                       " joints, more than the 2^32 - 1 the joints' numbers "
                       "can hold: use a coarser mesh.");
    n_global_joints = total;
    using Cell      = dealii::parallel::fullydistributed::Triangulation<
      3>::active_cell_iterator;
    dealii::GridTools::exchange_cell_data_to_ghosts<
      std::uint64_t,
      dealii::parallel::fullydistributed::Triangulation<3>>(
      *triangulation,
      [&](const Cell &cell) -> dealii::std_cxx17::optional<std::uint64_t> {
        const unsigned int t = cell->active_cell_index();
        return (first[t] << 4) | upper[t];
      },
      [&](const Cell &cell, const std::uint64_t &data) {
        const unsigned int t = cell->active_cell_index();
        first[t]             = data >> 4;
        upper[t]             = data & 15;
      });

    global_joint.assign(model.n_joints, 0);
    for (unsigned int t = 0; t < model.n_tets; ++t)
      for (unsigned int f = 0; f < 4; ++f)
        if (const int code = model.face_joint[4 * t + f];
            code >= 0 && (code & 1) == 0)
          {
            if (!(upper[t] & (1u << f)))
              throw std::logic_error("LocalModel: a joint's tet a is not "
                                     "the lower of its two");
            global_joint[code >> 1] =
              first[t] + __builtin_popcount(upper[t] & ((1u << f) - 1));
          }
    for (unsigned int j = 1; j < model.n_joints; ++j)
      if (global_joint[j] <= global_joint[j - 1])
        throw std::logic_error("LocalModel: the joints are not in the order "
                               "of their global ids");
  }

  std::size_t
  LocalModel::memory_consumption() const
  {
    return model.memory_consumption() + triangulation->memory_consumption() +
           (dof_handler ? dof_handler->memory_consumption() : 0) +
           sizeof(std::uint32_t) *
             (global_tet.capacity() + global_joint.capacity());
  }
} // namespace fdem
