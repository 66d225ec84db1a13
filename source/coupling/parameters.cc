#include <fdem/base/parameter_tools.h>
#include <fdem/coupling/parameters.h>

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
      prm.leave_subsection();
    }

    void
    ExpansionMaterial::declare_parameters(ParameterHandler &prm)
    {
      prm.declare_entry("thermal expansion",
                        "1e-5",
                        Patterns::Double(),
                        "Linear thermal expansion coefficient alpha of eq 24. "
                        "Units: 1/K.");
    }

    void
    ExpansionMaterial::parse_parameters(ParameterHandler &prm)
    {
      thermal_expansion = prm.get_double("thermal expansion");
    }

    void
    ExpansionMaterial::check(const std::string &s) const
    {
      require(thermal_expansion >= 0,
              "Parameter '" + s + "/thermal expansion' must be >= 0.");
    }
  } // namespace Parameters
} // namespace fdem
