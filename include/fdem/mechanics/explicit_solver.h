#ifndef fdem_mechanics_explicit_solver_h
#define fdem_mechanics_explicit_solver_h

#include <fdem/base/cell_fields.h>
#include <fdem/base/thread_balancer.h>
#include <fdem/contact/contact_solver.h>
#include <fdem/discretization/fdem_model.h>
#include <fdem/discretization/partition.h>
#include <fdem/mechanics/boundary_conditions.h>
#include <fdem/mechanics/cohesive_law.h>
#include <fdem/mechanics/parameters.h>
#include <fdem/mechanics/tet_kernels.h>

#include <array>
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
    /// the joint's tensile strength and whether it lies between two grains
    /// (for the output, which may not hold the joint)
    double tensile_strength = 0;
    bool   grain_boundary   = false;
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
   * With MPI each process runs the step on its share of the tets
   * (Partition), with the same bits for any number of processes.
   */
  /// The six components xx, yy, zz, xy, yz, xz of the symmetric part of
  /// the stress @p T and its largest principal value, in @p out.
  void
  stress_components(const Mat3 &T, double out[7]);

  /// Their names in a snapshot, with @p prefix ("" or "recovered_").
  std::vector<std::string>
  stress_component_names(const std::string &prefix);

  class ExplicitSolver
  {
  public:
    /**
     * The solver of this process's part of the mesh @p local (whose
     * model's masses and joint materials are set,
     * FDEMModel::assign_materials) with the materials' mechanical entries,
     * their densities and the boundary conditions, indexed by material id
     * and slot; @p contact is the contact phase, or nullptr without contact;
     * @p comm: the processes that share the work (Partition; one process:
     * one part, the whole mesh, with no ghosts).
     */
    ExplicitSolver(LocalModel                                        &local,
                   const Parameters::Time                            &time,
                   const Parameters::Mechanics                       &mechanics,
                   const std::vector<Parameters::MechanicalMaterial> &materials,
                   const std::vector<double>                         &density,
                   const std::vector<Parameters::Boundary> &boundaries,
                   std::unique_ptr<ContactSolver>           contact,
                   const Parameters::GrainBoundary *grain_boundary = nullptr,
                   MPI_Comm                         comm = MPI_COMM_SELF);
    ~ExplicitSolver();

    /// What this process computes of the model.
    const Partition &
    partition() const
    {
      return *parts;
    }

    /// With more than one process, the lighter exchange of a coupled step
    /// and of a statistics row: every process's breaks merged (and so
    /// every joint's state), what the heat and the crack conduction read.
    /// The damage stays with the processes that compute each joint.
    void
    synchronize_breaks();


    /// The largest stable step: P-wave speed, element heights, joint
    /// penalty and, without mass scaling, the contact stiffness of every
    /// face.
    double
    stable_time_step() const
    {
      return critical_step;
    }

    /// Each joint's tensile strength and cohesion from its law slot
    /// (model.joint_material): the law's, or Weibull draws of that scale.
    /// The constructor calls it; call it again after changing the slots.
    void
    assign_joint_strengths();

    /// How the threads share the step's loops over the tets and their
    /// nodes (ThreadShares: as the threads' measured speeds ask).
    const ThreadShares &
    tet_thread_shares() const
    {
      return tet_shares;
    }
    /// Fixed shares @p s of every loop, one per thread, which no longer
    /// follow the times (for tests: no result depends on them).
    void
    fix_thread_shares(const std::vector<double> &s)
    {
      tet_shares.fix(s);
      joint_shares.fix(s);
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

    /// Selective mass scaling is on (mechanics/mass scaling).
    bool
    mass_scaled() const
    {
      return mass_scaling;
    }

    /// The mass added by the mass scaling over the physical mass (0
    /// without it).
    double
    added_mass_fraction() const;

    /// With mass scaling: node @p n's stable step with its dynamic mass and
    /// the contact stiffness of its faces that can touch (at least the step
    /// over the safety factor where mass was added).
    double
    node_stable_step(unsigned int n) const;

    /// The nodal masses of the dynamics: the physical lumped masses, plus
    /// what the mass scaling added.
    const double *
    dynamic_mass() const
    {
      return mass_scaling ? scaled_mass.data() : model.mass.data();
    }

    /// Energies now (one pass over tets and joints), and with contact its
    /// statistics in @p contact. With processes: collective, from each
    /// process's own tets, joints and pairs (the whole state not needed);
    /// every sum is added in the order of the 64-tet blocks, the same bits
    /// for any number of processes.
    Energies
    energies(ContactStatistics *contact = nullptr) const;

    /// Whether any joint's damage grew since the last call (with
    /// processes: collective, each process looks at the joints it owns).
    bool
    damage_grew();
    /// The joints past their peak and not broken (with processes:
    /// collective, each counts the joints it owns).
    unsigned int
    softening_joints() const;

    /// The crack faces of the breaks: for each event, in order, the three
    /// midpoints of the joint's node pairs (9 doubles). With processes:
    /// collective, each from the owner of its joint (the whole state not
    /// needed).
    std::vector<double>
    crack_faces() const;

    /// Throws InstabilityError if the state holds NaN or has run away (with
    /// processes: collective, whole state not needed).
    void
    check_stability();

    double        time = 0;
    unsigned long step = 0;

    /// The coupled step (Fig. 8) being run from now on, recorded with each
    /// break (0: none).
    void
    start_coupled_step(const unsigned long n)
    {
      coupled_step = n;
    }

    /// Every break so far, in the order of steps and joint numbers (with
    /// processes: every process's, once merged, synchronize_breaks()).
    const std::vector<BreakEvent> &
    breaks() const
    {
      return events;
    }
    /// Broken joints per mode (index: FailureMode).
    std::array<unsigned int, 5> broken_count = {{0, 0, 0, 0, 0}};
    /// The joints broken in the run (modes I, II and I-II), and with
    /// @p pre_existing those broken from the start too.
    unsigned int
    n_broken(const bool pre_existing = false) const
    {
      return broken_count[1] + broken_count[2] + broken_count[3] +
             (pre_existing ? broken_count[4] : 0);
    }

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

    /// The mechanics' cell data of a snapshot, for the own tets of
    /// @p fields: the stress of each tet (stress_components()), its
    /// material id, the largest damage of the joints on its faces, its
    /// grain (with grains) and the weakest tensile strength on its faces
    /// (with sampled strengths).
    void
    cell_fields(CellFields &fields) const;

    /// The recovered nodal stress, per node (tet corner 4 t + v): the
    /// mean, weighted by the tets' volumes, of the stress of the tets
    /// bonded to the node at its mesh vertex (FDEMModel::bonded_roots), so
    /// continuous in intact rock and not averaged across a crack. With
    /// the breaks merged (synchronize_breaks()); collective: the values of
    /// this process's own nodes (the others' 0), with the bits of one
    /// process's; the stresses of the other processes' tets at its
    /// vertices travel point to point (Partition::vertex_halo).
    std::vector<Mat3>
    recovered_stress() const;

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

    /// The isotropic thermal stress of each tet (eq 25, Pa; the coupling's
    /// ThermalLoad computes it), applied from the next step on.
    void
    set_thermal_stress(const std::vector<double> &s);

    /// E(T) / E of each tet from now on. The strain energy at the present
    /// strain changes with the modulus; that change is counted with the
    /// thermal work, so the energy balance still closes.
    void
    set_modulus_factor(const std::vector<double> &f);

    /// Save or restore everything the next step reads: the model's state,
    /// time and counters, breaks, the thermal load and the energy
    /// accumulators, the boundary conditions' and the contact's state.
    void
    state(Checkpoint &c);

    /// Whether every joint writes its shear stress, opening and slip
    /// (FDEMModel::joint_shear_stress, joint_opening, joint_slip) at every
    /// step, those on the elastic path too; off (the default), only the
    /// joints off it do: nothing of the time loop or the output reads them,
    /// and leaving out their arithmetic and stores made
    /// the step 5-6% faster at 10^5-10^6 tets (doc/benchmark.md).
    void
    record_joint_diagnostics(const bool every_step)
    {
      joint_diagnostics = every_step;
    }

    /// Whether a step computes its tets and joints lanes at a time
    /// (advance_tets(), advance_elastic_joints(); the default), and with
    /// AVX-512 gathers and updates 8 nodes' or a tet's values as vectors,
    /// or each element and node alone (advance_tet(), advance_joint(), the
    /// one-value loops). Both give the same bits: the switch is there for
    /// the tests that show it.
    void
    compute_in_lanes(const bool on)
    {
      in_lanes = on;
    }

    /// The passes of advance(), in order on one process (with processes
    /// the joints and the gather come after the tets' ghost exchange).
    enum Pass : unsigned int
    {
      tets_pass,        ///< tet forces (eq 9-10) and gravity
      joints_pass,      ///< the joints (eq 11-12, Fig. 5)
      gather_pass,      ///< each tet adds its faces' joint forces
      contact_pass,     ///< contact, mass scaling's update, face loads
      update_pass,      ///< the central-difference update (eq 1, 13)
      constraints_pass, ///< constraints, the contact's end of step
      n_passes
    };
    static constexpr const char *pass_names[n_passes] =
      {"tets", "joints", "gather", "contact, loads", "update", "constraints"};

    /// Wall seconds advance() has spent in each pass since the solver was
    /// made (on the calling thread, around the threads' work).
    std::array<double, n_passes> pass_seconds = {};

    /// The bytes each pass reads and writes in a step of this process
    /// while every joint is intact and elastic (the elastic joints' path,
    /// without record_joint_diagnostics()):
    /// every array it touches counted once, a written one once more (the
    /// count of the stream triad: no write-allocate, no cache misses
    /// beyond one pass over each array). The contact's pass is not counted
    /// (0).
    std::array<double, n_passes>
    pass_bytes() const;

  private:
    void
    add_thermal_stress(const unsigned int t, Mat3 &T) const
    {
      if (thermal_stress_of_tet.empty())
        return;
      const double s = thermal_stress_of_tet[t];
      T[0] += s;
      T[4] += s;
      T[8] += s;
    }

    // The passes of advance() (Pass), each in the source file of its
    // stage: mechanics/tet_forces.cc, joint_forces.cc and update.cc.

    /// The tets' pass: each of this process's tets computes its forces
    /// (advance_tets(), advance_tet()) and writes its own 4 nodes; the
    /// viscous work per block of tets (tet_block_work).
    void
    compute_tet_forces();

    /// The joints' pass: each joint with a tet here (advance_elastic_joints(),
    /// advance_joint()) writes its own force buffer; the breaks found go to
    /// pending_events in joint order.
    void
    compute_joint_forces();

    /// Each tet t0 <= t < t1 adds the forces of the intact joints on its
    /// faces to its nodes, face by face (the same order for any thread
    /// count).
    void
    gather_joint_forces(int t0, int t1);

    /// The update's pass: the central-difference update with mass damping
    /// (eq 1, 13) of this process's nodes with the dynamic masses @p m; the
    /// damping work per block of nodes (node_block_work).
    void
    central_difference_update(const double *m);

    /// Whether a coordinate i0 <= i < i1 of a position or velocity is not
    /// finite or a node moved more than 10 domain sizes.
    bool
    ran_away(unsigned int i0, unsigned int i1) const;

    /// Elements a step evaluates side by side (base/lanes.h): 8 where a
    /// register holds 8 doubles (a build with AVX-512), else 4.
#if defined(__AVX512F__)
    static constexpr int lanes = 8;
#else
    static constexpr int lanes = 4;
#endif

    /// Tets a step evaluates side by side.
    static constexpr int tet_lanes = lanes;

    /// One tet's step: its stress (eq 9, with the thermal stress) and the
    /// forces on its nodes (eq 10) with gravity; returns its viscous power.
    double
    advance_tet(unsigned int t);

    /// advance_tet() for tets t .. t + tet_lanes - 1 at once (their viscous
    /// powers added to @p power in tet order), with the same bits for each;
    /// false, having changed nothing, if some of them are viscous and some
    /// are not.
    bool
    advance_tets(unsigned int t, double &power);

    /// Joints a step evaluates side by side.
    static constexpr int joint_lanes = lanes;

    /// One joint's step: kinematics, cohesive law, pair forces, work, its
    /// break into @p events (if @p report).
    void
    advance_joint(unsigned int             j,
                  const double            *x,
                  bool                     report,
                  std::vector<BreakEvent> &events);

    /// The step of joint_lanes intact joints @p j at once, if every one is
    /// undamaged, without plastic slip and stays inside its elastic range
    /// (most joints, most steps): the same bits as advance_joint() for each.
    /// Returns false, having changed nothing, if one is not.
    /// With @p diagnostics, their shear stress, opening and slip too
    /// (record_joint_diagnostics()); without, the compiler leaves out the
    /// slip's and the shear stress's arithmetic.
    template <bool diagnostics>
    bool
    advance_elastic_joints(const unsigned int *j, const double *x);

    void
    compute_stable_time_step(
      const std::vector<Parameters::MechanicalMaterial> &materials,
      const std::vector<double>                         &density);

    /// The stable step 2 / omega (sqrt(1 + xi^2) - xi), xi = omega r, of a
    /// node with the squared frequency bound @p omega2 and viscous ratio
    /// @p xi_rate = r = mu / M.
    static double
    damped_limit(double omega2, double xi_rate);

    /// Mass scaling: give the faces of the new contact candidates their
    /// contact stiffness and the nodes that then need it their mass.
    void
    update_mass_scaling();
    /// added_fraction from the masses now (collective on a part).
    void
    find_added_mass();

    /// The breaks found on this process since the last merge (of its own
    /// joints) join the list of every process's, in the order of steps and
    /// joints; returns whether there were any anywhere.
    bool
    merge_events();

    /// The recoverable energy of joint @p j (0 unless intact).
    double
    joint_elastic_energy(unsigned int j) const;

    /// Bring the ghost tets' positions up to date (with processes, after
    /// a step; collective): what a reader of both sides of a joint needs.
    void
    update_ghosts() const;

    FDEMModel               &model;
    bool                     joint_diagnostics = false;
    bool                     in_lanes          = true;
    std::vector<TetMaterial> tet_materials;
    std::vector<double>      thermal_stress_of_tet; ///< per tet, or empty
    /// E(T) / E per tet (young's modulus factor), or empty
    std::vector<double> modulus_factor;
    bool                modulus_varies = false; ///< some material has E(T)

    /// The elastic constants of tet t, with its E(T) factor.
    TetMaterial
    material_of(const unsigned int t) const
    {
      TetMaterial m = tet_materials[model.material[t]];
      if (!modulus_factor.empty())
        {
          m.two_mu_lame *= modulus_factor[t];
          m.three_kappa *= modulus_factor[t];
        }
      return m;
    }
    /// Work of the thermal load: each tet's thermal forces are those of the
    /// isotropic stress s (eq 26), whose power is -s dV/dt; s is constant
    /// between two calls of set_thermal_stress, so the work over that span
    /// is -s (V - V at the call), exactly.
    /// per block of Partition::block tets (each on one process)
    std::vector<double> thermal_block_work;
    std::vector<double> volume_at_load;
    /// the work since the last call of set_thermal_stress, per block of
    /// the tets t0 <= t < t1 (t0 at a block's start)
    std::vector<double>
    thermal_work_since_load(unsigned int t0, unsigned int t1) const;
    /// s (V - V_load) of tet t at the volume V: minus the work of its
    /// thermal stress s since the load was set (at the volume V_load)
    double
    thermal_load_work(const unsigned int t, const double V) const
    {
      return thermal_stress_of_tet[t] * (V - volume_at_load[t]);
    }
    std::vector<JointLaw>               joint_laws;
    std::vector<double>                 weibull_modulus; ///< per law slot
    unsigned int                        strength_seed = 0;
    Vec3                                gravity;
    double                              mass_damping;
    double                              dt            = 0;
    double                              critical_step = 0;
    double                              domain_size   = 0;
    std::unique_ptr<BoundaryConditions> bcs;
    /// damping work per block of Partition::block tets and 4 * block
    /// nodes (each block on one process), summed in block order when read;
    /// and what the mass scaling took, per block of nodes
    std::vector<double> tet_block_work, node_block_work, scaling_block_work;
    std::unique_ptr<Partition> parts;
    std::vector<BreakEvent>    pending_events;
    /// every break so far (breaks())
    std::vector<BreakEvent> events;
    /// the coupled step being run (start_coupled_step())
    unsigned long coupled_step = 0;
    /// each joint's damage at the last damage_grew()
    std::vector<double> damage_seen;
    double handed_to_contact = 0; ///< sum of BreakEvent::handed_to_contact
    /// Mass scaling: on; the dynamic masses; the squared highest frequency
    /// (with the physical mass) and viscous ratio mu / M of each node; the
    /// tet faces whose contact stiffness is counted; the detections seen.
    bool                mass_scaling = false;
    std::vector<double> scaled_mass;
    /// added_mass_fraction(), found when the masses change
    double                               added_fraction = 0;
    std::vector<double>                  node_omega2, node_xi_rate;
    std::vector<std::uint8_t>            face_touching;
    unsigned long                        seen_detections = 0;
    double                               safety_factor   = 1;
    std::vector<std::vector<BreakEvent>> thread_events;
    /// How the threads share the step's loops over tets (and their nodes)
    /// and over joints, by their measured speeds
    ThreadShares tet_shares, joint_shares;
    /// For each tet face with a joint: which of the tet's own nodes take
    /// the joint's pair forces 0, 1, 2 (2 bits each), so that the gather
    /// reads no node numbers
    std::vector<std::uint8_t> face_pair_vertices;
    /// the other processes' tets at this process's vertices, for the
    /// recovered stress in pieces (built at its first use)
    mutable std::unique_ptr<Partition::Halo> stress_halo;
    std::unique_ptr<ContactSolver>           contact_solver;
  };
} // namespace fdem

#endif
