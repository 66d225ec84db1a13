// Verification of heat conduction against closed forms (paper sec. 4.1-4.2,
// eq 27-28), a conservation law and the order of convergence.
#include <deal.II/base/mpi.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/tria.h>

#include <fdem/base/parameter_tools.h>
#include <fdem/mesh/mesh.h>
#include <fdem/simulator/simulator.h>

#include "check.h"
#include "prm_blocks.h"
#include "test_case.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

using namespace fdem;

namespace
{
  using prm_blocks::bc;
  using prm_blocks::box;
  using prm_blocks::thermal_boundary_conditions;

  // material 0 with rho = k = C_p = 1: the heat equation of a unit
  // diffusivity
  const std::string unit_diffusivity =
    "subsection material 0\n set density = 1\n set thermal conductivity = 1\n"
    " set specific heat = 1\nend\n";

  std::string
  output(const std::string &name)
  {
    return "subsection output\n set directory = output_heat_" + name +
           "\n set progress interval = 1000\nend\n";
  }

  // eq 27: semi-infinite solid, convection h to an ambient T_a at x = 0.
  double
  strip_solution(double x, double t)
  {
    const double k = 4.2, h = 1.0, kappa = 4.2 / (2500 * 880), Ta = 200;
    const double s = std::sqrt(kappa * t);
    return Ta * (std::erfc(x / (2 * s)) -
                 std::exp(h * x / k + h * h * kappa * t / (k * k)) *
                   std::erfc(x / (2 * s) + h * s / k));
  }

  double
  strip_error(const std::string &overrides)
  {
    const std::string dir = FDEM_SOURCE_DIR "/prm";
    TestCase          sim(read_text_file(dir + "/heat_strip.prm") + overrides +
                   output("strip"),
                 dir);
    auto             &h     = sim.heat();
    double            error = 0;
    for (const double t_check : {1e6, 2e6, 3e6})
      {
        while (h.time < t_check * (1 - 1e-12))
          h.advance();
        for (unsigned int n = 0; n < h.temperatures().size(); ++n)
          error =
            std::max(error,
                     std::abs(h.temperatures()[n] -
                              strip_solution(h.node_positions()[3 * n], h.time)));
      }
    return error;
  }

  // Sec. 4.1 as shipped: explicit, 10 s steps; max nodal error < 1% of 200.
  void
  strip_explicit()
  {
    const double e = strip_error("");
    std::cout << "strip, explicit 10 s: max error " << e << " degC\n";
    CHECK(e < 2.0);
  }

  // The same with the implicit solver at a 10x larger step.
  void
  strip_implicit()
  {
    for (const std::string theta : {"1", "0.5"})
      {
        const double e = strip_error("subsection heat\n set solver = implicit\n"
                                     " set time step = 100\n set theta = " +
                                     theta + "\nend\n");
        std::cout << "strip, implicit 100 s, theta " << theta << ": max error "
                  << e << " degC\n";
        CHECK(e < 2.0);
      }
  }

  // eq 28: steady hollow cylinder, T_a = 100 inside, T_b = 25 outside, as
  // shipped in prm/cylinder_steady_heat.prm.
  std::string
  cylinder(const std::string &solver)
  {
    return read_text_file(FDEM_SOURCE_DIR "/prm/cylinder_steady_heat.prm") +
           "subsection heat\n set solver = " + solver + "\nend\n";
  }

  double
  cylinder_error(const HeatSolver &h)
  {
    const double a = 0.02, b = 0.15, Ta = 100, Tb = 25;
    double       error = 0;
    for (unsigned int n = 0; n < h.temperatures().size(); ++n)
      {
        const double r =
          std::hypot(h.node_positions()[3 * n], h.node_positions()[3 * n + 1]);
        const double T = std::log(b / r) / std::log(b / a) * Ta +
                         std::log(a / r) / std::log(a / b) * Tb;
        error = std::max(error, std::abs(h.temperatures()[n] - T));
      }
    return error;
  }

  void
  cylinder_steady()
  {
    TestCase           sim(cylinder("steady") + output("cylinder_steady"));
    const unsigned int it = sim.heat().solve_steady();
    const double       e  = cylinder_error(sim.heat());
    std::cout << "cylinder, steady solve: " << sim.heat().temperatures().size()
              << " nodes, " << it << " CG iterations, max error " << e
              << " degC\n";
    CHECK(e < 0.01 * 75);
  }

