// The run loop: one loop for every physics, driven by a stepper
// (steppers.h), with its output, progress lines, checkpoints and signals.
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <fdem/base/checkpoint.h>
#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>
#include <fdem/base/thread_balancer.h>
#include <fdem/discretization/local_model.h>
#include <fdem/output/output_writer.h>
#include <fdem/simulator/simulator.h>

#include "steppers.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <omp.h>

namespace fdem
{
  namespace
  {
    /// Set by the first SIGTERM or SIGINT; the loop then finishes its step,
    /// writes a checkpoint and stops. A second signal ends the run at once.
    volatile std::sig_atomic_t stop_signal = 0;

    extern "C" void
    on_stop_signal(const int signal)
    {
      if (stop_signal != 0)
        std::_Exit(128 + signal);
      stop_signal = signal;
    }

  } // namespace

  void
  Simulator::run_loop(Stepper &p)
  {
    const double start         = wall_seconds();
    double       last_progress = start;
    auto         progress      = [&]() {
      const double now      = wall_seconds();
      last_progress         = now;
      const double fraction = p.finished() ? 1 : p.time() / p.end_time;
      const double eta =
        fraction > 0 ? (now - start) * (1 - fraction) / fraction : 0;
      log << p.step_name << " " << p.step() << ", t = " << std::setprecision(4)
          << p.time() << " s (" << std::fixed << std::setprecision(1)
          << 100 * fraction << "%)";
      if (p.has_breaks())
        log << ", broken joints " << p.broken();
      log << ", wall " << now - start << " s, ETA " << eta << " s"
          << std::defaultfloat << std::setprecision(6) << std::endl;
    };
    // the wall time of the output, added to the part "output" of the step
    double     output_time = 0;
    const auto write       = [&output_time](const std::function<void()> &w) {
      const double t0 = wall_seconds();
      w();
      output_time += wall_seconds() - t0;
    };
    // what was written after which step (nothing is written twice) is part
    // of the run's state, as is the next snapshot time
    auto &l = loop;
    if (l.n_steps == 0)
      {
        l.next_snapshot_time = p.snapshots.first_time();
        write([&p]() { p.write_statistics(); });
        write([&p]() { p.write_monitors(); });
        write([&p]() { p.write_snapshot(); });
      }
    double last_checkpoint = start;
    keep_last_good(p.step());
    try
      {
        steps(p, progress, write, last_checkpoint, last_progress);
      }
    catch (const InstabilityError &e)
      {
        throw InstabilityError(std::string(e.what()) + write_last_good());
      }
    // the last state, once
    if (l.statistics_at != l.n_steps)
      write([&p]() { p.write_statistics(); });
    if (l.monitors_at != l.n_steps)
      write([&p]() { p.write_monitors(); });
    if (l.snapshot_at != l.n_steps)
      write([&p]() { p.write_snapshot(); });
    progress();
    auto parts = p.parts();
    parts.emplace_back("output", output_time);
    p.summary();
    log << "Wall time " << wall_seconds() - start << " s";
    for (unsigned int i = 0; i < parts.size(); ++i)
      log << (i == 0 ? ": " : ", ") << parts[i].first << " " << parts[i].second
          << " s";
    if (parameters.n_threads > 1)
      log << "; " << parameters.n_threads << " threads in "
          << std::lround(100 * thread_share)
          << "% of the steps, 1 in the others (the faster, as measured)";
    if (explicit_solver &&
        explicit_solver->tet_thread_shares().shares().size() > 1)
      {
        std::ostringstream shares;
        shares << std::fixed << std::setprecision(2);
        for (const double s : explicit_solver->tet_thread_shares().shares())
          shares << " " << s;
        log << "; the threads' shares of the tets" << shares.str();
      }
    log << std::endl;
  }

