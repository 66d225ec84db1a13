#ifndef fdem_coupling_crack_conduction_h
#define fdem_coupling_crack_conduction_h

#include <fdem/contact/contact_solver.h>
#include <fdem/coupling/parameters.h>
#include <fdem/discretization/fdem_model.h>
#include <fdem/discretization/partition.h>
#include <fdem/thermal/heat_solver.h>

#include <cstdint>
#include <vector>

namespace fdem
{
  /**
   * Cracks that hinder heat: the mechanics' broken joints told to the heat
   * solver before each heat step. The thermal nodes of the corners that
   * intact joints no longer tie together split (the heat counterpart of the
   * per-tet mechanical nodes), and across each broken joint the corners
   * facing each other exchange G (T_b - T_a), G = h A / 3 with h the
   * contact conductance at the pressure the contact puts across the joint
   * (Parameters::Coupling::crack_conductance_at); an open crack passes no
   * heat. Deterministic: it depends on the state only, not on the order of
   * the threads.
   *
   * The model, the contact and the heat are those of the process's part
   * of the mesh: it splits the nodes with the other processes when the
   * whole mesh's count of broken joints changes (the split is
   * collective). With processes, each counts the touching joints it owns
   * (a joint's force is known around it only).
   */
  class CrackConduction
  {
  public:
    /// (@p model, @p parts: the mechanics' model and its processes,
    /// ExplicitSolver::partition())
    CrackConduction(const Parameters::Coupling &coupling,
                    HeatSolver                 &heat,
                    const FDEMModel            &model,
                    const Partition            &parts);

    /// Split the nodes if joints broke since the last call (@p n_broken:
    /// the broken joints of the whole mesh, the same on every process)
    /// and set the links of the next heat step from the contact forces
    /// now (collective with several processes).
    void
    update(const FDEMModel &model,
           ContactSolver   &contact,
           std::uint64_t    n_broken);

    /// Broken joints of the whole mesh whose faces touch now (the links
    /// carrying heat).
    std::uint64_t
    touching() const
    {
      return n_touching;
    }

  private:
    const Parameters::Coupling prm;
    HeatSolver                &heat;
    const Partition           &parts;
    std::uint64_t              broken_seen = ~std::uint64_t(0);
    std::vector<std::uint32_t> broken; ///< the broken joints, in order
    std::vector<double>        force;  ///< per joint, normal contact force
    std::uint64_t              n_touching = 0;
  };
} // namespace fdem

#endif
