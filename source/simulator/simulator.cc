#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>

#include <fdem/base/checkpoint.h>
#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>
#include <fdem/base/parameter_tools.h>
#include <fdem/base/thread_balancer.h>
#include <fdem/discretization/local_model.h>
#include <fdem/mesh/mesh.h>
#include <fdem/output/output_writer.h>
#include <fdem/simulator/simulator.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <omp.h>

namespace fdem
{
  namespace
  {
    bool
    first_process()
    {
      return this_process() == 0;
    }

    /// Run @p work on process 0 only (what writes or makes a file), and
    /// throw its InputError on every process, so that none is left waiting.
    void
    on_first_process(const std::function<void()> &work)
    {
      std::string error;
      if (first_process())
        try
          {
            work();
          }
        catch (const InputError &e)
          {
            error = e.what();
          }
      if (n_processes() > 1)
        error = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, error, 0);
      if (!error.empty())
        throw InputError(error);
    }

    double
    wall_time()
    {
      return std::chrono::duration<double>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
    }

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

    /// FNV-1a over the mesh: vertices, the cells' vertex indices, material
    /// and boundary ids (a checkpoint is resumed only on its own mesh).
    std::string
    mesh_fingerprint(const dealii::Triangulation<3> &tria)
    {
      Fingerprint f;
      for (const auto &v : tria.get_vertices())
        for (unsigned int d = 0; d < 3; ++d)
          f.add(v[d]);
      for (const auto &cell : tria.active_cell_iterators())
        {
          for (unsigned int v = 0; v < cell->n_vertices(); ++v)
            f.add(cell->vertex_index(v));
          f.add(static_cast<unsigned int>(cell->material_id()));
          for (unsigned int i = 0; i < cell->n_faces(); ++i)
            if (cell->at_boundary(i))
              f.add(static_cast<unsigned int>(cell->face(i)->boundary_id()));
        }
      return f.hex() + " (" + std::to_string(tria.n_active_cells()) + " tets)";
    }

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

  /**
   * What the shared loop needs of a physics: how to take a step, when it is
   * done, what its statistics, monitors and snapshots are, and what its
   * progress line and summary say.
   */
  struct Simulator::Stepping
  {
    std::string                    step_name; ///< "step", "heat step", ...
    std::function<void()>          advance;
    std::function<bool()>          finished;
    std::function<double()>        time;
    std::function<unsigned long()> step;
    double                         end_time            = 0;
    unsigned int                   statistics_interval = 1;
    unsigned int                   monitor_interval    = 1;
    SnapshotSchedule               snapshots{0, 0};
    std::function<void()>          write_statistics;
    std::function<void()>          write_monitors;
    std::function<void()>          write_snapshot;
    /// broken joints, for the progress line (empty: none)
    std::function<unsigned int()> broken;
    std::function<void()>         summary;
    /// wall time of the parts of a step, for the closing summary
    std::vector<std::pair<std::string, double>> parts;
  };

  std::unique_ptr<ExplicitSolver>
  make_mechanics(FDEMModel             &model,
                 const Parameters::All &prm,
                 const MPI_Comm         comm,
                 const LocalModel      *part)
  {
    std::vector<double> rho, strength, penalty;
    for (const auto &b : prm.material_parts(&Parameters::Material::body))
      rho.push_back(b.density);
    const auto mechanics = prm.material_parts(&Parameters::Material::mechanics);
    for (const auto &m : mechanics)
      {
        strength.push_back(m.tensile_strength);
        penalty.push_back(m.fracture_penalty);
      }
    model.assign_materials(rho,
                           strength,
                           prm.mechanics.broken_material_interfaces);
    if (!model.grain.empty()) // the grain boundaries' slots
      for (unsigned int m = 0, n = penalty.size(); m < n; ++m)
        penalty.push_back(penalty[m]);
    std::unique_ptr<ContactSolver> contact;
    if (prm.contact.enabled)
      contact =
        std::make_unique<ContactSolver>(model,
                                        prm.contact,
                                        prm.material_parts(
                                          &Parameters::Material::contact),
                                        penalty);
    return std::make_unique<ExplicitSolver>(model,
                                            prm.time,
                                            prm.mechanics,
                                            mechanics,
                                            rho,
                                            prm.boundaries,
                                            std::move(contact),
                                            &prm.grain_boundary,
                                            comm,
                                            part);
  }

  Simulator::Simulator(const Parameters::All &prm, std::ostream &log_stream)
    : parameters(prm)
    , log(log_stream)
  {
    if (parameters.n_threads == 0)
      parameters.n_threads = omp_get_max_threads(); // cores or OMP_NUM_THREADS
  }

