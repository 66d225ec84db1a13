#include <deal.II/dofs/dof_tools.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/lac/vector.h>

#include <fdem/base/exceptions.h>
#include <fdem/thermal/heat_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

// The implicit (theta) and steady schemes of the heat solver: the system of
// each tet, assembled into Trilinos' matrix, solved by CG preconditioned by
// AMG, and the heat flow through the boundaries from the solution.

namespace fdem
{
  /// The objects of the implicit and steady solvers (Trilinos).
  struct HeatSolver::Implicit
  {
    dealii::TrilinosWrappers::SparseMatrix                     matrix;
    dealii::TrilinosWrappers::MPI::Vector                      rhs, solution;
    dealii::AffineConstraints<double>                          constraints;
    std::unique_ptr<dealii::TrilinosWrappers::PreconditionAMG> amg;
    bool                matrix_steady = false;
    double              matrix_step   = -1;
    std::vector<double> matrix_h;
  };

  void
  HeatSolver::DeleteImplicit::operator()(Implicit *const p) const
  {
    delete p;
  }

  void
  HeatSolver::set_up_implicit()
  {
    const dealii::DoFHandler<3> &dh = dof_handler;
    dt                              = prm.time_step;
    if (prm.solver == Parameters::HeatSolverType::implicit &&
        !(std::ceil(prm.end_time / dt) < 1e11))
      throw InputError("Parameters 'heat/end time' and 'heat/time step': "
                       "about " +
                       std::to_string(prm.end_time / dt) +
                       " implicit steps; that would not end: use a "
                       "larger step.");
    implicit.reset(new Implicit());
    auto &im = *implicit;
    // the rows of its own nodes, in the nodes' numbers: every tet
    // at them is in the part
    const dealii::types::global_dof_index N = dh.n_dofs();
    dealii::IndexSet                      rows(N), part_nodes(N);
    for (const auto n : own_nodes)
      rows.add_index(node_number[n]);
    part_nodes.add_indices(node_number.begin(), node_number.end());
    rows.compress();
    part_nodes.compress();
    dealii::DynamicSparsityPattern dsp(N, N, part_nodes);
    for (unsigned int t = 0; t < n_tets; ++t)
      for (unsigned int l = 0; l < 4; ++l)
        for (unsigned int m = 0; m < 4; ++m)
          dsp.add(node_number[tet_nodes[4 * t + l]],
                  node_number[tet_nodes[4 * t + m]]);
    im.matrix.reinit(rows, rows, dsp, ranges.comm);
    im.rhs.reinit(rows, ranges.comm);
    im.solution.reinit(rows, ranges.comm);
  }

  void
  HeatSolver::discard_implicit_matrix()
  {
    if (implicit)
      implicit->amg.reset(); // the matrix changes: rebuild it
  }

  void
  HeatSolver::implicit_step(const double k)
  {
    const double heat_before = heat_in;
    assemble_and_solve(prm.theta, k, false);
    flow = (heat_in - heat_before) / k;
  }

  struct HeatSolver::ImplicitSolve
  {
    double theta, k_step;
    bool   steady;
    /// the time at the end of the step (steady: now)
    double t_new;
    /// the matrix changes: it and its AMG hierarchy are rebuilt
    bool rebuild = false;
    /// the temperatures at the start of the step
    std::vector<double> T_old;
    /// the system of one tet: its matrix, right-hand side and rows
    dealii::FullMatrix<double> A = dealii::FullMatrix<double>(4, 4);
    dealii::Vector<double>     b = dealii::Vector<double>(4);
    std::vector<dealii::types::global_dof_index> dofs =
      std::vector<dealii::types::global_dof_index>(4);
  };

  void
  HeatSolver::assemble_and_solve(const double theta,
                                 const double k_step,
                                 const bool   steady)
  {
    ImplicitSolve s;
    s.theta  = theta;
    s.k_step = k_step;
    s.steady = steady;
    s.t_new  = steady ? time : time + k_step;
    assemble(s);
    solve_system();
    sum_boundary_flows(s);
  }

