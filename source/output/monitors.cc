#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <fdem/base/exceptions.h>
#include <fdem/output/monitors.h>

#include <algorithm>
#include <iomanip>
#include <sstream>

namespace fdem
{
  MonitorWriter::MonitorWriter(const Parameters::Monitors     &mon,
                               const dealii::Triangulation<3> &tria,
                               const TetRanges                &ranges_in,
                               const std::string              &directory,
                               const bool                      with_mechanics,
                               const bool                      with_heat,
                               const bool                      resume)
    : ranges(ranges_in)
  {
    // Monitor points: the tet that holds each, by barycentric coordinates.
    recovered = mon.recovered;
    if (mon.names.empty())
      return;
    std::ostringstream header;
    header << "time,step";
    for (const auto &name : mon.names)
      {
        if (with_heat)
          header << ",T_" << name;
        if (with_mechanics)
          header << ",max_principal_stress_" << name;
        if (with_mechanics && mon.cylindrical)
          header << ",radial_stress_" << name << ",tangential_stress_" << name;
      }
    header << "\n";
    for (unsigned int i = 0; i < mon.points.size(); ++i)
      {
        double                best     = -1e300;
        unsigned int          best_tet = 0;
        std::array<double, 4> best_lambda{};
        // each process its own tets, then the best of all processes'
        // (ties: the lowest process, whose tets come first, as on one
        // process)
        for (const auto &cell : tria.active_cell_iterators())
          {
            if (!ranges.owns_tet(cell->active_cell_index()))
              continue;
            double x[12];
            for (unsigned int v = 0; v < 4; ++v)
              for (unsigned int d = 0; d < 3; ++d)
                x[3 * v + d] = cell->vertex(v)[d];
            const Mat3            Dinv = inverse(edge_matrix(x));
            std::array<double, 4> l;
            double                r[3];
            for (unsigned int d = 0; d < 3; ++d)
              r[d] = mon.points[i][d] - x[d];
            l[0] = 1;
            for (unsigned int k = 0; k < 3; ++k)
              {
                l[k + 1] = Dinv[3 * k] * r[0] + Dinv[3 * k + 1] * r[1] +
                           Dinv[3 * k + 2] * r[2];
                l[0] -= l[k + 1];
              }
            const double worst = *std::min_element(l.begin(), l.end());
            if (worst > best)
              {
                best        = worst;
                best_tet    = cell->active_cell_index();
                best_lambda = l;
              }
          }
        unsigned int owner = ranges.owner(best_tet);
        if (ranges.distributed())
          {
            struct
            {
              double value;
              int    rank;
            } mine{best, static_cast<int>(ranges.rank)}, all;
            check_mpi(
              MPI_Allreduce(
                &mine, &all, 1, MPI_DOUBLE_INT, MPI_MAXLOC, ranges.comm),
              "the monitor points' tets");
            best  = all.value;
            owner = all.rank;
          }
        if (best < -1e-6)
          {
            std::ostringstream s;
            s << "Monitor point '" << mon.names[i] << "' at " << mon.points[i]
              << " lies outside the mesh (parameter 'monitors/points').";
            throw InputError(s.str());
          }
        monitor_tet.push_back(best_tet);
        monitor_owner.push_back(owner);
        monitor_lambda.push_back(best_lambda);
        if (mon.cylindrical)
          {
            // e_r: from the axis to the point; e_theta = axis x e_r
            const dealii::Tensor<1, 3> rel = mon.points[i] - mon.axis_point;
            dealii::Tensor<1, 3>       er =
              rel - (rel * mon.axis_direction) * mon.axis_direction;
            if (er.norm() == 0)
              throw InputError("Monitor point '" + mon.names[i] +
                               "' lies on the cylinder axis: its radial "
                               "direction is undefined.");
            er /= er.norm();
            const dealii::Tensor<1, 3> et =
              cross_product_3d(mon.axis_direction, er);
            monitor_frame.push_back(
              {{er[0], er[1], er[2], et[0], et[1], et[2]}});
          }
      }
    // the file last: the search above is collective on a part of the mesh
    if (ranges.rank == 0)
      {
        monitors.open(directory + "/monitors.csv",
                      resume ? std::ios::app : std::ios::out);
        if (!monitors)
          throw InputError("Cannot write to the output folder '" + directory +
                           "' (parameter 'output/directory').");
        monitors << std::setprecision(12);
        if (!resume)
          monitors << header.str();
      }
  }


  void
  MonitorWriter::values(const unsigned int       i,
                        const ExplicitSolver    *solver,
                        const HeatSolver        *heat,
                        const std::vector<Mat3> &nodal,
                        std::vector<double>     &out) const
  {
    const unsigned int t = monitor_tet[i];
    if (heat)
      out.push_back(heat->temperature_in_tet(t, monitor_lambda[i]));
    if (!solver)
      return;
    Mat3 T = {{0, 0, 0, 0, 0, 0, 0, 0, 0}};
    if (recovered)
      for (unsigned int v = 0; v < 4; ++v)
        for (unsigned int k = 0; k < 9; ++k)
          T[k] += monitor_lambda[i][v] * nodal[4 * t + v][k];
    else
      T = solver->stress(t);
    const auto st = symmetric_part(T);
    out.push_back(dealii::eigenvalues(st)[0]);
    if (!monitor_frame.empty())
      {
        const auto &fr = monitor_frame[i];
        for (const unsigned int o : {0u, 3u})
          {
            double s = 0;
            for (unsigned int a = 0; a < 3; ++a)
              for (unsigned int b = 0; b < 3; ++b)
                s += fr[o + a] * T[3 * a + b] * fr[o + b];
            out.push_back(s);
          }
      }
  }

  void
  MonitorWriter::write(const double          time,
                       const unsigned long   step,
                       const ExplicitSolver *solver,
                       const HeatSolver     *heat)
  {
    if (monitor_tet.empty())
      return;
    // the recovered stress, once for all the points
    const std::vector<Mat3> nodal =
      solver && recovered ? solver->recovered_stress() : std::vector<Mat3>();
    // each point's values from the owner of its tet
    std::vector<double>       mine;
    std::vector<unsigned int> owner;
    for (unsigned int i = 0; i < monitor_tet.size(); ++i)
      {
        owner.push_back(monitor_owner[i]);
        if (monitor_owner[i] == ranges.rank)
          values(i, solver, heat, nodal, mine);
      }
    const unsigned int per_point =
      (heat ? 1 : 0) + (solver ? (monitor_frame.empty() ? 1 : 3) : 0);
    const std::vector<double> all =
      ranges.gather_in_order(owner, per_point, mine);
    if (!monitors.is_open())
      return;
    monitors << time << ',' << step;
    for (const double x : all)
      monitors << ',' << x;
    monitors << '\n';
    monitors.flush();
  }

} // namespace fdem
