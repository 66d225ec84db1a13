#include <fdem/base/parameter_tools.h>
#include <fdem/base/time_function.h>
#include <fdem/thermal/parameters.h>

namespace fdem
{
  namespace Parameters
  {
    namespace
    {
      // The names of the selections, in the order of their enums.
      constexpr std::array<const char *, 4> heat_solvers = {
        {"explicit", "implicit", "steady", "prescribed"}};
      constexpr std::array<const char *, 4> thermal_boundary_types = {
        {"none", "temperature", "convection", "flux"}};
    } // namespace

    // ---------------------------------------------------------------- heat
    void
    Heat::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("heat");
      prm.declare_entry("solver",
                        "explicit",
                        Patterns::Selection(selection_names(heat_solvers)),
                        "explicit: the nodal scheme of the paper (eq 16-22); "
                        "implicit: theta scheme solved with Trilinos CG + AMG; "
                        "steady: the steady state in one solve; prescribed: "
                        "no heat equation, the temperature is 'prescribed "
                        "temperature' at every node and step (a furnace's "
                        "uniform heating, a measured field).");
      prm.declare_entry("end time", "1", Patterns::Double(0), "Units: s.");
      prm.declare_entry("time step",
                        "0",
                        Patterns::Double(0),
                        "Thermal time step; 0 (explicit only) uses the safety "
                        "factor times the stable limit. Units: s.");
      prm.declare_entry("safety factor",
                        "0.5",
                        Patterns::Double(0, 1),
                        "Fraction of the stable explicit step used by the "
                        "automatic step and by sub-steps. Units: none.");
      prm.declare_entry("sub-stepping",
                        "false",
                        Patterns::Bool(),
                        "Explicit solver: split a time step above the stable "
                        "limit into stable sub-steps instead of refusing it.");
      prm.declare_entry("theta",
                        "1",
                        Patterns::Double(0.5, 1),
                        "Implicit solver: 1 is backward Euler, 0.5 "
                        "Crank-Nicolson. Units: none.");
      prm.declare_entry("initial temperature",
                        "0",
                        Patterns::Anything(),
                        "Initial temperature as a muParser function of x, y, "
                        "z. Units: degC (or K, consistently).");
      prm.declare_entry("prescribed temperature",
                        "0",
                        Patterns::Anything(),
                        "For solver = prescribed: the temperature as a "
                        "muParser function of x, y, z, t, set at every node "
                        "after each step of 'time step' (and at t = 0 "
                        "instead of 'initial temperature'). Units: degC.");
      prm.declare_entry("solver tolerance",
                        "1e-10",
                        Patterns::Double(0),
                        "Relative residual of the CG solves. Units: none.");
      prm.declare_entry("output interval",
                        "0",
                        Patterns::Integer(0),
                        "Thermal steps between VTU snapshots; 0 writes the "
                        "first and the last state.");
      prm.declare_entry(
        "statistics interval",
        "100",
        Patterns::Integer(1),
        "Thermal (or coupled) steps between rows of heat.csv, "
        "and of statistics.csv and coupled.csv in coupled runs.");
      prm.leave_subsection();
    }

