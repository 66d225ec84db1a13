#ifndef fdem_mechanics_boundary_conditions_h
#define fdem_mechanics_boundary_conditions_h

#include <fdem/base/checkpoint.h>
#include <fdem/base/time_function.h>
#include <fdem/discretization/fdem_model.h>
#include <fdem/discretization/partition.h>
#include <fdem/mechanics/parameters.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fdem
{
  /**
   * The mechanical boundary conditions compiled for the time loop: the
   * constrained node components (fixed, velocity, displacement, and every
   * node of a fixed or rigidly moved material) and the loaded boundary
   * faces (dead tractions, follower pressures), with the work they do.
   */
  class BoundaryConditions
  {
  public:
    /// Refuses a condition on a boundary id the mesh does not have, and a
    /// function that is not finite where it acts at t = 0; @p mesh_ids:
    /// the whole mesh's boundary ids (LocalModel::boundary_ids).
    BoundaryConditions(
      const FDEMModel                                   &model,
      const std::vector<Parameters::Boundary>           &boundaries,
      const std::vector<Parameters::MechanicalMaterial> &materials,
      const std::vector<unsigned int>                   &mesh_ids);
    ~BoundaryConditions();

    /// Add the tractions and pressures at @p time to model.f, on the faces
    /// of this process's tets.
    void
    add_loads(FDEMModel       &model,
              double           time,
              double           dt,
              const Partition &partition);

    /// Impose the constrained components on the step from @p time to
    /// @p time + dt, after the free update of model.x and model.v;
    /// @p mass: the nodal masses of the dynamics (for the reactions); on
    /// this process's nodes.
    void
    apply_constraints(FDEMModel       &model,
                      double           time,
                      double           dt,
                      const double    *mass,
                      const Partition &partition);

    /// The parameter of a boundary function that is NaN or infinite at
    /// @p time where it acts ("" if none): for the message of an unstable
    /// run.
    std::string
    non_finite_function(const FDEMModel &model, double time) const;

    /// Work of the prescribed motions and loads so far (J): the work of
    /// each loaded face and each constraint, summed in their order over
    /// the whole mesh, each item's from its owner (collective).
    double
    work(const Partition &partition) const;

    /// Save or restore the work done so far, each process its own items of
    /// @p partition at their places in the whole lists.
    void
    state(Checkpoint &c, const Partition &partition);

  private:
    /// Coordinate d of the centre of boundary face @p face (reference).
    static double
    face_centre(const FDEMModel &model, unsigned int face, unsigned int d);

    struct Constraint
    {
      std::uint32_t node;
      std::uint8_t  component;
      std::uint8_t  bc;
    };
    struct LoadedFace
    {
      std::uint32_t face; ///< index into model.boundary_faces
      std::uint8_t  bc;
      std::uint32_t tet; ///< the face's tet
    };

    std::vector<Parameters::BoundaryType>      bc_type;
    std::vector<std::unique_ptr<TimeFunction>> bc_function;
    std::vector<Constraint>                    constraints;
    std::vector<LoadedFace>                    loaded_faces;
    /// the work of each loaded face and constraint so far (this process's
    /// own items count; a checkpoint read fills the others with stale values)
    std::vector<double> face_work, constraint_work;
    /// values of the spatially uniform boundary functions in this step
    std::vector<std::array<double, 3>> uniform_values;
  };
} // namespace fdem

#endif