  void
  cylinder_explicit_to_steady()
  {
    TestCase sim(cylinder("explicit") + output("cylinder_explicit"));
    auto    &h = sim.heat();
    while (h.time < 12000)
      h.advance();
    const double e = cylinder_error(h);
    std::cout << "cylinder, explicit to t = 12000 s (" << h.step
              << " steps): max error " << e << " degC\n";
    CHECK(e < 0.01 * 75);
  }

  // Fixed temperature T_a at x = 0 of a long bar: T = T_a erfc(x / 2 sqrt(kappa
  // t)).
  void
  dirichlet_erfc()
  {
    std::ostringstream s;
    s << "set physics = thermal\n"
      << box("1, 0.05, 0.05", "80, 1, 1") << unit_diffusivity
      << "subsection heat\n set end time = 0.01\nend\n"
      << thermal_boundary_conditions(bc(0, 0, "temperature", "100"))
      << output("erfc");
    TestCase sim(s.str());
    auto    &h = sim.heat();
    while (h.time < 0.01)
      h.advance();
    double error = 0;
    for (unsigned int n = 0; n < h.temperatures().size(); ++n)
      error = std::max(error,
                       std::abs(h.temperatures()[n] -
                                100 * std::erfc(h.node_positions()[3 * n] /
                                                (2 * std::sqrt(h.time)))));
    std::cout << "erfc: max error " << error << " (T_a = 100)\n";
    CHECK(error < 1.0);
  }

  // A decaying sinusoidal mode in the unit cube, T = 0 on the boundary:
  // the nodal error falls at second order under refinement.
  void
  convergence()
  {
    std::vector<double> errors;
    for (const unsigned int n : {4u, 8u, 16u, 32u})
      {
        std::ostringstream s;
        s << "set physics = thermal\n"
          << box(1, 1, 1, n, n, n) << unit_diffusivity
          << "subsection heat\n set safety factor = 0.25\n"
          << " set initial temperature = sin(pi*x)*sin(pi*y)*sin(pi*z)\nend\n"
          << thermal_boundary_conditions(
               prm_blocks::on_box_faces("temperature", "0"))
          << output("convergence");
        TestCase     sim(s.str());
        auto        &h     = sim.heat();
        const double t_end = 1. / (3 * M_PI * M_PI);
        while (h.time < t_end * (1 - 1e-12))
          h.advance();
        double error = 0;
        for (unsigned int i = 0; i < h.temperatures().size(); ++i)
          {
            const double *p = &h.node_positions()[3 * i];
            const double  T = std::sin(M_PI * p[0]) * std::sin(M_PI * p[1]) *
                             std::sin(M_PI * p[2]) *
                             std::exp(-3 * M_PI * M_PI * h.time);
            error = std::max(error, std::abs(h.temperatures()[i] - T));
          }
        errors.push_back(error);
      }
    for (unsigned int i = 1; i < errors.size(); ++i)
      {
        const double rate = std::log2(errors[i - 1] / errors[i]);
        std::cout << "max error " << errors[i - 1] << " -> " << errors[i]
                  << ": rate " << rate << "\n";
        // the coarsest pair is still pre-asymptotic
        CHECK(rate > (i == 1 ? 1.6 : 1.85));
      }
  }

