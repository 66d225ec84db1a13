#ifndef fdem_mechanics_parameters_h
#define fdem_mechanics_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/tensor.h>

#include <fdem/mechanics/cohesive_law.h>
#include <fdem/mechanics/tet_kernels.h>

#include <array>
#include <string>

namespace fdem
{
  namespace Parameters
  {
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

    /// Global mechanical settings (subsection "mechanics").
    struct Mechanics
    {
      dealii::Tensor<1, 3> gravity;
      double               mass_damping; ///< 1/s
      SofteningLaw         softening_law;
      /// the step without the contact stiffness; mass added at the nodes of
      /// faces that can touch where their stable step needs it
      bool mass_scaling;
      /// joints between tets of different materials start broken
      bool broken_material_interfaces;
      /// seed of the Weibull-distributed joint strengths
      unsigned int strength_seed;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      /// The check against the contact: mass scaling needs @p contact.
      void
      check(bool contact) const;
    };

    /// How the tets of a material move.
    enum class Motion
    {
      free,     ///< by the equations of motion
      fixed,    ///< every node held
      velocity, ///< every node moved with a prescribed velocity (a platen)
    };

    /// The mechanics' entries of a material block (subsection "material N"):
    /// the elastic tet, the joints' cohesive law and the motion.
    struct MechanicalMaterial
    {
      double youngs_modulus, poissons_ratio, viscous_damping;
      double tensile_strength, cohesion, internal_friction_angle, energy_mode_I,
        energy_mode_II, fracture_penalty;
      /// > 0: the joints' strengths are Weibull draws with these scales
      double      weibull_modulus;
      Motion      motion;
      std::string velocity; ///< 3 expressions in x,y,z,t for Motion::velocity
      /// f(T) of E(T) = E f(T), 0 < f <= 1 ("1": constant)
      std::string modulus_factor;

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

    /**
     * The cohesive law of the joints between two grains (subsection
     * "grains"): its own strengths and fracture energies; the penalty, the
     * softening curve and the elastic constants are those of the weaker
     * mineral of the two.
     */
    struct GrainBoundary
    {
      double tensile_strength, cohesion, internal_friction_angle, energy_mode_I,
        energy_mode_II, weibull_modulus;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check() const;

      /// The law of a grain boundary next to @p mineral.
      JointLaw
      joint_law(const MechanicalMaterial &mineral, SofteningLaw law) const;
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

    /**
     * The kinds of mechanical boundary condition by name: the one table
     * that the parameter file's 'type' (its names and help) and
     * BoundaryConditions (what a kind acts on) read. A new kind is an
     * entry here and its action in BoundaryConditions.
     */
    struct BoundaryKind
    {
      /// What the kind acts on.
      enum class Acts
      {
        nothing,
        components, ///< the chosen components of the faces' nodes
        faces       ///< a load on the faces
      };
      BoundaryType type;
      const char  *name;
      Acts         acts;
      /// components of its function (0: it has none)
      unsigned int n_components;
      const char  *help;
    };
    /// Every kind, in the order of BoundaryType.
    const std::vector<BoundaryKind> &
    boundary_kinds();
    /// The kind of @p type.
    const BoundaryKind &
    boundary_kind(BoundaryType type);

    /// One boundary condition (subsection "boundary conditions/bc N").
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
  } // namespace Parameters
} // namespace fdem

#endif
