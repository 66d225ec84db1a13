#include <fdem/base/exceptions.h>
#include <fdem/thermal/heat_solver.h>

#include <cmath>

// The prescribed temperature field of the heat solver (solver =
// prescribed): no heat equation, the temperature is a given field T(x, t).

namespace fdem
{
  void
  HeatSolver::set_up_prescribed()
  {
    // (bc_type: none where a condition has no boundary id)
    for (unsigned int b = 0; b < bc_type.size(); ++b)
      if (bc_type[b] != Parameters::ThermalBoundaryType::none)
        throw InputError(
          "Subsection 'thermal boundary conditions/bc " + std::to_string(b) +
          "' sets a condition, but 'heat/solver = prescribed' solves no "
          "heat equation: remove the thermal boundary conditions or "
          "choose another solver.");
    dt = prm.time_step;
    if (!(std::ceil(prm.end_time / dt) < 1e11))
      throw InputError("Parameters 'heat/end time' and 'heat/time step': "
                       "about " +
                       std::to_string(prm.end_time / dt) +
                       " steps; that would not end: use a larger step.");
  }

  void
  HeatSolver::prescribed_step(const double k)
  {
    const double heat_before = heat_in;
    // the field of the next time; the heat it takes counts as entered
    time += k;
    // (on a part: every node takes the field, the own nodes add their
    // heat to the sum of the processes before them, in node order)
    const auto take = [&](const unsigned int n, double &sum) {
      const double T = prescribed->value(&node_position[3 * n], time, 0);
      sum += capacity[n] * (T - temperature[n]);
      temperature[n] = T;
    };
    heat_in        = ranges.sum_in_process_order(1, [&](double *sum) {
      if (ranges.rank == 0)
        sum[0] = heat_in;
      for (const auto n : own_nodes)
        take(n, sum[0]);
    })[0];
    double ignored = 0;
    for (unsigned int n = 0; n < n_nodes; ++n)
      if (!own_node[n])
        take(n, ignored);
    flow = (heat_in - heat_before) / k;
  }
} // namespace fdem
