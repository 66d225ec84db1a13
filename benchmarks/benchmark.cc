// Throughput of the explicit mechanical step: (tet + joint) updates per
// second on box meshes, single-threaded and on all cores, and the memory
// the time loop's arrays take per tet. Prints a Markdown table.
//
// A second table times the heat solvers: explicit node updates per second,
// one implicit (backward Euler) step and the steady solve, with their CG
// iterations.
//
// usage: benchmark [--tets N1,N2,...] [--steps S] [--repeat R]
//                  [--heat-tets N1,N2,...] [--contact-tets N1,N2,...]
//                  [--coupled on|off] [--order spatial|source]
//
// --order source keeps the mesh's own cell order (mesh/spatial order =
// false) instead of the Morton order. The stream triad measured in the same
// run gives the fraction of the memory bandwidth the step reaches, by two
// counts of the bytes: every array once per step, and each pass's own
// (ExplicitSolver::pass_bytes(), with the passes' times in a table).
//
// A contact table times the broad phase per tet and the contact forces per
// active pair on fragmented boxes, and the step of an intact body with
// contact off and on (--contact-tets 0 skips it).
//
// --mpi parts prints only the table of the processes' parts of the mesh
// (LocalModel); --mpi on prints only the distributed tables: run it as
// mpirun -np P benchmark --mpi on --tets ...; per box, the processes, the
// threads per process, the step's wall time (slowest process, median of the
// repeats), the ghost exchange per step (bytes and messages of the busiest
// process), the energies of a statistics row, a checkpoint, and each
// process's resident memory; then the contact of the
// fragmented boxes on the processes (pairs, detection, forces per step,
// the pairs' bytes and the memory of the largest process) and a detection
// after a break on the intact boxes.
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>

#include <fdem/base/parameter_tools.h>
#include <fdem/discretization/local_model.h>
#include <fdem/mesh/mesh.h>
#include <fdem/simulator/simulator.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <malloc.h>
#include <omp.h>

using namespace fdem;

namespace
{
  template <typename T>
  double
  bytes(const std::vector<T> &v)
  {
    return v.capacity() * sizeof(T);
  }

  double
  model_bytes(const FDEMModel &m)
  {
    return bytes(m.X0) + bytes(m.x) + bytes(m.v) + bytes(m.f) + bytes(m.mass) +
           bytes(m.dof) + bytes(m.reference_inverse) + bytes(m.volume0) +
           bytes(m.material) + bytes(m.face_joint) + bytes(m.joint_nodes) +
           bytes(m.joint_tets) + bytes(m.joint_size) + bytes(m.joint_area0) +
           bytes(m.joint_material) + bytes(m.joint_damage) +
           bytes(m.joint_normal_stress) + bytes(m.joint_shear_stress) +
           bytes(m.joint_opening) + bytes(m.joint_slip) + bytes(m.joint_work) +
           bytes(m.joint_delta) + bytes(m.joint_state) + bytes(m.joint_force) +
           bytes(m.boundary_faces);
  }

  /// The stream triad a = b + s c on arrays far larger than the caches,
  /// with @p threads threads: the best of 5, in bytes per second (3 arrays
  /// of 8-byte values moved per element, the write counted once).
  double
  stream_triad(const int threads)
  {
    const long          n = 1l << 25; // 256 MB per array
    std::vector<double> a(n), b(n, 1.), c(n, 2.);
    omp_set_num_threads(threads);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) // first touch by the threads that use them
      a[i] = 0, b[i] = 1, c[i] = 2;
    double best = 1e300;
    for (int r = 0; r < 5; ++r)
      {
        const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; ++i)
          a[i] = b[i] + 3. * c[i];
        best = std::min(best,
                        std::chrono::duration<double>(
                          std::chrono::steady_clock::now() - t0)
                          .count());
      }
    if (a[n / 2] != 7.)
      throw std::runtime_error("stream triad: wrong result");
    return 3. * 8. * n / best;
  }
} // namespace

namespace
{
  std::string
  box_prm(const double target);

  /// The intact box of box_prm() with viscous tets, its bottom fixed and its
  /// top moved up: what the distributed tables step.
  std::string
  pulled_box_prm(const double target)
  {
    return box_prm(target) +
           "subsection material 0\n set viscous damping = 1000\nend\n"
           "subsection boundary conditions\n subsection bc 0\n  set "
           "boundary id = 4\n  set type = fixed\n end\n subsection bc "
           "1\n  set boundary id = 5\n  set type = velocity\n  set "
           "components = z\n  set function = 0; 0; 1\n end\nend\n";
  }

