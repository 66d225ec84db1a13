// OutputWriter: the rows of the CSV files (statistics.csv, breaks.csv,
// heat.csv, coupled.csv; monitors.csv through MonitorWriter) and the
// output's state in a checkpoint.

#include <fdem/base/exceptions.h>
#include <fdem/output/output_writer.h>

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <sstream>

namespace fdem
{
  void
  OutputWriter::write_monitors(const double          time,
                               const unsigned long   step,
                               const ExplicitSolver *solver,
                               const HeatSolver     *heat)
  {
    monitor_writer->write(time, step, solver, heat); // collective
  }

  void
  OutputWriter::write_coupled_step(const unsigned long   coupled_step,
                                   const double          time,
                                   const unsigned int    mechanical_steps,
                                   const double          kinetic_ratio,
                                   const unsigned int    softening,
                                   const ExplicitSolver &solver)
  {
    if (!active)
      return;
    const auto &b = solver.broken_count;
    coupled_statistics << coupled_step << ',' << time << ',' << mechanical_steps
                       << ',' << kinetic_ratio << ',' << solver.time_step()
                       << ',' << solver.time << ',' << b[1] + b[2] + b[3] << ','
                       << softening << '\n';
  }

  void
  OutputWriter::write_statistics(const ExplicitSolver &solver)
  {
    // with processes: every process takes part in the sums
    ContactStatistics cs;
    const Energies    e = solver.energies(&cs);
    if (!active)
      return;
    const auto &b = solver.broken_count;
    statistics << solver.time << ',' << solver.step << ',' << e.kinetic << ','
               << e.strain << ',' << e.joint_elastic << ','
               << e.joint_dissipated << ',' << e.damping << ','
               << e.boundary_work << ',' << e.gravity_work << ','
               << b[1] + b[2] + b[3] << ',' << b[1] << ',' << b[2] << ','
               << b[3] << ',' << e.contact << ',' << e.friction;
    if (solver.contact())
      {
        statistics << ',' << cs.candidate_pairs << ',' << cs.active_pairs << ','
                   << cs.total_normal_force << ',' << cs.detections;
      }
    else
      statistics << ",0,0,0,0";
    statistics << ',' << e.thermal_work;
    if (solver.mass_scaled())
      statistics << ',' << solver.added_mass_fraction();
    statistics << '\n';
    statistics.flush();
  }

  void
  OutputWriter::write_new_events(const ExplicitSolver &solver)
  {
    if (!active)
      return;
    static const char *names[] = {"intact", "I", "II", "I-II"};
    for (; events_written < solver.breaks().size(); ++events_written)
      {
        const auto &e = solver.breaks()[events_written];
        breaks << e.step << ',' << e.coupled_step << ',' << e.time << ','
               << e.joint << ',' << names[static_cast<unsigned int>(e.mode)]
               << ',' << e.position[0] << ',' << e.position[1] << ','
               << e.position[2] << ',' << e.tensile_strength << ','
               << e.grain_boundary << '\n';
      }
    breaks.flush();
  }

  void
  OutputWriter::write_heat_statistics(const HeatSolver &heat)
  {
    const HeatSolver::Totals q = heat.totals(); // collective in pieces
    if (!active)
      return;
    heat_statistics << heat.time << ',' << heat.step << ',' << q.min_temperature
                    << ',' << q.max_temperature << ',' << q.stored << ','
                    << q.boundary << ',' << q.flow << '\n';
    heat_statistics.flush();
  }

  namespace
  {
    /// Save the length of a CSV file now, or cut it back to the saved
    /// length and append from there.
    void
    csv_state(Checkpoint        &c,
              const std::string &name,
              std::ofstream     &file,
              const std::string &path,
              const int          precision)
    {
      std::uint64_t length = 0;
      if (c.writing() && file.is_open())
        {
          file.flush();
          length = static_cast<std::uint64_t>(file.tellp());
        }
      c.item("output." + name, length);
      if (c.reading() && file.is_open())
        {
          file.close();
          if (!std::filesystem::exists(path) ||
              std::filesystem::file_size(path) < length)
            throw InputError("Cannot resume: '" + path +
                             "' is shorter than at the checkpoint (was the "
                             "output folder changed?).");
          std::filesystem::resize_file(path, length);
          file.open(path, std::ios::app);
          file << std::setprecision(precision);
        }
    }

    void
    records_state(Checkpoint                                  &c,
                  const std::string                           &name,
                  std::vector<std::pair<double, std::string>> &records)
    {
      std::vector<double> times;
      std::string         names;
      for (const auto &r : records)
        {
          times.push_back(r.first);
          names += r.second + "\n";
        }
      c.item("output." + name + ".times", times);
      c.item("output." + name + ".files", names);
      if (c.reading())
        {
          records.clear();
          std::istringstream in(names);
          std::string        file;
          for (unsigned int i = 0; std::getline(in, file); ++i)
            records.emplace_back(times.at(i), file);
        }
    }
  } // namespace

  void
  OutputWriter::state(Checkpoint &c)
  {
    // every process numbers its pieces of the snapshots
    c.item("output.snapshot", snapshot);
    if (!active)
      return;
    const std::string d = output_directory + "/";
    csv_state(c, "statistics", statistics, d + "statistics.csv", 12);
    csv_state(c, "breaks", breaks, d + "breaks.csv", 12);
    csv_state(c, "heat", heat_statistics, d + "heat.csv", 12);
    csv_state(c, "coupled", coupled_statistics, d + "coupled.csv", 10);
    csv_state(c, "monitors", monitor_writer->file(), d + "monitors.csv", 12);
    records_state(c, "solution", solution_records);
    records_state(c, "cracks", crack_records);
    for (auto *entries : {&solution_xdmf, &crack_xdmf})
      {
        // the XDMF entries, one per line (their text has no '\x1e')
        std::string joined;
        for (const auto &e : *entries)
          joined += e + '\x1e';
        c.item(entries == &solution_xdmf ? "output.solution.xdmf" :
                                           "output.cracks.xdmf",
               joined);
        if (c.reading())
          {
            entries->clear();
            std::istringstream in(joined);
            std::string        e;
            while (std::getline(in, e, '\x1e'))
              entries->push_back(e);
          }
      }
    std::uint64_t events = events_written;
    c.item("output.events_written", events);
    if (c.reading())
      {
        events_written = events;
        // the snapshots up to the checkpoint, and no later ones
        write_pvd_records();
        for (const auto &f : std::filesystem::directory_iterator(d))
          {
            const std::string n   = f.path().stem().string();
            const std::string ext = f.path().extension().string();
            // solution_NNNNN.vtu / .pvtu / .h5, a piece solution_NNNNN.RRRR.vtu
            for (const std::string prefix : {"solution_", "cracks_"})
              if (n.rfind(prefix, 0) == 0 &&
                  (n.size() == prefix.size() + 5 ||
                   (n.size() == prefix.size() + 10 &&
                    n[prefix.size() + 5] == '.')) &&
                  (ext == ".vtu" || ext == ".pvtu" || ext == ".h5") &&
                  std::all_of(n.begin() + prefix.size(),
                              n.begin() + prefix.size() + 5,
                              [](const char ch) {
                                return ch >= '0' && ch <= '9';
                              }) &&
                  std::stoul(n.substr(prefix.size(), 5)) >= snapshot)
                std::filesystem::remove(f.path());
          }
      }
  }
} // namespace fdem