  // mesh/spatial order on a thin slab (0.3 x 0.3 x 0.02 m, one layer of
  // cubes cut into tets, like the cracking cases' discs): the first half of
  // the renumbered tets is a half of the slab, not its bottom layer (as a
  // key that scaled each axis by its own extent made it), so the halves of
  // two threads or processes share only the joints on one cut.
  void
  spatial_order_thin_slab()
  {
    dealii::Triangulation<3> tria;
    dealii::GridGenerator::subdivided_hyper_rectangle_with_simplices(
      tria, {12, 12, 1}, {0, 0, 0}, {0.3, 0.3, 0.02});
    renumber_spatially(tria);
    std::vector<dealii::Point<3>> centres;
    for (const auto &cell : tria.active_cell_iterators())
      centres.push_back(cell->center());
    const std::size_t half  = centres.size() / 2;
    double            lo[3] = {1, 1, 1}, hi[3] = {-1, -1, -1};
    for (std::size_t c = 0; c < half; ++c)
      for (unsigned int d = 0; d < 3; ++d)
        {
          lo[d] = std::min(lo[d], centres[c][d]);
          hi[d] = std::max(hi[d], centres[c][d]);
        }
    std::cout << centres.size() << " tets; the first half's centroids span "
              << hi[0] - lo[0] << " x " << hi[1] - lo[1] << " x "
              << hi[2] - lo[2] << " m\n";
    CHECK(centres.size() > 500);
    // one of the long axes is halved, the height is not
    CHECK(std::min(hi[0] - lo[0], hi[1] - lo[1]) < 0.16);
    CHECK(hi[2] - lo[2] > 0.0075);
  }

  // mesh/spatial order on the gmsh-made hollow cylinder: the renumbered
  // mesh is the same mesh (the same vertices, the same boundary ids, hence
  // the same steady temperatures of eq 28 node by node) in another order.
  void
  spatial_order_same_answer()
  {
    std::vector<std::array<double, 4>> nodes[2];
    std::array<double, 3>              first_tet[2];
    for (unsigned int k = 0; k < 2; ++k)
      {
        TestCase sim(cylinder("steady") +
                     "subsection mesh\n set spatial order = " +
                     (k == 0 ? "false" : "true") + "\nend\n" +
                     output("order_" + std::to_string(k)));
        auto    &h = sim.heat();
        h.solve_steady();
        for (unsigned int n = 0; n < h.temperatures().size(); ++n)
          nodes[k].push_back({{h.node_positions()[3 * n],
                               h.node_positions()[3 * n + 1],
                               h.node_positions()[3 * n + 2],
                               h.temperatures()[n]}});
        for (unsigned int d = 0; d < 3; ++d)
          first_tet[k][d] = h.node_positions()[3 * h.corner_nodes()[0] + d];
        std::sort(nodes[k].begin(), nodes[k].end());
      }
    CHECK(first_tet[0] != first_tet[1]); // the order did change
    CHECK(nodes[0].size() == nodes[1].size() && nodes[0].size() > 100);
    double dx = 0, dT = 0;
    for (unsigned int n = 0; n < nodes[0].size() && n < nodes[1].size(); ++n)
      {
        for (unsigned int d = 0; d < 3; ++d)
          dx = std::max(dx, std::abs(nodes[0][n][d] - nodes[1][n][d]));
        dT = std::max(dT, std::abs(nodes[0][n][3] - nodes[1][n][3]));
      }
    std::cout << nodes[0].size() << " nodes: largest difference of position "
              << dx << " m, of temperature " << dT << " degC\n";
    CHECK(dx == 0);
    CHECK(dT < 1e-8); // the CG tolerance, from another order of the sums
  }

  // The box of the heat-balance tests: convection on x = 0, a flux on
  // y = 1 and the third condition @p bc2, with the @p solver lines of
  // subsection heat, to t = 2e5 s.
  std::string
  balance_case(const std::string &solver, const std::string &bc2)
  {
    return "set physics = thermal\n" + box("1, 1, 1", "4, 3, 2") +
           "subsection heat\n set end time = 2e5\n"
           " set initial temperature = 10 + x\n" +
           solver + "end\n" +
           thermal_boundary_conditions(bc(0, 0, "convection", "50; 300") +
                                       bc(1, 3, "flux", "1000*sin(t/1e4)") +
                                       bc2);
  }

  // Explicit solver with convection and flux boundaries: the heat stored
  // equals the heat that entered through the boundaries, to round-off.
  void
  energy_balance()
  {
    TestCase sim(
      balance_case("", bc(2, 5, "convection", "5 + 1e-4*t; -20 + 10*y")) +
      output("balance"));
    auto &h = sim.heat();
    while (h.time < 2e5)
      h.advance();
    std::cout << "stored " << h.stored_heat() << " J, entered "
              << h.boundary_heat() << " J\n";
    CHECK(std::abs(h.stored_heat()) > 1e6);
    CHECK_CLOSE(h.stored_heat(),
                h.boundary_heat(),
                1e-10 * std::abs(h.boundary_heat()));
  }


