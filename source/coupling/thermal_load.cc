#include <deal.II/base/function_parser.h>

#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>
#include <fdem/coupling/thermal_load.h>

#include <cmath>
#include <sstream>

namespace fdem
{
  ExpansionStrain::ExpansionStrain(const std::string &alpha_of_T,
                                   const std::string &parameter)
    : parser(std::make_unique<dealii::FunctionParser<1>>())
    , name(parameter)
    , expression(alpha_of_T)
  {
    parser->initialize("T", alpha_of_T, {{"pi", M_PI}});
    above = {0.};
    below = {0.};
  }

  ExpansionStrain::~ExpansionStrain() = default;

  double
  ExpansionStrain::alpha(const double T) const
  {
    const double a = parser->value(dealii::Point<1>(T));
    if (!std::isfinite(a))
      {
        std::ostringstream s;
        s << "Parameter '" << name << "' = '" << expression << "' is " << a
          << " at T = " << T
          << " degC, which the run has reached: alpha(T) must be finite "
             "over the temperatures of the run.";
        throw InstabilityError(s.str());
      }
    return a;
  }

  void
  ExpansionStrain::extend_to(const long k) const
  {
    // Simpson's rule on each new cell [k h, (k + 1) h] (or its mirror below)
    auto        &table = k >= 0 ? above : below;
    const double sign  = k >= 0 ? 1. : -1.;
    const long   need  = k >= 0 ? k + 1 : -k;
    while (static_cast<long>(table.size()) <= need)
      {
        const double T0 = sign * h * (table.size() - 1), T1 = T0 + sign * h;
        table.push_back(table.back() +
                        sign * h / 6. *
                          (alpha(T0) + 4 * alpha(0.5 * (T0 + T1)) + alpha(T1)));
      }
  }

  double
  ExpansionStrain::operator()(const double T) const
  {
    if (!(T > -273.15 && T < 1e4))
      {
        std::ostringstream s;
        s << "A tet's temperature is " << T << " degC: parameter '" << name
          << "' (alpha(T)) is integrated from -273.15 to 10^4 degC only.";
        throw InstabilityError(s.str());
      }
    const double x = T / h;
    const long   k = static_cast<long>(std::floor(x));
    extend_to(k);
    const auto eps = [&](const long i) {
      return i >= 0 ? above[i] : below[-i];
    };
    return eps(k) + (eps(k + 1) - eps(k)) * (x - k);
  }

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
        strain_of.push_back(
          expansion[i].expansion_function.empty() ?
            nullptr :
            std::make_unique<ExpansionStrain>(expansion[i].expansion_function,
                                              "material " + std::to_string(i) +
                                                "/thermal expansion"));
        auto f =
          std::make_unique<TemperatureFactor>(materials[i].modulus_factor,
                                              "material " + std::to_string(i) +
                                                "/young's modulus factor",
                                              1.);
        modulus_of.push_back(f->is_one() ? nullptr : std::move(f));
      }
    reference = tet_temperatures(heat.initial_temperatures());
  }

  std::vector<double>
  ThermalLoad::tet_temperatures(const std::vector<double> &nodal,
                                const unsigned int         first,
                                const unsigned int         end) const
  {
    const auto         &n = heat.corner_nodes();
    std::vector<double> T(n.size() / 4, 0.);
    for (unsigned int t = first; t < std::min<std::size_t>(end, T.size()); ++t)
      T[t] = 0.25 * (nodal[n[4 * t]] + nodal[n[4 * t + 1]] +
                     nodal[n[4 * t + 2]] + nodal[n[4 * t + 3]]);
    return T;
  }

  void
  ThermalLoad::apply(ExplicitSolver &solver) const
  {
    // the load of this process's own tets (the heat solver holds their
    // temperatures)
    const TetRanges          &P = solver.partition();
    const std::vector<double> T =
      tet_temperatures(heat.temperatures(), P.tet_begin, P.tet_end);
    std::vector<double> s(T.size(), 0.);
    std::vector<double> f; // E(T) / E, if some material has it
    for (const auto &m : modulus_of)
      if (m)
        f.assign(T.size(), 1.);
    // alpha(T) or E(T) may fail at one process's tets alone
    collectively(P.comm, [&]() {
      for (unsigned int t = P.tet_begin; t < P.tet_end; ++t)
        {
          const auto   m     = model.material[t];
          const double T_ref = coupling.reference_is_initial ?
                                 reference[t] :
                                 coupling.reference_temperature;
          if (const auto &eps = strain_of[m]) // int_{T_ref}^{T} alpha
            s[t] = thermal_stress(tet_materials[m],
                                  1.,
                                  (*eps)(T[t]) - (*eps)(T_ref));
          else
            s[t] = thermal_stress(tet_materials[m], alpha[m], T[t] - T_ref);
          if (modulus_of[m])
            {
              f[t] = (*modulus_of[m])(T[t]);
              s[t] *= f[t];
            }
        }
    });
    if (!f.empty())
      solver.set_modulus_factor(f);
    solver.set_thermal_stress(s);
  }
} // namespace fdem