  std::string
  box_prm(const double target)
  {
    // 5 tets per cube, cubes as close to a cube as the count allows
    const unsigned int n = std::max(1., std::round(std::cbrt(target / 5.)));
    std::ostringstream prm;
    prm << "subsection mesh\n set source = box\n subsection box\n"
        << "  set upper corner = 1, 1, 1\n  set subdivisions = " << n << ", "
        << n << ", " << n << "\n end\nend\n"
        << "subsection output\n set directory = output_benchmark\nend\n";
    return prm.str();
  }

  /// The line @p key ("VmRSS:" ...) of /proc/self/status, in bytes (0 if
  /// there is none).
  double
  status_bytes(const std::string &key)
  {
    std::ifstream status("/proc/self/status");
    std::string   line;
    while (std::getline(status, line))
      if (line.rfind(key, 0) == 0)
        return 1024. * std::stod(line.substr(key.size()));
    return 0;
  }

  /// This process's resident memory now (bytes; 0 if unknown), after
  /// handing the free heap back to the system (so that what an earlier
  /// table freed does not count).
  double
  resident_bytes()
  {
    malloc_trim(0);
    return status_bytes("VmRSS:");
  }

  /// This process's peak resident memory since the last
  /// reset_peak_resident() (bytes; 0 if unknown).
  double
  peak_resident_bytes()
  {
    return status_bytes("VmHWM:");
  }
  /// The peak resident memory set back to the resident memory now (Linux:
  /// 5 into /proc/self/clear_refs).
  void
  reset_peak_resident()
  {
    malloc_trim(0);
    std::ofstream("/proc/self/clear_refs") << "5";
  }

  /// The fragmented box of the contact tables: every joint broken, every
  /// tet grown by 1% about its centroid, so that neighbours overlap.
  void
  fragment(FDEMModel &m)
  {
    for (auto &state : m.joint_state)
      state = FailureMode::mode_I;
    for (unsigned int t = 0; t < m.n_tets; ++t)
      {
        double c[3] = {0, 0, 0};
        for (unsigned int v = 0; v < 4; ++v)
          for (unsigned int d = 0; d < 3; ++d)
            c[d] += m.x[12 * t + 3 * v + d] / 4;
        for (unsigned int v = 0; v < 4; ++v)
          for (unsigned int d = 0; d < 3; ++d)
            m.x[12 * t + 3 * v + d] =
              c[d] + 1.01 * (m.x[12 * t + 3 * v + d] - c[d]);
      }
  }

  double
  seconds_since(const std::chrono::steady_clock::time_point &t0)
  {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
      .count();
  }

  /// The median over @p repeat runs of the slowest process's time of
  /// @p n calls of @p work, per call (s; collective).
  template <typename Work>
  double
  median_time(const MPI_Comm     comm,
              const unsigned int repeat,
              const unsigned int n,
              const Work        &work)
  {
    std::vector<double> times;
    for (unsigned int r = 0; r < repeat; ++r)
      {
        MPI_Barrier(comm);
        const auto t0 = std::chrono::steady_clock::now();
        for (unsigned int k = 0; k < n; ++k)
          work();
        times.push_back(dealii::Utilities::MPI::max(seconds_since(t0), comm) /
                        n);
      }
    std::sort(times.begin(), times.end());
    return times[times.size() / 2];
  }

