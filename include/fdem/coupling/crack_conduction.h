#ifndef fdem_coupling_crack_conduction_h
#define fdem_coupling_crack_conduction_h

#include <fdem/contact/contact_solver.h>
#include <fdem/coupling/parameters.h>
#include <fdem/discretization/fdem_model.h>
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
   */
  class CrackConduction
  {
  public:
    CrackConduction(const Parameters::Coupling &coupling, HeatSolver &heat);

    /// Split the nodes if joints broke since the last call and set the
    /// links of the next heat step from the contact forces now.
    void
    update(const FDEMModel &model, ContactSolver &contact);

    /// Broken joints whose faces touch now (the links carrying heat).
    unsigned int
    touching() const
    {
      return n_touching;
    }

  private:
    const Parameters::Coupling prm;
    HeatSolver                &heat;
    unsigned int               broken_seen = ~0u;
    std::vector<std::uint32_t> broken; ///< the broken joints, in order
    std::vector<double>        force;  ///< per joint, normal contact force
    unsigned int               n_touching = 0;
  };
} // namespace fdem

#endif
