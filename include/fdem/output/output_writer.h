#ifndef fdem_output_output_writer_h
#define fdem_output_output_writer_h

#include <deal.II/base/data_out_base.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe.h>
#include <deal.II/grid/tria.h>

#include <fdem/base/checkpoint.h>
#include <fdem/discretization/fdem_model.h>
#include <fdem/discretization/partition.h>
#include <fdem/mechanics/explicit_solver.h>
#include <fdem/output/monitors.h>
#include <fdem/output/parameters.h>
#include <fdem/thermal/heat_solver.h>

#include <array>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace fdem
{
  /**
   * Everything the program writes to the output folder:
   * - solution_NNNNN.vtu + solution.pvd: displacement and velocity of the
   *   per-tet nodes (discontinuous across broken joints), stress tensor,
   *   max principal stress (tension positive), material id, joint damage;
   *   temperature and heat flux when heat conduction runs;
   * - cracks_NNNNN.vtu + cracks.pvd: the broken joints as triangles with
   *   their mode (1: I, 2: II, 3: I-II) and break time;
   * - statistics.csv: energies and broken joints per mode over time;
   * - breaks.csv: every break (step, time, joint, mode, position);
   * - heat.csv: temperature range, stored heat and the heat that entered
   *   through the boundaries;
   * - monitors.csv: the fields at the named monitor points (MonitorWriter);
   * - coupled.csv: per coupled step, the mechanical steps it ran, the
   *   kinetic energy ratio, broken and softening joints.
   * The mechanical parts are written when a mechanical solver is given, the
   * thermal ones when a heat solver is. With more than one MPI process,
   * process 0 writes every file but the pieces of the snapshots, which
   * each process writes of its own tets; the rows are sums and values
   * that the processes send it (collective calls).
   */
  class OutputWriter
  {
  public:
    /// @p coupled: a thermo-mechanical run (coupled.csv); @p resume: a run
    /// that continues from a checkpoint appends to the files, which state()
    /// then cuts back to the checkpoint; @p mass_scaling: statistics.csv
    /// gets the added mass fraction. @p tria is this process's part of
    /// the mesh (LocalModel) and @p tets the processes' tets
    /// (ExplicitSolver::partition()); with several processes the snapshots
    /// are in pieces, each process its own tets'.
    OutputWriter(const Parameters::Output       &output,
                 const Parameters::Monitors     &monitors,
                 const dealii::Triangulation<3> &tria,
                 const dealii::DoFHandler<3>    *mechanics_dofs,
                 const dealii::DoFHandler<3>    *thermal_dofs,
                 bool                            coupled,
                 bool                            resume,
                 bool                            mass_scaling,
                 const TetRanges                &tets);
    ~OutputWriter();

    void
    write_snapshot(double                time,
                   unsigned long         step,
                   const FDEMModel      *model,
                   const ExplicitSolver *solver,
                   const HeatSolver     *heat);

    /// The state before a run became unstable, for a look at it:
    /// last_good_state.vtu (and last_good_cracks.vtu), not in the .pvd.
    void
    write_last_good_state(double                time,
                          unsigned long         step,
                          const FDEMModel      *model,
                          const ExplicitSolver *solver,
                          const HeatSolver     *heat);

    /// A row of statistics.csv (collective with processes: the energies
    /// are sums over every process's blocks, the whole state not needed).
    void
    write_statistics(const ExplicitSolver &solver);

    void
    write_heat_statistics(const HeatSolver &heat);

    void
    write_monitors(double                time,
                   unsigned long         step,
                   const ExplicitSolver *solver,
                   const HeatSolver     *heat);

    /// A row of coupled.csv (@p softening: joints past their peak, not
    /// broken).
    void
    write_coupled_step(unsigned long         coupled_step,
                       double                time,
                       unsigned int          mechanical_steps,
                       double                kinetic_ratio,
                       unsigned int          softening,
                       const ExplicitSolver &solver);

    /// Append the breaks that happened since the last call, with the broken
    /// joint's tensile strength and whether it lay between two grains.
    void
    write_new_events(const ExplicitSolver &solver);

    /// Save the output's state (the length of every CSV file, the
    /// snapshots so far), or restore it: cut the files back to it, list
    /// exactly those snapshots in the .pvd files and remove later ones.
    void
    state(Checkpoint &c);

  private:
    /// Write @p name in the output folder through a temporary file.
    void
    write_atomically(const std::string                         &name,
                     const std::function<void(std::ostream &)> &write) const;
    void
    write_pvd_records() const;
    /// The fields as @p base.vtu or .h5; @p listed: a snapshot of the
    /// series (in the field format), else a single VTU file. A snapshot
    /// in VTU on several processes is @p base.pvtu, listing the pieces
    /// @p base.RRRR.vtu that each process writes of its own tets
    /// (collective).
    void
    write_fields(const std::string    &base,
                 bool                  listed,
                 double                time,
                 unsigned long         step,
                 const FDEMModel      *model,
                 const ExplicitSolver *solver,
                 const HeatSolver     *heat);
    /// The fields of one snapshot (write_fields()): the vectors the
    /// DataOut objects it is written from read, and the calls that add
    /// them to each, in order.
    struct Fields;
    /// write_fields(): the per-tet nodal displacement and velocity of the
    /// tets [@p first, @p last) (their cell data: the modules'
    /// cell_fields()).
    void
    mechanical_fields(Fields            &fields,
                      unsigned int       first,
                      unsigned int       last,
                      const FDEMModel   &model);
    /// write_fields(): the recovered nodal stress per tet corner
    /// (output/recovered stress) of the tets [@p first, @p last).
    void
    recovered_stress_fields(Fields               &fields,
                            unsigned int          first,
                            unsigned int          last,
                            const ExplicitSolver &solver);
    /// write_fields(): the temperature (per tet corner where cracks split
    /// the nodes) of the tets [@p first, @p last).
    void
    thermal_fields(Fields           &fields,
                   unsigned int      first,
                   unsigned int      last,
                   const HeatSolver &heat);
    /// write_fields(): @p fields of the tets [@p first, @p last) as
    /// @p base.h5, @p base.vtu or (@p pieces) this process's pieces of
    /// @p base.pvtu, and the records that list them (collective).
    void
    write_field_files(const Fields      &fields,
                      const std::string &base,
                      bool               listed,
                      double             time,
                      unsigned long      step,
                      bool               pieces,
                      unsigned int       first,
                      unsigned int       last);
    /// The cracks: a triangle per break at @p faces
    /// (ExplicitSolver::crack_faces()).
    void
    write_cracks(const ExplicitSolver      &solver,
                 const std::vector<double> &faces,
                 const std::string         &base,
                 bool                       listed);
    /// Write @p name (HDF5) through @p write, a temporary file and a
    /// rename, and list it in the series of @p records and @p xdmf.
    void
    write_hdf5(const std::string                              &name,
               double                                          time,
               const std::function<void(dealii::DataOutBase::DataOutFilter &,
                                        const std::string &)> &write,
               const dealii::ReferenceCell                    &cell,
               unsigned int                                    dim,
               std::vector<std::pair<double, std::string>>    &records,
               std::vector<std::string>                       &xdmf,
               MPI_Comm                                        comm);

    std::string                  output_directory;
    const dealii::DoFHandler<3> *mechanics_dofs;
    const dealii::DoFHandler<3> *thermal_dofs;
    /// a scalar FE_SimplexDGP(1) for the temperatures of split thermal
    /// nodes (one value per tet corner; made at the first split)
    std::unique_ptr<dealii::FiniteElement<3>> corner_fe;
    std::unique_ptr<dealii::DoFHandler<3>>    corner_dofs;
    /// the DoF of each tet corner 4 t + v in corner_dofs
    std::vector<dealii::types::global_dof_index> corner_dof;
    bool recovered_stress = false; ///< write the recovered nodal stress
    /// corner_dofs, made at the first call
    const dealii::DoFHandler<3>                                             &
    corner_handler();
    std::vector<std::pair<double, std::string>> solution_records, crack_records;
    /// HDF5 output: the XDMF entries of the snapshots so far
    std::vector<std::string> solution_xdmf, crack_xdmf;
    bool                     hdf5 = false;
    /// the zlib level of the VTU files (output/vtu compression)
    dealii::DataOutBase::VtkFlags::ZlibCompressionLevel compression;
    std::ofstream statistics, breaks, heat_statistics, coupled_statistics;
    std::unique_ptr<MonitorWriter> monitor_writer;
    std::size_t                    events_written = 0;
    /// this process writes the files (process 0)
    bool active = true;
    /// the tets of each process: on several, every process writes its
    /// tets' piece of each VTU snapshot and process 0 the .pvtu record
    TetRanges ranges;
    bool
    in_pieces() const
    {
      return ranges.distributed();
    }
    /// A VTU snapshot in pieces: at most this many of a process's tets in
    /// one piece file (the patches of one piece at a time are in memory).
    static constexpr unsigned int cells_per_piece = 1u << 16;
    unsigned int                  snapshot        = 0;
  };
} // namespace fdem

#endif