  /// The mechanical step of the intact box on the processes of
  /// MPI_COMM_WORLD (the same box as the main table).
  void
  mpi_benchmark(const std::vector<double> &sizes,
                const unsigned int         steps,
                const unsigned int         repeat)
  {
    const MPI_Comm     comm = MPI_COMM_WORLD;
    const unsigned int P    = dealii::Utilities::MPI::n_mpi_processes(comm);
    const bool first = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
    if (first)
      std::cout << "| tets | processes | threads each | ms/step (median of "
                << repeat
                << ") | ghost bytes/step | ghost messages/step | "
                   "energies ms | checkpoint ms | resident MB per process "
                   "(max) |\n"
                   "|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const double target : sizes)
      {
        std::ostringstream log;
        Simulator sim(Parameters::All::from_string(pulled_box_prm(target)),
                      log);
        sim.setup();
        auto       &solver = sim.solver();
        const auto &part   = solver.partition();
        // one thread per process, and the cores shared out
        std::vector<int> thread_counts = {1};
        const int        per_process   = omp_get_num_procs() / P;
        if (per_process > 1)
          thread_counts.push_back(per_process);
        for (const int threads : thread_counts)
          {
            omp_set_num_threads(threads);
            solver.advance(); // warm-up
            const double t =
              median_time(comm, repeat, steps, [&] { solver.advance(); });
            // after a step, the slowest process's time of @p work
            const auto after_a_step = [&](const auto &work) {
              solver.advance();
              MPI_Barrier(comm);
              const auto t0 = std::chrono::steady_clock::now();
              work();
              return dealii::Utilities::MPI::max(
                std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                              t0)
                  .count(),
                comm);
            };
            // a statistics row's energies: each process sums its own
            // blocks, the blocks' sums travel (no whole state)
            const double energies =
              after_a_step([&]() { (void)solver.energies(); });
            // a checkpoint: each process writes its own part (parallel
            // HDF5), with no all-gather; the second one is timed
            sim.write_checkpoint(1);
            const double checkpoint =
              after_a_step([&]() { sim.write_checkpoint(2); });
            MPI_Barrier(comm);
            if (first) // they are large
              for (const char *f : {"output_benchmark/checkpoint_000000001.h5",
                                    "output_benchmark/checkpoint_000000002.h5"})
                std::filesystem::remove(f);
            const double ghost = dealii::Utilities::MPI::max(
              static_cast<double>(part.ghost_bytes_per_step()), comm);
            const double messages = dealii::Utilities::MPI::max(
              static_cast<double>(part.ghosts.neighbours.size()), comm);
            const double memory =
              dealii::Utilities::MPI::max(resident_bytes(), comm);
            if (first)
              std::cout << "| " << sim.model().n_tets << " | " << P << " | "
                        << threads << " | " << 1e3 * t << " | " << ghost
                        << " | " << messages << " | " << 1e3 * energies << " | "
                        << 1e3 * checkpoint << " | "
                        << std::lround(memory / 1e6) << " |" << std::endl;
          }
      }

    // The contact of the fragmented box (the contact table of one
    // process): every joint broken, every tet grown by 1%, one thread per
    // process; the detection and the forces of a step (slowest process),
    // each process on its part of the mesh
    if (first)
      std::cout << "\nContact, every joint broken:\n\n| tets | processes | "
                   "candidate pairs | active pairs | detection (ms) | "
                   "forces per step (ms) | pairs held (MB, largest) | "
                   "resident (MB, largest) |\n"
                   "|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    omp_set_num_threads(1);
    for (const double target : sizes)
        {
          std::ostringstream log;
          Simulator          sim(Parameters::All::from_string(
                          box_prm(target) +
                          "subsection contact\n set enable = true\nend\n"),
                        log);
          sim.setup();
          auto &m = sim.model();
          fragment(m);
          auto        &contact = *sim.solver().contact();
          const double detection =
            median_time(comm, repeat, 1, [&] { contact.detect(m); });
          const double dt = sim.solver().time_step();
          contact.add_forces(m, dt, false); // warm-up
          const double forces = median_time(comm, repeat, steps, [&] {
            contact.add_forces(m, dt, false);
          });
          const auto   cs   = contact.statistics_now();
          const double held = dealii::Utilities::MPI::max(
            static_cast<double>(contact.pair_bytes()), comm);
          const double memory =
            dealii::Utilities::MPI::max(resident_bytes(), comm);
          if (first)
            std::cout << "| " << sim.solver().partition().tet_range.back()
                      << " | " << P << " | " << cs.candidate_pairs << " | " << cs.active_pairs
                      << " | " << 1e3 * detection << " | " << 1e3 * forces
                      << " | " << held / 1e6 << " | "
                      << std::lround(memory / 1e6) << " |" << std::endl;
        }

