#ifndef fdem_mechanics_explicit_solver_h
#define fdem_mechanics_explicit_solver_h

#include <fdem/contact/contact_solver.h>
#include <fdem/discretization/fdem_model.h>
#include <fdem/io/parameters.h>
#include <fdem/io/time_function.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace fdem
{
  /// A joint that broke: the numerical counterpart of an acoustic emission.
  struct BreakEvent
  {
    unsigned long step;         ///< mechanical step
    unsigned long coupled_step; ///< coupled step of Fig. 8 (0: none)
    double        time;
    unsigned int  joint;
    FailureMode   mode;
    Vec3          position; ///< centre of the joint's face
    /// elastic energy of a joint broken in compression, which the contact
    /// across it takes over (J); 0 for a break in tension
    double handed_to_contact = 0;
  };

  /// Energies of the mechanical system (J).
  struct Energies
  {
    double kinetic          = 0;
    double strain           = 0; ///< elastic energy of the tets
    double joint_elastic    = 0; ///< recoverable energy of intact joints
    double joint_dissipated = 0; ///< work on joints minus their elastic energy
    double boundary_work    = 0; ///< work of prescribed motions and loads
    double gravity_work     = 0; ///< work of gravity, m g . (x - X0)
    double damping          = 0; ///< work of the viscous and mass damping
    /// work done against the normal contact forces, plus the elastic
    /// energy of joints broken in compression handed over to contact
    double contact      = 0;
    double friction     = 0; ///< dissipated by contact friction
    double thermal_work = 0; ///< work of the thermal load (eq 26)
  };

  /**
   * Explicit central-difference solver of eq 1 and 13 with lumped masses:
   * tet forces (eq 9-10), joint forces with the cohesive law (eq 11-12,
   * Fig. 5), boundary conditions and gravity, mass-proportional damping.
   * The step runs over the model's flat arrays with OpenMP; each tet writes
   * only its own nodes and each joint only its own force buffer, which the
   * tets then gather, so results are bitwise the same for any thread count.
   */
  class ExplicitSolver
  {
  public:
    ExplicitSolver(FDEMModel &model, const Parameters::All &prm);
    ~ExplicitSolver();

    /// The largest stable step: P-wave speed, element heights, joint penalty.
    double
    stable_time_step() const
    {
      return critical_step;
    }

    /// Set the step; refuses one above the stable limit (InputError).
    void
    set_time_step(double dt);

    double
    time_step() const
    {
      return dt;
    }

    /// Advance by one step.
    void
    advance();

    /// Energies now (one pass over tets and joints).
    Energies
    energies() const;

    /// Throws InstabilityError if the state holds NaN or has run away.
    void
    check_stability() const;

    double        time = 0;
    unsigned long step = 0;
    /// The coupled step (Fig. 8) being run, recorded with each break.
    unsigned long coupled_step = 0;

    /// Every break so far, in the order of steps and joint numbers.
    std::vector<BreakEvent> events;
    /// Broken joints per mode (index: FailureMode).
    std::array<unsigned int, 5> broken_count = {{0, 0, 0, 0, 0}};

    /// The contact phase, or nullptr if contact is off.
    ContactSolver *
    contact()
    {
      return contact_solver.get();
    }
    const ContactSolver *
    contact() const
    {
      return contact_solver.get();
    }

    /// Total Cauchy stress of tet t now (tension positive), thermal part
    /// included.
    Mat3
    stress(unsigned int t) const;

    /// Change the loading between stages of a run: gravity (m/s^2) and the
    /// mass damping (1/s; it does not change the stable step).
    void
    set_gravity(const Vec3 &g)
    {
      gravity = g;
    }
    void
    set_mass_damping(const double eta)
    {
      mass_damping = eta;
    }

    /// Mean temperature of each tet minus its reference (eq 24-26); the
    /// thermal stress of eq 25 is applied from the next step on.
    void
    set_temperature_change(const std::vector<double> &dT);

  private:
    void
    add_thermal_stress(const unsigned int t, Mat3 &T) const
    {
      if (temperature_change.empty())
        return;
      const auto   m = model.material[t];
      const double s = thermal_stress(tet_materials[m],
                                      thermal_factor[m],
                                      temperature_change[t]);
      T[0] += s;
      T[4] += s;
      T[8] += s;
    }

    struct Constraint
    {
      std::uint32_t node;
      std::uint8_t  component;
      std::uint8_t  bc;
    };
    struct LoadedFace
    {
      std::uint32_t face; ///< index into model.boundary_faces
      std::uint8_t  bc;
    };

    void
    compute_stable_time_step(const Parameters::All &prm);
    void
    apply_constraints();
    void
    add_loads();

    FDEMModel               &model;
    std::vector<TetMaterial> tet_materials;
    std::vector<double>      thermal_factor;     ///< alpha per material
    std::vector<double>      temperature_change; ///< per tet, or empty
    /// Work of the thermal load: each tet's thermal forces are those of the
    /// isotropic stress s (eq 26), whose power is -s dV/dt; s is constant
    /// between two calls of set_temperature_change, so the work over that
    /// span is -s (V - V at the call), exactly.
    double              thermal_work = 0;
    std::vector<double> volume_at_load;
    double
                                               thermal_work_since_load() const;
    std::vector<JointLaw>                      joint_laws;
    Vec3                                       gravity;
    double                                     mass_damping;
    double                                     dt            = 0;
    double                                     critical_step = 0;
    double                                     domain_size   = 0;
    std::vector<Parameters::BoundaryType>      bc_type;
    std::vector<std::unique_ptr<TimeFunction>> bc_function;
    std::vector<Constraint>                    constraints;
    std::vector<LoadedFace>                    loaded_faces;
    double                                     boundary_work = 0;
    double                                     damping_work  = 0;
    double handed_to_contact = 0; ///< sum of BreakEvent::handed_to_contact
    static constexpr int block_size = 2048;
    std::vector<double>  tet_block_power, node_block_power;
    /// values of the spatially uniform boundary functions in this step
    std::vector<std::array<double, 3>>   uniform_values;
    std::vector<std::vector<BreakEvent>> thread_events;
    std::unique_ptr<ContactSolver>       contact_solver;
  };
} // namespace fdem

#endif
