#ifndef fdem_source_simulator_steppers_h
#define fdem_source_simulator_steppers_h

// The steppers of the run loop (Simulator::run_loop): what one physics
// does in a step and what it writes. Internal to the simulator.

#include <fdem/base/wall_clock.h>
#include <fdem/coupling/coupled_step.h>
#include <fdem/mechanics/explicit_solver.h>
#include <fdem/output/output_writer.h>
#include <fdem/simulator/parameters.h>
#include <fdem/thermal/heat_solver.h>

#include <iosfwd>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace fdem
{
  /// When snapshots fall due: every @p time_interval of simulated time
  /// (s) and/or every @p step_interval steps; 0 switches either off.
  class SnapshotSchedule
  {
  public:
    SnapshotSchedule(const double time_interval, const unsigned int steps)
      : time_interval(time_interval)
      , step_interval(steps)
    {
    }

    /// The first snapshot time by the time interval.
    double
    first_time() const
    {
      return time_interval;
    }

    /// Is a snapshot due after the step to @p time? @p next_time is the
    /// time of the next one by the time interval (part of the run's state).
    bool
    due(const double time, const unsigned long step, double &next_time) const
    {
      bool due = step_interval > 0 && step % step_interval == 0;
      if (time_interval > 0 && time >= next_time * (1 - 1e-12))
        {
          next_time += time_interval;
          due = true;
        }
      return due;
    }

  private:
    double       time_interval;
    unsigned int step_interval;
  };

  /**
   * What the run loop needs of a physics: how to take a step, when it is
   * done, what its statistics, monitors and snapshots are, and what its
   * progress line and summary say. One of three: the mechanics alone
   * (MechanicalStepper), the heat alone (HeatStepper) and the coupled
   * step of Fig. 8 (CoupledStepper); make_stepper() picks it.
   */
  class Stepper
  {
  public:
    Stepper(std::string      step_name,
            double           end_time,
            unsigned int     statistics_interval,
            unsigned int     monitor_interval,
            SnapshotSchedule snapshots)
      : step_name(std::move(step_name))
      , end_time(end_time)
      , statistics_interval(statistics_interval)
      , monitor_interval(monitor_interval)
      , snapshots(snapshots)
    {
    }
    virtual ~Stepper() = default;

    virtual void
    advance() = 0;
    virtual bool
    finished() const = 0;
    virtual double
    time() const = 0;
    virtual unsigned long
    step() const = 0;
    virtual void
    write_statistics() = 0;
    virtual void
    write_monitors() = 0;
    virtual void
    write_snapshot() = 0;
    /// Broken joints for the progress line (a physics without joints has
    /// none to show: has_breaks() false).
    virtual bool
    has_breaks() const
    {
      return false;
    }
    virtual unsigned int
    broken() const
    {
      return 0;
    }
    /// The "Done:" lines at the end.
    virtual void
    summary() = 0;
    /// The wall time of the parts of a step, for the closing summary.
    virtual std::vector<std::pair<std::string, double>>
    parts() const
    {
      return {};
    }
    /// What is said after the closing summary.
    virtual void
    after_loop()
    {
    }

    const std::string      step_name; ///< "step", "heat step", ...
    const double           end_time;
    const unsigned int     statistics_interval;
    const unsigned int     monitor_interval;
    const SnapshotSchedule snapshots;
  };

  /// What the steppers write to and read from.
  struct StepperContext
  {
    const Parameters::All &parameters;
    std::ostream          &log;
    OutputWriter          &output;
    ExplicitSolver        *mechanics; ///< null: no mechanics
    HeatSolver            *heat;      ///< null: no heat
    CoupledStep           *coupled;   ///< null: not coupled
    const FDEMModel       *model;     ///< the mechanics' model
    /// cracks that hinder heat: nodes split off, touching joints
    const CrackConduction *crack_conduction;
    unsigned long          n_vertex_nodes; ///< the thermal DoFs
  };

  /// The stepper of the run's physics (not for a steady heat solve alone,
  /// which takes no steps).
  std::unique_ptr<Stepper>
  make_stepper(const StepperContext &context);
} // namespace fdem

#endif
