#ifndef fdem_io_parameters_h
#define fdem_io_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>

#include <fdem/mechanics/kernels.h>

#include <array>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdem
{
  /**
   * Thrown for input the program refuses: the message names the parameter
   * and the fix. main() prints it and exits with a non-zero code.
   */
  class InputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Thrown when a run becomes unstable (NaN or runaway motion).
  class InstabilityError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// The part of a deal.II exception's message a user needs (no stack trace).
  std::string
  deal_ii_message(const std::exception &e);

  /// The whole text of a file (InputError if it cannot be read).
  std::string
  read_text_file(const std::string &file_name);

  /// Refuse a boundary condition whose boundary id the mesh does not have;
  /// the message lists the ids the mesh has.
  void
  require_boundary_id_in_mesh(const std::map<unsigned int, bool> &ids_in_mesh,
                              int                                 id,
                              const std::string                  &section);

  namespace Parameters
  {
    std::string
    clean_message(const std::string &what);

    /// Where the mesh comes from (subsection "mesh").
    struct Mesh
    {
      std::string source; ///< "box", "hollow cylinder" or "gmsh"
      std::string file;   ///< .msh or .geo file for source = gmsh
      double      gmsh_mesh_size;
      // box
      dealii::Point<3>            box_lower, box_upper;
      std::array<unsigned int, 3> box_subdivisions;
      // hollow cylinder
      double cylinder_inner_radius, cylinder_outer_radius, cylinder_height,
        cylinder_mesh_size, cylinder_inner_mesh_size;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm,
                       const std::string        &input_directory);
      void
      check() const;
    };

    /// Mechanical time stepping (subsection "time").
    struct Time
    {
      double       end_time;
      double       time_step; ///< 0: automatic
      double       safety_factor;
      unsigned int max_steps; ///< 0: no limit

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check() const;
    };

    /// One rock material (subsection "material N").
    struct Material
    {
      double density, youngs_modulus, poissons_ratio, viscous_damping;
      double tensile_strength, cohesion, internal_friction_angle,
        fracture_friction_angle, energy_mode_I, energy_mode_II,
        fracture_penalty;
      double normal_contact_penalty, tangential_contact_penalty;
      /// "free", "fixed" or "velocity": a fixed or rigidly moved body
      std::string motion;
      std::string velocity; ///< 3 expressions in x,y,z,t for "velocity"
      double      thermal_conductivity, specific_heat, thermal_expansion;
      /// full conductivity tensor kxx, kyy, kzz, kxy, kyz, kxz (empty:
      /// isotropic)
      std::vector<double> conductivity_tensor;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check(const std::string &section) const;

      TetMaterial
      tet_material() const;
      JointLaw
      joint_law(SofteningLaw law) const;
      double
      p_wave_modulus() const;
    };

    /// Global mechanical settings (subsection "mechanics").
    struct Mechanics
    {
      dealii::Tensor<1, 3> gravity;
      double               mass_damping; ///< 1/s
      SofteningLaw         softening_law;
      /// joints between tets of different materials start broken
      bool broken_material_interfaces;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check() const;
    };

    /// Contact between tets that broke apart (subsection "contact").
    struct Contact
    {
      bool   enabled;
      double search_buffer; ///< m; 0: automatic

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check() const;
    };

    /// What a boundary condition prescribes.
    enum class BoundaryType
    {
      none,
      fixed,
      velocity,
      displacement,
      traction,
      pressure
    };

    /// One boundary condition slot (subsection "boundary conditions/bc N").
    struct Boundary
    {
      int                 boundary_id; ///< -1: slot unused
      BoundaryType        type;
      std::array<bool, 3> components;
      std::string         function; ///< muParser expressions in x,y,z,t

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check(const std::string &section) const;
      unsigned int
      n_function_components() const;
    };

    /// Heat conduction (subsection "heat").
    struct Heat
    {
      std::string  solver; ///< "explicit", "implicit" or "steady"
      double       end_time;
      double       time_step; ///< 0: automatic (explicit only)
      double       safety_factor;
      bool         sub_stepping;
      double       theta;
      std::string  initial_temperature; ///< function of x, y, z
      double       solver_tolerance;
      unsigned int output_interval; ///< steps between VTU snapshots (0: ends)
      unsigned int statistics_interval;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check() const;
    };

    enum class ThermalBoundaryType
    {
      none,
      temperature,
      convection,
      flux
    };

    /// One thermal boundary condition (subsection "thermal boundary
    /// conditions/bc N").
    struct ThermalBoundary
    {
      int                 boundary_id;
      ThermalBoundaryType type;
      std::string         function;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check(const std::string &section) const;
      unsigned int
      n_function_components() const
      {
        return type == ThermalBoundaryType::convection ? 2 : 1;
      }
    };

    /// The thermo-mechanical coupled step of Fig. 8 (subsection "coupling").
    struct Coupling
    {
      bool         reference_is_initial; ///< Delta T from the initial field
      double       reference_temperature;
      unsigned int mechanical_steps;  ///< per coupled step (at most)
      double       kinetic_tolerance; ///< 0: always run all the steps
      unsigned int check_interval;
      unsigned int output_interval; ///< coupled steps between VTU snapshots

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
    };

    /// Named points where fields are recorded (subsection "monitors").
    struct Monitors
    {
      std::vector<std::string>      names;
      std::vector<dealii::Point<3>> points;
      unsigned int                  interval;
      bool                          cylindrical = false;
      dealii::Point<3>              axis_point;
      dealii::Tensor<1, 3>          axis_direction;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
    };

    /// Output (subsection "output").
    struct Output
    {
      std::string  directory;
      double       vtu_interval;        ///< s; 0: first and last step only
      unsigned int statistics_interval; ///< steps
      double       progress_interval;   ///< wall-clock seconds

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check() const;
    };

    constexpr unsigned int max_materials  = 8;
    constexpr unsigned int max_boundaries = 12;

    /// All parameters of a run.
    struct All
    {
      Mesh                         mesh;
      Time                         time;
      Mechanics                    mechanics;
      Contact                      contact;
      std::vector<Material>        materials; ///< indexed by material id
      std::vector<Boundary>        boundaries;
      Output                       output;
      unsigned int                 n_threads;
      std::string                  physics; ///< "mechanical" or "thermal"
      Coupling                     coupling;
      Heat                         heat;
      std::vector<ThermalBoundary> thermal_boundaries;
      Monitors                     monitors;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm,
                       const std::string        &input_directory);
      void
      check() const;

      /// Read, parse and check a .prm file (throws InputError).
      static All
      from_file(const std::string &file_name);
      /// Parse and check .prm text (tests; relative paths to @p directory).
      static All
      from_string(const std::string &text, const std::string &directory = ".");
    };
  } // namespace Parameters
} // namespace fdem

#endif
