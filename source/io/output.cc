#include <deal.II/base/data_out_base.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <fdem/io/output.h>

#include <filesystem>
#include <iomanip>

namespace fdem
{
  OutputWriter::OutputWriter(const Parameters::Output    &prm,
                             const dealii::DoFHandler<3> &dh)
    : output_directory(prm.directory)
    , dof_handler(dh)
  {
    std::filesystem::create_directories(output_directory);
    statistics.open(output_directory + "/statistics.csv");
    breaks.open(output_directory + "/breaks.csv");
    if (!statistics || !breaks)
      throw InputError("Cannot write to the output folder '" +
                       output_directory + "' (parameter 'output/directory').");
    statistics
      << "time,step,kinetic_energy,strain_energy,joint_elastic_energy,"
         "joint_dissipated_energy,damping_work,boundary_work,gravity_work,"
         "broken_joints,broken_mode_I,broken_mode_II,broken_mode_I_II\n";
    breaks << "step,time,joint,mode,x,y,z\n";
    statistics << std::setprecision(10);
    breaks << std::setprecision(10);
  }

  void
  OutputWriter::write_statistics(const ExplicitSolver &solver)
  {
    const Energies e = solver.energies();
    const auto    &b = solver.broken_count;
    statistics << solver.time << ',' << solver.step << ',' << e.kinetic << ','
               << e.strain << ',' << e.joint_elastic << ','
               << e.joint_dissipated << ',' << e.damping << ','
               << e.boundary_work << ',' << e.gravity_work << ','
               << b[1] + b[2] + b[3] << ',' << b[1] << ',' << b[2] << ','
               << b[3] << '\n';
    statistics.flush();
  }

  void
  OutputWriter::write_new_events(const ExplicitSolver &solver)
  {
    static const char *names[] = {"intact", "I", "II", "I-II"};
    for (; events_written < solver.events.size(); ++events_written)
      {
        const auto &e = solver.events[events_written];
        breaks << e.step << ',' << e.time << ',' << e.joint << ','
               << names[static_cast<unsigned int>(e.mode)] << ','
               << e.position[0] << ',' << e.position[1] << ',' << e.position[2]
               << '\n';
      }
    breaks.flush();
  }

  void
  OutputWriter::write_snapshot(const FDEMModel      &model,
                               const ExplicitSolver &solver)
  {
    const std::string suffix = [&] {
      std::ostringstream s;
      s << std::setw(5) << std::setfill('0') << snapshot++;
      return s.str();
    }();

    // nodal fields through the DoFs of FESystem(FE_SimplexDGP(1), 3)
    dealii::Vector<double> displacement(dof_handler.n_dofs()),
      velocity(dof_handler.n_dofs());
    for (unsigned int i = 0; i < 3 * model.n_nodes; ++i)
      {
        displacement[model.dof[i]] = model.x[i] - model.X0[i];
        velocity[model.dof[i]]     = model.v[i];
      }
    const unsigned int                 n = model.n_tets;
    std::vector<dealii::Vector<float>> cell(9, dealii::Vector<float>(n));
    static const char                 *cell_names[9] = {"stress_xx",
                                                        "stress_yy",
                                                        "stress_zz",
                                                        "stress_xy",
                                                        "stress_yz",
                                                        "stress_xz",
                                                        "max_principal_stress",
                                                        "material_id",
                                                        "joint_damage"};
    for (unsigned int t = 0; t < n; ++t)
      {
        const Mat3                    T = solver.stress(t);
        dealii::SymmetricTensor<2, 3> s;
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = i; j < 3; ++j)
            s[i][j] = 0.5 * (T[3 * i + j] + T[3 * j + i]);
        cell[0][t]  = s[0][0];
        cell[1][t]  = s[1][1];
        cell[2][t]  = s[2][2];
        cell[3][t]  = s[0][1];
        cell[4][t]  = s[1][2];
        cell[5][t]  = s[0][2];
        cell[6][t]  = dealii::eigenvalues(s)[0];
        cell[7][t]  = model.material[t];
        double dmax = 0;
        for (unsigned int fc = 0; fc < 4; ++fc)
          if (model.face_joint[4 * t + fc] >= 0)
            dmax =
              std::max(dmax,
                       model.joint_damage[model.face_joint[4 * t + fc] >> 1]);
        cell[8][t] = dmax;
      }

    dealii::DataOut<3> data_out;
    data_out.attach_dof_handler(dof_handler);
    const std::vector<
      dealii::DataComponentInterpretation::DataComponentInterpretation>
      vector_field(
        3, dealii::DataComponentInterpretation::component_is_part_of_vector);
    data_out.add_data_vector(displacement,
                             std::vector<std::string>(3, "displacement"),
                             dealii::DataOut<3>::type_dof_data,
                             vector_field);
    data_out.add_data_vector(velocity,
                             std::vector<std::string>(3, "velocity"),
                             dealii::DataOut<3>::type_dof_data,
                             vector_field);
    for (unsigned int k = 0; k < 9; ++k)
      data_out.add_data_vector(cell[k],
                               cell_names[k],
                               dealii::DataOut<3>::type_cell_data);
    const dealii::MappingFE<3> mapping(dealii::FE_SimplexP<3>(1));
    data_out.build_patches(mapping, 1);
    dealii::DataOutBase::VtkFlags flags;
    flags.time  = solver.time;
    flags.cycle = solver.step;
    data_out.set_flags(flags);
    const std::string name = "solution_" + suffix + ".vtu";
    std::ofstream     out(output_directory + "/" + name);
    data_out.write_vtu(out);
    solution_records.emplace_back(solver.time, name);
    std::ofstream pvd(output_directory + "/solution.pvd");
    dealii::DataOutBase::write_pvd_record(pvd, solution_records);

    if (solver.broken_count[1] + solver.broken_count[2] +
          solver.broken_count[3] >
        0)
      write_cracks(model, solver, "cracks_" + suffix + ".vtu");
  }

  void
  OutputWriter::write_cracks(const FDEMModel      &model,
                             const ExplicitSolver &solver,
                             const std::string    &name)
  {
    std::vector<dealii::DataOutBase::Patch<2, 3>> patches;
    for (const auto &e : solver.events)
      {
        dealii::DataOutBase::Patch<2, 3> p;
        p.reference_cell = dealii::ReferenceCells::Triangle;
        p.n_subdivisions = 1;
        for (unsigned int k = 0; k < 3; ++k)
          for (unsigned int d = 0; d < 3; ++d)
            p.vertices[k][d] =
              0.5 * (model.x[3 * model.joint_node(e.joint, 0, k) + d] +
                     model.x[3 * model.joint_node(e.joint, 1, k) + d]);
        p.data.reinit(3, 3);
        for (unsigned int k = 0; k < 3; ++k)
          {
            p.data(0, k) = static_cast<float>(e.mode);
            p.data(1, k) = e.time;
            p.data(2, k) = e.step;
          }
        p.patch_index = patches.size();
        patches.push_back(p);
      }
    const std::vector<std::string> names = {"mode", "break_time", "break_step"};
    dealii::DataOutBase::VtkFlags  flags;
    flags.time  = solver.time;
    flags.cycle = solver.step;
    std::ofstream out(output_directory + "/" + name);
    dealii::DataOutBase::write_vtu(patches, names, {}, flags, out);
    crack_records.emplace_back(solver.time, name);
    std::ofstream pvd(output_directory + "/cracks.pvd");
    dealii::DataOutBase::write_pvd_record(pvd, crack_records);
  }
} // namespace fdem