  Simulator::~Simulator() = default;

  FDEMModel &
  Simulator::model()
  {
    return part ? part->model : fdem_model;
  }

  const FDEMModel &
  Simulator::model() const
  {
    return part ? part->model : fdem_model;
  }

  void
  Simulator::setup(const bool resume)
  {
    const auto &dir = parameters.output.directory;
    on_first_process([&]() {
      std::error_code error;
      std::filesystem::create_directories(dir, error);
      if (error || !std::filesystem::is_directory(dir))
        throw InputError("Parameter 'output/directory' = '" + dir +
                         "': the folder cannot be created (" +
                         (error ? error.message() : "not a folder") +
                         "); name a folder you can write to.");
      if (!parameters.parameters_in_effect.empty())
        {
          std::ofstream in_effect(dir + "/parameters.prm");
          in_effect << parameters.parameters_in_effect;
        }
    });
    for (const auto &w : parameters.warnings)
      log << "Warning: " << w << "\n";
    for (const auto &o : parameters.overrides)
      log << "--set " << o << "\n";

    // the material ids of a mesh: in every physics stored in a byte
    const auto material_ids = [](const dealii::Triangulation<3> &tria) {
      unsigned int n = 1;
      for (const auto &cell : tria.active_cell_iterators())
        {
          if (cell->material_id() > 255)
            throw InputError("The mesh has material id " +
                             std::to_string(cell->material_id()) +
                             ": only ids 0 to 255 are supported (renumber the "
                             "gmsh physical volumes).");
          n = std::max<unsigned int>(n, cell->material_id() + 1);
        }
      return n;
    };
    // material ids that no block sets take the defaults
    unsigned int n_ids = 1;
    if (parameters.mesh.distributed)
      {
        // process 0 meshes and lays the grains, then sends the others
        // their parts of the mesh and what they need of the rest
        part = std::make_unique<LocalModel>(
          [&](dealii::Triangulation<3> &serial) {
            create_mesh(parameters.mesh, dir, serial);
            mesh_hash = mesh_fingerprint(serial);
            grains    = assign_grains(parameters.grains, serial);
            n_ids     = material_ids(serial);
          },
          MPI_COMM_WORLD,
          0,
          parameters.physics != Parameters::Physics::thermal);
        if (n_processes() > 1)
          {
            mesh_hash =
              dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, mesh_hash, 0);
            n_ids = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, n_ids, 0);
            auto &g         = grains;
            g.grain_of_cell = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD,
                                                                g.grain_of_cell,
                                                                0);
            g.mineral_of_grain =
              dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD,
                                                g.mineral_of_grain,
                                                0);
            g.grain_volume = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD,
                                                               g.grain_volume,
                                                               0);
          }
      }
    else
      {
        // process 0 meshes (gmsh writes the .msh to the output folder),
        // the others read what it wrote: every process holds the same mesh
        triangulation = std::make_unique<dealii::Triangulation<3>>();
        on_first_process(
          [&]() { create_mesh(parameters.mesh, dir, *triangulation); });
        if (!first_process())
          create_mesh(parameters.mesh, dir, *triangulation, false);
        mesh_hash = mesh_fingerprint(*triangulation);
        grains    = assign_grains(parameters.grains, *triangulation);
        n_ids     = material_ids(*triangulation);
      }
    if (!grains.grain_of_cell.empty())
      log << grains.summary(parameters.grains) << "\n";
    // set after meshing: the gmsh library resets the OpenMP thread count
    omp_set_num_threads(parameters.n_threads);
    parameters.cover_material_ids(n_ids);
    if (!grains.grain_of_cell.empty() && parameters.materials.size() > 128)
      throw InputError("With grains, at most 128 material ids (0 to 127) are "
                       "supported: the grain boundaries take a second slot "
                       "per material.");
    const auto density = parameters.material_parts(&Parameters::Material::body);
    std::vector<double> rho;
    for (const auto &b : density)
      rho.push_back(b.density);

    using Parameters::Physics;
    if (parameters.physics == Physics::mechanical)
      for (unsigned int m = 0; m < parameters.materials.size(); ++m)
        if (parameters.materials[m].mechanics.modulus_factor != "1")
          throw InputError(
            "Parameter 'material " + std::to_string(m) +
            "/young's modulus factor' makes E depend on the temperature, "
            "which a mechanical run does not have: set 'physics = "
            "thermo-mechanical' or remove the entry.");
    if (parameters.physics != Physics::thermal)
      {
        // Per-tet nodes: the DoFs of a discontinuous linear vector element.
        if (part) // (the part's model is built: LocalModel)
          {
            auto &g = part->model.grain;
            if (!grains.grain_of_cell.empty())
              for (const unsigned int t : part->global_tet)
                g.push_back(grains.grain_of_cell[t]);
            grains.grain_of_cell.clear();
          }
        else
          {
            fe = std::make_unique<dealii::FESystem<3, 3>>(
              dealii::FE_SimplexDGP<3>(1), 3);
            dof_handler =
              std::make_unique<dealii::DoFHandler<3>>(*triangulation);
            dof_handler->distribute_dofs(*fe);
            fdem_model.build(*triangulation, *dof_handler);
            fdem_model.grain = grains.grain_of_cell;
          }
        explicit_solver =
          make_mechanics(model(), parameters, MPI_COMM_WORLD, part.get());
        check_step_count();
        print_summary();
      }
    if (parameters.physics != Physics::mechanical)
      {
        // Temperatures on the mesh vertices: the DoFs of FE_SimplexP(1).
        // (on a part of the mesh, the heat numbers its nodes as the whole
        // mesh's: deal.II's DoFs of a part are numbered otherwise)
        thermal_fe          = std::make_unique<dealii::FE_SimplexP<3>>(1);
        thermal_dof_handler = std::make_unique<dealii::DoFHandler<3>>(
          part ? *part->triangulation : *triangulation);
        thermal_dof_handler->distribute_dofs(*thermal_fe);
        const auto thermal =
          parameters.material_parts(&Parameters::Material::thermal);
        if (part)
          {
            if (!explicit_solver) // (the part has no model then)
              heat_partition =
                std::make_unique<TetRanges>(part->tet_ranges(MPI_COMM_WORLD));
            heat_solver =
              std::make_unique<HeatSolver>(*part->triangulation,
                                           *thermal_dof_handler,
                                           parameters.heat,
                                           parameters.thermal_boundaries,
                                           thermal,
                                           rho,
                                           part_tets(),
                                           part->boundary_ids);
          }
        else
          heat_solver =
            std::make_unique<HeatSolver>(*triangulation,
                                         *thermal_dof_handler,
                                         parameters.heat,
                                         parameters.thermal_boundaries,
                                         thermal,
                                         rho,
                                         MPI_COMM_WORLD);
        print_thermal_summary();
      }
    if (heat_solver && explicit_solver)
      thermal_load = std::make_unique<ThermalLoad>(
        model(),
        *heat_solver,
        parameters.coupling,
        parameters.material_parts(&Parameters::Material::mechanics),
        parameters.material_parts(&Parameters::Material::expansion));
    if (parameters.coupling.cracks_hinder_heat)
      {
        if (!thermal_load)
          throw InputError(
            "'coupling/cracks hinder heat = true' needs a coupled run: set "
            "'physics = coupled' or turn it off.");
        if (!explicit_solver->contact())
          throw InputError(
            "'coupling/cracks hinder heat = true' takes the pressure across "
            "a crack from the contact: set 'contact/enable = true' or turn "
            "it off.");
        crack_conduction =
          std::make_unique<CrackConduction>(parameters.coupling,
                                            *heat_solver,
                                            model(),
                                            explicit_solver->partition());
      }
    check_step_count();
    // process 0 opens the files; the others' writer writes nothing
    const auto make_output = [&]() {
      // (a part of the mesh: its triangulation and DoFs, its own tets)
      const dealii::DoFHandler<3> *dofs = !part ? dof_handler.get() :
                                          explicit_solver ?
                                                  part->dof_handler.get() :
                                                  nullptr;
      output = std::make_unique<OutputWriter>(parameters.output,
                                              parameters.monitors,
                                              part ? *part->triangulation :
                                                     *triangulation,
                                              dofs,
                                              thermal_dof_handler.get(),
                                              thermal_load != nullptr,
                                              resume,
                                              explicit_solver &&
                                                explicit_solver->mass_scaled(),
                                              part ? &part_tets() : nullptr);
    };
    if (part) // at once: finding the monitor points is collective there
      collectively<InputError>(MPI_COMM_WORLD, make_output);
    else
      {
        on_first_process(make_output);
        if (!first_process())
          make_output();
      }
    if (resume)
      load_checkpoint();
  }

  void
  Simulator::check_settled()
  {
    const auto         &c      = parameters.coupling;
    auto               &s      = *explicit_solver;
    const std::uint64_t broken = s.n_broken();
    auto               &l      = loop;
    const bool          softer = s.damage_grew(); // collective
    if (softer || broken != l.broken_seen ||
        heat_solver->temperature_rate() > c.settled_temperature_rate)
      {
        l.settled_for = 0;
        l.broken_seen = broken;
        return;
      }
    ++l.settled_for;
    // the energies cost about a mechanical step: checked every 100
    if (l.settled_for < c.settled_steps || l.settled_for % 100 != 0)
      return;
    const Energies e = s.energies(); // collective, whole state not needed
    const double   ratio =
      e.kinetic / std::max(e.strain + e.joint_elastic, 1e-300);
    if (ratio >= c.settled_kinetic_ratio)
      return;
    l.settled = 1;
    log << "Settled at coupled step " << heat_solver->step
        << " (t = " << heat_solver->time << " s): no joint has softened "
        << "further or broken for " << l.settled_for
        << " coupled steps, no temperature changes faster than "
        << heat_solver->temperature_rate() << " degC/s and kinetic / elastic "
        << "energy is " << ratio
        << "; stopping here ('coupling/stop when settled')." << std::endl;
  }

  void
  Simulator::check_step_count() const
  {
    // beyond this a run would not end (and t + dt == t comes near)
    constexpr double   limit = 1e11;
    const auto        *s     = explicit_solver.get();
    const auto        *h     = heat_solver.get();
    double             n     = 0;
    std::ostringstream what;
    if (s && parameters.physics == Parameters::Physics::mechanical)
      {
        const auto &t = parameters.time;
        n             = std::ceil(t.end_time / s->time_step());
        if (t.max_steps > 0)
          n = std::min<double>(n, t.max_steps);
        what << "'time/end time' = " << t.end_time << " s in steps of "
             << s->time_step() << " s";
      }
    else if (s && h)
      {
        const double heat_steps =
          parameters.heat.solver == Parameters::HeatSolverType::steady ?
            1 :
            std::ceil(parameters.heat.end_time / h->time_step());
        n = heat_steps * parameters.coupling.mechanical_steps;
        what << heat_steps << " coupled steps to 'heat/end time' of "
             << parameters.coupling.mechanical_steps
             << " ('coupling/mechanical steps per coupled step') each";
      }
    if (n >= limit || !std::isfinite(n))
      {
        std::ostringstream m;
        m << "This run would take about " << n << " mechanical steps ("
          << what.str()
          << "): it would not end; shorten the end time or check the "
             "materials and the step.";
        throw InputError(m.str());
      }
  }

  const TetRanges &
  Simulator::part_tets() const
  {
    if (explicit_solver)
      return explicit_solver->partition();
    return *heat_partition;
  }

  void
  Simulator::print_summary() const
  {
    const FDEMModel &m = model();
    const Partition &P = explicit_solver->partition();
    // the whole mesh's counts: on parts of it, sums of the processes'
    // own tets and joints (collective)
    const auto sum = [&](const unsigned long n) {
      return part ? dealii::Utilities::MPI::sum(n, MPI_COMM_WORLD) : n;
    };
    if (!part)
      log << m.summary() << "\n";
    else
      {
        double min[2] = {-m.min_edge, -m.min_height}, hi = m.max_edge;
        MPI_Allreduce(
          MPI_IN_PLACE, min, 2, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        const unsigned long held =
          dealii::Utilities::MPI::max<unsigned long>(m.n_tets, MPI_COMM_WORLD);
        const double megabytes =
          dealii::Utilities::MPI::max(1e-6 * part->memory_consumption(),
                                      MPI_COMM_WORLD);
        log << "Mesh: " << part->n_global_tets << " tetrahedra, "
            << part->n_global_joints << " joint elements, "
            << sum(m.boundary_faces.size()) << " boundary faces, "
            << 4ul * part->n_global_tets << " FDEM nodes\n"
            << "      edge length " << -min[0] << " .. "
            << dealii::Utilities::MPI::max(hi, MPI_COMM_WORLD)
            << " m, smallest element height " << -min[1] << " m\n"
            << "Distributed mesh: " << P.n_ranks << " parts; the largest holds "
            << held << " tets (its own and the ghosts around them), "
            << megabytes << " MB\n";
      }
    std::vector<unsigned long> count(256, 0);
    for (unsigned int t = part ? P.tet_begin : 0;
         t < (part ? P.tet_end : m.n_tets);
         ++t)
      ++count[m.material[t]];
    if (part)
      MPI_Allreduce(MPI_IN_PLACE,
                    count.data(),
                    count.size(),
                    MPI_UNSIGNED_LONG,
                    MPI_SUM,
                    MPI_COMM_WORLD);
    std::map<unsigned int, unsigned long> per_material;
    for (unsigned int id = 0; id < count.size(); ++id)
      if (count[id] > 0)
        per_material[id] = count[id];
    for (const auto &pm : per_material)
      {
        const auto &mat = parameters.materials[pm.first];
        const auto &m   = mat.mechanics;
        log << "Material " << pm.first << " (" << pm.second
            << " tets): rho = " << mat.body.density
            << " kg/m^3, E = " << m.youngs_modulus
            << " Pa, nu = " << m.poissons_ratio
            << ", f_t = " << m.tensile_strength << " Pa, c = " << m.cohesion
            << " Pa, G_I = " << m.energy_mode_I
            << ", G_II = " << m.energy_mode_II
            << " J/m^2, p_f = " << m.fracture_penalty << " Pa";
        if (m.weibull_modulus > 0)
          log << "; strengths Weibull, modulus " << m.weibull_modulus
              << " (f_t, c: scales)";
        log << "\n";
      }
    if (!m.grain.empty())
      {
        unsigned long n = 0;
        for (unsigned int j = 0; j < m.n_joints; ++j)
          n += m.grain_boundary(j) && (!part || P.owns_joint(j));
        n             = sum(n);
        const auto &g = parameters.grain_boundary;
        log << "Grain boundaries (" << n
            << " joints): f_t = " << g.tensile_strength
            << " Pa, c = " << g.cohesion
            << " Pa, phi = " << g.internal_friction_angle
            << " deg, G_I = " << g.energy_mode_I
            << ", G_II = " << g.energy_mode_II << " J/m^2";
        if (g.weibull_modulus > 0)
          log << "; strengths Weibull, modulus " << g.weibull_modulus;
        log << "\n";
      }
    const auto &es = *explicit_solver;
    log << "Time step " << es.time_step() << " s (stable limit "
        << es.stable_time_step() << " s";
    if (es.mass_scaled())
      log << " of the tets and joints; mass scaling: the nodes of faces that "
             "can touch get the mass the contact needs at this step";
    log << ")";
    if (parameters.physics == Parameters::Physics::mechanical)
      log << ", about "
          << static_cast<unsigned long>(
               std::ceil(parameters.time.end_time / es.time_step()))
          << " steps to t = " << parameters.time.end_time << " s";
    log << "; " << omp_get_max_threads() << " thread(s)";
    if (es.partition().distributed())
      log << " in each of " << es.partition().n_ranks << " processes";
    log << "; output in '" << parameters.output.directory << "'" << std::endl;
  }

  void
  Simulator::print_thermal_summary() const
  {
    const auto &h = *heat_solver;
    log << "Mesh: "
        << (part ? part->n_global_tets : triangulation->n_active_cells())
        << " tetrahedra, " << thermal_dof_handler->n_dofs()
        << " temperature nodes\n";
    using Parameters::HeatSolverType;
    const auto solver = parameters.heat.solver;
    if (solver == HeatSolverType::explicit_nodal)
      log << "Heat: explicit, step " << h.time_step() << " s in "
          << h.sub_steps() << " sub-step(s); stable limit "
          << h.stable_time_step()
          << " s (eq 23 with m = 1: " << h.paper_critical_time_step() << " s)";
    else if (solver == HeatSolverType::implicit)
      log << "Heat: implicit (Trilinos CG + AMG), step " << h.time_step()
          << " s, theta " << parameters.heat.theta;
    else if (solver == HeatSolverType::prescribed)
      log << "Heat: prescribed field '" << parameters.heat.prescribed
          << "', step " << h.time_step() << " s";
    else
      log << "Heat: steady (Trilinos CG + AMG)";
    if (part)
      log << "; on the parts of the mesh of " << n_processes()
          << " process(es)";
    else if (n_processes() > 1)
      log << (solver == HeatSolverType::explicit_nodal ?
                "; in pieces: its own nodes on each of " :
              solver == HeatSolverType::prescribed ?
                "; the whole field on each of " :
                "; the matrix's rows of its own nodes on each of ")
          << n_processes() << " processes";
    log << "; output in '" << parameters.output.directory << "'" << std::endl;
  }

  void
  Simulator::update_thermal_load()
  {
    thermal_load->apply(*explicit_solver);
  }

  unsigned int
  Simulator::relax_mechanics()
  {
    const auto  &c = parameters.coupling;
    auto        &s = *explicit_solver;
    unsigned int n = 0;
    while (n < c.mechanical_steps)
      {
        s.advance();
        ++n;
        if (c.kinetic_tolerance > 0 && n % c.check_interval == 0)
          {
            const Energies e = s.energies(); // collective
            last_kinetic_ratio =
              e.kinetic / std::max(e.strain + e.joint_elastic, 1e-300);
            if (last_kinetic_ratio < c.kinetic_tolerance)
              break;
          }
      }
    // what the heat and the crack conduction read: the breaks (the damage
    // stays with each joint's processes; a checkpoint makes the whole state
    // whole)
    s.synchronize_breaks();
    return n;
  }

  void
  Simulator::run_loop(Stepping &p)
  {
    const double start         = wall_time();
    double       last_progress = start;
    auto         progress      = [&]() {
      const double now      = wall_time();
      last_progress         = now;
      const double fraction = p.finished() ? 1 : p.time() / p.end_time;
      const double eta =
        fraction > 0 ? (now - start) * (1 - fraction) / fraction : 0;
      log << p.step_name << " " << p.step() << ", t = " << std::setprecision(4)
          << p.time() << " s (" << std::fixed << std::setprecision(1)
          << 100 * fraction << "%)";
      if (p.broken)
        log << ", broken joints " << p.broken();
      log << ", wall " << now - start << " s, ETA " << eta << " s"
          << std::defaultfloat << std::setprecision(6) << std::endl;
    };
    // the wall time of the output, added to the part "output" of the step
    double     output_time = 0;
    const auto write       = [&output_time](const std::function<void()> &w) {
      const double t0 = wall_time();
      w();
      output_time += wall_time() - t0;
    };
    // what was written after which step (nothing is written twice) is part
    // of the run's state, as is the next snapshot time
    auto &l = loop;
    if (l.n_steps == 0)
      {
        l.next_snapshot_time = p.snapshots.first_time();
        write(p.write_statistics);
        write(p.write_monitors);
        write(p.write_snapshot);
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
      write(p.write_statistics);
    if (l.monitors_at != l.n_steps)
      write(p.write_monitors);
    if (l.snapshot_at != l.n_steps)
      write(p.write_snapshot);
    progress();
    p.parts.emplace_back("output", output_time);
    p.summary();
    log << "Wall time " << wall_time() - start << " s";
    for (unsigned int i = 0; i < p.parts.size(); ++i)
      log << (i == 0 ? ": " : ", ") << p.parts[i].first << " "
          << p.parts[i].second << " s";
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
  Simulator::steps(Stepping                                         &p,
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
        const double        now  = wall_time();
        // what process 0's clock says and a signal to any process are
        // decided together, so that every process takes the same path
        int stop       = stop_signal;
        int checkpoint = (cp.interval > 0 && step % cp.interval == 0) ||
                         (cp.wall_interval > 0 &&
                          now - last_checkpoint > 60 * cp.wall_interval);
        if (processes) // one reduction: a signal anywhere, process 0's clock
          {
            int flags[2] = {stop, first_process() ? checkpoint : 0};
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
            write(p.write_statistics);
            l.statistics_at = l.n_steps;
            keep_last_good(step);
          }
        if (monitors)
          {
            write(p.write_monitors);
            l.monitors_at = l.n_steps;
          }
        if (snapshot)
          {
            write(p.write_snapshot);
            l.snapshot_at = l.n_steps;
          }
        if (now - last_progress > parameters.output.progress_interval)
          progress();
        if (checkpoint || stop != 0)
          {
            write_checkpoint(step);
            last_checkpoint = wall_time();
          }
        if (stop != 0)
          {
            // the last statistics line, for a look at where it stopped
            if (l.statistics_at != l.n_steps)
              write(p.write_statistics);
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
  Simulator::synchronize()
  {
    if (explicit_solver)
      explicit_solver->synchronize();
    if (heat_solver)
      heat_solver->synchronize();
  }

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
        // the solvers back to that state (not the output: its files stay),
        // whole for the snapshot of it; a part of the mesh reads its part
        // back from the file (as a resume does: the state in memory is the
        // own items only) and writes its piece of the snapshot
        if (part)
          {
            last_good.reset();
            Checkpoint c = Checkpoint::read(file, MPI_COMM_WORLD);
            solvers_state(c);
          }
        else
          {
            last_good->rewind();
            solvers_state(*last_good);
            synchronize();
          }
        const double t =
          heat_solver ? heat_solver->time : explicit_solver->time;
        output->write_last_good_state(t,
                                      last_good_step,
                                      explicit_solver ? &model() : nullptr,
                                      explicit_solver.get(),
                                      heat_solver.get());
        m << " The last good state (step " << last_good_step << ", t = " << t
          << " s) is in '" << dir << "/last_good_state."
          << (part ? "pvtu" : "vtu") << "' and, to resume from, in '" << file
          << "'.";
      }
    catch (const std::exception &e)
      {
        m << " (The last good state could not be written: " << e.what() << ")";
      }
    last_good.reset();
    return m.str();
  }

  void
  Simulator::run(const bool resume)
  {
    setup(resume);
    stop_signal = 0;
    std::signal(SIGTERM, on_stop_signal);
    std::signal(SIGINT, on_stop_signal);
    using Parameters::HeatSolverType;
    auto      *s           = explicit_solver.get();
    auto      *h           = heat_solver.get();
    const auto b           = [s]() { return s->n_broken(); };
    const auto broken_text = [s]() {
      const auto &b    = s->broken_count;
      std::string text = "broken joints: " + std::to_string(b[1]) +
                         " mode I, " + std::to_string(b[2]) + " mode II, " +
                         std::to_string(b[3]) + " mode I-II";
      if (s->mass_scaled())
        {
          std::ostringstream m;
          m << "; mass scaling added " << 100 * s->added_mass_fraction()
            << "% of the mass";
          text += m.str();
        }
      return text;
    };
    const bool steady = h && parameters.heat.solver == HeatSolverType::steady;

    if (s && !h) // the FDEM mechanics alone
      {
        const auto &t = parameters.time;
        Stepping    p;
        p.step_name = "step";
        p.advance   = [s]() { s->advance(); };
        p.finished  = [s, &t]() {
          return s->time >= t.end_time * (1 - 1e-12) ||
                 (t.max_steps > 0 && s->step >= t.max_steps);
        };
        p.time                = [s]() { return s->time; };
        p.step                = [s]() { return s->step; };
        p.end_time            = t.end_time;
        p.statistics_interval = parameters.output.statistics_interval;
        p.monitor_interval    = parameters.monitors.interval;
        p.snapshots = SnapshotSchedule(parameters.output.vtu_interval, 0);
        p.write_statistics = [this, s]() {
          s->check_stability();
          output->write_statistics(*s);
          output->write_new_events(*s);
        };
        // no monitor row or snapshot of an unstable state
        p.write_monitors = [this, s]() {
          s->check_stability();
          output->write_monitors(s->time, s->step, s, nullptr);
        };
        p.write_snapshot = [this, s]() {
          s->check_stability();
          output->write_snapshot(s->time, s->step, &model(), s, nullptr);
        };
        p.broken  = b;
        p.summary = [this, s, broken_text]() {
          s->check_stability();
          log << "Done: " << s->step << " steps, t = " << s->time << " s; "
              << broken_text() << std::endl;
        };
        run_loop(p);
        return;
      }

    if (h && !s && steady) // the steady temperature in one solve
      {
        output->write_heat_statistics(*h);
        output->write_monitors(h->time, h->step, nullptr, h);
        const unsigned int it = h->solve_steady();
        output->write_heat_statistics(*h);
        output->write_monitors(h->time, h->step, nullptr, h);
        output->write_snapshot(h->time, h->step, nullptr, nullptr, h);
        log << "Steady state: " << it
            << " CG iterations; heat flow into the body (W):";
        const auto &q = h->boundary_flows();
        for (unsigned int b = 0; b < q.size(); ++b)
          if (parameters.thermal_boundaries[b].boundary_id >= 0)
            log << " bc " << b << " " << q[b] << ",";
        log << " net " << h->boundary_flow() << std::endl;
        return;
      }

    const auto &heat = parameters.heat;
    if (h && !s) // heat conduction alone
      {
        Stepping p;
        p.step_name = "heat step";
        // the whole field is checked after every step: a NaN from a
        // boundary function is caught before any file is written with it
        p.advance = [h]() {
          h->advance();
          h->check_finite();
        };
        p.finished = [h, &heat]() {
          return h->time >= heat.end_time * (1 - 1e-12);
        };
        p.time                = [h]() { return h->time; };
        p.step                = [h]() { return h->step; };
        p.end_time            = heat.end_time;
        p.statistics_interval = heat.statistics_interval;
        p.monitor_interval    = parameters.monitors.interval;
        p.snapshots           = SnapshotSchedule(parameters.output.vtu_interval,
                                       heat.output_interval);
        p.write_statistics = [this, h]() { output->write_heat_statistics(*h); };
        p.write_monitors   = [this, h]() {
          output->write_monitors(h->time, h->step, nullptr, h);
        };
        p.write_snapshot = [this, h]() {
          output->write_snapshot(h->time, h->step, nullptr, nullptr, h);
        };
        p.summary = [this, h]() {
          log << "Done: " << h->step << " heat steps, t = " << h->time
              << " s; stored heat " << h->stored_heat() << " J" << std::endl;
        };
        run_loop(p);
        return;
      }

    // The coupled step of Fig. 8: heat conduction, thermal load, N
    // mechanical steps; the wall time of each part is kept.
    auto    &n_mech_total = loop.n_mech_total;
    auto    &n_mech_last  = loop.n_mech_last;
    auto    &n_coupled    = loop.n_coupled;
    Stepping p;
    p.step_name      = "coupled step";
    p.parts          = {{"heat", 0.}, {"thermal load", 0.}, {"mechanics", 0.}};
    const auto timed = [&p](const unsigned int part, const auto &work) {
      const double start = wall_time();
      work();
      p.parts[part].second += wall_time() - start;
    };
    p.advance = [&]() {
      timed(0, [&]() {
        if (crack_conduction) // the pairs' forces: each from its owner
          crack_conduction->update(model(), *s->contact(), s->n_broken(true));
        if (steady)
          h->solve_steady();
        else
          h->advance();
        h->check_finite();
      });
      s->coupled_step = steady ? n_coupled + 1 : h->step;
      timed(1, [&]() { update_thermal_load(); });
      timed(2, [&]() {
        n_mech_last = relax_mechanics();
        s->check_stability();
      });
      n_mech_total += n_mech_last;
      ++n_coupled;
      output->write_new_events(*s);
      if (parameters.coupling.stop_when_settled && !steady)
        check_settled();
    };
    p.finished = [&]() {
      return steady ? n_coupled >= 1 :
                      h->time >= heat.end_time * (1 - 1e-12) || loop.settled;
    };
    p.time = [h]() { return h->time; };
    // the steady solve takes no heat step: its one coupled step counts
    p.step = [h, steady, &n_coupled]() -> unsigned long {
      return steady ? n_coupled : h->step;
    };
    p.end_time            = heat.end_time;
    p.statistics_interval = heat.statistics_interval;
    p.monitor_interval    = parameters.monitors.interval;
    p.snapshots           = SnapshotSchedule(parameters.output.vtu_interval,
                                   parameters.coupling.output_interval);
    p.write_statistics    = [&]() {
      if (n_coupled > 0)
        output->write_coupled_step(p.step(),
                                   h->time,
                                   n_mech_last,
                                   last_kinetic_ratio,
                                   s->softening_joints(), // collective
                                   *s);
      output->write_heat_statistics(*h);
      output->write_statistics(*s);
    };
    p.write_monitors = [&]() {
      output->write_monitors(h->time, p.step(), s, h);
    };
    p.write_snapshot = [&]() {
      output->write_snapshot(h->time, p.step(), &model(), s, h);
    };
    p.broken  = b;
    p.summary = [&]() {
      log << "Done: " << p.step() << " coupled steps, " << n_mech_total
          << " mechanical steps, t = " << h->time << " s; " << broken_text()
          << std::endl;
      if (crack_conduction)
        log << "Cracks: "
            << h->n_thermal_nodes() - thermal_dof_handler->n_dofs()
            << " thermal nodes split off, " << crack_conduction->touching()
            << " broken joints touching, " << h->crack_heat()
            << " J crossed cracks; " << h->sub_steps()
            << " explicit heat sub-steps per step" << std::endl;
    };
    const std::uint64_t mech_at_start = n_mech_total; // > 0 when resumed
    run_loop(p);
    log << "Mechanics: " << n_mech_total << " steps, "
        << 1e3 * p.parts[2].second /
             std::max<std::uint64_t>(n_mech_total - mech_at_start, 1)
        << " ms per mechanical step" << std::endl;
  }

  void
  Simulator::state(Checkpoint &c)
  {
    c.item("run.n_steps", loop.n_steps);
    c.item("run.statistics_at", loop.statistics_at);
    c.item("run.monitors_at", loop.monitors_at);
    c.item("run.snapshot_at", loop.snapshot_at);
    c.item("run.next_snapshot_time", loop.next_snapshot_time);
    c.item("run.n_mech_total", loop.n_mech_total);
    c.item("run.n_mech_last", loop.n_mech_last);
    c.item("run.n_coupled", loop.n_coupled);
    c.item("run.last_kinetic_ratio", last_kinetic_ratio);
    c.item("run.settled_for", loop.settled_for);
    c.item("run.broken_seen", loop.broken_seen);
    c.item("run.settled", loop.settled);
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
    const double start = wall_time();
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
    if (!first_process())
      return;
    // keep the newest ones
    const auto all = checkpoint_files(dir);
    for (std::size_t i = 0; i + parameters.checkpoint.keep < all.size(); ++i)
      fs::remove(all[i]);
    log << "Checkpoint '" << name << "': " << fs::file_size(name) / 1e6
        << " MB in " << wall_time() - start << " s" << std::endl;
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