  // The implicit solver (theta = 1 and 0.5) with convection, flux and a
  // fixed temperature: the heat stored equals the heat that entered through
  // the boundaries (fluxes and the reactions at the fixed nodes), to the
  // solver tolerance, and the mean flow of the last step is consistent.
  void
  implicit_energy_balance()
  {
    for (const std::string theta : {"1", "0.5"})
      {
        TestCase sim(
          balance_case(" set solver = implicit\n set theta = " + theta +
                         "\n set time step = 5000\n"
                         " set solver tolerance = 1e-12\n",
                       bc(2, 1, "temperature", "20 + 1e-3*t*z")) +
          output("implicit_balance"));
        auto &h = sim.heat();
        while (h.time < 2e5 * (1 - 1e-12))
          h.advance();
        double by_bc = 0;
        for (const double q : h.boundary_flows())
          by_bc += q;
        std::cout << "theta " << theta << ": stored " << h.stored_heat()
                  << " J, entered " << h.boundary_heat() << " J, last flow "
                  << h.boundary_flow() << " W\n";
        CHECK(std::abs(h.stored_heat()) > 1e6);
        CHECK_CLOSE(h.stored_heat(),
                    h.boundary_heat(),
                    1e-7 * std::abs(h.boundary_heat()));
        CHECK_CLOSE(h.boundary_flow(), by_bc, 1e-12 * std::abs(by_bc) + 1e-9);
      }
  }

  // Steady conduction through a slab between two fixed temperatures: the
  // heat flow through each face is k A dT / L (exact for linear elements),
  // into the body at the hot face and out at the cold one.
  void
  steady_slab_flow()
  {
    std::ostringstream s;
    s << "set physics = thermal\n"
      << box("0.5, 2, 3", "3, 2, 2")
      << "subsection material 0\n set thermal conductivity = 2\n"
      << "end\nsubsection heat\n set solver = steady\nend\n"
      << thermal_boundary_conditions(bc(0, 0, "temperature", "100") +
                                     bc(1, 1, "temperature", "40"))
      << output("steady_slab");
    TestCase sim(s.str());
    auto    &h = sim.heat();
    h.solve_steady();
    const double q  = 2 * (2 * 3) * (100 - 40) / 0.5; // k A dT / L (W)
    const auto  &qb = h.boundary_flows();
    std::cout << "slab: bc 0 " << qb[0] << " W, bc 1 " << qb[1] << " W, net "
              << h.boundary_flow() << " W (k A dT / L = " << q << " W)\n";
    CHECK_CLOSE(qb[0], q, 1e-8 * q);
    CHECK_CLOSE(qb[1], -q, 1e-8 * q);
    CHECK(std::abs(h.boundary_flow()) < 1e-8 * q);
  }

  // The explicit solver with the automatic step ends on the end time (the
  // last step is shortened), not one step past it.
  void
  lands_on_end_time()
  {
    for (const std::string solver : {"explicit", "implicit"})
      {
        std::ostringstream s;
        s << "set physics = thermal\n"
          << box("1, 1, 1", "4, 3, 2")
          << "subsection heat\n set solver = " << solver
          << "\n set end time = 155.367\n set time step = "
          << (solver == "explicit" ? "0" : "0.7")
          << "\n set initial temperature = 10 + x\nend\n"
          << "subsection material 0\n set thermal conductivity = 1e6\nend\n"
          << output("end_time");
        TestCase     sim(s.str());
        auto        &h     = sim.heat();
        unsigned int steps = 0;
        while (h.time < 155.367 * (1 - 1e-12))
          {
            h.advance();
            ++steps;
          }
        std::cout << solver << ": " << steps << " steps of " << h.time_step()
                  << " s, ended at t = " << h.time << " s\n";
        CHECK(steps > 2);
        CHECK_CLOSE(h.time, 155.367, 1e-9);
      }
  }

