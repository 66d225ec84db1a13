#include <deal.II/base/function_parser.h>

#include <fdem/base/exceptions.h>
#include <fdem/base/parameter_tools.h>
#include <fdem/coupling/parameters.h>

#include <cmath>
#include <limits>

namespace fdem
{
  namespace Parameters
  {
    void
    Coupling::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("coupling");
      prm.declare_entry("reference temperature",
                        "initial",
                        Patterns::Anything(),
                        "Temperature at which a tet is free of thermal stress: "
                        "'initial' (each tet's initial mean temperature) or a "
                        "number. Units: degC.");
      prm.declare_entry("mechanical steps per coupled step",
                        "100",
                        Patterns::Integer(1),
                        "Mechanical (dynamic relaxation) steps after each "
                        "thermal step (Fig. 8); with a kinetic energy "
                        "tolerance, the most that are run.");
      prm.declare_entry("kinetic energy tolerance",
                        "0",
                        Patterns::Double(0),
                        "Quasi-static control: stop the mechanical steps of a "
                        "coupled step once kinetic / (strain + joint elastic) "
                        "energy falls below this; 0 always runs them all. "
                        "Units: none.");
      prm.declare_entry("check interval",
                        "10",
                        Patterns::Integer(1),
                        "Mechanical steps between checks of the tolerance.");
      prm.declare_entry("output interval",
                        "0",
                        Patterns::Integer(0),
                        "Coupled steps between VTU snapshots; 0 writes the "
                        "first and the last state.");
      prm.declare_entry("stop when settled",
                        "false",
                        Patterns::Bool(),
                        "Stop before 'heat/end time' once the run has settled: "
                        "no joint has softened further or broken for "
                        "'settled steps' coupled steps, no node's temperature "
                        "changes faster than 'settled temperature rate', and "
                        "kinetic / (strain + joint elastic) energy is below "
                        "'settled kinetic ratio'. The run says when and why.");
      prm.declare_entry("settled steps",
                        "5000",
                        Patterns::Integer(1),
                        "Coupled steps without a joint softening further or "
                        "breaking before a run counts as settled.");
      prm.declare_entry("settled temperature rate",
                        "1e-5",
                        Patterns::Double(0),
                        "The fastest change of any node's temperature a "
                        "settled run may have. Units: degC/s.");
      prm.declare_entry("settled kinetic ratio",
                        "1e-6",
                        Patterns::Double(0),
                        "Kinetic / (strain + joint elastic) energy below which "
                        "a settled run is at rest. Units: none.");
      prm.declare_entry(
        "cracks hinder heat",
        "false",
        Patterns::Bool(),
        "Split the thermal nodes where joints break, so that the "
        "temperature can jump across a crack; heat then crosses a broken "
        "joint only where its faces touch, with the conductance below "
        "(needs contact and the explicit heat solver). Intact material "
        "conducts as without it.");
      prm.declare_entry("crack conductance",
                        "0",
                        Patterns::Double(0),
                        "Contact conductance h_c of a closed crack, per unit "
                        "area: h = h_c min(1, p / p_ref)^n at contact pressure "
                        "p, 0 where the faces do not touch. Units: "
                        "W/(m^2 K).");
      prm.declare_entry("crack conductance pressure",
                        "0",
                        Patterns::Double(0),
                        "Contact pressure p_ref at which a crack reaches h_c; "
                        "0: h_c wherever the faces touch. Units: Pa.");
      prm.declare_entry("crack conductance exponent",
                        "1",
                        Patterns::Double(0),
                        "Exponent n of the pressure in h = h_c "
                        "min(1, p / p_ref)^n. Units: none.");
      prm.leave_subsection();
    }

    void
    Coupling::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("coupling");
      const std::string ref = prm.get("reference temperature");
      reference_is_initial  = ref == "initial";
      reference_temperature = 0;
      if (!reference_is_initial)
        reference_temperature =
          parse_doubles(ref, 1, "coupling/reference temperature")[0];
      mechanical_steps  = prm.get_integer("mechanical steps per coupled step");
      kinetic_tolerance = prm.get_double("kinetic energy tolerance");
      check_interval    = prm.get_integer("check interval");
      output_interval   = prm.get_integer("output interval");
      stop_when_settled = prm.get_bool("stop when settled");
      settled_steps     = prm.get_integer("settled steps");
      settled_temperature_rate   = prm.get_double("settled temperature rate");
      settled_kinetic_ratio      = prm.get_double("settled kinetic ratio");
      cracks_hinder_heat         = prm.get_bool("cracks hinder heat");
      crack_conductance          = prm.get_double("crack conductance");
      crack_conductance_pressure = prm.get_double("crack conductance pressure");
      crack_conductance_exponent = prm.get_double("crack conductance exponent");
      prm.leave_subsection();
    }

    void
    ExpansionMaterial::declare_parameters(ParameterHandler &prm)
    {
      prm.declare_entry(
        "thermal expansion",
        "1e-5",
        Patterns::Anything(),
        "Linear thermal expansion coefficient alpha of eq 24: a number, or a "
        "muParser function of the temperature T (degC), for example "
        "'T < 573 ? 1.4e-5 : 3e-5'. With a function the thermal strain is "
        "the integral of alpha(T) dT from the reference temperature, not "
        "alpha times the rise. Units: 1/K.");
    }

    void
    ExpansionMaterial::parse_parameters(ParameterHandler &prm)
    {
      const std::string text = prm.get("thermal expansion");
      expansion_function.clear();
      thermal_expansion = std::numeric_limits<double>::quiet_NaN();
      try
        {
          std::size_t  used = 0;
          const double a    = std::stod(text, &used);
          const bool   only =
            text.find_first_not_of(" \t", used) == std::string::npos;
          if (only)
            thermal_expansion = a;
        }
      catch (...)
        {
        }
      if (std::isnan(thermal_expansion))
        expansion_function = text;
    }

    void
    ExpansionMaterial::check(const std::string &s) const
    {
      const std::string p = "Parameter '" + s + "/thermal expansion'";
      if (expansion_function.empty())
        {
          require(thermal_expansion >= 0, p + " must be >= 0.");
          return;
        }
      // a syntax error surfaces at the first evaluation; the temperatures a
      // run reaches are checked as it reaches them (ExpansionStrain)
      dealii::FunctionParser<1> alpha;
      double                    a = 0;
      try
        {
          alpha.initialize("T", expansion_function, {{"pi", M_PI}});
          a = alpha.value(dealii::Point<1>(20.));
        }
      catch (...)
        {
          throw InputError(p + " = '" + expansion_function +
                           "': neither a number nor a valid function of the "
                           "temperature T.");
        }
      require(std::isfinite(a),
              p + " = '" + expansion_function + "' is " + std::to_string(a) +
                " at T = 20 degC: alpha(T) must be finite.");
    }

    void
    Coupling::check(const bool  coupled,
                    const bool  contact,
                    const Heat &heat) const
    {
      if (!cracks_hinder_heat)
        return;
      require(coupled,
              "'coupling/cracks hinder heat = true' needs a coupled run: set "
              "'physics = thermo-mechanical' or turn it off.");
      require(contact,
              "'coupling/cracks hinder heat = true' takes the pressure across "
              "a crack from the contact: set 'contact/enable = true' or turn "
              "it off.");
      require(heat.solver == HeatSolverType::explicit_nodal,
              "'coupling/cracks hinder heat = true' splits the thermal nodes "
              "where joints break, which only 'heat/solver = explicit' "
              "supports: choose the explicit solver or set it to false.");
    }
  } // namespace Parameters
} // namespace fdem
