#include <fdem/coupling/thermal_load.h>

namespace fdem
{
  ThermalLoad::ThermalLoad(
    const FDEMModel                                   &m,
    const HeatSolver                                  &h,
    const Parameters::Coupling                        &c,
    const std::vector<Parameters::MechanicalMaterial> &materials,
    const std::vector<Parameters::ExpansionMaterial>  &expansion)
    : model(m)
    , heat(h)
    , coupling(c)
  {
    for (unsigned int i = 0; i < materials.size(); ++i)
      {
        tet_materials.push_back(materials[i].tet_material());
        alpha.push_back(expansion[i].thermal_expansion);
      }
    reference = tet_temperatures(heat.initial_condition);
  }

  std::vector<double>
  ThermalLoad::tet_temperatures(const std::vector<double> &nodal) const
  {
    const auto         &n = heat.tet_nodes;
    std::vector<double> T(n.size() / 4);
    for (unsigned int t = 0; t < T.size(); ++t)
      T[t] = 0.25 * (nodal[n[4 * t]] + nodal[n[4 * t + 1]] +
                     nodal[n[4 * t + 2]] + nodal[n[4 * t + 3]]);
    return T;
  }

  std::vector<double>
  ThermalLoad::temperature_change() const
  {
    std::vector<double> dT = tet_temperatures(heat.temperature);
    for (unsigned int t = 0; t < dT.size(); ++t)
      dT[t] -= coupling.reference_is_initial ? reference[t] :
                                               coupling.reference_temperature;
    return dT;
  }

  void
  ThermalLoad::apply(ExplicitSolver &solver) const
  {
    const std::vector<double> dT = temperature_change();
    std::vector<double>       s(dT.size());
    for (unsigned int t = 0; t < dT.size(); ++t)
      {
        const auto m = model.material[t];
        s[t]         = thermal_stress(tet_materials[m], alpha[m], dT[t]);
      }
    solver.set_thermal_stress(s);
  }
} // namespace fdem