  void
  HeatSolver::assemble(ImplicitSolve &s)
  {
    auto &im = *implicit;
    // (the matrix's rows and columns: the nodes' numbers)
    im.constraints.clear();
    for (unsigned int i = 0; i < fixed_nodes.size(); ++i)
      {
        const unsigned int n = fixed_nodes[i];
        im.constraints.add_line(number_of(n));
        im.constraints.set_inhomogeneity(
          number_of(n),
          bc_function[fixed_bc[i]]->value(&node_position[3 * n], s.t_new, 0));
      }
    im.constraints.close();

    // The matrix (and its AMG hierarchy) is rebuilt only when it changes:
    // another kind of solve, another step, or a convection coefficient
    // that depends on time. Otherwise only the right-hand side is assembled.
    std::vector<double> h_now;
    for (const auto &face : faces)
      if (bc_type[face.bc] == Parameters::ThermalBoundaryType::convection)
        h_now.push_back(bc_function[face.bc]->value(face.centre, s.t_new, 0));
    s.rebuild = !im.amg || im.matrix_steady != s.steady ||
                im.matrix_step != s.k_step || im.matrix_h != h_now;
    // (each part has its faces; the rebuild is collective)
    s.rebuild = ranges.max(int(s.rebuild)) != 0;
    if (s.rebuild)
      {
        im.matrix        = 0;
        im.matrix_steady = s.steady;
        im.matrix_step   = s.k_step;
        im.matrix_h      = h_now;
      }
    im.rhs  = 0;
    s.T_old = temperature;

    // each tet assembled once: by the owner of its range
    for (unsigned int t = ranges.tet_begin; t < ranges.tet_end; ++t)
      {
        tet_system(t, s);
        if (s.rebuild)
          im.constraints.distribute_local_to_global(
            s.A, s.b, s.dofs, im.matrix, im.rhs);
        else // A is needed for the inhomogeneities of fixed temperatures
          im.constraints.distribute_local_to_global(s.b, s.dofs, im.rhs, s.A);
      }
    im.rhs.compress(dealii::VectorOperation::add);
    if (s.rebuild)
      {
        im.matrix.compress(dealii::VectorOperation::add);
        dealii::TrilinosWrappers::PreconditionAMG::AdditionalData data;
        data.elliptic              = true;
        data.higher_order_elements = false;
        data.smoother_sweeps       = 2;
        data.aggregation_threshold = 0.02;
        im.amg = std::make_unique<dealii::TrilinosWrappers::PreconditionAMG>();
        im.amg->initialize(im.matrix, data);
      }
  }

  // The system of tet t, with the temperatures T0 at the start of the step
  // (the flux and convection terms of its boundary faces included).
  void
  HeatSolver::tet_system(const unsigned int t, ImplicitSolve &s) const
  {
    s.A = 0;
    s.b = 0;
    double Tl[4];
    for (unsigned int l = 0; l < 4; ++l)
      {
        s.dofs[l] = number_of(tet_nodes[4 * t + l]);
        Tl[l]     = s.T_old[tet_nodes[4 * t + l]];
      }
    for (unsigned int l = 0; l < 4; ++l)
      for (unsigned int m = 0; m < 4; ++m)
        {
          const double K = conductance[t][sym4(l, m)];
          s.A(l, m)      = s.steady ? K : s.theta * K;
          if (!s.steady)
            s.b(l) -= (1 - s.theta) * K * Tl[m];
        }
    for (unsigned int i = face_start[t]; i < face_start[t + 1]; ++i)
      {
        const Face         &face = faces[i];
        const TimeFunction &fun  = *bc_function[face.bc];
        const bool          conv =
          bc_type[face.bc] == Parameters::ThermalBoundaryType::convection;
        for (unsigned int k = 0; k < 3; ++k)
          {
            const unsigned int l  = face.local[k];
            const double       a3 = face.area / 3.;
            if (conv)
              {
                const double h1 = fun.value(face.centre, s.t_new, 0);
                const double T1 = fun.value(face.centre, s.t_new, 1);
                if (s.steady)
                  {
                    s.A(l, l) += h1 * a3;
                    s.b(l) += h1 * T1 * a3;
                  }
                else
                  {
                    const double h0 = fun.value(face.centre, time, 0);
                    const double T0 = fun.value(face.centre, time, 1);
                    s.A(l, l) += s.theta * h1 * a3;
                    s.b(l) += s.theta * h1 * T1 * a3 +
                              (1 - s.theta) * h0 * (T0 - Tl[l]) * a3;
                  }
              }
            else
              s.b(l) +=
                (s.steady ? fun.value(face.centre, s.t_new, 0) :
                            s.theta * fun.value(face.centre, s.t_new, 0) +
                              (1 - s.theta) * fun.value(face.centre, time, 0)) *
                a3;
          }
      }
    if (!s.steady)
      for (unsigned int l = 0; l < 4; ++l)
        {
          // the tet's own share rho C_p V / 4 of the lumped capacity
          const double c = tet_capacity[t];
          s.A(l, l) += c / s.k_step;
          s.b(l) += c / s.k_step * Tl[l];
        }
  }

