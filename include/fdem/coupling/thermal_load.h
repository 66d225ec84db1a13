#ifndef fdem_coupling_thermal_load_h
#define fdem_coupling_thermal_load_h

#include <fdem/coupling/parameters.h>
#include <fdem/discretization/fdem_model.h>
#include <fdem/mechanics/explicit_solver.h>
#include <fdem/mechanics/parameters.h>
#include <fdem/thermal/heat_solver.h>

#include <vector>

namespace fdem
{
  /**
   * The thermal load of the coupled step (eq 24-26): each tet's Delta T is
   * the mean of its 4 nodal temperatures minus its reference (the mean of
   * the initial field, or a given temperature), and its isotropic thermal
   * stress -E/(1-2nu) alpha Delta T (eq 25) is handed to the mechanics,
   * whose tet forces (eq 10) then carry the nodal forces of eq 26.
   */
  class ThermalLoad
  {
  public:
    ThermalLoad(const FDEMModel                                   &model,
                const HeatSolver                                  &heat,
                const Parameters::Coupling                        &coupling,
                const std::vector<Parameters::MechanicalMaterial> &materials,
                const std::vector<Parameters::ExpansionMaterial>  &expansion);

    /// Mean over each tet of a nodal temperature field.
    std::vector<double>
    tet_temperatures(const std::vector<double> &nodal) const;

    /// Delta T of each tet for the temperatures of the heat solver now.
    std::vector<double>
    temperature_change() const;

    /// Set the thermal stress of @p solver from the temperatures now.
    void
    apply(ExplicitSolver &solver) const;

    /// Reference temperature of each tet: the mean of the initial field.
    const std::vector<double> &
    reference_temperature() const
    {
      return reference;
    }

  private:
    const FDEMModel           &model;
    const HeatSolver          &heat;
    const Parameters::Coupling coupling;
    std::vector<TetMaterial>   tet_materials;
    std::vector<double>        alpha; ///< per material (1/K)
    std::vector<double>        reference;
  };
} // namespace fdem

#endif