  void
  Simulator::steps(Stepper                                          &p,
                   const std::function<void()>                      &progress,
                   const std::function<void(std::function<void()>)> &write,
                   double &last_checkpoint,
                   double &last_progress)
  {
    auto          &l  = loop;
    const auto    &cp = parameters.checkpoint;
    ThreadBalancer threads(parameters.n_threads);
    const bool     processes = n_processes() > 1;
    while (!p.finished())
      {
        threads.before_step();
        p.advance();
        threads.after_step();
        ++l.n_steps;
        const unsigned long step = p.step();
        const double        now  = wall_seconds();
        // what process 0's clock says and a signal to any process are
        // decided together, so that every process takes the same path
        int stop       = stop_signal;
        int checkpoint = (cp.interval > 0 && step % cp.interval == 0) ||
                         (cp.wall_interval > 0 &&
                          now - last_checkpoint > 60 * cp.wall_interval);
        if (processes) // one reduction: a signal anywhere, process 0's clock
          {
            int flags[2] = {stop, this_process() == 0 ? checkpoint : 0};
            MPI_Allreduce(
              MPI_IN_PLACE, flags, 2, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
            stop       = flags[0];
            checkpoint = flags[1];
          }
        const bool statistics = step % p.statistics_interval == 0;
        const bool monitors   = step % p.monitor_interval == 0;
        const bool snapshot =
          p.snapshots.due(p.time(), step, l.next_snapshot_time);
        // a checkpoint and a snapshot (VTU or HDF5) are written in pieces,
        // a statistics or monitor row summed from each process's part (the
        // recovered stress from the groups of its own nodes): none needs
        // the whole state, only the breaks merged
        if (statistics || monitors || snapshot)
          synchronize_rows();
        if (statistics)
          {
            write([&p]() { p.write_statistics(); });
            l.statistics_at = l.n_steps;
            keep_last_good(step);
          }
        if (monitors)
          {
            write([&p]() { p.write_monitors(); });
            l.monitors_at = l.n_steps;
          }
        if (snapshot)
          {
            write([&p]() { p.write_snapshot(); });
            l.snapshot_at = l.n_steps;
          }
        if (now - last_progress > parameters.output.progress_interval)
          progress();
        if (checkpoint || stop != 0)
          {
            write_checkpoint(step);
            last_checkpoint = wall_seconds();
          }
        if (stop != 0)
          {
            // the last statistics line, for a look at where it stopped
            if (l.statistics_at != l.n_steps)
              write([&p]() { p.write_statistics(); });
            progress();
            throw StoppedBySignal(
              std::string(stop == SIGINT ? "SIGINT" : "SIGTERM") + " after " +
              p.step_name + " " + std::to_string(step) +
              ": checkpoint written to '" + parameters.output.directory +
              "'; continue with 'fdem-tm3d " + "<case>.prm --resume'.");
          }
      }
    // the last rows and snapshot, like every other, need only the breaks
    // merged (each process keeps its part of the state)
    synchronize_rows();
    thread_share = threads.share_with_threads();
  }

  void
  Simulator::synchronize_rows()
  {
    // the heat's rows are summed from each process's nodes (totals())
    if (explicit_solver)
      explicit_solver->synchronize_breaks();
  }

  void
  Simulator::run_steady_heat()
  {
    auto &h = *heat_solver;
    output->write_heat_statistics(h);
    output->write_monitors(h.time, h.step, nullptr, &h);
    const unsigned int it = h.solve_steady();
    output->write_heat_statistics(h);
    output->write_monitors(h.time, h.step, nullptr, &h);
    output->write_snapshot(h.time, h.step, nullptr, nullptr, &h);
    log << "Steady state: " << it
        << " CG iterations; heat flow into the body (W):";
    const auto &q = h.boundary_flows();
    for (unsigned int b = 0; b < q.size(); ++b)
      if (parameters.thermal_boundaries[b].boundary_id >= 0)
        log << " bc " << b << " " << q[b] << ",";
    log << " net " << h.boundary_flow() << std::endl;
  }

  void
  Simulator::run(const bool resume)
  {
    setup(resume);
    stop_signal = 0;
    std::signal(SIGTERM, on_stop_signal);
    std::signal(SIGINT, on_stop_signal);
    if (heat_solver && !explicit_solver &&
        parameters.heat.solver == Parameters::HeatSolverType::steady)
      return run_steady_heat(); // no steps
    const auto stepper =
      make_stepper({parameters,
                    log,
                    *output,
                    explicit_solver.get(),
                    heat_solver.get(),
                    coupled_step.get(),
                    explicit_solver ? &model() : nullptr,
                    crack_conduction.get(),
                    thermal_dof_handler ? thermal_dof_handler->n_dofs() : 0});
    run_loop(*stepper);
    stepper->after_loop();
  }
} // namespace fdem