  // A step 10x above the stable limit with sub-stepping gives the same
  // answer as the stable step.
  void
  sub_stepping()
  {
    std::vector<double> T[2];
    for (unsigned int k = 0; k < 2; ++k)
      {
        std::ostringstream s;
        s << "set physics = thermal\n"
          << box("1, 1, 1", "4, 2, 2")
          << "subsection heat\n set time step = " << (k == 0 ? "2000" : "20000")
          << "\n set sub-stepping = true\n set safety factor = 0.5\nend\n"
          << thermal_boundary_conditions(
               bc(0, 0, "temperature", "min(1e-4*t, 500)"))
          << output("substep");
        TestCase sim(s.str());
        auto    &h = sim.heat();
        if (k == 1)
          CHECK(h.sub_steps() > 1);
        while (h.time < 2e5 * (1 - 1e-12))
          h.advance();
        T[k] = h.temperatures();
      }
    double diff = 0, peak = 0;
    for (unsigned int i = 0; i < T[0].size(); ++i)
      {
        diff = std::max(diff, std::abs(T[0][i] - T[1][i]));
        peak = std::max(peak, std::abs(T[0][i]));
      }
    std::cout << "sub-stepping: max difference " << diff << " of " << peak
              << "\n";
    CHECK(peak > 0.05);
    CHECK(diff < 0.01 * peak);
  }
  // A full conductivity tensor (eq 14): with T = x on the whole boundary the
  // steady solution is T = x, and every tet carries the flux q = -k e_x.
  void
  anisotropic_conductivity()
  {
    std::ostringstream s;
    s << "set physics = thermal\n"
      << box("1, 1, 1", "3, 3, 3")
      << "subsection material 0\n set conductivity tensor = 2, 3, 1, 1, 0.5, "
         "-0.4\nend\n"
      << "subsection heat\n set solver = steady\nend\n"
      << thermal_boundary_conditions(
           prm_blocks::on_box_faces("temperature", "x"))
      << output("anisotropic");
    TestCase sim(s.str());
    auto    &h = sim.heat();
    h.solve_steady();
    for (unsigned int n = 0; n < h.temperatures().size(); ++n)
      CHECK_CLOSE(h.temperatures()[n], h.node_positions()[3 * n], 1e-8);
    // k = [[2, 1, -0.4], [1, 3, 0.5], [-0.4, 0.5, 1]] (xx yy zz xy yz xz)
    for (unsigned int t = 0; t < h.corner_nodes().size() / 4; ++t)
      {
        const Vec3 q = h.heat_flux(t);
        CHECK_CLOSE(q[0], -2.0, 1e-7);
        CHECK_CLOSE(q[1], -1.0, 1e-7);
        CHECK_CLOSE(q[2], 0.4, 1e-7);
      }
  }

  // 'step' in a boundary function counts thermal steps: the paper's ramp of
  // 0.01 degC per step reaches 1 degC after 100 steps.
  void
  step_variable()
  {
    std::ostringstream s;
    s << "set physics = thermal\nsubsection mesh\n set source = box\nend\n"
      << "subsection heat\n set time step = 10\n set end time = 1000\n"
      << " set initial temperature = 25\nend\n"
      << thermal_boundary_conditions(
           bc(0, 1, "temperature", "min(25 + 0.01*step, 500)"))
      << output("step");
    TestCase sim(s.str());
    auto    &h = sim.heat();
    for (unsigned int i = 0; i < 100; ++i)
      h.advance();
    double T_max = 0;
    for (const double T : h.temperatures())
      T_max = std::max(T_max, T);
    CHECK_CLOSE(T_max, 26.0, 1e-9);
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize           mpi(argc, argv, 1);
  const std::map<std::string, std::function<void()>> tests = {
    {"strip_explicit", strip_explicit},
    {"strip_implicit", strip_implicit},
    {"cylinder_steady", cylinder_steady},
    {"cylinder_explicit_to_steady", cylinder_explicit_to_steady},
    {"dirichlet_erfc", dirichlet_erfc},
    {"convergence", convergence},
    {"energy_balance", energy_balance},
    {"spatial_order_same_answer", spatial_order_same_answer},
    {"spatial_order_thin_slab", spatial_order_thin_slab},
    {"implicit_energy_balance", implicit_energy_balance},
    {"steady_slab_flow", steady_slab_flow},
    {"lands_on_end_time", lands_on_end_time},
    {"sub_stepping", sub_stepping},
    {"step_variable", step_variable},
    {"anisotropic_conductivity", anisotropic_conductivity}};
  return run_tests(tests, argc, argv);
}
