#ifndef fdem_io_output_h
#define fdem_io_output_h

#include <deal.II/dofs/dof_handler.h>

#include <fdem/discretization/fdem_model.h>
#include <fdem/io/parameters.h>
#include <fdem/mechanics/explicit_solver.h>

#include <fstream>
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
   * - cracks_NNNNN.vtu + cracks.pvd: the broken joints as triangles with
   *   their mode (1: I, 2: II, 3: I-II) and break time;
   * - statistics.csv: energies and broken joints per mode over time;
   * - breaks.csv: every break (step, time, joint, mode, position).
   */
  class OutputWriter
  {
  public:
    OutputWriter(const Parameters::Output    &prm,
                 const dealii::DoFHandler<3> &dof_handler);

    void
    write_snapshot(const FDEMModel &model, const ExplicitSolver &solver);

    void
    write_statistics(const ExplicitSolver &solver);

    /// Append the breaks that happened since the last call.
    void
    write_new_events(const ExplicitSolver &solver);

    const std::string &
    directory() const
    {
      return output_directory;
    }

  private:
    void
    write_cracks(const FDEMModel      &model,
                 const ExplicitSolver &solver,
                 const std::string    &name);

    std::string                                 output_directory;
    const dealii::DoFHandler<3>                &dof_handler;
    std::vector<std::pair<double, std::string>> solution_records, crack_records;
    std::ofstream                               statistics, breaks;
    std::size_t                                 events_written = 0;
    unsigned int                                snapshot       = 0;
  };
} // namespace fdem

#endif