    // What a break costs the contact on the intact box: a new detection
    // with one more broken joint (an interior one each time; slowest
    // process, median).
    if (first)
      std::cout << "\nIntact box with contact, a detection after a break:\n\n"
                   "| tets | processes | detection (ms) |\n|---:|---:|---:|\n";
    for (const double target : sizes)
      {
        std::ostringstream log;
        Simulator          sim(Parameters::All::from_string(
                        box_prm(target) +
                        "subsection contact\n set enable = true\nend\n"),
                      log);
        sim.setup();
        sim.solver().advance();
        auto               &m       = sim.model();
        auto               &contact = *sim.solver().contact();
        std::vector<double> td;
        for (unsigned int r = 0; r < repeat; ++r)
          {
            m.joint_state[(2 * r + 1) * m.n_joints / (2 * repeat)] =
              FailureMode::mode_I;
            MPI_Barrier(comm);
            const auto t0 = std::chrono::steady_clock::now();
            contact.detect(m);
            td.push_back(dealii::Utilities::MPI::max(seconds_since(t0), comm));
          }
        std::sort(td.begin(), td.end());
        if (first)
          std::cout << "| " << m.n_tets << " | " << P << " | "
                    << 1e3 * td[td.size() / 2] << " |" << std::endl;
      }
  }

  /// Each process's part of the mesh (LocalModel) of the intact box on
  /// the processes of MPI_COMM_WORLD.
  void
  parts_benchmark(const std::vector<double> &sizes,
                  const unsigned int         steps,
                  const unsigned int         repeat)
  {
    const MPI_Comm     comm = MPI_COMM_WORLD;
    const unsigned int P    = dealii::Utilities::MPI::n_mpi_processes(comm);
    const bool first = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
    // Each process's part of the mesh on deal.II's fully distributed
    // triangulation (LocalModel: own tets and a ghost layer) against the
    // whole model every process holds today: tets and bytes (model arrays,
    // triangulation, DoFs) of the largest part, its set-up time (the mesh
    // made on process 0, the parts sent from there), and the mechanical
    // step of the pulled box on the parts (one thread per process, slowest
    // process, median of the repeats).
    if (first)
      std::cout << "\nThe part of each process (LocalModel):\n\n| tets | "
                   "processes | tets held (largest part) | of which ghosts | "
                   "bytes held (MB, largest part) | whole model and mesh (MB) "
                   "| set-up of the parts (s) | ms/step |\n"
                   "|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    omp_set_num_threads(1);
    for (const double target : sizes)
      {
        Parameters::All prm =
          Parameters::All::from_string(pulled_box_prm(target));
        prm.cover_material_ids(1);
        dealii::Triangulation<3> serial;
        create_mesh(prm.mesh, "output_benchmark", serial);
        dealii::FESystem<3>   fe(dealii::FE_SimplexDGP<3>(1), 3);
        dealii::DoFHandler<3> dh(serial);
        dh.distribute_dofs(fe);
        FDEMModel m;
        m.build(serial, dh);
        const double whole = m.memory_consumption() +
                             serial.memory_consumption() +
                             dh.memory_consumption();
        MPI_Barrier(comm);
        const auto t0 = std::chrono::steady_clock::now();
        // the mesh made on process 0 only, the parts sent from there
        LocalModel part(
          [&](dealii::Triangulation<3> &tria) {
            create_mesh(prm.mesh, "output_benchmark", tria);
          },
          comm);
        const double setup =
          dealii::Utilities::MPI::max(seconds_since(t0), comm);
        const double held =
          dealii::Utilities::MPI::max(double(part.model.n_tets), comm);
        const double ghosts = dealii::Utilities::MPI::max(
          double(part.model.n_tets - (part.own_end - part.own_begin)), comm);
        const double bytes =
          dealii::Utilities::MPI::max(double(part.memory_consumption()), comm);
        // the step on the parts
        const auto solver = make_mechanics(part, prm, comm);
        solver->advance(); // warm-up
        const double on_parts =
          1e3 * median_time(comm, repeat, steps, [&] { solver->advance(); });
        if (first)
          std::cout << "| " << serial.n_active_cells() << " | " << P << " | "
                    << held << " | " << ghosts << " | " << bytes / 1e6 << " | "
                    << whole / 1e6 << " | " << setup << " | " << on_parts
                    << " |" << std::endl;
      }

    // A checkpoint of the pulled box run on the parts (mesh/distributed),
    // read back into the mechanics by every process: whole (every entry
    // into memory, then the part's items taken) or as a run's --resume
    // does (each entry read when asked for, only the part's items; the
    // checksum checked by all together). The slowest process's time and
    // the largest peak of resident memory the read added.
    if (first)
      std::cout << "\nA checkpoint read on the parts:\n\n| tets | processes | "
                   "file (MB) | read whole (ms) | its peak added (MB) | "
                   "read the part (ms) | its peak added (MB) |\n"
                   "|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const double target : sizes)
      {
        std::ostringstream log;
        Simulator          sim(Parameters::All::from_string(
                        pulled_box_prm(target) +
                        "subsection mesh\n set distributed = true\nend\n"),
                      log);
        sim.setup();
        sim.solver().advance();
        sim.write_checkpoint(1);
        const std::string file = "output_benchmark/checkpoint_000000001.h5";
        double            ms[2], added[2];
        for (const bool part : {false, true})
          {
            MPI_Barrier(comm);
            reset_peak_resident();
            const double before = peak_resident_bytes();
            const auto   t0     = std::chrono::steady_clock::now();
            {
              Checkpoint c =
                part ? Checkpoint::read(file, comm) : Checkpoint::read(file);
              sim.solver().state(c);
            }
            ms[part] =
              1e3 * dealii::Utilities::MPI::max(seconds_since(t0), comm);
            added[part] =
              dealii::Utilities::MPI::max(peak_resident_bytes() - before, comm);
          }
        MPI_Barrier(comm);
        const double bytes =
          first ? double(std::filesystem::file_size(file)) : 0.;
        if (first)
          {
            std::filesystem::remove(file);
            std::cout << "| " << sim.model().n_tets << " (part) | " << P
                      << " | " << bytes / 1e6 << " | " << ms[0] << " | "
                      << added[0] / 1e6 << " | " << ms[1] << " | "
                      << added[1] / 1e6 << " |" << std::endl;
          }
      }
  }

  void
  heat_benchmark(const std::vector<double> &sizes,
                 const unsigned int         steps,
                 const unsigned int         repeat)
  {
    const std::string bcs =
      "set physics = thermal\n"
      "subsection thermal boundary conditions\n subsection bc 0\n"
      "  set boundary id = 0\n  set type = temperature\n  set function = 100\n"
      " end\n subsection bc 1\n  set boundary id = 1\n  set type = convection\n"
      "  set function = 10; 20\n end\nend\n";
    std::cout << "\n| tets | nodes | explicit node updates/s, 1 thread | "
                 "2 threads | implicit step (s) | CG its | steady solve (s) | "
                 "CG its |\n|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const double target : sizes)
      {
        std::ostringstream log;
        double             rate[2];
        unsigned int       n_nodes = 0, n_tets = 0;
        {
          Simulator sim(Parameters::All::from_string(box_prm(target) + bcs),
                        log);
          sim.setup();
          auto &h = sim.heat();
          n_nodes = h.temperatures().size();
          n_tets  = h.corner_nodes().size() / 4;
          for (const int threads : {1, omp_get_num_procs()})
            {
              omp_set_num_threads(threads);
              std::vector<double> times;
              for (unsigned int r = 0; r < repeat; ++r)
                {
                  const auto t0 = std::chrono::steady_clock::now();
                  for (unsigned int s = 0; s < steps; ++s)
                    h.advance();
                  times.push_back(seconds_since(t0));
                }
              std::sort(times.begin(), times.end());
              rate[threads == 1 ? 0 : 1] = double(n_nodes) * steps *
                                           h.sub_steps() /
                                           times[times.size() / 2];
            }
        }
        double       t_implicit, t_steady;
        unsigned int it_implicit, it_steady;
        {
          Simulator sim(Parameters::All::from_string(
                          box_prm(target) + bcs +
                          "subsection heat\n set solver = implicit\n"
                          " set time step = 1e5\nend\n"),
                        log);
          sim.setup();
          auto      &h  = sim.heat();
          const auto t0 = std::chrono::steady_clock::now();
          h.advance();
          t_implicit  = seconds_since(t0);
          it_implicit = h.last_iterations();
        }
        {
          Simulator sim(Parameters::All::from_string(
                          box_prm(target) + bcs +
                          "subsection heat\n set solver = steady\nend\n"),
                        log);
          sim.setup();
          const auto t0 = std::chrono::steady_clock::now();
          it_steady     = sim.heat().solve_steady();
          t_steady      = seconds_since(t0);
        }
        std::cout << "| " << n_tets << " | " << n_nodes << " | " << rate[0]
                  << " | " << rate[1] << " | " << t_implicit << " | "
                  << it_implicit << " | " << t_steady << " | " << it_steady
                  << " |" << std::endl;
      }
  }
  /// The coupled step of Fig. 8 on the sec. 4.2 cylinder, split into its
  /// parts, and the wall time of the whole shipped case.
  void
  coupled_benchmark(const unsigned int repeat)
  {
    const std::string prm =
      read_text_file(FDEM_SOURCE_DIR "/prm/cylinder_thermal_stress.prm") +
      "subsection output\n set directory = output_benchmark\nend\n";
    const unsigned int n_mech = 100;
    double             t_heat = 0, t_load = 0, t_mech = 0;
    unsigned int       n_tets = 0;
    {
      std::ostringstream log;
      Simulator          sim(Parameters::All::from_string(
                      prm + "subsection heat\n set solver = explicit\nend\n"),
                    log);
      sim.setup();
      n_tets = sim.model().n_tets;
      std::vector<double> th, tl, tm;
      for (unsigned int r = 0; r < repeat; ++r)
        {
          auto t0 = std::chrono::steady_clock::now();
          sim.heat().advance();
          th.push_back(seconds_since(t0));
          t0 = std::chrono::steady_clock::now();
          sim.update_thermal_load();
          tl.push_back(seconds_since(t0));
          t0 = std::chrono::steady_clock::now();
          for (unsigned int i = 0; i < n_mech; ++i)
            sim.solver().advance();
          tm.push_back(seconds_since(t0));
        }
      for (auto *v : {&th, &tl, &tm})
        std::sort(v->begin(), v->end());
      t_heat = th[repeat / 2];
      t_load = tl[repeat / 2];
      t_mech = tm[repeat / 2];
    }
    std::cout << "\nCoupled step on the sec. 4.2 cylinder (" << n_tets
              << " tets), explicit heat, " << n_mech
              << " mechanical steps per coupled step, median of " << repeat
              << ":\n\n| part | ms per coupled step |\n|---|---:|\n"
              << "| heat step | " << 1e3 * t_heat << " |\n"
              << "| thermal load | " << 1e3 * t_load << " |\n"
              << "| mechanics (" << n_mech << " steps) | " << 1e3 * t_mech
              << " |\n";
    std::ostringstream log;
    const auto         t0 = std::chrono::steady_clock::now();
    Simulator          sim(Parameters::All::from_string(prm), log);
    sim.run();
    std::cout << "\nWhole prm/cylinder_thermal_stress.prm (steady heat, "
                 "relaxation to a kinetic energy ratio of 1e-10): "
              << seconds_since(t0) << " s wall\n";
  }

  /// Contact: broad-phase time per tet on fully fragmented boxes (every
  /// joint broken, every tet grown by 1% about its centroid so that each
  /// face pair overlaps), the force cost per active pair, and the cost of
  /// contact on an intact body.
  void
  contact_benchmark(const std::vector<double> &sizes,
                    const unsigned int         steps,
                    const unsigned int         repeat)
  {
    const std::string on     = "subsection contact\n set enable = true\nend\n";
    auto              median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    std::cout << "\nContact on fragmented boxes (all joints broken), "
              << omp_get_max_threads() << " threads, median of " << repeat
              << ":\n\n| tets | candidate pairs | active pairs | detection "
                 "(s) | detection per tet (us) | forces per active pair (us) "
                 "|\n|---:|---:|---:|---:|---:|---:|\n";
    for (const double target : sizes)
      {
        std::ostringstream log;
        Simulator sim(Parameters::All::from_string(box_prm(target) + on), log);
        sim.setup();
        auto &m = sim.model();
        fragment(m);
        auto               &contact = *sim.solver().contact();
        std::vector<double> td, tf;
        for (unsigned int r = 0; r < repeat; ++r)
          {
            const auto t0 = std::chrono::steady_clock::now();
            contact.detect(m);
            td.push_back(seconds_since(t0));
          }
        const double dt = sim.solver().time_step();
        contact.add_forces(m, dt, false); // warm-up
        for (unsigned int r = 0; r < repeat; ++r)
          {
            const auto t0 = std::chrono::steady_clock::now();
            for (unsigned int s = 0; s < steps; ++s)
              contact.add_forces(m, dt, false);
            tf.push_back(seconds_since(t0) / steps);
          }
        const auto cs = contact.statistics_now();
        std::cout << "| " << m.n_tets << " | " << cs.candidate_pairs << " | "
                  << cs.active_pairs << " | " << median(td) << " | "
                  << 1e6 * median(td) / m.n_tets << " | "
                  << 1e6 * median(tf) / std::max(1u, cs.active_pairs) << " |"
                  << std::endl;
      }

    // An intact body: the step with contact off and on.
    const double target = sizes.size() > 1 ? sizes[1] : sizes[0];
    double       t_step[2], t_break = 0;
    unsigned int n_tets = 0, pairs = 0;
    for (const bool enabled : {false, true})
      {
        std::ostringstream log;
        Simulator          sim(Parameters::All::from_string(
                        box_prm(target) + (enabled ? on : std::string())),
                      log);
        sim.setup();
        n_tets = sim.model().n_tets;
        sim.solver().advance();
        std::vector<double> times;
        for (unsigned int r = 0; r < repeat; ++r)
          {
            const auto t0 = std::chrono::steady_clock::now();
            for (unsigned int s = 0; s < steps; ++s)
              sim.solver().advance();
            times.push_back(seconds_since(t0) / steps);
          }
        t_step[enabled] = median(times);
        if (enabled)
          {
            pairs = sim.solver().contact()->statistics_now().candidate_pairs;
            // what a break costs the contact: a new detection with the
            // bonds of one more broken joint (an interior one each time)
            auto               &m       = sim.model();
            auto               &contact = *sim.solver().contact();
            std::vector<double> td;
            for (unsigned int r = 0; r < repeat; ++r)
              {
                m.joint_state[(2 * r + 1) * m.n_joints / (2 * repeat)] =
                  FailureMode::mode_I;
                const auto t0 = std::chrono::steady_clock::now();
                contact.detect(m);
                td.push_back(seconds_since(t0));
              }
            t_break = median(td);
          }
      }
    std::cout << "\nIntact box of " << n_tets << " tets: " << 1e3 * t_step[0]
              << " ms per step without contact, " << 1e3 * t_step[1]
              << " ms with contact on (" << pairs << " candidate pairs): ratio "
              << t_step[1] / t_step[0] << "; a detection after a break "
              << 1e3 * t_break << " ms" << std::endl;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  std::vector<double>                      sizes         = {1e4, 1e5, 1e6};
  std::vector<double>                      heat_sizes    = {1e5, 1e6};
  std::vector<double>                      contact_sizes = {1e4, 1e5, 1e6};
  bool                                     coupled       = true;
  bool                                     spatial_order = true;
  bool                                     distributed   = false;
  bool                                     parts_only    = false;
  unsigned int                             steps = 20, repeat = 3;
  const auto                               usage = []() {
    std::cerr
      << "usage: benchmark [--tets N1,N2,...] [--steps S] [--repeat R]\n"
                                       "                 [--heat-tets N1,...] [--contact-tets N1,...]"
                                       " [--coupled on|off]\n"
                                       "                 [--order spatial|source] [--mpi on|off|parts]\n"
                                       "(defaults: 1e4,1e5,1e6 tets, 20 steps, 3 repeats, coupled "
                                       "on; the 1e6 cases need about 17 GB)\n";
  };
  std::string current; // the option being read, for the message
  try
    {
      for (int i = 1; i < argc; i += 2)
        {
          const std::string a = argv[i];
          current = a + (i + 1 < argc ? " " + std::string(argv[i + 1]) : "");
          if (i + 1 >= argc)
            throw std::invalid_argument(a);
          const std::string v        = argv[i + 1];
          const auto        sizes_of = [&v]() {
            return dealii::Utilities::string_to_double(
              dealii::Utilities::split_string_list(v, ','));
          };
          if (a == "--tets")
            sizes = sizes_of();
          else if (a == "--steps")
            steps = std::stoi(v);
          else if (a == "--repeat")
            repeat = std::stoi(v);
          else if (a == "--coupled" && (v == "on" || v == "off"))
            coupled = v == "on";
          else if (a == "--contact-tets")
            contact_sizes = sizes_of();
          else if (a == "--heat-tets")
            heat_sizes = sizes_of();
          else if (a == "--order" && (v == "spatial" || v == "source"))
            spatial_order = v == "spatial";
          else if (a == "--mpi" && (v == "on" || v == "off" || v == "parts"))
            {
              distributed = v != "off";
              parts_only  = v == "parts";
            }
          else
            throw std::invalid_argument(a);
        }
      if (steps < 1 || repeat < 1)
        throw std::invalid_argument("--steps/--repeat");
    }
  catch (...)
    {
      std::cerr << "benchmark: bad or unknown argument '" << current << "'\n";
      usage();
      return 1;
    }
  if (distributed)
    {
      if (!parts_only)
        mpi_benchmark(sizes, steps, repeat);
      parts_benchmark(sizes, steps, repeat);
      return 0;
    }
  const int all_threads = omp_get_num_procs();

  // the memory bandwidth of this machine now, for the fraction below
  const double triad[2] = {stream_triad(1), stream_triad(all_threads)};
  std::cout << "Stream triad: " << triad[0] / 1e9 << " GB/s on 1 thread, "
            << triad[1] / 1e9 << " GB/s on " << all_threads << "\n\n";
  std::cout << "| tets | joints | bytes/tet | threads | updates/s (median of "
            << repeat
            << ") | per core | ms/step | GB/s moved | of stream | GB/s by "
               "passes | of stream |\n"
               "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  // the passes of the step, printed after the table
  std::ostringstream passes;
  passes << "\nThe step's passes (ExplicitSolver::Pass): ms per step (the mean "
            "of all repeats), the bytes each reads and writes per step (each "
            "array it touches once, a written one once more: the triad's "
            "count) and that rate as a fraction of the stream triad\n\n"
            "| tets | threads | pass | ms/step | MB/step | GB/s | of stream "
            "|\n|---:|---:|---|---:|---:|---:|---:|\n";
  for (const double target : sizes)
    {
      // 5 tets per cube, cubes as close to a cube as the count allows
      const unsigned int n = std::max(1., std::round(std::cbrt(target / 5.)));
      std::ostringstream prm;
      prm
        << "subsection mesh\n set source = box\n subsection box\n"
        << "  set upper corner = 1, 1, 1\n  set subdivisions = " << n << ", "
        << n << ", " << n << "\n end\nend\n"
        << "subsection material 0\n set viscous damping = 1000\nend\n"
        << "subsection boundary conditions\n subsection bc 0\n  set boundary "
           "id = 4\n"
        << "  set type = fixed\n end\n subsection bc 1\n  set boundary id = 5\n"
        << "  set type = velocity\n  set components = z\n  set function = 0; "
           "0; 1\n"
        << " end\nend\nsubsection output\n set directory = "
           "output_benchmark\nend\n"
        << "subsection mesh\n set spatial order = "
        << (spatial_order ? "true" : "false") << "\nend\n";
      std::ostringstream log;
      Simulator          sim(Parameters::All::from_string(prm.str()), log);
      sim.setup();
      auto        &model   = sim.model();
      const double updates = double(model.n_tets + model.n_joints) * steps;
      for (const int threads : {1, all_threads})
        {
          omp_set_num_threads(threads);
          sim.solver().advance(); // warm-up
          const auto          seconds0 = sim.solver().pass_seconds;
          std::vector<double> times;
          for (unsigned int r = 0; r < repeat; ++r)
            {
              const auto t0 = std::chrono::steady_clock::now();
              for (unsigned int s = 0; s < steps; ++s)
                sim.solver().advance();
              times.push_back(std::chrono::duration<double>(
                                std::chrono::steady_clock::now() - t0)
                                .count());
            }
          std::sort(times.begin(), times.end());
          const double t = times[times.size() / 2];
          // every array of the time loop read once per step: a lower bound
          // of the traffic (written arrays move twice)
          const double moved = model_bytes(model) * steps / t;
          const double bw    = triad[threads == 1 ? 0 : 1];
          // the passes: each pass's arrays, as many times as it goes over
          // them
          const auto  &solver    = sim.solver();
          const auto   bytes     = solver.pass_bytes();
          double       by_passes = 0;
          const double n         = double(steps) * repeat;
          for (unsigned int p = 0; p < ExplicitSolver::n_passes; ++p)
            {
              by_passes += bytes[p];
              const double dt = (solver.pass_seconds[p] - seconds0[p]) / n;
              passes << "| " << model.n_tets << " | " << threads << " | "
                     << ExplicitSolver::pass_names[p] << " | " << 1e3 * dt
                     << " | " << bytes[p] / 1e6 << " | "
                     << (bytes[p] > 0 ? bytes[p] / dt / 1e9 : 0.) << " | "
                     << std::lround(100 * bytes[p] / dt / bw) << "% |\n";
            }
          std::cout << "| " << model.n_tets << " | " << model.n_joints << " | "
                    << std::round(model_bytes(model) / model.n_tets) << " | "
                    << threads << " | " << updates / t << " | "
                    << updates / t / threads << " | " << 1e3 * t / steps
                    << " | " << moved / 1e9 << " | "
                    << std::lround(100 * moved / bw) << "% | "
                    << by_passes * steps / t / 1e9 << " | "
                    << std::lround(100 * by_passes * steps / t / bw) << "% |"
                    << std::endl;
        }
    }
  std::cout << passes.str();
  heat_benchmark(heat_sizes, steps, repeat);
  if (!contact_sizes.empty() && contact_sizes[0] > 0)
    contact_benchmark(contact_sizes, steps, repeat);
  if (coupled)
    coupled_benchmark(repeat);
}
