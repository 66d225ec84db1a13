#include <fdem/base/parameter_tools.h>
#include <fdem/base/time_function.h>
#include <fdem/mechanics/parameters.h>

#include <cmath>

namespace fdem
{
  namespace Parameters
  {
    namespace
    {
      // The names of the selections, in the order of their enums.
      constexpr std::array<const char *, 2> softening_laws = {
        {"linear", "munjiza"}};
      constexpr std::array<const char *, 3> motions = {
        {"free", "fixed", "velocity"}};
    } // namespace

    const std::vector<BoundaryKind> &
    boundary_kinds()
    {
      using A = BoundaryKind::Acts;
      static const std::vector<BoundaryKind> kinds = {
        {BoundaryType::none, "none", A::nothing, 0, "the slot is unused"},
        {BoundaryType::fixed,
         "fixed",
         A::components,
         0,
         "the chosen components do not move"},
        {BoundaryType::velocity,
         "velocity",
         A::components,
         3,
         "the chosen components' velocity follows 'function' (3 "
         "components, m/s)"},
        {BoundaryType::displacement,
         "displacement",
         A::components,
         3,
         "the chosen components' displacement follows 'function' (3 "
         "components, m)"},
        {BoundaryType::traction,
         "traction",
         A::faces,
         3,
         "a dead load (3 components, Pa, per reference area)"},
        {BoundaryType::pressure,
         "pressure",
         A::faces,
         1,
         "a follower load normal to the current face, positive pushing "
         "into the body (1 component, Pa)"}};
      return kinds;
    }

    namespace
    {
      /// The kinds' names, in the order of BoundaryType.
      std::vector<const char *>
      boundary_kind_names()
      {
        std::vector<const char *> names;
        for (const auto &k : boundary_kinds())
          names.push_back(k.name);
        return names;
      }
    } // namespace

    const BoundaryKind &
    boundary_kind(const BoundaryType type)
    {
      const auto &kinds = boundary_kinds();
      const auto  k     = static_cast<std::size_t>(type);
      if (k >= kinds.size() || kinds[k].type != type)
        throw std::logic_error("boundary_kind: the table is out of order");
      return kinds[k];
    }

    namespace
    {
      /// The checks of a cohesive law's strengths and energies; @p p is the
      /// start of the message up to the entry's name.
      void
      check_joint_strengths(const std::string &p,
                            const double       tensile_strength,
                            const double       cohesion,
                            const double       friction_angle,
                            const double       energy_mode_I,
                            const double       energy_mode_II)
      {
        require(tensile_strength > 0,
                p + "tensile strength' must be positive.");
        require(cohesion > 0, p + "cohesion' must be positive.");
        require(friction_angle >= 0 && friction_angle < 90,
                p + "internal friction angle' must lie in [0, 90) degrees.");
        require(energy_mode_I > 0 && energy_mode_II > 0,
                p + "mode I/II fracture energy' must be positive.");
      }
    } // namespace

    // ---------------------------------------------------------------- time
    void
    Time::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("time");
      prm.declare_entry("end time",
                        "1e-3",
                        Patterns::Double(0),
                        "Simulated time at which the run stops. Units: s.");
      prm.declare_entry("time step",
                        "0",
                        Patterns::Double(0),
                        "Mechanical time step; 0 chooses the stable step "
                        "(P-wave speed, smallest element height, joint "
                        "penalty; with contact on, the contact stiffness of "
                        "every face) times the safety factor. A value above "
                        "the stable limit is refused. Units: s.");
      prm.declare_entry("safety factor",
                        "0.5",
                        Patterns::Double(0, 1),
                        "Fraction of the estimated stable step used by the "
                        "automatic time step; with 'mechanics/mass scaling' "
                        "also the margin the added mass keeps: a node's "
                        "stable step is brought to 'time step' / this. "
                        "Units: none.");
      prm.declare_entry("maximum number of steps",
                        "0",
                        Patterns::Integer(0),
                        "Stop after this many steps even before 'end time'; "
                        "0 means no limit.");
      prm.leave_subsection();
    }

