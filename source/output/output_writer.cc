#include <deal.II/base/data_out_base.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/grid/filtered_iterator.h>
#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>
#include <fdem/output/output_writer.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace fdem
{
  OutputWriter::OutputWriter(const Parameters::Output       &output,
                             const Parameters::Monitors     &monitors,
                             const dealii::Triangulation<3> &tria,
                             const dealii::DoFHandler<3>    *mech,
                             const dealii::DoFHandler<3>    *thermal,
                             const bool                      coupled,
                             const bool                      resume,
                             const bool                      mass_scaling,
                             const TetRanges                &tets)
    : output_directory(output.directory)
    , mechanics_dofs(mech)
    , thermal_dofs(thermal)
    , recovered_stress(output.recovered_stress)
    , hdf5(output.field_format == Parameters::FieldFormat::hdf5)
    , compression(output.vtu_compression == Parameters::VtuCompression::fast ?
                    dealii::DataOutBase::VtkFlags::best_speed :
                  output.vtu_compression == Parameters::VtuCompression::small ?
                    dealii::DataOutBase::VtkFlags::best_compression :
                    dealii::DataOutBase::VtkFlags::default_compression)
    , active(this_process() == 0)
    , ranges(tets)
  {
    // the XDMF records of HDF5 snapshots count nodes in 32 bits (deal.II's
    // XDMFEntry): a solution snapshot has 4 per tet, a cracks snapshot 3
    // per broken joint (at most 2 joints per tet)
    const unsigned int n_tets = ranges.tet_range.back();
    if (hdf5 && 6. * n_tets > std::numeric_limits<unsigned int>::max())
      throw InputError(
        "The mesh has " + std::to_string(n_tets) +
        " tets: more than the 715,827,882 whose HDF5 snapshots an XDMF "
        "record can list (their node counts are 32-bit numbers); set "
        "'output/field format = vtu'.");
    // with more than one process, process 0 writes every file but the
    // pieces of the snapshots; every process finds the monitor points
    if (active)
      std::filesystem::create_directories(output_directory);
    monitor_writer = std::make_unique<MonitorWriter>(monitors,
                                                     tria,
                                                     ranges,
                                                     output_directory,
                                                     mech != nullptr,
                                                     thermal != nullptr,
                                                     resume);
    if (!active)
      return;
    const std::string dir = output_directory;
    // a resumed run appends to the files (cut back to the checkpoint by
    // state()) and writes no headers
    auto open = [&](std::ofstream &f, const std::string &name) {
      f.open(dir + "/" + name, resume ? std::ios::app : std::ios::out);
      if (!f)
        throw InputError("Cannot write to the output folder '" + dir +
                         "' (parameter 'output/directory').");
      f << std::setprecision(12);
    };
    if (mech)
      {
        open(statistics, "statistics.csv");
        open(breaks, "breaks.csv");
        if (!resume)
          statistics
            << "time,step,kinetic_energy,strain_energy,joint_elastic_energy,"
               "joint_dissipated_energy,damping_work,boundary_work,gravity_"
               "work,"
               "broken_joints,broken_mode_I,broken_mode_II,broken_mode_I_II,"
               "contact_energy,friction_dissipation,contact_candidates,"
               "contact_pairs,contact_normal_force,contact_detections,"
               "thermal_work"
            << (mass_scaling ? ",added_mass_fraction\n" : "\n");
        if (!resume)
          breaks << "step,coupled_step,time,joint,mode,x,y,z,tensile_"
                    "strength,grain_boundary\n";
      }
    if (thermal)
      {
        open(heat_statistics, "heat.csv");
        if (!resume)
          heat_statistics << "time,step,min_temperature,max_temperature,"
                             "stored_heat,boundary_heat,boundary_flow\n";
      }

    if (coupled)
      {
        open(coupled_statistics, "coupled.csv");
        if (!resume)
          coupled_statistics
            << "coupled_step,time,mechanical_steps,kinetic_energy_ratio,"
               "mechanical_time_step,mechanical_time,broken_joints,"
               "softening_joints\n";
        coupled_statistics << std::setprecision(10);
      }
  }

  OutputWriter::~OutputWriter() = default;

  void
  OutputWriter::write_snapshot(const double          time,
                               const unsigned long   step,
                               const FDEMModel      *model,
                               const ExplicitSolver *solver,
                               const HeatSolver     *heat)
  {
    if (!active && !in_pieces())
      return;
    const std::string suffix = [&] {
      std::ostringstream s;
      s << std::setw(5) << std::setfill('0') << snapshot++;
      return s.str();
    }();
    write_fields("solution_" + suffix, true, time, step, model, solver, heat);
    // the cracks (one file, process 0's), their faces from the joints'
    // owners
    const bool                cracks = solver && solver->n_broken() > 0;
    const std::vector<double> faces =
      cracks ? solver->crack_faces() : std::vector<double>();
    if (active && cracks)
      write_cracks(*solver, faces, "cracks_" + suffix, true);
  }

  void
  OutputWriter::write_last_good_state(const double          time,
                                      const unsigned long   step,
                                      const FDEMModel      *model,
                                      const ExplicitSolver *solver,
                                      const HeatSolver     *heat)
  {
    // (every process its piece, the cracks' faces from the joints' owners)
    if (!active && !in_pieces())
      return;
    write_fields("last_good_state", false, time, step, model, solver, heat);
    if (!solver || solver->breaks().empty())
      return;
    const std::vector<double> faces = solver->crack_faces();
    if (active)
      write_cracks(*solver, faces, "last_good_cracks", false);
  }

  namespace
  {
    /// The XDMF file that lists the HDF5 snapshots @p entries (the content
    /// of each XDMFEntry) as one time series.
    void
    write_xdmf(std::ostream &out, const std::vector<std::string> &entries)
    {
      out << "<?xml version=\"1.0\" ?>\n"
          << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
          << "<Xdmf Version=\"2.0\">\n"
          << "  <Domain>\n"
          << "    <Grid Name=\"CellTime\" GridType=\"Collection\" "
             "CollectionType=\"Temporal\">\n";
      for (const auto &e : entries)
        out << e;
      out << "    </Grid>\n  </Domain>\n</Xdmf>\n";
    }
  } // namespace

  void
  OutputWriter::write_hdf5(
    const std::string                              &name,
    const double                                    time,
    const std::function<void(dealii::DataOutBase::DataOutFilter &,
                             const std::string &)> &write,
    const dealii::ReferenceCell                    &cell,
    const unsigned int                              dim,
    std::vector<std::pair<double, std::string>>    &records,
    std::vector<std::string>                       &xdmf,
    const MPI_Comm                                  comm)
  {
    // per-tet nodes: vertices at the same place stay apart
    dealii::DataOutBase::DataOutFilter filter(
      dealii::DataOutBase::DataOutFilterFlags(false, true));
    const std::string path = output_directory + "/" + name;
    // with processes, each writes its own tets' part (collective on comm)
    write(filter, path + ".tmp");
    const std::uint64_t counts[2] = {filter.n_nodes(), filter.n_cells()};
    std::uint64_t       total[2]  = {counts[0], counts[1]};
    if (comm != MPI_COMM_SELF)
      MPI_Allreduce(counts, total, 2, MPI_UINT64_T, MPI_SUM, comm);
    // (the mesh's size was checked against the 32-bit counts at set-up)
    if (std::max(total[0], total[1]) > std::numeric_limits<unsigned int>::max())
      throw std::logic_error("an HDF5 snapshot too large for its XDMF record");
    if (!active)
      return;
    std::filesystem::rename(path + ".tmp", path);
    dealii::XDMFEntry entry(name,
                            name,
                            time,
                            static_cast<unsigned int>(total[0]),
                            static_cast<unsigned int>(total[1]),
                            dim,
                            3);
    for (unsigned int i = 0; i < filter.n_data_sets(); ++i)
      entry.add_attribute(filter.get_data_set_name(i),
                          filter.get_data_set_dim(i));
    records.emplace_back(time, name);
    xdmf.push_back(entry.get_xdmf_content(3, cell));
    write_pvd_records();
  }

  const dealii::DoFHandler<3> &
  OutputWriter::corner_handler()
  {
    if (!corner_dofs)
      {
        corner_fe   = std::make_unique<dealii::FE_SimplexDGP<3>>(1);
        corner_dofs = std::make_unique<dealii::DoFHandler<3>>(
          mechanics_dofs->get_triangulation());
        corner_dofs->distribute_dofs(*corner_fe);
        corner_dof.resize(4 *
                          corner_dofs->get_triangulation().n_active_cells());
        std::vector<dealii::types::global_dof_index> d(4);
        for (const auto &c : corner_dofs->active_cell_iterators())
          {
            c->get_dof_indices(d);
            for (unsigned int v = 0; v < 4; ++v)
              corner_dof[4 * c->active_cell_index() + v] = d[v];
          }
      }
    return *corner_dofs;
  }

  struct OutputWriter::Fields
  {
    using Out = dealii::DataOut<3>;
    /// the DoF values of the own tets (a part of the mesh numbers its DoFs
    /// globally; each process has those of its own tets)
    using DofVector = dealii::LinearAlgebra::distributed::Vector<double>;
    /// the fields, added to each DataOut the snapshot is written from
    std::vector<std::function<void(Out &)>> add;
    DofVector displacement, velocity, temperature, corner_temperature;
    std::vector<dealii::Vector<float>> cell;
    std::vector<std::string>           cell_names;
    std::vector<DofVector>             recovered;
  };

  namespace
  {
    /// @p v with the DoFs of @p dh this process owns.
    void
    dof_vector(dealii::LinearAlgebra::distributed::Vector<double> &v,
               const dealii::DoFHandler<3>                        &dh)
    {
      v.reinit(dh.locally_owned_dofs(), dh.get_communicator());
    }
  } // namespace

  void
  OutputWriter::write_fields(const std::string    &base,
                             const bool            listed,
                             const double          time,
                             const unsigned long   step,
                             const FDEMModel      *model,
                             const ExplicitSolver *solver,
                             const HeatSolver     *heat)
  {
    // a snapshot (the last good state too) on several processes: each its
    // own tets' piece
    const bool         pieces  = in_pieces();
    const unsigned int t_first = ranges.tet_begin, t_end = ranges.tet_end;
    Fields fields;
    if (model && solver)
      mechanical_fields(fields, t_first, t_end, *model);
    if (recovered_stress && model && solver)
      recovered_stress_fields(fields, t_first, t_end, *solver);
    if (heat)
      thermal_fields(fields, t_first, t_end, *heat);
    // the cell data, from the modules that produce it
    CellFields cells(model ? model->n_tets : heat->corner_nodes().size() / 4,
                     t_first,
                     t_end);
    if (model && solver)
      solver->cell_fields(cells);
    if (heat)
      heat->cell_fields(cells);
    using Out = Fields::Out;
    fields.cell.resize(cells.values.size());
    for (unsigned int k = 0; k < cells.values.size(); ++k)
      {
        fields.cell[k].reinit(cells.n_tets);
        std::copy(cells.values[k].begin(),
                  cells.values[k].end(),
                  fields.cell[k].begin());
        fields.add.push_back([&fields, &cells, k](Out &d) {
          d.add_data_vector(fields.cell[k],
                            cells.names[k],
                            Out::type_cell_data);
        });
      }
    write_field_files(fields, base, listed, time, step, pieces, t_first, t_end);
  }

  void
  OutputWriter::mechanical_fields(Fields            &fields,
                                  const unsigned int t_first,
                                  const unsigned int t_end,
                                  const FDEMModel   &model)
  {
    using Out = Fields::Out;
    const std::vector<
      dealii::DataComponentInterpretation::DataComponentInterpretation>
      vector_field(
        3, dealii::DataComponentInterpretation::component_is_part_of_vector);
    auto &displacement = fields.displacement;
    auto &velocity     = fields.velocity;
    // nodal fields through the DoFs of FESystem(FE_SimplexDGP(1), 3)
    dof_vector(displacement, *mechanics_dofs);
    dof_vector(velocity, *mechanics_dofs);
    for (unsigned int i = 12 * t_first; i < 12 * t_end; ++i)
      {
        displacement[model.dof[i]] = model.x[i] - model.X0[i];
        velocity[model.dof[i]]     = model.v[i];
      }
    for (auto *v : {&displacement, &velocity})
      fields.add.push_back([vector_field, v, velocity = &velocity](Out &d) {
        d.add_data_vector(*v,
                          std::vector<std::string>(
                            3, v == velocity ? "velocity" : "displacement"),
                          Out::type_dof_data,
                          vector_field);
      });
  }

  void
  OutputWriter::recovered_stress_fields(Fields               &fields,
                                        const unsigned int    t_first,
                                        const unsigned int    t_end,
                                        const ExplicitSolver &solver)
  {
    using Out = Fields::Out;
    // the recovered nodal stress, per tet corner (FE_SimplexDGP(1))
    auto &recovered = fields.recovered;
    recovered.resize(7);
    const auto             &dh = corner_handler();
    const std::vector<Mat3> R  = solver.recovered_stress();
    for (auto &r : recovered)
      dof_vector(r, dh);
    for (unsigned int c = 4 * t_first; c < 4 * t_end; ++c)
      {
        double s[7];
        stress_components(R[c], s);
        for (unsigned int k = 0; k < 7; ++k)
          recovered[k][corner_dof[c]] = s[k];
      }
    const auto names = stress_component_names("recovered_");
    for (unsigned int k = 0; k < 7; ++k)
      fields.add.push_back([this, r = &recovered[k], name = names[k]](Out &d) {
        d.add_data_vector(*corner_dofs, *r, name);
      });
  }

  void
  OutputWriter::thermal_fields(Fields            &fields,
                               const unsigned int t_first,
                               const unsigned int t_end,
                               const HeatSolver  &heat)
  {
    using Out = Fields::Out;
    if (heat.split() && mechanics_dofs)
      {
        // cracks split nodes: the temperature of each tet corner
        auto &corner_temperature = fields.corner_temperature;
        dof_vector(corner_temperature, corner_handler());
        for (unsigned int c = 4 * t_first; c < 4 * t_end; ++c)
          corner_temperature[corner_dof[c]] =
            heat.corner_temperature(c);
        fields.add.push_back([this, T = &corner_temperature](Out &d) {
          d.add_data_vector(*corner_dofs, *T, "temperature");
        });
      }
    else
      {
        // the values of the DoFs at the tets [t_first, t_end), from
        // their corners (on a part of the mesh, deal.II numbers the
        // DoFs otherwise than the heat its nodes; each process fills
        // the DoFs it owns, which are at its own tets)
        auto &temperature = fields.temperature;
        dof_vector(temperature, *thermal_dofs);
        const auto &own = thermal_dofs->locally_owned_dofs();
        std::vector<dealii::types::global_dof_index> dofs(4);
        for (const auto &c : thermal_dofs->active_cell_iterators())
          if (const unsigned int t = c->active_cell_index();
              t >= t_first && t < t_end)
            {
              c->get_dof_indices(dofs);
              for (unsigned int v = 0; v < 4; ++v)
                if (own.is_element(dofs[v]))
                  temperature[dofs[v]] =
                    heat.corner_temperature(4 * t + v);
            }
        fields.add.push_back([this, T = &temperature](Out &d) {
          d.add_data_vector(*thermal_dofs, *T, "temperature");
        });
      }
  }

  void
  OutputWriter::write_field_files(const Fields       &fields,
                                  const std::string  &base,
                                  const bool          listed,
                                  const double        time,
                                  const unsigned long step,
                                  const bool          pieces,
                                  const unsigned int  t_first,
                                  const unsigned int  t_end)
  {
    using Out = Fields::Out;
    // the patches of the tets [first, last) (a piece: of this process's)
    const dealii::MappingFE<3>    mapping(dealii::FE_SimplexP<3>(1));
    dealii::DataOutBase::VtkFlags flags;
    flags.compression_level = compression;
    flags.time              = time;
    flags.cycle             = step;
    const auto out = [&](const unsigned int first, const unsigned int last) {
      auto d = std::make_unique<Out>();
      d->attach_dof_handler(mechanics_dofs ? *mechanics_dofs : *thermal_dofs);
      using Cell = Out::cell_iterator;
      if (pieces)
        d->set_cell_selection(
          dealii::FilteredIterator<Cell>([first, last](const Cell &c) {
            return c->is_active() && c->active_cell_index() >= first &&
                   c->active_cell_index() < last;
          }));
      for (const auto &f : fields.add)
        f(*d);
      d->build_patches(mapping, 1);
      d->set_flags(flags);
      return d;
    };
    if (listed && hdf5)
      write_hdf5(
        base + ".h5",
        time,
        [&](dealii::DataOutBase::DataOutFilter &filter,
            const std::string                  &path) {
          const auto d = out(t_first, t_end);
          d->write_filtered_data(filter);
          d->write_hdf5_parallel(filter,
                                 path,
                                 pieces ? ranges.comm : MPI_COMM_SELF);
        },
        dealii::ReferenceCells::Tetrahedron,
        3,
        solution_records,
        solution_xdmf,
        pieces ? ranges.comm : MPI_COMM_SELF);
    else if (pieces)
      {
        // at most cells_per_piece tets a piece, so that the patches of
        // one piece at a time are in memory: process r writes
        // base.RRRR.vtu, or base.RRRR.KKKK.vtu if it has several pieces
        const unsigned int n =
          (t_end - t_first + cells_per_piece - 1) / cells_per_piece;
        std::vector<unsigned int> n_pieces(ranges.n_ranks, 0);
        check_mpi(
          MPI_Allgather(
            &n, 1, MPI_UNSIGNED, n_pieces.data(), 1, MPI_UNSIGNED, ranges.comm),
          "the snapshot's pieces");
        const auto piece = [&base](const unsigned int r,
                                   const unsigned int k,
                                   const unsigned int of) {
          std::ostringstream s;
          s << base << '.' << std::setw(4) << std::setfill('0') << r;
          if (of > 1)
            s << '.' << std::setw(4) << std::setfill('0') << k;
          s << ".vtu";
          return s.str();
        };
        // (adding a vector of a part of the mesh to a DataOut is
        // collective: every process makes as many as the most pieces)
        const unsigned int most =
          *std::max_element(n_pieces.begin(), n_pieces.end());
        std::unique_ptr<Out> d;
        for (unsigned int k = 0; k < most; ++k)
          {
            d.reset();
            const unsigned int first =
              std::min(t_end, t_first + k * cells_per_piece);
            d = out(first, std::min(t_end, first + cells_per_piece));
            if (k < n)
              write_atomically(piece(ranges.rank, k, n),
                               [&](std::ostream &o) { d->write_vtu(o); });
          }
        if (active)
          {
            std::vector<std::string> names;
            for (unsigned int r = 0; r < ranges.n_ranks; ++r)
              for (unsigned int k = 0; k < n_pieces[r]; ++k)
                names.push_back(piece(r, k, n_pieces[r]));
            const std::string name = base + ".pvtu";
            write_atomically(name, [&](std::ostream &o) {
              d->write_pvtu_record(o, names);
            });
            if (listed)
              {
                solution_records.emplace_back(time, name);
                write_pvd_records();
              }
          }
      }
    else
      {
        const std::string name = base + ".vtu";
        const auto        d    = out(t_first, t_end);
        write_atomically(name, [&](std::ostream &o) { d->write_vtu(o); });
        if (listed)
          {
            solution_records.emplace_back(time, name);
            write_pvd_records();
          }
      }
  }

  void
  OutputWriter::write_cracks(const ExplicitSolver      &solver,
                             const std::vector<double> &faces,
                             const std::string         &base,
                             const bool                 listed)
  {
    std::vector<dealii::DataOutBase::Patch<2, 3>> patches;
    for (std::size_t i = 0; i < solver.breaks().size(); ++i)
      {
        const auto                      &e = solver.breaks()[i];
        dealii::DataOutBase::Patch<2, 3> p;
        p.reference_cell = dealii::ReferenceCells::Triangle;
        p.n_subdivisions = 1;
        for (unsigned int k = 0; k < 3; ++k)
          for (unsigned int d = 0; d < 3; ++d)
            p.vertices[k][d] = faces[9 * i + 3 * k + d];
        p.data.reinit(5, 3);
        for (unsigned int k = 0; k < 3; ++k)
          {
            p.data(0, k) = static_cast<float>(e.mode);
            p.data(1, k) = e.time;
            p.data(2, k) = e.step;
            p.data(3, k) = e.tensile_strength;
            p.data(4, k) = e.grain_boundary;
          }
        p.patch_index = patches.size();
        patches.push_back(p);
      }
    const std::vector<std::string> names = {
      "mode", "break_time", "break_step", "tensile_strength", "grain_boundary"};
    dealii::DataOutBase::VtkFlags flags;
    flags.compression_level = compression;
    flags.time              = solver.time;
    flags.cycle             = solver.step;
    if (listed && hdf5)
      {
        write_hdf5(
          base + ".h5",
          solver.time,
          [&](dealii::DataOutBase::DataOutFilter &filter,
              const std::string                  &path) {
            dealii::DataOutBase::write_filtered_data(patches,
                                                     names,
                                                     {},
                                                     filter);
            dealii::DataOutBase::write_hdf5_parallel(patches,
                                                     filter,
                                                     path,
                                                     MPI_COMM_SELF);
          },
          dealii::ReferenceCells::Triangle,
          2,
          crack_records,
          crack_xdmf,
          MPI_COMM_SELF);
        return;
      }
    const std::string name = base + ".vtu";
    write_atomically(name, [&](std::ostream &out) {
      dealii::DataOutBase::write_vtu(patches, names, {}, flags, out);
    });
    if (listed)
      {
        crack_records.emplace_back(solver.time, name);
        write_pvd_records();
      }
  }

  void
  OutputWriter::write_atomically(
    const std::string                         &name,
    const std::function<void(std::ostream &)> &write) const
  {
    // a run stopped while writing leaves no half-written file behind
    const std::string path = output_directory + "/" + name;
    {
      std::ofstream out(path + ".tmp");
      write(out);
      if (!out)
        throw InputError("Cannot write '" + path +
                         "' (parameter 'output/directory').");
    }
    std::filesystem::rename(path + ".tmp", path);
  }

  void
  OutputWriter::write_pvd_records() const
  {
    if (hdf5)
      {
        if (!solution_xdmf.empty())
          write_atomically("solution.xdmf", [&](std::ostream &out) {
            write_xdmf(out, solution_xdmf);
          });
        if (!crack_xdmf.empty())
          write_atomically("cracks.xdmf", [&](std::ostream &out) {
            write_xdmf(out, crack_xdmf);
          });
        return;
      }
    if (!solution_records.empty())
      write_atomically("solution.pvd", [&](std::ostream &out) {
        dealii::DataOutBase::write_pvd_record(out, solution_records);
      });
    if (!crack_records.empty())
      write_atomically("cracks.pvd", [&](std::ostream &out) {
        dealii::DataOutBase::write_pvd_record(out, crack_records);
      });
  }
} // namespace fdem
