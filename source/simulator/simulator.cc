// The set-up of a run: the mesh and grains, the mechanics, the heat, the
// coupling and the output (Simulator::setup), and the checks of a run's
// size.
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>

#include <fdem/base/checkpoint.h>
#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>
#include <fdem/base/parameter_tools.h>
#include <fdem/discretization/local_model.h>
#include <fdem/mesh/mesh.h>
#include <fdem/output/output_writer.h>
#include <fdem/simulator/simulator.h>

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
  } // namespace

  std::unique_ptr<ExplicitSolver>
  make_mechanics(LocalModel            &local,
                 const Parameters::All &prm,
                 const MPI_Comm         comm)
  {
    FDEMModel          &model = local.model;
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
    return std::make_unique<ExplicitSolver>(local,
                                            prm.time,
                                            prm.mechanics,
                                            mechanics,
                                            rho,
                                            prm.boundaries,
                                            std::move(contact),
                                            &prm.grain_boundary,
                                            comm);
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
    return local_model->model;
  }

  const FDEMModel &
  Simulator::model() const
  {
    return local_model->model;
  }

  void
  Simulator::setup(const bool resume)
  {
    set_up_output_folder();
    const unsigned int n_ids = set_up_mesh();
    if (!grains.grain_of_cell.empty())
      log << grains.summary(parameters.grains) << "\n";
    // set after meshing: the gmsh library resets the OpenMP thread count
    omp_set_num_threads(parameters.n_threads);
    // material ids that no block sets take the defaults
    parameters.cover_material_ids(n_ids);
    if (!grains.grain_of_cell.empty() && parameters.materials.size() > 128)
      throw InputError("With grains, at most 128 material ids (0 to 127) are "
                       "supported: the grain boundaries take a second slot "
                       "per material.");
    if (parameters.physics != Parameters::Physics::thermal)
      set_up_mechanics();
    if (parameters.physics != Parameters::Physics::mechanical)
      set_up_heat();
    set_up_coupling();
    check_step_count();
    set_up_output(resume);
    if (resume)
      load_checkpoint();
  }

  void
  Simulator::set_up_output_folder()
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
    if (!parameters.mesh.distributed)
      log << "Warning: 'mesh/distributed = false' has no effect any more: "
             "every process holds its own part of the mesh (one process "
             "the whole of it), with the same results as the whole mesh on "
             "every process had; remove the entry.\n";
  }

  unsigned int
  Simulator::set_up_mesh()
  {
    const auto &dir = parameters.output.directory;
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
    // Every run is a run on parts: process 0 meshes and lays the grains,
    // then sends every process its part of the mesh (its tets and a layer
    // of ghosts; one process: the whole mesh, no ghosts) and what it
    // needs of the rest.
    unsigned int n_ids = 1;
    local_model               = std::make_unique<LocalModel>(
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
        n_ids   = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, n_ids, 0);
        auto &g = grains;
        g.grain_of_cell =
          dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, g.grain_of_cell, 0);
        g.mineral_of_grain =
          dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD,
                                            g.mineral_of_grain,
                                            0);
        g.grain_volume =
          dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, g.grain_volume, 0);
      }
    return n_ids;
  }

  void
  Simulator::set_up_mechanics()
  {
    // the part's model is built (LocalModel: its per-tet nodes are the
    // DoFs of a discontinuous linear vector element); its grains
    auto &g = local_model->model.grain;
    if (!grains.grain_of_cell.empty())
      for (const unsigned int t : local_model->global_tet)
        g.push_back(grains.grain_of_cell[t]);
    grains.grain_of_cell.clear();
    explicit_solver =
      make_mechanics(*local_model, parameters, MPI_COMM_WORLD);
    check_step_count();
    print_summary();
  }

  void
  Simulator::set_up_heat()
  {
    const auto density = parameters.material_parts(&Parameters::Material::body);
    std::vector<double> rho;
    for (const auto &b : density)
      rho.push_back(b.density);
    // Temperatures on the mesh vertices: the DoFs of FE_SimplexP(1).
    // (on a part of the mesh, the heat numbers its nodes as the whole
    // mesh's: deal.II's DoFs of a part are numbered otherwise)
    thermal_fe = std::make_unique<dealii::FE_SimplexP<3>>(1);
    thermal_dof_handler =
      std::make_unique<dealii::DoFHandler<3>>(*local_model->triangulation);
    thermal_dof_handler->distribute_dofs(*thermal_fe);
    const auto thermal =
      parameters.material_parts(&Parameters::Material::thermal);
    if (!explicit_solver) // (the part has no model then)
      heat_partition =
        std::make_unique<TetRanges>(local_model->tet_ranges(MPI_COMM_WORLD));
    heat_solver = std::make_unique<HeatSolver>(*local_model->triangulation,
                                               *thermal_dof_handler,
                                               parameters.heat,
                                               parameters.thermal_boundaries,
                                               thermal,
                                               rho,
                                               part_tets(),
                                               local_model->boundary_ids);
    print_thermal_summary();
  }

  void
  Simulator::set_up_coupling()
  {
    if (heat_solver && explicit_solver)
      thermal_load = std::make_unique<ThermalLoad>(
        model(),
        *heat_solver,
        parameters.coupling,
        parameters.material_parts(&Parameters::Material::mechanics),
        parameters.material_parts(&Parameters::Material::expansion));
    if (parameters.coupling.cracks_hinder_heat)
      crack_conduction =
        std::make_unique<CrackConduction>(parameters.coupling,
                                          *heat_solver,
                                          model(),
                                          explicit_solver->partition());
    if (thermal_load)
      coupled_step =
        std::make_unique<CoupledStep>(parameters.coupling,
                                      parameters.heat.solver ==
                                        Parameters::HeatSolverType::steady,
                                      *explicit_solver,
                                      *heat_solver,
                                      *thermal_load,
                                      crack_conduction.get(),
                                      model(),
                                      loop.coupled,
                                      log);
  }

  void
  Simulator::set_up_output(const bool resume)
  {
    // process 0 opens the files; the others' writer writes nothing. At
    // once on every process: finding the monitor points is collective.
    collectively<InputError>(MPI_COMM_WORLD, [&]() {
      // the part's triangulation and DoFs (none without mechanics), its
      // own tets
      output = std::make_unique<OutputWriter>(
        parameters.output,
        parameters.monitors,
        *local_model->triangulation,
        explicit_solver ? local_model->dof_handler.get() : nullptr,
        thermal_dof_handler.get(),
        thermal_load != nullptr,
        resume,
        explicit_solver && explicit_solver->mass_scaled(),
        part_tets());
    });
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
  Simulator::update_thermal_load()
  {
    coupled_step->apply_thermal_load();
  }

  unsigned int
  Simulator::relax_mechanics()
  {
    return coupled_step->relax_mechanics();
  }
} // namespace fdem
