// A run's state: written as checkpoints, kept in memory as the last good
// state, and read back by --resume.
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <fdem/base/checkpoint.h>
#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>
#include <fdem/base/parameter_tools.h>
#include <fdem/discretization/local_model.h>
#include <fdem/output/output_writer.h>
#include <fdem/simulator/simulator.h>

#include "steppers.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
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
    /// The checkpoint after @p step in @p dir: checkpoint_NNNNNNNNN.h5.
    std::string
    checkpoint_name(const std::string &dir, const std::uint64_t step)
    {
      std::ostringstream name;
      name << dir << "/checkpoint_" << std::setw(9) << std::setfill('0') << step
           << ".h5";
      return name.str();
    }

    /// The checkpoint files in @p dir, oldest first (by their step numbers,
    /// also past the nine digits of the names).
    std::vector<std::string>
    checkpoint_files(const std::string &dir)
    {
      namespace fs = std::filesystem;
      std::vector<std::pair<std::uint64_t, std::string>> found;
      if (fs::is_directory(dir))
        for (const auto &f : fs::directory_iterator(dir))
          {
            const std::string n = f.path().stem().string();
            if (n.rfind("checkpoint_", 0) == 0 && f.path().extension() == ".h5")
              found.emplace_back(std::stoull(n.substr(11)), f.path().string());
          }
      std::sort(found.begin(), found.end());
      std::vector<std::string> files;
      for (const auto &f : found)
        files.push_back(f.second);
      return files;
    }

    /// The parameters in effect without the entries a resumed run may
    /// change: end times, step limit, threads, progress, checkpoints and
    /// whether the mesh is distributed; one 'path/entry = value' line each.
    std::string
    resumable_parameters(const std::string &in_effect)
    {
      std::string out;
      for (const auto &[entry, value] : Parameters::entries_of(in_effect))
        if (entry.rfind("checkpoint/", 0) != 0 &&
            entry != "number of threads" && entry != "mesh/distributed" &&
            entry != "time/end time" &&
            entry != "time/maximum number of steps" &&
            entry != "heat/end time" && entry != "output/progress interval")
          out += entry + " = " + value + "\n";
      return out;
    }
  } // namespace

  void
  Simulator::keep_last_good(const std::uint64_t step)
  {
    last_good        = std::make_unique<Checkpoint>();
    last_good_step   = step;
    std::string mesh = mesh_hash, prm = parameters.parameters_in_effect;
    last_good->item("run.mesh", mesh);
    last_good->item("run.parameters", prm);
    // with processes: each keeps its own part, written in pieces if it is
    // ever written (write_last_good)
    last_good->set_in_pieces(n_processes() > 1);
    state(*last_good);
  }

  std::string
  Simulator::write_last_good()
  {
    if (!last_good)
      return "";
    const std::string  dir  = parameters.output.directory;
    const std::string  file = checkpoint_name(dir, last_good_step);
    std::ostringstream m;
    try
      {
        // each process its part (collective)
        last_good->write(file, MPI_COMM_WORLD);
        // the solvers back to that state (not the output: its files
        // stay): each process reads its part back from the file (as a
        // resume does: the state in memory is the own items only) and
        // writes its piece of the snapshot
        last_good.reset();
        Checkpoint c = Checkpoint::read(file, MPI_COMM_WORLD);
        solvers_state(c);
        const double t =
          heat_solver ? heat_solver->time : explicit_solver->time;
        output->write_last_good_state(t,
                                      last_good_step,
                                      explicit_solver ? &model() : nullptr,
                                      explicit_solver.get(),
                                      heat_solver.get());
        m << " The last good state (step " << last_good_step << ", t = " << t
          << " s) is in '" << dir << "/last_good_state."
          << (n_processes() > 1 ? "pvtu" : "vtu")
          << "' and, to resume from, in '" << file << "'.";
      }
    catch (const std::exception &e)
      {
        m << " (The last good state could not be written: " << e.what() << ")";
      }
    last_good.reset();
    return m.str();
  }

  void
  Simulator::state(Checkpoint &c)
  {
    c.item("run.n_steps", loop.n_steps);
    c.item("run.statistics_at", loop.statistics_at);
    c.item("run.monitors_at", loop.monitors_at);
    c.item("run.snapshot_at", loop.snapshot_at);
    c.item("run.next_snapshot_time", loop.next_snapshot_time);
    c.item("run.n_mech_total", loop.coupled.n_mech_total);
    c.item("run.n_mech_last", loop.coupled.n_mech_last);
    c.item("run.n_coupled", loop.coupled.n_coupled);
    c.item("run.last_kinetic_ratio", loop.coupled.last_kinetic_ratio);
    c.item("run.settled_for", loop.coupled.settled_for);
    c.item("run.broken_seen", loop.coupled.broken_seen);
    c.item("run.settled", loop.coupled.settled);
    solvers_state(c);
    output->state(c);
  }

  void
  Simulator::solvers_state(Checkpoint &c)
  {
    if (explicit_solver)
      explicit_solver->state(c);
    if (heat_solver)
      heat_solver->state(c);
  }

  void
  Simulator::write_checkpoint(const std::uint64_t step)
  {
    // never a checkpoint of an unstable state
    if (explicit_solver)
      explicit_solver->check_stability();
    if (heat_solver)
      heat_solver->check_finite();
    const double start = wall_seconds();
    Checkpoint   c;
    std::string  mesh = mesh_hash, prm = parameters.parameters_in_effect;
    c.item("run.mesh", mesh);
    c.item("run.parameters", prm);
    // with processes, each writes its own part (parallel HDF5); the
    // breaks are merged first (every process writes them)
    synchronize_rows();
    c.set_in_pieces(n_processes() > 1);
    state(c);
    namespace fs           = std::filesystem;
    const std::string dir  = parameters.output.directory;
    const std::string name = checkpoint_name(dir, step);
    c.write(name, MPI_COMM_WORLD);
    if (this_process() != 0)
      return;
    // keep the newest ones
    const auto all = checkpoint_files(dir);
    for (std::size_t i = 0; i + parameters.checkpoint.keep < all.size(); ++i)
      fs::remove(all[i]);
    log << "Checkpoint '" << name << "': " << fs::file_size(name) / 1e6
        << " MB in " << wall_seconds() - start << " s" << std::endl;
  }

  void
  Simulator::load_checkpoint()
  {
    namespace fs                 = std::filesystem;
    const std::string        dir = parameters.output.directory;
    std::vector<std::string> all = checkpoint_files(dir);
    if (all.empty())
      throw InputError("--resume: there is no checkpoint in the output "
                       "folder '" +
                       dir +
                       "' (parameter 'output/directory'); set "
                       "'checkpoint/interval' to write them.");
    std::reverse(all.begin(), all.end());
    // the newest checkpoint that reads back whole
    std::unique_ptr<Checkpoint> c;
    for (const auto &file : all)
      try
        {
          c = std::make_unique<Checkpoint>(
            Checkpoint::read(file, MPI_COMM_WORLD));
          break;
        }
      catch (const InputError &e)
        {
          log << "Skipped: " << e.what() << std::endl;
        }
    if (!c)
      throw InputError("--resume: no checkpoint in '" + dir +
                       "' can be read (all damaged).");
    std::string mesh, prm;
    c->item("run.mesh", mesh);
    c->item("run.parameters", prm);
    if (mesh != mesh_hash)
      throw InputError("--resume: the checkpoint '" + c->file() +
                       "' was written on another mesh (" + mesh +
                       "; this run's mesh: " + mesh_hash + ").");
    const std::string was = resumable_parameters(prm),
                      now =
                        resumable_parameters(parameters.parameters_in_effect);
    if (was != now)
      {
        // name the first entry that differs
        std::istringstream a(was), b(now);
        std::string        la, lb;
        while (std::getline(a, la) && std::getline(b, lb) && la == lb)
          ;
        throw InputError("--resume: the checkpoint '" + c->file() +
                         "' was written with other parameters ('" + la +
                         "'; now '" + lb +
                         "'). Only end times, the step limit, threads, "
                         "progress, checkpoint entries and 'mesh/distributed' "
                         "may change.");
      }
    // Every check above is made by all processes alike. A read that fails
    // after the checksum passed (an I/O error, the file gone meanwhile) may
    // fail on one process only while the others wait for it in the
    // exchanges of state(): that process says why and ends them all.
    try
      {
        state(*c);
      }
    catch (const InputError &e)
      {
        if (n_processes() > 1)
          {
            std::cerr << "Input error on process " << this_process() << ": "
                      << e.what() << std::endl;
            MPI_Abort(MPI_COMM_WORLD, 1);
          }
        throw;
      }
    log << "Resumed from '" << c->file() << "' after step " << loop.n_steps
        << std::endl;
  }
} // namespace fdem