    void
    Heat::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("heat");
      solver        = to_enum<HeatSolverType>(prm.get("solver"), heat_solvers);
      end_time      = prm.get_double("end time");
      time_step     = prm.get_double("time step");
      safety_factor = prm.get_double("safety factor");
      sub_stepping  = prm.get_bool("sub-stepping");
      theta         = prm.get_double("theta");
      initial_temperature = prm.get("initial temperature");
      prescribed          = prm.get("prescribed temperature");
      solver_tolerance    = prm.get_double("solver tolerance");
      output_interval     = prm.get_integer("output interval");
      statistics_interval = prm.get_integer("statistics interval");
      prm.leave_subsection();
    }

    void
    Heat::check() const
    {
      require(end_time > 0 || solver == HeatSolverType::steady,
              "Parameter 'heat/end time' must be positive.");
      require(solver != HeatSolverType::implicit || time_step > 0,
              "Parameter 'heat/time step' must be set (> 0) for the implicit "
              "solver.");
      require(solver != HeatSolverType::prescribed || time_step > 0,
              "Parameter 'heat/time step' must be set (> 0) for solver = "
              "prescribed: the temperature field is set once per step.");
      if (solver == HeatSolverType::prescribed)
        require_function_components("heat",
                                    prescribed,
                                    1,
                                    "prescribed temperature");
    }

    void
    Heat::check(const std::vector<ThermalBoundary> &boundaries) const
    {
      if (solver != HeatSolverType::prescribed)
        return;
      for (unsigned int b = 0; b < boundaries.size(); ++b)
        require(boundaries[b].boundary_id < 0 ||
                  boundaries[b].type == ThermalBoundaryType::none,
                "Subsection 'thermal boundary conditions/bc " +
                  std::to_string(b) +
                  "' sets a condition, but 'heat/solver = prescribed' solves "
                  "no heat equation: remove the thermal boundary conditions "
                  "or choose another solver.");
    }

    void
    ThermalBoundary::declare_parameters(ParameterHandler &prm)
    {
      prm.declare_entry("boundary id",
                        "-1",
                        Patterns::Integer(-1, 254),
                        "Boundary id this condition applies to; -1 leaves "
                        "the slot unused.");
      prm.declare_entry("type",
                        "none",
                        Patterns::Selection(
                          selection_names(thermal_boundary_types)),
                        "temperature: fixed T = function (degC); convection: "
                        "eq 21 with function = 'h; T_ambient' (W/(m^2 K); "
                        "degC); flux: heat flux into the body = function "
                        "(W/m^2).");
      prm.declare_entry("function",
                        "0",
                        Patterns::Anything(),
                        "muParser expressions of x, y, z, t and step (the "
                        "thermal step number, t / time step), separated by "
                        "';'.");
    }

    void
    ThermalBoundary::parse_parameters(ParameterHandler &prm)
    {
      boundary_id = prm.get_integer("boundary id");
      type =
        to_enum<ThermalBoundaryType>(prm.get("type"), thermal_boundary_types);
      function = prm.get("function");
    }

    void
    ThermalBoundary::check(const std::string &s) const
    {
      if (boundary_id >= 0 && type != ThermalBoundaryType::none)
        require_function_components(s, function, n_function_components());
    }

    void
    ThermalMaterial::declare_parameters(ParameterHandler &prm)
    {
      prm.declare_entry("thermal conductivity",
                        "4.2",
                        Patterns::Double(),
                        "Isotropic thermal conductivity k of eq 14. Units: "
                        "W/(m K).");
      prm.declare_entry("conductivity tensor",
                        "",
                        Patterns::Anything(),
                        "Anisotropic conductivity k_ij of eq 14 as kxx, kyy, "
                        "kzz, kxy, kyz, kxz; empty uses the isotropic value. "
                        "Units: W/(m K).");
      prm.declare_entry("specific heat",
                        "880",
                        Patterns::Double(),
                        "Specific heat C_p of eq 15. Units: J/(kg K).");
      prm.declare_entry("conductivity factor",
                        "1",
                        Patterns::Anything(),
                        "Temperature dependence of the conductivity: "
                        "k(T) = k f(T) with f a number or a muParser function "
                        "of the temperature T (degC), for example "
                        "'1 / (1 + 1.5e-3 * T)'; evaluated per tet at its "
                        "mean temperature every heat step. Units: none.");
      prm.declare_entry("specific heat factor",
                        "1",
                        Patterns::Anything(),
                        "Temperature dependence of the specific heat: "
                        "C_p(T) = C_p f(T), f a number or a function of T "
                        "(degC), evaluated per tet at its mean temperature "
                        "every heat step. Units: none.");
    }

    void
    ThermalMaterial::parse_parameters(ParameterHandler &prm)
    {
      thermal_conductivity = prm.get_double("thermal conductivity");
      specific_heat        = prm.get_double("specific heat");
      conductivity_factor  = prm.get("conductivity factor");
      specific_heat_factor = prm.get("specific heat factor");
      conductivity_tensor.clear();
      if (!prm.get("conductivity tensor").empty())
        conductivity_tensor = parse_doubles(prm.get("conductivity tensor"),
                                            6,
                                            "conductivity tensor");
    }

    void
    ThermalMaterial::check(const std::string &s) const
    {
      const std::string p = "Parameter '" + s + "/";
      require(thermal_conductivity > 0,
              p + "thermal conductivity' must be positive (got " +
                std::to_string(thermal_conductivity) + ").");
      require(specific_heat > 0,
              p + "specific heat' must be positive (got " +
                std::to_string(specific_heat) + ").");
      TemperatureFactor(conductivity_factor, s + "/conductivity factor");
      TemperatureFactor(specific_heat_factor, s + "/specific heat factor");
      if (!conductivity_tensor.empty())
        {
          const auto &k = conductivity_tensor;
          // positive definite: Sylvester's criterion
          const double m2 = k[0] * k[1] - k[3] * k[3];
          const double m3 = k[0] * (k[1] * k[2] - k[4] * k[4]) -
                            k[3] * (k[3] * k[2] - k[4] * k[5]) +
                            k[5] * (k[3] * k[4] - k[1] * k[5]);
          require(k[0] > 0 && m2 > 0 && m3 > 0,
                  p + "conductivity tensor' must be positive definite.");
        }
    }
  } // namespace Parameters
} // namespace fdem
