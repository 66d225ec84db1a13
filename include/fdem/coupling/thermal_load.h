#ifndef fdem_coupling_thermal_load_h
#define fdem_coupling_thermal_load_h

#include <fdem/base/time_function.h>
#include <fdem/coupling/parameters.h>
#include <fdem/discretization/fdem_model.h>
#include <fdem/mechanics/explicit_solver.h>
#include <fdem/mechanics/parameters.h>
#include <fdem/thermal/heat_solver.h>

#include <memory>
#include <vector>

namespace dealii
{
  template <int dim>
  class FunctionParser;
}

namespace fdem
{
  /**
   * The thermal strain of a temperature-dependent expansion,
   * eps(T) = int_0^T alpha(T') dT' (T in degC), so that
   * eps(T) - eps(T_ref) is the strain from the reference whatever alpha does
   * in between (a jump like quartz's near 573 degC included). Tabulated
   * lazily on a grid of 0.01 K, each cell integrated with Simpson's rule,
   * and interpolated linearly: a jump of alpha inside a cell costs at most
   * the jump times 0.01 K of strain; a smooth alpha is exact to the
   * interpolation error h^2/8 alpha'. The table grows as the run reaches
   * new temperatures (deterministic: it depends on the temperatures only).
   */
  class ExpansionStrain
  {
  public:
    ExpansionStrain(const std::string &alpha_of_T, const std::string &name);
    ~ExpansionStrain();

    /// int_0^T alpha (InstabilityError if alpha is not finite on the way,
    /// or T outside -273.15 .. 10^4 degC). alpha may be negative (beta
    /// quartz contracts slightly on heating).
    double
    operator()(double T) const;

    static constexpr double h = 0.01; ///< grid step (K)

  private:
    double
    alpha(double T) const;
    void
    extend_to(long k) const;

    std::unique_ptr<dealii::FunctionParser<1>> parser;
    std::string                                name, expression;
    /// eps at k h for k = 0, 1, ... and at -k h for k = 0, 1, ...
    mutable std::vector<double> above, below;
  };

  /**
   * The thermal load of the coupled step (eq 24-26): each tet's Delta T is
   * the mean of its 4 nodal temperatures minus its reference (the mean of
   * the initial field, or a given temperature), and its isotropic thermal
   * stress -E/(1-2nu) alpha Delta T (eq 25; with alpha(T),
   * -E/(1-2nu) int_{T_ref}^T alpha) is handed to the mechanics,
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

    /// Mean over each tet of a nodal temperature field (of the tets
    /// first <= t < end; 0 for the others).
    std::vector<double>
    tet_temperatures(const std::vector<double> &nodal,
                     unsigned int               first = 0,
                     unsigned int               end   = ~0u) const;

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
    std::vector<double>        alpha; ///< per material (1/K); NaN: alpha(T)
    /// per material: the strain of alpha(T), or null for a constant alpha
    std::vector<std::unique_ptr<ExpansionStrain>> strain_of;
    /// per material: E(T) / E, or null for a constant E
    std::vector<std::unique_ptr<TemperatureFactor>> modulus_of;
    std::vector<double>                             reference;
  };
} // namespace fdem

#endif
