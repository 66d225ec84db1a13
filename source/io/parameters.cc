#include <deal.II/base/exceptions.h>
#include <deal.II/base/utilities.h>

#include <fdem/io/parameters.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fdem
{
  namespace Parameters
  {
    using dealii::ParameterHandler;
    using dealii::Patterns::Anything;
    using dealii::Patterns::Bool;
    using dealii::Patterns::Double;
    using dealii::Patterns::FileName;
    using dealii::Patterns::Integer;
    using dealii::Patterns::List;
    using dealii::Patterns::Selection;

    namespace
    {
      std::vector<double>
      parse_doubles(const std::string &text,
                    const unsigned int n,
                    const std::string &name)
      {
        std::vector<double> v;
        try
          {
            v = dealii::Utilities::string_to_double(
              dealii::Utilities::split_string_list(text, ','));
          }
        catch (...)
          {
            v.clear();
          }
        if (v.size() != n)
          throw InputError("Parameter '" + name + "' = '" + text +
                           "': expected " + std::to_string(n) +
                           " comma-separated numbers.");
        return v;
      }

      void
      require(const bool condition, const std::string &message)
      {
        if (!condition)
          throw InputError(message);
      }

      /// The expressions of a boundary function: as many as the type needs.
      void
      require_function_components(const std::string &section,
                                  const std::string &function,
                                  const unsigned int n,
                                  const std::string &name = "function")
      {
        const auto parts = dealii::Utilities::split_string_list(function, ';');
        require(parts.size() == n,
                "Parameter '" + section + "/" + name + "' = '" + function +
                  "' must have " + std::to_string(n) +
                  " expression(s) separated by ';' for this type.");
      }

      /// Declare numbered slots 'prefix 0', 'prefix 1', ... of one block,
      /// inside the subsection @p outer (none if empty).
      template <typename Block>
      void
      declare_slots(ParameterHandler  &prm,
                    const std::string &outer,
                    const std::string &prefix,
                    const unsigned int n)
      {
        if (!outer.empty())
          prm.enter_subsection(outer);
        for (unsigned int i = 0; i < n; ++i)
          {
            prm.enter_subsection(prefix + " " + std::to_string(i));
            Block::declare_parameters(prm);
            prm.leave_subsection();
          }
        if (!outer.empty())
          prm.leave_subsection();
      }

      template <typename Block>
      void
      parse_slots(ParameterHandler   &prm,
                  const std::string  &outer,
                  const std::string  &prefix,
                  std::vector<Block> &blocks,
                  const unsigned int  n)
      {
        blocks.resize(n);
        if (!outer.empty())
          prm.enter_subsection(outer);
        for (unsigned int i = 0; i < n; ++i)
          {
            prm.enter_subsection(prefix + " " + std::to_string(i));
            blocks[i].parse_parameters(prm);
            prm.leave_subsection();
          }
        if (!outer.empty())
          prm.leave_subsection();
      }

    } // namespace

    /// The useful part of a deal.II exception message.
    std::string
    clean_message(const std::string &what)
    {
      const std::string key = "Additional information:";
      const auto        p   = what.find(key);
      std::string       m =
        p == std::string::npos ? what : what.substr(p + key.size());
      const auto q = m.find("Stacktrace:");
      if (q != std::string::npos)
        m = m.substr(0, q);
      const auto b = m.find_first_not_of(" \n\t");
      const auto e = m.find_last_not_of(" \n\t-");
      return b == std::string::npos ? m : m.substr(b, e - b + 1);
    }

    // ---------------------------------------------------------------- mesh
    void
    Mesh::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("mesh");
      prm.declare_entry(
        "source",
        "box",
        Selection("box|hollow cylinder|gmsh"),
        "Where the tetrahedral mesh comes from: a built-in box, "
        "a built-in hollow cylinder (meshed with gmsh), or a "
        "gmsh file (see 'file').");
      prm.declare_entry("file",
                        "",
                        Anything(),
                        "For source = gmsh: a .msh file (volume physical tags "
                        "become material ids, surface physical tags boundary "
                        "ids) or a .geo file that gmsh meshes in 3D. Relative "
                        "to the .prm file's folder.");
      prm.declare_entry("gmsh mesh size",
                        "0",
                        Double(0),
                        "For a .geo file: the largest element size gmsh may "
                        "use; 0 keeps the sizes set in the file. Units: m.");
      prm.enter_subsection("box");
      prm.declare_entry("lower corner",
                        "0, 0, 0",
                        Anything(),
                        "Lower corner x, y, z. Units: m.");
      prm.declare_entry("upper corner",
                        "1, 1, 1",
                        Anything(),
                        "Upper corner x, y, z. Units: m.");
      prm.declare_entry("subdivisions",
                        "2, 2, 2",
                        Anything(),
                        "Number of cubes along x, y, z; each cube is split "
                        "into 5 tetrahedra. Boundary ids: 0/1 at x min/max, "
                        "2/3 at y min/max, 4/5 at z min/max. Material id 0.");
      prm.leave_subsection();
      prm.enter_subsection("hollow cylinder");
      prm.declare_entry("inner radius",
                        "0.02",
                        Double(0),
                        "Inner radius a. Units: m.");
      prm.declare_entry("outer radius",
                        "0.15",
                        Double(0),
                        "Outer radius b. Units: m.");
      prm.declare_entry("height",
                        "0.02",
                        Double(0),
                        "Height along z (from z = 0). Units: m.");
      prm.declare_entry("inner mesh size",
                        "0",
                        Double(0),
                        "Element size at the inner surface, graded to 'mesh "
                        "size' over a third of the wall; 0 uses 'mesh size' "
                        "everywhere. Units: m.");
      prm.declare_entry("mesh size",
                        "0.008",
                        Double(0),
                        "Element size gmsh aims at. Units: m. Boundary ids: "
                        "0 inner surface, 1 outer surface, 2 bottom (z = 0), "
                        "3 top. Material id 0.");
      prm.leave_subsection();
      prm.leave_subsection();
    }

    void
    Mesh::parse_parameters(ParameterHandler  &prm,
                           const std::string &input_directory)
    {
      prm.enter_subsection("mesh");
      source = prm.get("source");
      file   = prm.get("file");
      if (!file.empty() && std::filesystem::path(file).is_relative())
        file = (std::filesystem::path(input_directory) / file).string();
      gmsh_mesh_size = prm.get_double("gmsh mesh size");
      prm.enter_subsection("box");
      const auto lo =
        parse_doubles(prm.get("lower corner"), 3, "mesh/box/lower corner");
      const auto hi =
        parse_doubles(prm.get("upper corner"), 3, "mesh/box/upper corner");
      const auto n =
        parse_doubles(prm.get("subdivisions"), 3, "mesh/box/subdivisions");
      for (unsigned int d = 0; d < 3; ++d)
        {
          box_lower[d] = lo[d];
          box_upper[d] = hi[d];
          require(n[d] >= 1 && n[d] == std::floor(n[d]),
                  "Parameter 'mesh/box/subdivisions': each entry must be a "
                  "positive integer.");
          box_subdivisions[d] = static_cast<unsigned int>(n[d]);
        }
      prm.leave_subsection();
      prm.enter_subsection("hollow cylinder");
      cylinder_inner_radius    = prm.get_double("inner radius");
      cylinder_outer_radius    = prm.get_double("outer radius");
      cylinder_height          = prm.get_double("height");
      cylinder_mesh_size       = prm.get_double("mesh size");
      cylinder_inner_mesh_size = prm.get_double("inner mesh size");
      prm.leave_subsection();
      prm.leave_subsection();
    }

    void
    Mesh::check() const
    {
      if (source == "box")
        for (unsigned int d = 0; d < 3; ++d)
          require(box_upper[d] > box_lower[d],
                  "Parameter 'mesh/box/upper corner' must exceed 'lower "
                  "corner' in every coordinate.");
      if (source == "hollow cylinder")
        {
          require(cylinder_inner_radius > 0 &&
                    cylinder_outer_radius > cylinder_inner_radius,
                  "Parameters 'mesh/hollow cylinder/inner radius' and 'outer "
                  "radius': need 0 < inner radius < outer radius.");
          require(cylinder_height > 0 && cylinder_mesh_size > 0,
                  "Parameters 'mesh/hollow cylinder/height' and 'mesh size' "
                  "must be positive.");
        }
      if (source == "gmsh")
        {
          require(!file.empty(),
                  "Parameter 'mesh/file' is empty: name the .msh or .geo file "
                  "for source = gmsh.");
          require(std::filesystem::exists(file),
                  "Mesh file '" + file +
                    "' does not exist (parameter 'mesh/file'; relative paths "
                    "start at the .prm file's folder).");
          const auto ext = std::filesystem::path(file).extension().string();
          require(ext == ".msh" || ext == ".geo",
                  "Parameter 'mesh/file' = '" + file +
                    "': the file must end in .msh or .geo.");
        }
    }

    // ---------------------------------------------------------------- time
    void
    Time::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("time");
      prm.declare_entry("end time",
                        "1e-3",
                        Double(0),
                        "Simulated time at which the run stops. Units: s.");
      prm.declare_entry("time step",
                        "0",
                        Double(0),
                        "Mechanical time step; 0 chooses the stable step "
                        "(P-wave speed, smallest element height, joint "
                        "penalty; with contact on, the contact stiffness of "
                        "every face) times the safety factor. A value above "
                        "the stable limit is refused. Units: s.");
      prm.declare_entry("safety factor",
                        "0.5",
                        Double(0, 1),
                        "Fraction of the estimated stable step used by the "
                        "automatic time step. Units: none.");
      prm.declare_entry("maximum number of steps",
                        "0",
                        Integer(0),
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
    Material::declare_parameters(ParameterHandler &prm)
    {
      // Defaults: Table 1 of the paper (rock and joint parameters).
      prm.declare_entry("density",
                        "2300",
                        Double(),
                        "Bulk density rho. Units: kg/m^3.");
      prm.declare_entry("young's modulus",
                        "20e9",
                        Double(),
                        "Young's modulus E. Units: Pa.");
      prm.declare_entry("poisson's ratio",
                        "0.2",
                        Double(),
                        "Poisson's ratio nu, in [0, 0.5). Units: none.");
      prm.declare_entry("viscous damping",
                        "0",
                        Double(),
                        "Viscosity mu of the strain-rate term 2 mu D of eq 9 "
                        "(dynamic relaxation); 2 h sqrt(E rho) damps the "
                        "highest mode of an element of size h critically. "
                        "Units: Pa s.");
      prm.declare_entry("tensile strength",
                        "10e6",
                        Double(),
                        "Joint tensile strength f_t. Units: Pa.");
      prm.declare_entry("cohesion",
                        "20e6",
                        Double(),
                        "Joint cohesion c of eq 12. Units: Pa.");
      prm.declare_entry(
        "internal friction angle",
        "30",
        Double(),
        "Friction angle phi of intact material in eq 12. Units: degrees.");
      prm.declare_entry(
        "fracture friction angle",
        "30",
        Double(),
        "Friction angle of fractures (contact friction). Units: degrees.");
      prm.declare_entry("mode I fracture energy",
                        "2.0",
                        Double(),
                        "Energy G_I dissipated per unit area by a mode I "
                        "break, elastic part included. Units: J/m^2.");
      prm.declare_entry("mode II fracture energy",
                        "10",
                        Double(),
                        "Energy G_II dissipated per unit area by a mode II "
                        "break. Units: J/m^2.");
      prm.declare_entry("thermal conductivity",
                        "4.2",
                        Double(),
                        "Isotropic thermal conductivity k of eq 14. Units: "
                        "W/(m K).");
      prm.declare_entry("conductivity tensor",
                        "",
                        Anything(),
                        "Anisotropic conductivity k_ij of eq 14 as kxx, kyy, "
                        "kzz, kxy, kyz, kxz; empty uses the isotropic value. "
                        "Units: W/(m K).");
      prm.declare_entry("specific heat",
                        "880",
                        Double(),
                        "Specific heat C_p of eq 15. Units: J/(kg K).");
      prm.declare_entry("thermal expansion",
                        "1e-5",
                        Double(),
                        "Linear thermal expansion coefficient alpha of eq 24. "
                        "Units: 1/K.");
      prm.declare_entry(
        "fracture penalty",
        "2000e9",
        Double(),
        "Joint penalty p_f: the elastic joint stiffness per "
        "unit area is p_f / h (h: the joint's size). Units: Pa.");
      prm.declare_entry("normal contact penalty",
                        "2000e9",
                        Double(),
                        "Normal penalty p of the potential contact force eq "
                        "2-5; between two materials the smaller is used. "
                        "Across a broken joint it is lowered so that the "
                        "contact is as stiff as the joint was (p_f / h). "
                        "Units: Pa.");
      prm.declare_entry("tangential contact penalty",
                        "2000e9",
                        Double(),
                        "Tangential penalty p_t of eq 6: the friction spring "
                        "of a contact is p_t S_B (S_B: the contact area). "
                        "Units: Pa/m.");
      prm.declare_entry("motion",
                        "free",
                        Selection("free|fixed|velocity"),
                        "'free': the material moves by the equations of "
                        "motion; 'fixed': every node of its tets is held; "
                        "'velocity': every node moves with 'velocity' (a "
                        "rigid loading platen).");
      prm.declare_entry("velocity",
                        "0; 0; 0",
                        Anything(),
                        "Velocity of a material with motion = velocity: "
                        "three expressions in x, y, z, t separated by ';' "
                        "(x, y, z: initial position). Units: m/s.");
    }

    void
    Material::parse_parameters(ParameterHandler &prm)
    {
      density                    = prm.get_double("density");
      youngs_modulus             = prm.get_double("young's modulus");
      poissons_ratio             = prm.get_double("poisson's ratio");
      viscous_damping            = prm.get_double("viscous damping");
      tensile_strength           = prm.get_double("tensile strength");
      cohesion                   = prm.get_double("cohesion");
      internal_friction_angle    = prm.get_double("internal friction angle");
      fracture_friction_angle    = prm.get_double("fracture friction angle");
      energy_mode_I              = prm.get_double("mode I fracture energy");
      energy_mode_II             = prm.get_double("mode II fracture energy");
      fracture_penalty           = prm.get_double("fracture penalty");
      normal_contact_penalty     = prm.get_double("normal contact penalty");
      tangential_contact_penalty = prm.get_double("tangential contact penalty");
      motion                     = prm.get("motion");
      velocity                   = prm.get("velocity");
      thermal_conductivity       = prm.get_double("thermal conductivity");
      specific_heat              = prm.get_double("specific heat");
      thermal_expansion          = prm.get_double("thermal expansion");
      conductivity_tensor.clear();
      if (!prm.get("conductivity tensor").empty())
        conductivity_tensor = parse_doubles(prm.get("conductivity tensor"),
                                            6,
                                            "conductivity tensor");
    }

    void
    Material::check(const std::string &s) const
    {
      const std::string p = "Parameter '" + s + "/";
      require(density > 0, p + "density' must be positive.");
      require(youngs_modulus > 0,
              p + "young's modulus' must be positive (got " +
                std::to_string(youngs_modulus) + ").");
      require(poissons_ratio >= 0 && poissons_ratio < 0.5,
              p + "poisson's ratio' = " + std::to_string(poissons_ratio) +
                " must lie in [0, 0.5): the volumetric factor E/(1-2nu) of "
                "eq 9 is infinite at 0.5.");
      require(viscous_damping >= 0, p + "viscous damping' must be >= 0.");
      require(tensile_strength > 0, p + "tensile strength' must be positive.");
      require(cohesion > 0, p + "cohesion' must be positive.");
      require(internal_friction_angle >= 0 && internal_friction_angle < 90,
              p + "internal friction angle' must lie in [0, 90) degrees.");
      require(fracture_friction_angle >= 0 && fracture_friction_angle < 90,
              p + "fracture friction angle' must lie in [0, 90) degrees.");
      require(energy_mode_I > 0 && energy_mode_II > 0,
              p + "mode I/II fracture energy' must be positive.");
      require(fracture_penalty > 0, p + "fracture penalty' must be positive.");
      require(normal_contact_penalty > 0,
              p + "normal contact penalty' must be positive.");
      require(tangential_contact_penalty >= 0,
              p + "tangential contact penalty' must be >= 0 (0: no "
                  "friction spring, no friction).");
      if (motion == "velocity")
        require_function_components(s, velocity, 3, "velocity");
      require(thermal_conductivity > 0,
              p + "thermal conductivity' must be positive (got " +
                std::to_string(thermal_conductivity) + ").");
      require(specific_heat > 0,
              p + "specific heat' must be positive (got " +
                std::to_string(specific_heat) + ").");
      require(thermal_expansion >= 0, p + "thermal expansion' must be >= 0.");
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

    TetMaterial
    Material::tet_material() const
    {
      return {youngs_modulus / (1 + poissons_ratio),
              youngs_modulus / (1 - 2 * poissons_ratio),
              viscous_damping};
    }

    JointLaw
    Material::joint_law(const SofteningLaw law) const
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

    double
    Material::p_wave_modulus() const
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
        Anything(),
        "Gravitational acceleration g_x, g_y, g_z. Units: m/s^2.");
      prm.declare_entry("mass damping",
                        "0",
                        Double(0),
                        "Mass-proportional viscous damping C = eta M of eq 1 "
                        "(dynamic relaxation). Units: 1/s.");
      prm.declare_entry("softening law",
                        "linear",
                        Selection("linear|munjiza"),
                        "Post-peak curve of the joints: a straight line, or "
                        "Munjiza's curve z(D) (Fig. 5).");
      prm.declare_entry("broken material interfaces",
                        "false",
                        Bool(),
                        "Joints between tets of different materials start "
                        "broken: pre-existing fractures, or bodies meshed "
                        "in contact with shared nodes. Contact acts across "
                        "them.");
      prm.leave_subsection();
    }

    void
    Mechanics::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("mechanics");
      const auto g = parse_doubles(prm.get("gravity"), 3, "mechanics/gravity");
      for (unsigned int d = 0; d < 3; ++d)
        gravity[d] = g[d];
      mass_damping               = prm.get_double("mass damping");
      softening_law              = prm.get("softening law") == "linear" ?
                                     SofteningLaw::linear :
                                     SofteningLaw::munjiza;
      broken_material_interfaces = prm.get_bool("broken material interfaces");
      prm.leave_subsection();
    }

    void
    Mechanics::check() const
    {
    }

    // ------------------------------------------------------------- contact
    void
    Contact::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("contact");
      prm.declare_entry("enable",
                        "false",
                        Bool(),
                        "Contact between tets with a free face (boundary or "
                        "broken joint) that are not bonded by intact joints: "
                        "potential normal force (eq 2-5) and Coulomb "
                        "friction (eq 6-8) with each material's penalties "
                        "and fracture friction angle.");
      prm.declare_entry("search buffer",
                        "0",
                        Double(0),
                        "Distance d_b added to the bounding boxes of the "
                        "broad phase; detection runs again when a node has "
                        "moved more than d_b / 2 since the last one. 0: a "
                        "fifth of the mean edge length. Units: m.");
      prm.leave_subsection();
    }

    void
    Contact::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("contact");
      enabled       = prm.get_bool("enable");
      search_buffer = prm.get_double("search buffer");
      prm.leave_subsection();
    }

    void
    Contact::check() const
    {
    }

    // ------------------------------------------------------------ boundary
    void
    Boundary::declare_parameters(ParameterHandler &prm)
    {
      prm.declare_entry("boundary id",
                        "-1",
                        Integer(-1, 254),
                        "Boundary id (gmsh surface physical tag) this "
                        "condition applies to; -1 leaves the slot unused.");
      prm.declare_entry("type",
                        "none",
                        Selection(
                          "none|fixed|velocity|displacement|traction|pressure"),
                        "fixed: the chosen components do not move; velocity / "
                        "displacement: the chosen components follow 'function' "
                        "(3 components, m/s or m); traction: a dead load "
                        "(3 components, Pa, per reference area); pressure: a "
                        "follower load normal to the current face, positive "
                        "pushing into the body (1 component, Pa).");
      prm.declare_entry("components",
                        "x, y, z",
                        Anything(),
                        "For fixed, velocity and displacement: the "
                        "constrained components, a list of x, y, z.");
      prm.declare_entry("function",
                        "0; 0; 0",
                        Anything(),
                        "muParser expressions of x, y, z (initial position, m) "
                        "and t (s), separated by ';'.");
    }

    void
    Boundary::parse_parameters(ParameterHandler &prm)
    {
      boundary_id  = prm.get_integer("boundary id");
      const auto t = prm.get("type");
      type         = t == "none"         ? BoundaryType::none :
                     t == "fixed"        ? BoundaryType::fixed :
                     t == "velocity"     ? BoundaryType::velocity :
                     t == "displacement" ? BoundaryType::displacement :
                     t == "traction"     ? BoundaryType::traction :
                                           BoundaryType::pressure;
      components   = {{false, false, false}};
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
      return type == BoundaryType::pressure ? 1 : 3;
    }

    void
    Boundary::check(const std::string &s) const
    {
      if (boundary_id >= 0 && type != BoundaryType::none)
        require_function_components(s, function, n_function_components());
    }

    // ---------------------------------------------------------------- heat
    void
    Heat::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("heat");
      prm.declare_entry("solver",
                        "explicit",
                        Selection("explicit|implicit|steady"),
                        "explicit: the nodal scheme of the paper (eq 16-22); "
                        "implicit: theta scheme solved with Trilinos CG + AMG; "
                        "steady: the steady state in one solve.");
      prm.declare_entry("end time", "1", Double(0), "Units: s.");
      prm.declare_entry("time step",
                        "0",
                        Double(0),
                        "Thermal time step; 0 (explicit only) uses the safety "
                        "factor times the stable limit. Units: s.");
      prm.declare_entry("safety factor",
                        "0.5",
                        Double(0, 1),
                        "Fraction of the stable explicit step used by the "
                        "automatic step and by sub-steps. Units: none.");
      prm.declare_entry("sub-stepping",
                        "false",
                        Bool(),
                        "Explicit solver: split a time step above the stable "
                        "limit into stable sub-steps instead of refusing it.");
      prm.declare_entry("theta",
                        "1",
                        Double(0.5, 1),
                        "Implicit solver: 1 is backward Euler, 0.5 "
                        "Crank-Nicolson. Units: none.");
      prm.declare_entry("initial temperature",
                        "0",
                        Anything(),
                        "Initial temperature as a muParser function of x, y, "
                        "z. Units: degC (or K, consistently).");
      prm.declare_entry("solver tolerance",
                        "1e-10",
                        Double(0),
                        "Relative residual of the CG solves. Units: none.");
      prm.declare_entry("output interval",
                        "0",
                        Integer(0),
                        "Thermal steps between VTU snapshots; 0 writes the "
                        "first and the last state.");
      prm.declare_entry(
        "statistics interval",
        "100",
        Integer(1),
        "Thermal (or coupled) steps between rows of heat.csv, "
        "and of statistics.csv and coupled.csv in coupled runs.");
      prm.leave_subsection();
    }

    void
    Heat::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("heat");
      solver              = prm.get("solver");
      end_time            = prm.get_double("end time");
      time_step           = prm.get_double("time step");
      safety_factor       = prm.get_double("safety factor");
      sub_stepping        = prm.get_bool("sub-stepping");
      theta               = prm.get_double("theta");
      initial_temperature = prm.get("initial temperature");
      solver_tolerance    = prm.get_double("solver tolerance");
      output_interval     = prm.get_integer("output interval");
      statistics_interval = prm.get_integer("statistics interval");
      prm.leave_subsection();
    }

    void
    Heat::check() const
    {
      require(end_time > 0 || solver == "steady",
              "Parameter 'heat/end time' must be positive.");
      require(solver != "implicit" || time_step > 0,
              "Parameter 'heat/time step' must be set (> 0) for the implicit "
              "solver.");
    }

    void
    ThermalBoundary::declare_parameters(ParameterHandler &prm)
    {
      prm.declare_entry("boundary id",
                        "-1",
                        Integer(-1, 254),
                        "Boundary id this condition applies to; -1 leaves "
                        "the slot unused.");
      prm.declare_entry("type",
                        "none",
                        Selection("none|temperature|convection|flux"),
                        "temperature: fixed T = function (degC); convection: "
                        "eq 21 with function = 'h; T_ambient' (W/(m^2 K); "
                        "degC); flux: heat flux into the body = function "
                        "(W/m^2).");
      prm.declare_entry("function",
                        "0",
                        Anything(),
                        "muParser expressions of x, y, z, t and step (the "
                        "thermal step number, t / time step), separated by "
                        "';'.");
    }

    void
    ThermalBoundary::parse_parameters(ParameterHandler &prm)
    {
      boundary_id  = prm.get_integer("boundary id");
      const auto t = prm.get("type");
      type         = t == "none"        ? ThermalBoundaryType::none :
                     t == "temperature" ? ThermalBoundaryType::temperature :
                     t == "convection"  ? ThermalBoundaryType::convection :
                                          ThermalBoundaryType::flux;
      function     = prm.get("function");
    }

    void
    ThermalBoundary::check(const std::string &s) const
    {
      if (boundary_id >= 0 && type != ThermalBoundaryType::none)
        require_function_components(s, function, n_function_components());
    }

    void
    Coupling::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("coupling");
      prm.declare_entry("reference temperature",
                        "initial",
                        Anything(),
                        "Temperature at which a tet is free of thermal stress: "
                        "'initial' (each tet's initial mean temperature) or a "
                        "number. Units: degC.");
      prm.declare_entry("mechanical steps per coupled step",
                        "100",
                        Integer(1),
                        "Mechanical (dynamic relaxation) steps after each "
                        "thermal step (Fig. 8); with a kinetic energy "
                        "tolerance, the most that are run.");
      prm.declare_entry("kinetic energy tolerance",
                        "0",
                        Double(0),
                        "Quasi-static control: stop the mechanical steps of a "
                        "coupled step once kinetic / (strain + joint elastic) "
                        "energy falls below this; 0 always runs them all. "
                        "Units: none.");
      prm.declare_entry("check interval",
                        "10",
                        Integer(1),
                        "Mechanical steps between checks of the tolerance.");
      prm.declare_entry("output interval",
                        "0",
                        Integer(0),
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
    Monitors::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("monitors");
      prm.declare_entry("points",
                        "",
                        Anything(),
                        "Named points 'name: x, y, z; name2: x, y, z' (m) "
                        "where the fields are recorded in monitors.csv.");
      prm.declare_entry("interval",
                        "100",
                        Integer(1),
                        "Steps between rows of monitors.csv (coupled steps in "
                        "thermo-mechanical runs).");
      prm.declare_entry("cylinder axis",
                        "",
                        Anything(),
                        "A point on and the direction of an axis, 'x, y, z, "
                        "dx, dy, dz' (m): the stress is also written as radial "
                        "and tangential components about it. Empty: none.");
      prm.leave_subsection();
    }

    void
    Monitors::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("monitors");
      names.clear();
      points.clear();
      for (const auto &entry :
           dealii::Utilities::split_string_list(prm.get("points"), ';'))
        {
          const auto colon = entry.find(':');
          require(colon != std::string::npos,
                  "Parameter 'monitors/points': entry '" + entry +
                    "' must read 'name: x, y, z'.");
          const auto c = parse_doubles(entry.substr(colon + 1),
                                       3,
                                       "monitors/points (" + entry + ")");
          names.push_back(dealii::Utilities::trim(entry.substr(0, colon)));
          points.emplace_back(c[0], c[1], c[2]);
        }
      interval    = prm.get_integer("interval");
      cylindrical = !prm.get("cylinder axis").empty();
      if (cylindrical)
        {
          const auto a   = parse_doubles(prm.get("cylinder axis"),
                                       6,
                                       "monitors/cylinder axis");
          axis_point     = dealii::Point<3>(a[0], a[1], a[2]);
          axis_direction = dealii::Tensor<1, 3>({a[3], a[4], a[5]});
          require(axis_direction.norm() > 0,
                  "Parameter 'monitors/cylinder axis': the direction is zero.");
          axis_direction /= axis_direction.norm();
        }
      prm.leave_subsection();
    }

    // -------------------------------------------------------------- output
    void
    Output::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("output");
      prm.declare_entry("directory",
                        "output",
                        Anything(),
                        "Folder for all output (created if missing); relative "
                        "to the current working directory.");
      prm.declare_entry("vtu interval",
                        "0",
                        Double(0),
                        "Simulated time between VTU snapshots; 0 writes the "
                        "first and the last state only. Units: s.");
      prm.declare_entry("statistics interval",
                        "100",
                        Integer(1),
                        "Steps between rows of statistics.csv.");
      prm.declare_entry("progress interval",
                        "10",
                        Double(0),
                        "Wall-clock time between progress lines on the "
                        "screen. Units: s.");
      prm.leave_subsection();
    }

    void
    Output::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("output");
      directory           = prm.get("directory");
      vtu_interval        = prm.get_double("vtu interval");
      statistics_interval = prm.get_integer("statistics interval");
      progress_interval   = prm.get_double("progress interval");
      prm.leave_subsection();
    }

    void
    Output::check() const
    {
      require(!directory.empty(), "Parameter 'output/directory' is empty.");
    }

    // ----------------------------------------------------------------- all
    void
    All::declare_parameters(ParameterHandler &prm)
    {
      prm.declare_entry("number of threads",
                        "0",
                        Integer(0),
                        "Threads of the time loop; 0 uses all cores (or "
                        "OMP_NUM_THREADS). Results do not depend on it.");
      Mesh::declare_parameters(prm);
      Time::declare_parameters(prm);
      Mechanics::declare_parameters(prm);
      Contact::declare_parameters(prm);
      declare_slots<Material>(prm, "", "material", max_materials);
      declare_slots<Boundary>(prm, "boundary conditions", "bc", max_boundaries);
      Output::declare_parameters(prm);
      prm.declare_entry("physics",
                        "mechanical",
                        Selection("mechanical|thermal|thermo-mechanical"),
                        "What the run solves: the FDEM mechanics, heat "
                        "conduction alone, or both coupled by the thermal "
                        "stress (Fig. 8).");
      Coupling::declare_parameters(prm);
      Heat::declare_parameters(prm);
      declare_slots<ThermalBoundary>(prm,
                                     "thermal boundary conditions",
                                     "bc",
                                     max_boundaries);
      Monitors::declare_parameters(prm);
    }

    void
    All::parse_parameters(ParameterHandler  &prm,
                          const std::string &input_directory)
    {
      n_threads = prm.get_integer("number of threads");
      mesh.parse_parameters(prm, input_directory);
      time.parse_parameters(prm);
      mechanics.parse_parameters(prm);
      contact.parse_parameters(prm);
      parse_slots(prm, "", "material", materials, max_materials);
      parse_slots(prm, "boundary conditions", "bc", boundaries, max_boundaries);
      output.parse_parameters(prm);
      physics = prm.get("physics");
      coupling.parse_parameters(prm);
      heat.parse_parameters(prm);
      parse_slots(prm,
                  "thermal boundary conditions",
                  "bc",
                  thermal_boundaries,
                  max_boundaries);
      monitors.parse_parameters(prm);
    }

    void
    All::check() const
    {
      mesh.check();
      time.check();
      mechanics.check();
      contact.check();
      for (unsigned int m = 0; m < materials.size(); ++m)
        materials[m].check("material " + std::to_string(m));
      for (unsigned int b = 0; b < boundaries.size(); ++b)
        boundaries[b].check("boundary conditions/bc " + std::to_string(b));
      output.check();
      heat.check();
      for (unsigned int b = 0; b < thermal_boundaries.size(); ++b)
        thermal_boundaries[b].check("thermal boundary conditions/bc " +
                                    std::to_string(b));
    }

    All
    All::from_string(const std::string &text, const std::string &directory)
    {
      ParameterHandler prm;
      declare_parameters(prm);
      try
        {
          prm.parse_input_from_string(text);
        }
      catch (const dealii::ExceptionBase &e)
        {
          throw InputError(
            "Cannot read the parameters: " + clean_message(e.what()) +
            " Run 'fdem-tm3d --print-parameters' for the list "
            "of parameters, their types and ranges.");
        }
      All all;
      all.parse_parameters(prm, directory);
      all.check();
      return all;
    }

    All
    All::from_file(const std::string &file_name)
    {
      const std::string text = read_text_file(file_name);
      const auto dir = std::filesystem::path(file_name).parent_path().string();
      try
        {
          return from_string(text, dir.empty() ? "." : dir);
        }
      catch (const InputError &e)
        {
          throw InputError(file_name + ": " + e.what());
        }
    }
  } // namespace Parameters

  std::string
  read_text_file(const std::string &file_name)
  {
    std::ifstream in(file_name);
    if (!in)
      throw InputError("Cannot open the file '" + file_name + "'.");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  void
  require_boundary_id_in_mesh(const std::map<unsigned int, bool> &ids_in_mesh,
                              const int                           id,
                              const std::string                  &section)
  {
    if (ids_in_mesh.count(id) > 0)
      return;
    std::ostringstream ids;
    for (const auto &i : ids_in_mesh)
      ids << " " << i.first;
    throw InputError("Parameter '" + section +
                     "/boundary id' = " + std::to_string(id) +
                     ": the mesh has no boundary face with this id (ids in "
                     "the mesh:" +
                     ids.str() + ").");
  }

  std::string
  deal_ii_message(const std::exception &e)
  {
    return Parameters::clean_message(e.what());
  }
} // namespace fdem