  void
  HeatSolver::solve_system()
  {
    auto &im = *implicit;
    for (const auto n : own_nodes)
      im.solution[number_of(n)] = temperature[n];
    im.solution.compress(dealii::VectorOperation::insert);
    dealii::SolverControl                                   control(10000,
                                  prm.solver_tolerance * im.rhs.l2_norm() +
                                    1e-300);
    dealii::SolverCG<dealii::TrilinosWrappers::MPI::Vector> cg(control);
    try
      {
        cg.solve(im.matrix, im.solution, im.rhs, *im.amg);
      }
    catch (const std::exception &e)
      {
        throw InstabilityError("The heat solve did not converge: " +
                               deal_ii_message(e));
      }
    im.constraints.distribute(im.solution);
    iterations = control.last_step();
    // its own nodes, and the others' of its work tets
    for (const auto n : own_nodes)
      temperature[n] = im.solution[number_of(n)];
    receive_temperatures();
  }

  void
  HeatSolver::sum_boundary_flows(ImplicitSolve &s)
  {
    // The heat flow into the body over the step, per boundary condition
    // (W): the flux and convection terms of the scheme, and at the fixed
    // nodes their reactions, the residuals A T - b of their unconstrained
    // rows. Sum C dT = k (sum of the flows) is the discrete heat balance.
    // Each node's terms are its owner's (with processes, the own faces' own
    // nodes and the residuals of the own fixed nodes, from the work tets);
    // the processes' sums are added in process order.
    bc_flow.assign(bc_type.size(), 0.);
    for (const auto i : own_faces)
      {
        const Face         &face = faces[i];
        const TimeFunction &fun  = *bc_function[face.bc];
        const bool          conv =
          bc_type[face.bc] == Parameters::ThermalBoundaryType::convection;
        const double a3 = face.area / 3.;
        for (const auto n : face.nodes)
          if (own_node[n])
            {
              const double q1 =
                conv ? fun.value(face.centre, s.t_new, 0) *
                         (fun.value(face.centre, s.t_new, 1) - temperature[n]) :
                       fun.value(face.centre, s.t_new, 0);
              const double q0 =
                s.steady ? 0 :
                conv     ? fun.value(face.centre, time, 0) *
                         (fun.value(face.centre, time, 1) - s.T_old[n]) :
                       fun.value(face.centre, time, 0);
              bc_flow[face.bc] +=
                a3 * (s.steady ? q1 : s.theta * q1 + (1 - s.theta) * q0);
            }
      }
    if (!fixed_nodes.empty())
      {
        const auto &slot = fixed_slot;
        for (const auto t : work_tets)
          {
            const std::uint32_t *nd = &tet_nodes[4 * t];
            if (slot[nd[0]] < 0 && slot[nd[1]] < 0 && slot[nd[2]] < 0 &&
                slot[nd[3]] < 0)
              continue;
            tet_system(t, s);
            for (unsigned int l = 0; l < 4; ++l)
              if (slot[nd[l]] >= 0 && own_node[nd[l]])
                {
                  double r = -s.b(l);
                  for (unsigned int m = 0; m < 4; ++m)
                    r += s.A(l, m) * temperature[nd[m]];
                  bc_flow[slot[nd[l]]] += r;
                }
          }
      }
    {
      const std::vector<double> all = ranges.all_gather(bc_flow);
      std::fill(bc_flow.begin(), bc_flow.end(), 0.);
      for (std::size_t i = 0; i < all.size(); ++i)
        bc_flow[i % bc_flow.size()] += all[i];
    }
    flow = 0;
    for (const double q : bc_flow)
      flow += q;
    if (!s.steady)
      {
        heat_in += s.k_step * flow;
        time += s.k_step;
      }
  }

  unsigned int
  HeatSolver::solve_steady()
  {
    if (!implicit)
      throw InputError("The steady solve needs 'heat/solver = steady'.");
    assemble_and_solve(1, 0, true);
    return iterations;
  }
} // namespace fdem
