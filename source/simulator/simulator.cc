#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>

#include <fdem/io/output.h>
#include <fdem/mesh/mesh.h>
#include <fdem/simulator/simulator.h>

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <ostream>

#include <omp.h>

namespace fdem
{
  namespace
  {
    double
    wall_time()
    {
      return std::chrono::duration<double>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
    }
  } // namespace

  Simulator::Simulator(const Parameters::All &prm, std::ostream &log_stream)
    : parameters(prm)
    , log(log_stream)
  {
    if (parameters.n_threads == 0)
      parameters.n_threads = omp_get_max_threads(); // cores or OMP_NUM_THREADS
  }

  Simulator::~Simulator() = default;

  void
  Simulator::setup()
  {
    std::filesystem::create_directories(parameters.output.directory);
    triangulation = std::make_unique<dealii::Triangulation<3>>();
    create_mesh(parameters.mesh, parameters.output.directory, *triangulation);
    // set after meshing: the gmsh library resets the OpenMP thread count
    omp_set_num_threads(parameters.n_threads);

    // Per-tet nodes: the DoFs of a discontinuous linear vector element.
    fe =
      std::make_unique<dealii::FESystem<3, 3>>(dealii::FE_SimplexDGP<3>(1), 3);
    dof_handler = std::make_unique<dealii::DoFHandler<3>>(*triangulation);
    dof_handler->distribute_dofs(*fe);

    fdem_model.build(*triangulation, *dof_handler);
    explicit_solver = std::make_unique<ExplicitSolver>(fdem_model, parameters);
    output = std::make_unique<OutputWriter>(parameters.output, *dof_handler);
    print_summary();
  }

  void
  Simulator::print_summary() const
  {
    log << fdem_model.summary() << "\n";
    std::map<unsigned int, unsigned int> per_material;
    for (const auto m : fdem_model.material)
      ++per_material[m];
    for (const auto &pm : per_material)
      {
        const auto &m = parameters.materials[pm.first];
        log << "Material " << pm.first << " (" << pm.second
            << " tets): rho = " << m.density
            << " kg/m^3, E = " << m.youngs_modulus
            << " Pa, nu = " << m.poissons_ratio
            << ", f_t = " << m.tensile_strength << " Pa, c = " << m.cohesion
            << " Pa, G_I = " << m.energy_mode_I
            << ", G_II = " << m.energy_mode_II
            << " J/m^2, p_f = " << m.fracture_penalty << " Pa\n";
      }
    const double n_steps =
      parameters.time.end_time / explicit_solver->time_step();
    log << "Time step " << explicit_solver->time_step() << " s (stable limit "
        << explicit_solver->stable_time_step() << " s), about "
        << static_cast<unsigned long>(std::ceil(n_steps))
        << " steps to t = " << parameters.time.end_time << " s; "
        << omp_get_max_threads() << " thread(s); output in '"
        << parameters.output.directory << "'" << std::endl;
  }

  void
  Simulator::report_progress(const bool force)
  {
    const double now = wall_time();
    if (!force && now - last_progress < parameters.output.progress_interval)
      return;
    last_progress         = now;
    const auto  &s        = *explicit_solver;
    const double fraction = s.time / parameters.time.end_time;
    const double eta =
      fraction > 0 ? (now - wall_start) * (1 - fraction) / fraction : 0;
    log << "step " << s.step << ", t = " << std::setprecision(4) << s.time
        << " s (" << std::fixed << std::setprecision(1) << 100 * fraction
        << "%), broken joints "
        << s.broken_count[1] + s.broken_count[2] + s.broken_count[3]
        << ", wall " << now - wall_start << " s, ETA " << eta << " s"
        << std::defaultfloat << std::setprecision(6) << std::endl;
  }

  void
  Simulator::run()
  {
    setup();
    auto        &s           = *explicit_solver;
    const double end_time    = parameters.time.end_time;
    const auto   max_steps   = parameters.time.max_steps;
    const double vtu_every   = parameters.output.vtu_interval;
    const auto   stats_every = parameters.output.statistics_interval;
    double       next_vtu    = vtu_every;
    wall_start = last_progress = wall_time();

    output->write_statistics(s);
    output->write_snapshot(fdem_model, s);
    while (s.time < end_time * (1 - 1e-12) &&
           (max_steps == 0 || s.step < max_steps))
      {
        s.advance();
        if (s.step % stats_every == 0)
          {
            s.check_stability();
            output->write_statistics(s);
            output->write_new_events(s);
          }
        if (vtu_every > 0 && s.time >= next_vtu * (1 - 1e-12))
          {
            output->write_snapshot(fdem_model, s);
            next_vtu += vtu_every;
          }
        report_progress(false);
      }
    s.check_stability();
    if (s.step % stats_every != 0)
      output->write_statistics(s);
    output->write_new_events(s);
    if (!(vtu_every > 0 &&
          std::abs(s.time - (next_vtu - vtu_every)) < 1e-12 * end_time))
      output->write_snapshot(fdem_model, s);
    report_progress(true);
    const auto &b = s.broken_count;
    log << "Done: " << s.step << " steps, t = " << s.time
        << " s; broken joints: " << b[1] << " mode I, " << b[2] << " mode II, "
        << b[3] << " mode I-II" << std::endl;
  }
} // namespace fdem
