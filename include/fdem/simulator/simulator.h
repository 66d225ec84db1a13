#ifndef fdem_simulator_simulator_h
#define fdem_simulator_simulator_h

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/grid/tria.h>

#include <fdem/base/checkpoint.h>
#include <fdem/coupling/coupled_step.h>
#include <fdem/coupling/crack_conduction.h>
#include <fdem/coupling/thermal_load.h>
#include <fdem/discretization/fdem_model.h>
#include <fdem/mechanics/explicit_solver.h>
#include <fdem/mesh/grains.h>
#include <fdem/simulator/parameters.h>
#include <fdem/thermal/heat_solver.h>

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>

namespace dealii
{
  template <int dim, int spacedim>
  class FESystem;
  template <int dim, int spacedim>
  class FiniteElement;
} // namespace dealii

namespace fdem
{
  class OutputWriter;
  class Stepper;
  struct LocalModel;

  /**
   * The mechanics of this process's part of the mesh @p local as a run
   * sets them up from @p prm: the materials' masses and joint laws
   * (FDEMModel::assign_materials; a grain structure, model.grain, set
   * before), the contact if enabled, and the solver on the processes of
   * @p comm.
   */
  std::unique_ptr<ExplicitSolver>
  make_mechanics(LocalModel &local, const Parameters::All &prm, MPI_Comm comm);

  /**
   * The top-level program: builds the mesh and the modules the physics
   * needs, then runs the time loop and writes the output. run() picks the
   * stepper of the physics (mechanical, thermal, coupled: steppers.h) and
   * runs the one loop: a step, the output that falls due, a progress line,
   * and at the end the last state and a summary. Tests call setup() and
   * then drive the modules or the pieces of the coupled step themselves.
   *
   * Its files: simulator.cc (the set-up), run.cc (the loop), steppers.cc
   * (the physics' steps and rows), checkpoint_restart.cc (the state,
   * checkpoints and resume), summaries.cc (what a run says at its start).
   */
  class Simulator
  {
  public:
    explicit Simulator(const Parameters::All &prm, std::ostream &log);
    ~Simulator();

    /// Mesh, DoFs, FDEM topology, solvers, output; prints the summary.
    /// With @p resume, the state of the newest valid checkpoint in the
    /// output folder is restored (InputError if there is none, or if it was
    /// written on another mesh or with other parameters).
    void
    setup(bool resume = false);

    /// setup() and the time loop to the end. SIGTERM or SIGINT finish the
    /// step, write a checkpoint and throw StoppedBySignal.
    void
    run(bool resume = false);

    /// Write the checkpoint after @p step into the output folder, as the
    /// run loop does (collective: with processes, each writes its part).
    void
    write_checkpoint(std::uint64_t step);

    /// The mechanics' model: this process's part's (one process: the
    /// whole mesh's).
    FDEMModel &
    model();
    const FDEMModel &
    model() const;
    ExplicitSolver &
    solver()
    {
      return *explicit_solver;
    }
    HeatSolver &
    heat()
    {
      return *heat_solver;
    }
    const GrainStructure &
    grain_structure() const
    {
      return grains;
    }

    /// The coupled step of Fig. 8 in its pieces: the thermal load from the
    /// temperatures now, then the mechanical steps (returns how many ran).
    void
    update_thermal_load();
    unsigned int
    relax_mechanics();

  private:
    /// Refuses a run of more steps than could ever end.
    void
    check_step_count() const;
    void
    print_summary() const;
    void
    print_thermal_summary() const;
    /// On a part of the mesh: its tets by process (the mechanics' or,
    /// with the heat alone, heat_partition).
    const TetRanges &
    part_tets() const;
    /// The parts of setup(): the output folder; the mesh and the grains
    /// (returns how many material ids the mesh has); the mechanics, the
    /// heat, the coupling of the two and the output.
    void
    set_up_output_folder();
    unsigned int
    set_up_mesh();
    void
    set_up_mechanics();
    void
    set_up_heat();
    void
    set_up_coupling();
    void
    set_up_output(bool resume);
    /// The steady temperature of a heat-only run, in one solve.
    void
    run_steady_heat();
    void
    run_loop(Stepper &stepping);
    /// The steps of run_loop, with its output and checkpoints.
    void
    steps(Stepper                                          &stepping,
          const std::function<void()>                      &progress,
          const std::function<void(std::function<void()>)> &write,
          double                                           &last_checkpoint,
          double                                           &last_progress);
    /// What a statistics or monitor row or a snapshot in pieces reads
    /// besides what each process sums or writes of its own part: the
    /// breaks.
    void
    synchronize_rows();
    /// Keep a copy of the state after @p step (checked as stable) in memory.
    void
    keep_last_good(std::uint64_t step);
    /// After an instability: write the kept state as a checkpoint and as
    /// last_good_state.vtu; returns the sentence that says where.
    std::string
    write_last_good();

    /// Save or restore the whole state of the run.
    void
    state(Checkpoint &c);
    /// Save or restore the solvers' part of it (mechanics, heat).
    void
    solvers_state(Checkpoint &c);
    void
    load_checkpoint();

    /// The counters of the run loop (part of the checkpoint).
    struct LoopState
    {
      std::uint64_t n_steps = 0; ///< steps of this run, resumed ones included
      /// after which step statistics, monitors and a snapshot were written
      std::uint64_t statistics_at = 0, monitors_at = 0, snapshot_at = 0;
      double        next_snapshot_time = 0;
      /// the coupled loop's counters (coupled runs)
      CoupledStep::Counters coupled;
    };
    LoopState   loop;
    std::string mesh_hash;
    /// the grains laid over the mesh (empty without 'grains')
    GrainStructure grains;

    Parameters::All parameters;
    std::ostream   &log;
    /// this process's part of the mesh (one process: the whole mesh),
    /// whose model the mechanics run on
    std::unique_ptr<LocalModel> local_model;
    /// the part's tets by process when no mechanics has them (the heat
    /// alone on a part, whose LocalModel then has no FDEMModel)
    std::unique_ptr<TetRanges>                   heat_partition;
    std::unique_ptr<ExplicitSolver>              explicit_solver;
    std::unique_ptr<OutputWriter>                output;
    std::unique_ptr<dealii::FiniteElement<3, 3>> thermal_fe;
    std::unique_ptr<dealii::DoFHandler<3>>       thermal_dof_handler;
    std::unique_ptr<HeatSolver>                  heat_solver;
    std::unique_ptr<ThermalLoad>                 thermal_load;
    std::unique_ptr<CrackConduction>             crack_conduction;
    /// the coupled step of Fig. 8 (coupled runs)
    std::unique_ptr<CoupledStep> coupled_step;
    std::unique_ptr<Checkpoint>  last_good;
    std::uint64_t                last_good_step = 0;
    /// the share of the steps the thread balancer ran with threads
    double thread_share = 1;
  };
} // namespace fdem

#endif
