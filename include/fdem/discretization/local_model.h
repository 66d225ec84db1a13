#ifndef fdem_discretization_local_model_h
#define fdem_discretization_local_model_h

#include <deal.II/distributed/fully_distributed_tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/grid/tria_description.h>

#include <fdem/discretization/fdem_model.h>
#include <fdem/discretization/partition.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <mpi.h>

namespace fdem
{
  /**
   * The part of the mesh one MPI process works on, as deal.II's
   * parallel::fullydistributed::Triangulation: the process's own tets (its
   * contiguous range of the Morton order, TetRanges) and the layer of
   * ghost tets that share a vertex with them, with the FDEMModel built on
   * it and the global ids of its tets, nodes and joints (the numbers of
   * the whole model of the same mesh on one process).
   *
   * Local numbers follow the global ones: the tets are in the order of
   * their global ids (the ghosts below the own range first, then the own
   * tets, then the ghosts above), the nodes are 4 t + v of their tet, the
   * joints in the order of their global ids. A joint is every face between
   * two tets of the part; its global id is the one the whole model gives it
   * (joints numbered by their tet a, the lower of the two, and its faces in
   * order), found from each tet's first joint and the faces on which it is
   * tet a, which the owners send to the ghosts' copies.
   *
   * The set-up's limit: the serial mesh is made whole on one process (per
   * group) or on every process, and then distributed, so that process
   * still holds the whole mesh (not the model) once during the set-up.
   */
  struct LocalModel
  {
    /// Distribute @p serial (the whole mesh, the same on every process of
    /// @p comm) and build this process's part (collective).
    LocalModel(const dealii::Triangulation<3> &serial, MPI_Comm comm);
    /// (@p with_model false: the part's triangulation and tets' numbers
    /// only, no FDEMModel, DoF handler or joints: for the heat alone)
    /// The same from the mesh that @p make_mesh fills on the first process
    /// of each group of @p group_size processes (0: one group), which
    /// sends the others their parts: the other processes never hold the
    /// whole mesh (collective).
    LocalModel(const std::function<void(dealii::Triangulation<3> &)> &make_mesh,
               MPI_Comm                                               comm,
               unsigned int group_size = 0,
               bool         with_model = true);

    /// The own tets' ranges in the part's numbering (what Partition adds
    /// the joints to).
    TetRanges
    tet_ranges(MPI_Comm comm) const;

    std::unique_ptr<dealii::parallel::fullydistributed::Triangulation<3>>
                                           triangulation;
    std::unique_ptr<dealii::FESystem<3>>   fe;
    std::unique_ptr<dealii::DoFHandler<3>> dof_handler;
    FDEMModel                              model;
    /// the local tet's global id
    std::vector<std::uint32_t> global_tet;
    /// the local joint's global id
    std::vector<std::uint32_t> global_joint;
    /// the process that owns the local tet
    std::vector<unsigned int> tet_owner;
    /// the boundary ids of the whole mesh's outer faces, in increasing order
    std::vector<unsigned int> boundary_ids;
    /// this process's own tets: local [own_begin, own_end), global
    /// [global_tet[own_begin], global_tet[own_begin] + own_end - own_begin)
    unsigned int own_begin = 0, own_end = 0;
    /// the whole mesh's tets and joints
    unsigned int n_global_tets = 0, n_global_joints = 0;

    /// The global id of local node @p n.
    std::uint64_t
    global_node(const unsigned int n) const
    {
      return 4 * std::uint64_t(global_tet[n / 4]) + n % 4;
    }

    /// Bytes held by the model's arrays and the triangulation.
    std::size_t
    memory_consumption() const;

  private:
    /// This process's part from its @p description.
    void
    build(
      const dealii::TriangulationDescription::Description<3, 3> &description,
      MPI_Comm                                                   comm,
      bool                                                       with_model);
  };
} // namespace fdem

#endif
