#ifndef fdem_output_monitors_h
#define fdem_output_monitors_h

#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/grid/tria.h>

#include <fdem/discretization/partition.h>
#include <fdem/mechanics/explicit_solver.h>
#include <fdem/output/parameters.h>
#include <fdem/thermal/heat_solver.h>

#include <array>
#include <fstream>
#include <string>
#include <vector>

namespace fdem
{
  /// The symmetric part of a stress stored as a 3x3 row-major matrix.
  inline dealii::SymmetricTensor<2, 3>
  symmetric_part(const Mat3 &T)
  {
    dealii::SymmetricTensor<2, 3> s;
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = i; j < 3; ++j)
        s[i][j] = 0.5 * (T[3 * i + j] + T[3 * j + i]);
    return s;
  }

  /**
   * monitors.csv: the fields at the named points of subsection "monitors"
   * (temperature, max principal stress, and the radial and tangential
   * stress about a cylinder axis), one row per call of write().
   */
  class MonitorWriter
  {
  public:
    /// Finds the tet of each point (InputError if one lies outside the
    /// mesh) on every process (@p ranges: whose tet it is) and writes the
    /// header on process 0, the one that writes the file; no file without
    /// monitor points.
    MonitorWriter(const Parameters::Monitors     &monitors,
                  const dealii::Triangulation<3> &tria,
                  const TetRanges                &ranges,
                  const std::string              &directory,
                  bool                            with_mechanics,
                  bool                            with_heat,
                  bool                            resume = false);

    /// A row of the fields now; @p solver or @p heat may be nullptr. With
    /// processes: collective, each point's values from the owner of its
    /// tet, which holds that tet's state (and, with the recovered stress,
    /// the groups of its nodes: ExplicitSolver::recovered_stress()).
    void
    write(double                time,
          unsigned long         step,
          const ExplicitSolver *solver,
          const HeatSolver     *heat);

    /// The file (closed if there are no monitor points).
    std::ofstream &
    file()
    {
      return monitors;
    }

  private:
    /// The values of point @p i (T, max principal stress, radial and
    /// tangential stress, as its columns have them), appended to @p out.
    void
    values(unsigned int             i,
           const ExplicitSolver    *solver,
           const HeatSolver        *heat,
           const std::vector<Mat3> &nodal,
           std::vector<double>     &out) const;

    const TetRanges &ranges;
    std::ofstream    monitors;
    /// per monitor point: the process that owns its tet, the tet (in that
    /// process's numbering) and the barycentric coordinates in it
    std::vector<unsigned int>          monitor_owner;
    std::vector<unsigned int>          monitor_tet;
    std::vector<std::array<double, 4>> monitor_lambda;
    /// per monitor point, for a cylindrical frame: e_r and e_theta
    std::vector<std::array<double, 6>> monitor_frame;
    bool                               recovered = false;
  };
} // namespace fdem

#endif
