#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>

#include <fdem/io/output.h>
#include <fdem/mesh/mesh.h>
#include <fdem/simulator/simulator.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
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

    if (parameters.physics != "thermal")
      {
        // Per-tet nodes: the DoFs of a discontinuous linear vector element.
        fe =
          std::make_unique<dealii::FESystem<3, 3>>(dealii::FE_SimplexDGP<3>(1),
                                                   3);
        dof_handler = std::make_unique<dealii::DoFHandler<3>>(*triangulation);
        dof_handler->distribute_dofs(*fe);
        fdem_model.build(*triangulation, *dof_handler);
        explicit_solver =
          std::make_unique<ExplicitSolver>(fdem_model, parameters);
        print_summary();
      }
    if (parameters.physics != "mechanical")
      {
        // Temperatures on the mesh vertices: the DoFs of FE_SimplexP(1).
        thermal_fe = std::make_unique<dealii::FE_SimplexP<3>>(1);
        thermal_dof_handler =
          std::make_unique<dealii::DoFHandler<3>>(*triangulation);
        thermal_dof_handler->distribute_dofs(*thermal_fe);
        heat_solver = std::make_unique<HeatSolver>(*triangulation,
                                                   *thermal_dof_handler,
                                                   parameters);
        print_thermal_summary();
      }
    if (heat_solver && explicit_solver)
      reference_temperature = tet_temperatures(heat_solver->initial_condition);
    output = std::make_unique<OutputWriter>(parameters,
                                            *triangulation,
                                            dof_handler.get(),
                                            thermal_dof_handler.get());
  }

  void
  Simulator::print_thermal_summary() const
  {
    const auto &h = *heat_solver;
    log << "Mesh: " << triangulation->n_active_cells() << " tetrahedra, "
        << thermal_dof_handler->n_dofs() << " temperature nodes\n";
    if (parameters.heat.solver == "explicit")
      log << "Heat: explicit, step " << h.time_step() << " s in "
          << h.sub_steps() << " sub-step(s); stable limit "
          << h.stable_time_step()
          << " s (eq 23 with m = 1: " << h.paper_critical_time_step() << " s)";
    else
      log << "Heat: " << parameters.heat.solver << " (Trilinos CG + AMG)"
          << (parameters.heat.solver == "implicit" ?
                ", step " + std::to_string(h.time_step()) + " s, theta " +
                  std::to_string(parameters.heat.theta) :
                std::string());
    log << "; output in '" << parameters.output.directory << "'" << std::endl;
  }

  std::vector<double>
  Simulator::tet_temperatures(const std::vector<double> &nodal) const
  {
    const auto         &h = *heat_solver;
    std::vector<double> T(h.tet_nodes.size() / 4);
    for (unsigned int t = 0; t < T.size(); ++t)
      T[t] =
        0.25 * (nodal[h.tet_nodes[4 * t]] + nodal[h.tet_nodes[4 * t + 1]] +
                nodal[h.tet_nodes[4 * t + 2]] + nodal[h.tet_nodes[4 * t + 3]]);
    return T;
  }

  void
  Simulator::update_thermal_load()
  {
    // Delta T of each tet: mean of its 4 nodal temperatures minus the
    // reference (eq 24-26)
    std::vector<double> dT = tet_temperatures(heat_solver->temperature);
    for (unsigned int t = 0; t < dT.size(); ++t)
      dT[t] -= parameters.coupling.reference_is_initial ?
                 reference_temperature[t] :
                 parameters.coupling.reference_temperature;
    explicit_solver->set_temperature_change(dT);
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
            const Energies e = s.energies();
            last_kinetic_ratio =
              e.kinetic / std::max(e.strain + e.joint_elastic, 1e-300);
            if (last_kinetic_ratio < c.kinetic_tolerance)
              break;
          }
      }
    return n;
  }

  void
  Simulator::run_coupled()
  {
    auto       &h = *heat_solver;
    auto       &s = *explicit_solver;
    const auto &p = parameters.heat;
    const auto &c = parameters.coupling;
    wall_start = last_progress = wall_time();
    std::ofstream coupled(parameters.output.directory + "/coupled.csv");
    coupled << "coupled_step,time,mechanical_steps,kinetic_energy_ratio,"
               "mechanical_time_step,mechanical_time,broken_joints,"
               "softening_joints\n"
            << std::setprecision(10);
    auto record = [&](const unsigned int n_mech) {
      // softening: past the peak of the cohesive law, not yet broken
      unsigned int softening = 0;
      for (unsigned int j = 0; j < fdem_model.n_joints; ++j)
        softening += fdem_model.joint_damage[j] > 0 &&
                     fdem_model.joint_state[j] == FailureMode::intact;
      coupled << h.step << ',' << h.time << ',' << n_mech << ','
              << last_kinetic_ratio << ',' << s.time_step() << ',' << s.time
              << ','
              << s.broken_count[1] + s.broken_count[2] + s.broken_count[3]
              << ',' << softening << '\n';
    };
    output->write_snapshot(h.time, h.step, &fdem_model, &s, &h);
    output->write_monitors(h.time, h.step, &s, &h);
    output->write_heat_statistics(h);
    output->write_statistics(s);
    unsigned long n_mech_total = 0;
    // wall time of the parts of a coupled step: heat, thermal load,
    // mechanics, output (events, statistics, monitors, snapshots)
    double     spent[4] = {0, 0, 0, 0};
    const auto timed    = [&](const unsigned int part, const auto &work) {
      const double start = wall_time();
      work();
      spent[part] += wall_time() - start;
    };
    auto coupled_step = [&](const bool steady) {
      // Fig. 8: heat conduction, thermal load, N mechanical steps
      timed(0, [&]() {
        if (steady)
          h.solve_steady();
        else
          h.advance();
      });
      s.coupled_step = h.step;
      timed(1, [&]() { update_thermal_load(); });
      unsigned int n = 0;
      timed(2, [&]() {
        n = relax_mechanics();
        s.check_stability();
      });
      n_mech_total += n;
      timed(3, [&]() { output->write_new_events(s); });
      return n;
    };
    if (p.solver == "steady")
      {
        const unsigned int n = coupled_step(true);
        record(n);
      }
    else
      while (h.time < p.end_time * (1 - 1e-12))
        {
          const unsigned int n            = coupled_step(false);
          const double       output_start = wall_time();
          if (h.step % p.statistics_interval == 0)
            {
              record(n);
              output->write_heat_statistics(h);
              output->write_statistics(s);
            }
          if (h.step % parameters.monitors.interval == 0)
            output->write_monitors(h.time, h.step, &s, &h);
          if (c.output_interval > 0 && h.step % c.output_interval == 0)
            output->write_snapshot(h.time, h.step, &fdem_model, &s, &h);
          const double now = wall_time();
          spent[3] += now - output_start;
          if (now - last_progress > parameters.output.progress_interval)
            {
              last_progress    = now;
              const double f   = h.time / p.end_time;
              const double eta = (now - wall_start) * (1 - f) / f;
              log << "coupled step " << h.step << ", t = " << h.time << " s ("
                  << std::fixed << std::setprecision(1) << 100 * f
                  << "%), broken joints "
                  << s.broken_count[1] + s.broken_count[2] + s.broken_count[3]
                  << ", ETA " << eta << " s" << std::defaultfloat
                  << std::setprecision(6) << std::endl;
            }
        }
    output->write_heat_statistics(h);
    output->write_statistics(s);
    output->write_monitors(h.time, h.step, &s, &h);
    output->write_snapshot(h.time, h.step, &fdem_model, &s, &h);
    const auto &b = s.broken_count;
    log << "Done: " << h.step << " coupled steps, " << n_mech_total
        << " mechanical steps, t = " << h.time << " s; broken joints: " << b[1]
        << " mode I, " << b[2] << " mode II, " << b[3] << " mode I-II"
        << std::endl;
    log << "Wall time " << wall_time() - wall_start << " s: heat " << spent[0]
        << " s, thermal load " << spent[1] << " s, mechanics " << spent[2]
        << " s (" << 1e3 * spent[2] / std::max<unsigned long>(n_mech_total, 1)
        << " ms per mechanical step), output " << spent[3] << " s" << std::endl;
  }

  void
  Simulator::run_thermal()
  {
    auto       &h = *heat_solver;
    const auto &p = parameters.heat;
    wall_start = last_progress = wall_time();
    output->write_heat_statistics(h);
    output->write_monitors(h.time, h.step, nullptr, &h);
    if (p.solver == "steady")
      {
        const unsigned int it = h.solve_steady();
        output->write_heat_statistics(h);
        output->write_monitors(h.time, h.step, nullptr, &h);
        output->write_snapshot(h.time, h.step, nullptr, nullptr, &h);
        log << "Steady state: " << it << " CG iterations" << std::endl;
        return;
      }
    output->write_snapshot(h.time, h.step, nullptr, nullptr, &h);
    while (h.time < p.end_time * (1 - 1e-12))
      {
        h.advance();
        for (const double T : {h.temperature.front(), h.temperature.back()})
          if (!std::isfinite(T))
            throw InstabilityError("The temperature became NaN/inf at step " +
                                   std::to_string(h.step) + ".");
        if (h.step % p.statistics_interval == 0)
          output->write_heat_statistics(h);
        if (h.step % parameters.monitors.interval == 0)
          output->write_monitors(h.time, h.step, nullptr, &h);
        if (p.output_interval > 0 && h.step % p.output_interval == 0)
          output->write_snapshot(h.time, h.step, nullptr, nullptr, &h);
        const double now = wall_time();
        if (now - last_progress > parameters.output.progress_interval)
          {
            last_progress = now;
            log << "heat step " << h.step << ", t = " << h.time << " s ("
                << 100 * h.time / p.end_time << "%)" << std::endl;
          }
      }
    if (h.step % p.statistics_interval != 0)
      output->write_heat_statistics(h);
    if (p.output_interval == 0 || h.step % p.output_interval != 0)
      output->write_snapshot(h.time, h.step, nullptr, nullptr, &h);
    log << "Done: " << h.step << " heat steps, t = " << h.time
        << " s; stored heat " << h.stored_heat() << " J" << std::endl;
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
    const auto &es = *explicit_solver;
    log << "Time step " << es.time_step() << " s (stable limit "
        << es.stable_time_step() << " s";
    log << "), about " << static_cast<unsigned long>(std::ceil(n_steps))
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
    if (heat_solver && explicit_solver)
      {
        run_coupled();
        return;
      }
    if (heat_solver)
      {
        run_thermal();
        return;
      }
    auto        &s           = *explicit_solver;
    const double end_time    = parameters.time.end_time;
    const auto   max_steps   = parameters.time.max_steps;
    const double vtu_every   = parameters.output.vtu_interval;
    const auto   stats_every = parameters.output.statistics_interval;
    double       next_vtu    = vtu_every;
    wall_start = last_progress = wall_time();

    output->write_statistics(s);
    output->write_monitors(s.time, s.step, &s, nullptr);
    output->write_snapshot(s.time, s.step, &fdem_model, &s, nullptr);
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
        if (s.step % parameters.monitors.interval == 0)
          output->write_monitors(s.time, s.step, &s, nullptr);
        if (vtu_every > 0 && s.time >= next_vtu * (1 - 1e-12))
          {
            output->write_snapshot(s.time, s.step, &fdem_model, &s, nullptr);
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
      output->write_snapshot(s.time, s.step, &fdem_model, &s, nullptr);
    report_progress(true);
    const auto &b = s.broken_count;
    log << "Done: " << s.step << " steps, t = " << s.time
        << " s; broken joints: " << b[1] << " mode I, " << b[2] << " mode II, "
        << b[3] << " mode I-II" << std::endl;
  }
} // namespace fdem
