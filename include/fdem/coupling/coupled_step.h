#ifndef fdem_coupling_coupled_step_h
#define fdem_coupling_coupled_step_h

#include <fdem/coupling/crack_conduction.h>
#include <fdem/coupling/parameters.h>
#include <fdem/coupling/thermal_load.h>
#include <fdem/discretization/fdem_model.h>
#include <fdem/mechanics/explicit_solver.h>
#include <fdem/thermal/heat_solver.h>

#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <utility>

namespace fdem
{
  /**
   * The staggered step of the paper's Fig. 8, one coupled step at a time:
   * heat conduction (a thermal step, or the one steady solve), the thermal
   * load of the new temperatures (eq 24-26), then up to N mechanical steps
   * of dynamic relaxation (optionally until the kinetic energy has died
   * out), and afterwards the settled check that ends a cracking run once
   * nothing changes any more (coupling/stop when settled).
   *
   * It holds no state of the solvers: its counters (Counters) belong to the
   * run and are written with its checkpoint; the solvers, the thermal load
   * and the crack conduction are the run's.
   */
  class CoupledStep
  {
  public:
    /// What the coupled loop counts (part of the run's checkpoint).
    struct Counters
    {
      std::uint64_t n_mech_total = 0; ///< mechanical steps of the run
      unsigned int  n_mech_last  = 0; ///< ... of the last coupled step
      unsigned int  n_coupled    = 0; ///< coupled steps taken
      /// kinetic / elastic energy at the last relaxation check
      double last_kinetic_ratio = 0;
      /// coupled steps without change, the breaks they compare with, and
      /// whether the run has settled
      std::uint64_t settled_for = 0, broken_seen = 0;
      unsigned int  settled = 0;
    };

    /// With @p crack_conduction (may be null) the heat crosses cracks only
    /// where their faces touch; @p steady: one steady solve for the heat.
    CoupledStep(const Parameters::Coupling &coupling,
                bool                        steady,
                ExplicitSolver             &mechanics,
                HeatSolver                 &heat,
                ThermalLoad                &thermal_load,
                CrackConduction            *crack_conduction,
                const FDEMModel            &model,
                Counters                   &counters,
                std::ostream               &log);

    /// One coupled step: heat, thermal load, mechanics; the wall time of
    /// each goes to parts().
    void
    advance();

    /// After a coupled step: has the run settled? Says so once it has
    /// (collective). Does nothing unless 'coupling/stop when settled'.
    void
    check_settled();

    /// The thermal load from the temperatures now.
    void
    apply_thermal_load();
    /// The mechanical steps of one coupled step (returns how many ran).
    unsigned int
    relax_mechanics();

    /// Has the run reached 'heat/end time' (or settled)?
    bool
    finished(double end_time) const;
    /// The coupled step's number: the heat's step (the steady solve takes
    /// none: its one coupled step counts).
    unsigned long
    step() const;
    double
    time() const;

    /// What the coupled loop has counted.
    const Counters &
    counters() const
    {
      return count;
    }

    /// The wall time of heat, thermal load and mechanics so far (s).
    const std::array<std::pair<std::string, double>, 3> &
    parts() const
    {
      return wall;
    }

  private:
    const Parameters::Coupling                   &coupling;
    const bool                                    steady;
    ExplicitSolver                               &mechanics;
    HeatSolver                                   &heat;
    ThermalLoad                                  &thermal_load;
    CrackConduction                              *crack_conduction;
    const FDEMModel                              &model;
    Counters                                     &count;
    std::ostream                                 &log;
    std::array<std::pair<std::string, double>, 3> wall = {
      {{"heat", 0.}, {"thermal load", 0.}, {"mechanics", 0.}}};
  };
} // namespace fdem

#endif