    void
    Time::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("time");
      end_time      = prm.get_double("end time");
      time_step     = prm.get_double("time step");
      safety_factor = prm.get_double("safety factor");
      max_steps     = prm.get_integer("maximum number of steps");
      prm.leave_subsection();
    }

    void
    Time::check() const
    {
      require(end_time > 0, "Parameter 'time/end time' must be positive.");
      require(safety_factor > 0,
              "Parameter 'time/safety factor' must lie in (0, 1].");
    }

    // ------------------------------------------------------------ material
    void
    MechanicalMaterial::declare_parameters(ParameterHandler &prm)
    {
      // Defaults: Table 1 of the paper (rock and joint parameters).
      prm.declare_entry("young's modulus",
                        "20e9",
                        Patterns::Double(),
                        "Young's modulus E. Units: Pa.");
      prm.declare_entry("young's modulus factor",
                        "1",
                        Patterns::Anything(),
                        "Temperature dependence of the tets' elastic "
                        "constants: E(T) = E f(T) with f a number or a "
                        "muParser function of the temperature T (degC), "
                        "0 < f <= 1 (the stable step is set with E), for "
                        "example 'max(0.3, 1 - 8e-4 * (T - 20))'; evaluated "
                        "per tet at its mean temperature every coupled step. "
                        "The joints' penalty stays as given. Units: none.");
      prm.declare_entry("poisson's ratio",
                        "0.2",
                        Patterns::Double(),
                        "Poisson's ratio nu, in [0, 0.5). Units: none.");
      prm.declare_entry("viscous damping",
                        "0",
                        Patterns::Double(),
                        "Viscosity mu of the strain-rate term 2 mu D of eq 9 "
                        "(dynamic relaxation); 2 h sqrt(E rho) damps the "
                        "highest mode of an element of size h critically. "
                        "Units: Pa s.");
      prm.declare_entry("tensile strength",
                        "10e6",
                        Patterns::Double(),
                        "Joint tensile strength f_t. Units: Pa.");
      prm.declare_entry("cohesion",
                        "20e6",
                        Patterns::Double(),
                        "Joint cohesion c of eq 12. Units: Pa.");
      prm.declare_entry(
        "internal friction angle",
        "30",
        Patterns::Double(),
        "Friction angle phi of intact material in eq 12. Units: degrees.");
      prm.declare_entry("mode I fracture energy",
                        "2.0",
                        Patterns::Double(),
                        "Energy G_I dissipated per unit area by a mode I "
                        "break, elastic part included. Units: J/m^2.");
      prm.declare_entry("mode II fracture energy",
                        "10",
                        Patterns::Double(),
                        "Energy G_II dissipated per unit area by a mode II "
                        "break. Units: J/m^2.");
      prm.declare_entry(
        "fracture penalty",
        "2000e9",
        Patterns::Double(),
        "Joint penalty p_f: the elastic joint stiffness per "
        "unit area is p_f / h (h: the joint's size). Units: Pa.");
      prm.declare_entry("weibull modulus",
                        "0",
                        Patterns::Double(0),
                        "0: every joint of this material has 'tensile "
                        "strength' and 'cohesion'. m > 0: each joint draws "
                        "its own from a Weibull distribution of modulus m "
                        "whose scales are 'tensile strength' and 'cohesion' "
                        "(mean = scale Gamma(1 + 1/m); two independent "
                        "draws, seeded by 'mechanics/strength seed'). "
                        "Units: none.");
      prm.declare_entry("motion",
                        "free",
                        Patterns::Selection(selection_names(motions)),
                        "'free': the material moves by the equations of "
                        "motion; 'fixed': every node of its tets is held; "
                        "'velocity': every node moves with 'velocity' (a "
                        "rigid loading platen).");
      prm.declare_entry("velocity",
                        "0; 0; 0",
                        Patterns::Anything(),
                        "Velocity of a material with motion = velocity: "
                        "three expressions in x, y, z, t separated by ';' "
                        "(x, y, z: initial position). Units: m/s.");
    }

    void
    MechanicalMaterial::parse_parameters(ParameterHandler &prm)
    {
      youngs_modulus          = prm.get_double("young's modulus");
      modulus_factor          = prm.get("young's modulus factor");
      poissons_ratio          = prm.get_double("poisson's ratio");
      viscous_damping         = prm.get_double("viscous damping");
      tensile_strength        = prm.get_double("tensile strength");
      cohesion                = prm.get_double("cohesion");
      internal_friction_angle = prm.get_double("internal friction angle");
      energy_mode_I           = prm.get_double("mode I fracture energy");
      energy_mode_II          = prm.get_double("mode II fracture energy");
      fracture_penalty        = prm.get_double("fracture penalty");
      weibull_modulus         = prm.get_double("weibull modulus");
      motion                  = to_enum<Motion>(prm.get("motion"), motions);
      velocity                = prm.get("velocity");
    }

    void
    MechanicalMaterial::check(const std::string &s) const
    {
      const std::string p = "Parameter '" + s + "/";
      TemperatureFactor(modulus_factor, s + "/young's modulus factor", 1.);
      require(youngs_modulus > 0,
              p + "young's modulus' must be positive (got " +
                std::to_string(youngs_modulus) + ").");
      require(poissons_ratio >= 0 && poissons_ratio < 0.5,
              p + "poisson's ratio' = " + std::to_string(poissons_ratio) +
                " must lie in [0, 0.5): the volumetric factor E/(1-2nu) of "
                "eq 9 is infinite at 0.5.");
      require(viscous_damping >= 0, p + "viscous damping' must be >= 0.");
      check_joint_strengths(p,
                            tensile_strength,
                            cohesion,
                            internal_friction_angle,
                            energy_mode_I,
                            energy_mode_II);
      require(fracture_penalty > 0, p + "fracture penalty' must be positive.");
      if (motion == Motion::velocity)
        require_function_components(s, velocity, 3, "velocity");
    }

    TetMaterial
    MechanicalMaterial::tet_material() const
    {
      return {youngs_modulus / (1 + poissons_ratio),
              youngs_modulus / (1 - 2 * poissons_ratio),
              viscous_damping};
    }

    JointLaw
    MechanicalMaterial::joint_law(const SofteningLaw law) const
    {
      return {tensile_strength,
              cohesion,
              std::tan(internal_friction_angle * M_PI / 180.),
              energy_mode_I,
              energy_mode_II,
              fracture_penalty,
              law,
              softening_integral(law)};
    }

    // ------------------------------------------------------ grain boundary
    void
    GrainBoundary::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("grains");
      prm.declare_entry("boundary tensile strength",
                        "5e6",
                        Patterns::Double(),
                        "Tensile strength f_t of the joints between two "
                        "grains (the joints inside a grain take their "
                        "mineral's). Units: Pa.");
      prm.declare_entry("boundary cohesion",
                        "10e6",
                        Patterns::Double(),
                        "Cohesion c of the joints between grains. Units: Pa.");
      prm.declare_entry("boundary internal friction angle",
                        "30",
                        Patterns::Double(),
                        "Friction angle phi of the joints between grains. "
                        "Units: degrees.");
      prm.declare_entry("boundary mode I fracture energy",
                        "1",
                        Patterns::Double(),
                        "G_I of the joints between grains. Units: J/m^2.");
      prm.declare_entry("boundary mode II fracture energy",
                        "5",
                        Patterns::Double(),
                        "G_II of the joints between grains. Units: J/m^2.");
      prm.declare_entry("boundary weibull modulus",
                        "0",
                        Patterns::Double(0),
                        "Weibull modulus of the grain boundaries' strengths "
                        "(see 'material N/weibull modulus'); 0: uniform. "
                        "Units: none.");
      prm.leave_subsection();
    }

    void
    GrainBoundary::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("grains");
      tensile_strength = prm.get_double("boundary tensile strength");
      cohesion         = prm.get_double("boundary cohesion");
      internal_friction_angle =
        prm.get_double("boundary internal friction angle");
      energy_mode_I   = prm.get_double("boundary mode I fracture energy");
      energy_mode_II  = prm.get_double("boundary mode II fracture energy");
      weibull_modulus = prm.get_double("boundary weibull modulus");
      prm.leave_subsection();
    }

    void
    GrainBoundary::check() const
    {
      check_joint_strengths("Parameter 'grains/boundary ",
                            tensile_strength,
                            cohesion,
                            internal_friction_angle,
                            energy_mode_I,
                            energy_mode_II);
    }

    JointLaw
    GrainBoundary::joint_law(const MechanicalMaterial &mineral,
                             const SofteningLaw        law) const
    {
      MechanicalMaterial m      = mineral;
      m.tensile_strength        = tensile_strength;
      m.cohesion                = cohesion;
      m.internal_friction_angle = internal_friction_angle;
      m.energy_mode_I           = energy_mode_I;
      m.energy_mode_II          = energy_mode_II;
      return m.joint_law(law);
    }

    double
    MechanicalMaterial::p_wave_modulus() const
    {
      const double nu = poissons_ratio;
      return youngs_modulus * (1 - nu) / ((1 + nu) * (1 - 2 * nu));
    }

    // ----------------------------------------------------------- mechanics
    void
    Mechanics::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("mechanics");
      prm.declare_entry(
        "gravity",
        "0, 0, 0",
        Patterns::Anything(),
        "Gravitational acceleration g_x, g_y, g_z. Units: m/s^2.");
      prm.declare_entry("mass damping",
                        "0",
                        Patterns::Double(0),
                        "Mass-proportional viscous damping C = eta M of eq 1 "
                        "(dynamic relaxation). Units: 1/s.");
      prm.declare_entry(
        "mass scaling",
        "false",
        Patterns::Bool(),
        "Selective mass scaling for contact: the step ('time/time step', or "
        "0 for the automatic one) is set by the tets and joints alone, not "
        "by the contact stiffness of every face; a face takes its contact "
        "stiffness once it can touch another tet (it is free: broken or on "
        "the boundary, and its tet is a contact candidate), and a node whose "
        "stable step then falls below the step divided by 'time/safety "
        "factor' gets the mass that brings it back (momentum kept, the "
        "kinetic energy lost counted with the damping work). The "
        "quasi-static equilibrium does not depend on the mass; the added "
        "mass fraction is printed and written to statistics.csv. Needs "
        "contact.");
      prm.declare_entry("softening law",
                        "linear",
                        Patterns::Selection(selection_names(softening_laws)),
                        "Post-peak curve of the joints: a straight line, or "
                        "Munjiza's curve z(D) (Fig. 5).");
      prm.declare_entry("broken material interfaces",
                        "false",
                        Patterns::Bool(),
                        "Joints between tets of different materials start "
                        "broken: pre-existing fractures, or bodies meshed "
                        "in contact with shared nodes. Contact acts across "
                        "them.");
      prm.declare_entry("strength seed",
                        "1",
                        Patterns::Integer(0),
                        "Seed of the Weibull-distributed joint strengths "
                        "('weibull modulus' of a material, 'grains/boundary "
                        "weibull modulus'): each joint's strengths are a "
                        "function of the seed and the joint's number alone, "
                        "the same for any thread count.");
      prm.leave_subsection();
    }

    void
    Mechanics::check(const bool contact) const
    {
      require(!mass_scaling || contact,
              "Parameter 'mechanics/mass scaling' = true needs contact "
              "('contact/enable' = true): without contact the step is the "
              "tets' and joints' anyway.");
    }

    void
    Mechanics::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("mechanics");
      const auto g = parse_doubles(prm.get("gravity"), 3, "mechanics/gravity");
      for (unsigned int d = 0; d < 3; ++d)
        gravity[d] = g[d];
      mass_damping = prm.get_double("mass damping");
      softening_law =
        to_enum<SofteningLaw>(prm.get("softening law"), softening_laws);
      mass_scaling               = prm.get_bool("mass scaling");
      broken_material_interfaces = prm.get_bool("broken material interfaces");
      strength_seed              = prm.get_integer("strength seed");
      prm.leave_subsection();
    }


    // ------------------------------------------------------------ boundary
    void
    Boundary::declare_parameters(ParameterHandler &prm)
    {
      std::string help;
      for (const auto &k : boundary_kinds())
        {
          if (k.type != BoundaryType::none)
            help += (help.empty() ? "" : "; ") + std::string(k.name) + ": " +
                    k.help;
        }
      prm.declare_entry("boundary id",
                        "-1",
                        Patterns::Integer(-1, 254),
                        "Boundary id (gmsh surface physical tag) this "
                        "condition applies to; -1 leaves the slot unused.");
      prm.declare_entry("type",
                        "none",
                        Patterns::Selection(
                          selection_names(boundary_kind_names())),
                        help + ".");
      prm.declare_entry("components",
                        "x, y, z",
                        Patterns::Anything(),
                        "For fixed, velocity and displacement: the "
                        "constrained components, a list of x, y, z.");
      prm.declare_entry("function",
                        "0; 0; 0",
                        Patterns::Anything(),
                        "muParser expressions of x, y, z (initial position, m) "
                        "and t (s), separated by ';'.");
    }

    void
    Boundary::parse_parameters(ParameterHandler &prm)
    {
      boundary_id = prm.get_integer("boundary id");
      type = to_enum<BoundaryType>(prm.get("type"), boundary_kind_names());
      components  = {{false, false, false}};
      for (const auto &c :
           dealii::Utilities::split_string_list(prm.get("components"), ','))
        {
          if (c == "x")
            components[0] = true;
          else if (c == "y")
            components[1] = true;
          else if (c == "z")
            components[2] = true;
          else
            throw InputError("Parameter 'components' = '" +
                             prm.get("components") +
                             "': use a list of x, y and z.");
        }
      function = prm.get("function");
    }

    unsigned int
    Boundary::n_function_components() const
    {
      return boundary_kind(type).n_components;
    }

    void
    Boundary::check(const std::string &s) const
    {
      // (a kind without a function, fixed, ignores the entry)
      if (boundary_id >= 0 && n_function_components() > 0)
        require_function_components(s, function, n_function_components());
    }
  } // namespace Parameters
} // namespace fdem
