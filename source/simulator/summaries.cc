// What a run says of itself at its start: the mesh, the materials, the
// steps and where the output goes.
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <fdem/base/checkpoint.h>
#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>
#include <fdem/discretization/local_model.h>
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
  void
  Simulator::print_summary() const
  {
    const FDEMModel &m = model();
    const Partition &P = explicit_solver->partition();
    // the whole mesh's counts: sums of the processes' own tets and joints
    // (collective)
    const auto sum = [&](const unsigned long n) {
      return dealii::Utilities::MPI::sum(n, MPI_COMM_WORLD);
    };
    double min[2] = {-m.min_edge, -m.min_height}, hi = m.max_edge;
    MPI_Allreduce(MPI_IN_PLACE, min, 2, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    const unsigned long held =
      dealii::Utilities::MPI::max<unsigned long>(m.n_tets, MPI_COMM_WORLD);
    const double megabytes =
      dealii::Utilities::MPI::max(1e-6 * local_model->memory_consumption(),
                                  MPI_COMM_WORLD);
    log << "Mesh: " << local_model->n_global_tets << " tetrahedra, "
        << local_model->n_global_joints << " joint elements, "
        << sum(m.boundary_faces.size()) << " boundary faces, "
        << 4ul * local_model->n_global_tets << " FDEM nodes\n"
        << "      edge length " << -min[0] << " .. "
        << dealii::Utilities::MPI::max(hi, MPI_COMM_WORLD)
        << " m, smallest element height " << -min[1] << " m\n";
    if (P.n_ranks > 1)
      log << "Distributed mesh: " << P.n_ranks << " parts; the largest holds "
          << held << " tets (its own and the ghosts around them), " << megabytes
          << " MB\n";
    std::vector<unsigned long> count(256, 0);
    for (unsigned int t = P.tet_begin; t < P.tet_end; ++t)
      ++count[m.material[t]];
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
          n += m.grain_boundary(j) && P.owns_joint(j);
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
    log << "Mesh: " << local_model->n_global_tets << " tetrahedra, "
        << thermal_dof_handler->n_dofs() << " temperature nodes\n";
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
    if (n_processes() > 1)
      log << "; on the parts of the mesh of " << n_processes() << " processes";
    log << "; output in '" << parameters.output.directory << "'" << std::endl;
  }
} // namespace fdem
