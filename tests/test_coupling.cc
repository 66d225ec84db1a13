// Verification of the thermo-mechanical coupling (paper sec. 3.4, 4.2):
// thermal stress as a volume load (eq 24-26) against closed forms.
#include <deal.II/base/mpi.h>
#include <deal.II/base/symmetric_tensor.h>

#include <fdem/base/parameter_tools.h>
#include <fdem/base/wall_clock.h>
#include <fdem/simulator/simulator.h>

#include "check.h"
#include "prm_blocks.h"
#include "test_case.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>

using namespace fdem;

namespace
{
  const double E = 20e9, nu = 0.2, alpha = 1e-5;

  // The body sits at 100 degC, stress free at 0 degC; no heat flows. Table
  // 1's rock with strong, stiff joints: the suddenly applied uniform load of
  // these tests (100 degC at once) would otherwise shear inclined joints
  // dynamically, and with p_f = 100 E the joints' compliance lowers the
  // stress of the held bar by 2.6% (measured); here the thermal stress is
  // under test, so p_f = 1000 E.
  std::string
  uniform_heating(const std::string &name)
  {
    return "set physics = thermo-mechanical\n"
           "subsection heat\n set initial temperature = 100\nend\n"
           "subsection coupling\n set reference temperature = 0\nend\n"
           "subsection output\n set directory = output_coupling_" +
           name + "\nend\n" + prm_blocks::stiff_rock();
  }

  void
  relax(Simulator &sim, double t_end)
  {
    sim.update_thermal_load();
    auto &s = sim.solver();
    while (s.time < t_end)
      s.advance();
    s.check_stability();
  }

  // Free expansion: an unconstrained cube heated uniformly by Delta T
  // reaches the strain alpha Delta T in every direction and no stress.
  void
  free_expansion()
  {
    std::ostringstream s;
    s << uniform_heating("free") << prm_blocks::box("1, 1, 1", "2, 2, 2")
      << "subsection mechanics\n set mass damping = 5000\nend\n";
    TestCase sim(s.str());
    relax(sim, 8e-3);
    const auto  &m  = sim.model();
    const double e0 = alpha * 100, s0 = E * alpha * 100;
    double       smax = 0;
    for (unsigned int t = 0; t < m.n_tets; ++t)
      {
        const Mat3 e = tet_strain(&m.x[12 * t], m.reference_inverse[t]);
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            CHECK_CLOSE(e[3 * i + j], i == j ? e0 : 0., 5e-3 * e0);
        for (const double x : sim.solver().stress(t))
          smax = std::max(smax, std::abs(x));
      }
    std::cout << "free expansion: largest stress " << smax
              << " Pa (E alpha dT = " << s0 << " Pa)\n";
    CHECK(smax < 1e-3 * s0);
    // energy: the thermal load does the work 3 kappa alpha dT Delta V =
    // 9 kappa e0^2 V; half is stored as the strain energy of the total
    // strain, half damped (a suddenly applied load), and the balance closes
    const Energies en     = sim.solver().energies();
    const double   kappa  = E / (3 * (1 - 2 * nu));
    double         volume = 0;
    for (unsigned int t = 0; t < m.n_tets; ++t)
      volume += m.volume0[t];
    const double w_closed = 9 * kappa * e0 * e0 * volume;
    const double stored   = en.kinetic + en.strain + en.joint_elastic +
                          en.joint_dissipated + en.damping + en.contact +
                          en.friction;
    std::cout << "thermal work " << en.thermal_work << " J (closed form "
              << w_closed << "), strain " << en.strain << ", damping "
              << en.damping << ", balance " << stored - en.thermal_work
              << " J\n";
    CHECK_CLOSE(en.thermal_work, w_closed, 0.01 * w_closed);
    CHECK_CLOSE(en.strain, 0.5 * w_closed, 0.01 * w_closed);
    CHECK_CLOSE(stored,
                en.thermal_work + en.boundary_work + en.gravity_work,
                0.005 * w_closed);
  }

  // A bar held at both ends and free laterally: sigma_zz = -E alpha Delta T.
  void
  constrained_bar()
  {
    std::ostringstream s;
    s << uniform_heating("bar") << prm_blocks::box("0.1, 0.1, 1", "1, 1, 10")
      << "subsection mechanics\n set mass damping = 5000\nend\n"
      << prm_blocks::bar_on_rollers(prm_blocks::fixed(1, 5, "z"));
    TestCase sim(s.str());
    relax(sim, 8e-3);
    const double s0 = -E * alpha * 100;
    for (unsigned int t = 0; t < sim.model().n_tets; ++t)
      {
        const Mat3 S = sim.solver().stress(t);
        CHECK_CLOSE(S[8], s0, 0.01 * std::abs(s0));
        CHECK_CLOSE(S[0], 0., 0.01 * std::abs(s0));
        CHECK_CLOSE(S[4], 0., 0.01 * std::abs(s0));
      }
  }

  // What the settled check reads of the joints: damage_grew() says whether a
  // joint softened further since it was last asked (once), and
  // softening_joints() counts the joints past their peak, not broken.
  void
  settled_damage()
  {
    Simulator sim(Parameters::All::from_string(
                    "subsection mesh\n set source = box\nend\n"
                    "subsection output\n set directory = "
                    "output_coupling_settled_damage\nend\n"),
                  std::cout);
    sim.setup();
    auto &s = sim.solver();
    auto &m = sim.model();
    CHECK(m.n_joints > 2);
    CHECK(!s.damage_grew());
    CHECK(s.softening_joints() == 0);
    m.joint_damage[1] = 0.25;
    CHECK(s.damage_grew());
    CHECK(!s.damage_grew()); // seen
    CHECK(s.softening_joints() == 1);
    m.joint_damage[1] = 0.5;
    m.joint_damage[2] = 1e-300; // the least growth counts
    CHECK(s.damage_grew());
    CHECK(s.softening_joints() == 2);
    m.joint_state[2] = FailureMode::mode_I; // broken: no longer softening
    CHECK(s.softening_joints() == 1);
  }

  // coupling/stop when settled: a box whose face is heated by 10 degC over
  // 10 s and then held stops once its temperature is stationary and its
  // mechanics at rest, not before the heating is over plus the settled
  // window, with the same temperatures and stresses as the run to the end.
  void
  stop_when_settled()
  {
    const auto case_text = [](const std::string &name, const bool stop) {
      std::ostringstream s;
      s << "set physics = thermo-mechanical\n"
        << prm_blocks::box("0.05, 0.05, 0.05", "2, 2, 2")
        << "subsection material 0\n set thermal conductivity = 200\n"
        << " set tensile strength = 1e9\n set cohesion = 1e9\nend\n"
        << "subsection heat\n set time step = 1\n set end time = 3000\n"
        << " set sub-stepping = true\n"
        << " set initial temperature = 25\nend\n"
        << prm_blocks::thermal_boundary_conditions(
             prm_blocks::bc(0, 0, "temperature", "min(25 + t, 35)"))
        << prm_blocks::boundary_conditions(prm_blocks::bc(0, 4, "fixed"))
        << "subsection mechanics\n set mass damping = 2e5\nend\n"
        << "subsection coupling\n set mechanical steps per coupled step = 20\n"
        << " set stop when settled = " << (stop ? "true" : "false")
        << "\n set settled steps = 200\nend\n"
        << "subsection output\n set directory = output_coupling_" << name
        << "\n set progress interval = 1000\nend\n";
      return s.str();
    };
    std::ostringstream log_stop, log_end;
    Simulator stopped(Parameters::All::from_string(case_text("settled", true)),
                      log_stop);
    stopped.run();
    Simulator to_end(Parameters::All::from_string(case_text("to_end", false)),
                     log_end);
    to_end.run();
    const auto &a = stopped.heat(), &b = to_end.heat();
    std::cout << "stopped at t = " << a.time << " s (rate "
              << a.temperature_rate()
              << " degC/s); the full run ended at t = " << b.time << " s\n";
    CHECK(log_stop.str().find("Settled at coupled step") != std::string::npos);
    CHECK(log_end.str().find("Settled at") == std::string::npos);
    CHECK(a.time < 0.9 * b.time);
    CHECK(a.time >= 10 + 200); // the heating, then the settled window
    CHECK(a.temperature_rate() <= 1e-5);
    double dT = 0, ds = 0, smax = 0;
    for (unsigned int n = 0; n < a.temperatures().size(); ++n)
      dT = std::max(dT, std::abs(a.temperatures()[n] - b.temperatures()[n]));
    for (unsigned int t = 0; t < stopped.model().n_tets; ++t)
      {
        const Mat3 sa = stopped.solver().stress(t),
                   sb = to_end.solver().stress(t);
        for (unsigned int k = 0; k < 9; ++k)
          {
            ds   = std::max(ds, std::abs(sa[k] - sb[k]));
            smax = std::max(smax, std::abs(sb[k]));
          }
      }
    std::cout << "largest difference to the full run: temperature " << dT
              << " degC, stress " << ds << " Pa (of " << smax << " Pa)\n";
    CHECK(dT < 0.01);
    CHECK(ds < 0.01 * smax);
  }

  // Sec. 4.2: the hollow cylinder (a = 20, b = 150 mm) with the steady
  // temperature of eq 28 (T_a = 100, T_b = 25 degC), top and bottom held in
  // z (plane strain), against eq 29-30.
  namespace cylinder
  {
    const double a = 0.02, b = 0.15, Ta = 100, Tb = 25;
    const double c = -E * alpha * (Ta - Tb) / (2 * (1 - nu));
    double
    sigma_r(const double r)
    {
      return c * (std::log(b / r) / std::log(b / a) -
                  ((b / r) * (b / r) - 1) / ((b / a) * (b / a) - 1));
    }
    double
    sigma_t(const double r)
    {
      return c * ((std::log(b / r) - 1) / std::log(b / a) +
                  ((b / r) * (b / r) + 1) / ((b / a) * (b / a) - 1));
    }
    double
    temperature(const double r)
    {
      return std::log(b / r) / std::log(b / a) * Ta +
             std::log(a / r) / std::log(a / b) * Tb;
    }
    // plane strain: u_r = r eps_theta, with eps_theta = [(1 - nu^2)
    // sigma_t - nu (1 + nu) sigma_r] / E + (1 + nu) alpha dT
    double
    u_r(const double r)
    {
      return r *
             (((1 - nu * nu) * sigma_t(r) - nu * (1 + nu) * sigma_r(r)) / E +
              (1 + nu) * alpha * (temperature(r) - Tb));
    }
    const double peak_s = std::abs(sigma_t(a));

    /// The errors of one mesh, each relative: stresses to the peak
    /// |sigma_theta| (at r = a), temperatures to T_a - T_b, u_r to its peak.
    struct Errors
    {
      double       h = 0, h_hole = 0;
      unsigned int n_tets = 0, broken = 0;
      double stress_l2 = 0, stress_bulk = 0, stress_max = 0, recovered_l2 = 0;
      double hole_element = 0, hole_recovered = 0; // sigma_theta at r = a
      double T_l2 = 0, T_max = 0, u_max = 0, wall = 0;
    };

    /// sigma_r and sigma_theta of a Cartesian stress at (x, y).
    std::array<double, 2>
    polar(const Mat3 &S, const double x, const double y)
    {
      const double r = std::hypot(x, y), er[3] = {x / r, y / r, 0},
                   et[3] = {-y / r, x / r, 0};
      double sr = 0, st = 0;
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = 0; j < 3; ++j)
          {
            sr += er[i] * S[3 * i + j] * er[j];
            st += et[i] * S[3 * i + j] * et[j];
          }
      return {{sr, st}};
    }

    /// Run prm/cylinder_thermal_stress.prm with mesh size h (and h_hole at
    /// the hole, 0: uniform) and fracture penalty p_f (0: as shipped), then
    /// measure. L2 norms by the 4-point Gauss rule of each tet.
    Errors
    errors(const double       h,
           const double       h_hole,
           const double       p_f,
           const std::string &name,
           const std::string &extra = "")
    {
      std::ostringstream prm;
      prm << read_text_file(FDEM_SOURCE_DIR "/prm/cylinder_thermal_stress.prm")
          << "subsection mesh\n subsection hollow cylinder\n  set mesh size = "
          << h << "\n";
      if (h_hole > 0)
        prm << "  set inner mesh size = " << h_hole << "\n";
      prm << " end\nend\nsubsection output\n set directory = "
          << "output_coupling_" << name << "\nend\n";
      if (p_f > 0)
        prm << "subsection material 0\n set fracture penalty = " << p_f
            << "\nend\n";
      prm << extra;
      std::ostringstream log;
      const double       start = wall_seconds();
      Simulator          sim(Parameters::All::from_string(prm.str()), log);
      sim.run();
      Errors      e;
      const auto &m             = sim.model();
      const auto &ht            = sim.heat();
      e.h                       = h;
      e.h_hole                  = h_hole > 0 ? h_hole : h;
      e.n_tets                  = m.n_tets;
      e.wall                    = wall_seconds() - start;
      const std::vector<Mat3> R = sim.solver().recovered_stress();
      // Gauss points of a tet: barycentric (a, b, b, b) and permutations
      const double ga = 0.5854101966249685, gb = 0.1381966011250105;
      double       volume = 0, s2 = 0, r2 = 0, t2 = 0;
      for (unsigned int t = 0; t < m.n_tets; ++t)
        {
          const double *X     = &m.X0[12 * t];
          const auto    S     = polar(sim.solver().stress(t),
                               0.25 * (X[0] + X[3] + X[6] + X[9]),
                               0.25 * (X[1] + X[4] + X[7] + X[10]));
          double        Xc[3] = {0, 0, 0};
          for (unsigned int v = 0; v < 4; ++v)
            for (unsigned int d = 0; d < 3; ++d)
              Xc[d] += 0.25 * X[3 * v + d];
          const double rc = std::hypot(Xc[0], Xc[1]);
          const double ec = std::max(std::abs(S[0] - sigma_r(rc)),
                                     std::abs(S[1] - sigma_t(rc)));
          e.stress_max    = std::max(e.stress_max, ec);
          if (rc >= 3 * a)
            e.stress_bulk = std::max(e.stress_bulk, ec);
          const double w = m.volume0[t] / 4;
          for (unsigned int q = 0; q < 4; ++q)
            {
              double lambda[4] = {gb, gb, gb, gb}, x[3] = {0, 0, 0};
              lambda[q] = ga;
              Mat3   Rq = {{0, 0, 0, 0, 0, 0, 0, 0, 0}};
              double Tq = 0;
              for (unsigned int v = 0; v < 4; ++v)
                {
                  for (unsigned int d = 0; d < 3; ++d)
                    x[d] += lambda[v] * X[3 * v + d];
                  for (unsigned int k = 0; k < 9; ++k)
                    Rq[k] += lambda[v] * R[4 * t + v][k];
                  Tq += lambda[v] * ht.temperatures()[ht.corner_nodes()[4 * t + v]];
                }
              const double r  = std::hypot(x[0], x[1]);
              const auto   Sq = polar(sim.solver().stress(t), x[0], x[1]);
              const auto   RP = polar(Rq, x[0], x[1]);
              s2 += w * (std::pow(Sq[0] - sigma_r(r), 2) +
                         std::pow(Sq[1] - sigma_t(r), 2));
              r2 += w * (std::pow(RP[0] - sigma_r(r), 2) +
                         std::pow(RP[1] - sigma_t(r), 2));
              t2 += w * std::pow(Tq - temperature(r), 2);
            }
          volume += m.volume0[t];
        }
      e.stress_l2    = std::sqrt(s2 / volume) / peak_s;
      e.recovered_l2 = std::sqrt(r2 / volume) / peak_s;
      e.T_l2         = std::sqrt(t2 / volume) / (Ta - Tb);
      // at the hole: the element of each corner on r = a, and the recovered
      // stress there
      double u_peak = 0;
      for (double q = a; q <= b; q += 1e-4)
        u_peak = std::max(u_peak, std::abs(u_r(q)));
      for (unsigned int n = 0; n < m.n_nodes; ++n)
        {
          const double *X = &m.X0[3 * n];
          const double  r = std::hypot(X[0], X[1]);
          const double  ur =
            ((m.x[3 * n] - X[0]) * X[0] + (m.x[3 * n + 1] - X[1]) * X[1]) / r;
          e.u_max = std::max(e.u_max, std::abs(ur - u_r(r)) / u_peak);
          if (r < a * (1 + 1e-6))
            {
              const auto Se = polar(sim.solver().stress(n / 4), X[0], X[1]);
              const auto Sr = polar(R[n], X[0], X[1]);
              e.hole_element =
                std::max(e.hole_element, std::abs(Se[1] - sigma_t(a)));
              e.hole_recovered =
                std::max(e.hole_recovered, std::abs(Sr[1] - sigma_t(a)));
            }
        }
      e.hole_element /= peak_s;
      e.hole_recovered /= peak_s;
      e.stress_bulk /= peak_s;
      e.stress_max /= peak_s;
      for (unsigned int n = 0; n < ht.temperatures().size(); ++n)
        {
          const double r =
            std::hypot(ht.node_positions()[3 * n], ht.node_positions()[3 * n + 1]);
          e.T_max =
            std::max(e.T_max,
                     std::abs(ht.temperatures()[n] - temperature(r)) / (Ta - Tb));
        }
      for (const auto st : m.joint_state)
        e.broken += st != FailureMode::intact;
      return e;
    }

    void
    print(const Errors &e)
    {
      std::cout << "cylinder h = " << 1000 * e.h << " mm (hole "
                << 1000 * e.h_hole << " mm), " << e.n_tets
                << " tets: stress L2 " << 100 * e.stress_l2 << "% (recovered "
                << 100 * e.recovered_l2 << "%), max " << 100 * e.stress_max
                << "% (" << 100 * e.stress_bulk
                << "% for r >= 3a); sigma_theta at the hole: element "
                << 100 * e.hole_element << "%, recovered "
                << 100 * e.hole_recovered << "%; T L2 " << 100 * e.T_l2
                << "%, max " << 100 * e.T_max << "%; u_r max " << 100 * e.u_max
                << "%; " << e.wall << " s\n";
    }

    double
    order(const Errors &coarse, const Errors &fine, double Errors::*what)
    {
      return std::log(coarse.*what / fine.*what) / std::log(coarse.h / fine.h);
    }
  } // namespace cylinder

  // Sec. 4.2 as a convergence study on the 16 and 8 mm meshes (the 4 mm,
  // the graded and the stiff-joint runs: FDEM_CONVERGENCE_FULL=file.csv,
  // which scripts/verification.py sets): the L2 errors fall, at 8 mm the
  // stress for r >= 3a is within 5% of the peak and the temperature within
  // 1%, the recovered nodal stress is closer than the elements' in L2 and at
  // the hole, and no joint breaks. The 8 mm run
  // is the shipped prm with a monitor at r = 80 mm checked against eq 29-30.
  void
  cylinder_plane_strain()
  {
    using namespace cylinder;
    const auto coarse =
      errors(0.016,
             0,
             0,
             "cylinder_16",
             "subsection output\n set recovered stress = true\nend\n"
             "subsection monitors\n set stress = recovered\nend\n");
    print(coarse);
    const auto fine = errors(0.008, 0, 0, "cylinder");
    print(fine);
    const double p_s = order(coarse, fine, &Errors::stress_l2),
                 p_T = order(coarse, fine, &Errors::T_l2);
    std::cout << "observed orders 16 -> 8 mm: stress " << p_s
              << ", recovered stress "
              << order(coarse, fine, &Errors::recovered_l2) << ", temperature "
              << p_T << "\n";
    // the coarse mesh has 8 facets around the hole and is not yet in the
    // asymptotic range: measured 0.62 (stress) and 0.30 (temperature); the
    // 8 -> 4 mm step gives about 1 and 1.4 (scripts/verification.py)
    CHECK(p_s > 0.5);
    CHECK(p_T > 0.2);
    CHECK(fine.recovered_l2 < fine.stress_l2);
    CHECK(fine.stress_bulk < 0.05);
    CHECK(fine.T_max < 0.01);
    CHECK(fine.u_max < 0.04);
    CHECK(fine.hole_recovered < fine.hole_element);
    CHECK(coarse.broken == 0 && fine.broken == 0);
    if (std::getenv("FDEM_CONVERGENCE_FULL"))
      {
        // the finer meshes and the stiffer joints, to a CSV for the report
        std::ofstream csv(std::getenv("FDEM_CONVERGENCE_FULL"));
        csv << "h_mm,h_hole_mm,fracture_penalty_over_E,tets,stress_l2,"
               "recovered_l2,stress_max,stress_bulk,hole_element,"
               "hole_recovered,T_l2,T_max,u_max,wall_s\n";
        const auto row = [&csv](const Errors &e, const double pf) {
          csv << 1000 * e.h << ',' << 1000 * e.h_hole << ',' << pf << ','
              << e.n_tets << ',' << e.stress_l2 << ',' << e.recovered_l2 << ','
              << e.stress_max << ',' << e.stress_bulk << ',' << e.hole_element
              << ',' << e.hole_recovered << ',' << e.T_l2 << ',' << e.T_max
              << ',' << e.u_max << ',' << e.wall << '\n';
          csv.flush();
        };
        row(coarse, 100);
        row(fine, 100);
        const auto stiff = errors(0.008, 0, 1000 * E, "cylinder_stiff");
        print(stiff);
        row(stiff, 1000);
        const auto graded = errors(0.008, 0.002, 0, "cylinder_graded");
        print(graded);
        row(graded, 100);
        const auto finest = errors(0.004, 0, 0, "cylinder_4");
        print(finest);
        row(finest, 100);
      }

    // monitors.csv of the 8 mm run: the last row holds, per point, T, the
    // max principal stress and the radial and tangential stress about the
    // axis; the point at r = 80 mm is the fourth
    std::ifstream csv("output_coupling_cylinder/monitors.csv");
    std::string   line, last;
    std::getline(csv, line);
    CHECK(line.find("radial_stress_r80,tangential_stress_r80") !=
          std::string::npos);
    while (std::getline(csv, line))
      if (!line.empty())
        last = line;
    std::vector<double> row;
    std::stringstream   ss(last);
    for (std::string cell; std::getline(ss, cell, ',');)
      row.push_back(std::stod(cell));
    CHECK(row.size() == 2 + 6 * 4);
    if (row.size() == 2 + 6 * 4)
      {
        const unsigned int k = 2 + 3 * 4;
        CHECK_CLOSE(row[k], temperature(0.08), 0.01 * (Ta - Tb));
        CHECK_CLOSE(row[k + 2], sigma_r(0.08), 0.04 * peak_s);
        CHECK_CLOSE(row[k + 3], sigma_t(0.08), 0.04 * peak_s);
      }
    // the 16 mm run wrote the recovered stress field
    std::ifstream     vtu("output_coupling_cylinder_16/solution_00001.vtu");
    const std::string text((std::istreambuf_iterator<char>(vtu)),
                           std::istreambuf_iterator<char>());
    CHECK(text.find("recovered_stress_xx") != std::string::npos);
  }

  // Sec. 4.3 on the shipped small variants, run to the first breaks: the
  // signs of eq 31-32 on the two boundaries before them, where they start,
  // the stress of the tets at the first broken joint, and the direction the
  // cracking grows in.
  void
  cracking(const bool inner_heated)
  {
    const std::string name = inner_heated ? "inner" : "outer";
    const std::string prm =
      read_text_file(FDEM_SOURCE_DIR "/prm/cylinder_cracking_" + name +
                     "_heating_small.prm") +
      "subsection output\n set directory = output_coupling_cracking_" + name +
      "\nend\n";
    std::ostringstream log;
    const auto         parameters = Parameters::All::from_string(prm);
    const auto        &rock       = parameters.materials[0];
    Simulator          sim(parameters, log);
    sim.setup();
    auto             &h = sim.heat();
    auto             &s = sim.solver();
    auto             &m = sim.model();
    const double      a = 0.02, b = 0.15, f_t = rock.mechanics.tensile_strength;
    std::vector<bool> ring[2] = {std::vector<bool>(m.n_tets, false),
                                 std::vector<bool>(m.n_tets, false)};
    for (const auto &bf : m.boundary_faces)
      if (bf.boundary_id < 2)
        ring[bf.boundary_id][bf.tet] = true;
    auto centroid = [&](unsigned int t) {
      dealii::Point<3> c;
      for (unsigned int v = 0; v < 4; ++v)
        for (unsigned int d = 0; d < 3; ++d)
          c[d] += m.x[12 * t + 3 * v + d] / 4;
      return c;
    };
    std::vector<double> s_max(m.n_tets, 0.);
    double              hoop[2] = {0, 0}, hoop_closed[2] = {0, 0};
    double              volume = 0;
    for (unsigned int t = 0; t < m.n_tets; ++t)
      volume += m.volume0[t];
    const auto heat_boundary = [](const unsigned long step) {
      return std::min(0.01 * step, 475.);
    };
    // a tet's max principal stress is kept until one of its own joints
    // starts to soften ("just before" its joint leaves the elastic range)
    std::vector<bool> softened(m.n_tets, false);
    auto              record = [&](const bool rings) {
      for (unsigned int j = 0; j < m.n_joints; ++j)
        if (m.joint_damage[j] > 0)
          softened[m.joint_tets[2 * j]] = softened[m.joint_tets[2 * j + 1]] =
            true;
      double       sum[2] = {0, 0};
      unsigned int n[2]   = {0, 0};
      for (unsigned int t = 0; t < m.n_tets; ++t)
        {
          if (softened[t])
            continue;
          const Mat3                    T = s.stress(t);
          dealii::SymmetricTensor<2, 3> st;
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = i; j < 3; ++j)
              st[i][j] = T[3 * i + j];
          s_max[t] = dealii::eigenvalues(st)[0];
          if (rings)
            for (unsigned int r = 0; r < 2; ++r)
              if (ring[r][t])
                {
                  const auto   c  = centroid(t);
                  const double th = std::atan2(c[1], c[0]);
                  const double sn = std::sin(th), cs = std::cos(th);
                  sum[r] +=
                    T[0] * sn * sn - 2 * T[1] * sn * cs + T[4] * cs * cs;
                  ++n[r];
                }
        }
      if (!rings)
        return;
      for (unsigned int r = 0; r < 2; ++r)
        hoop[r] = sum[r] / n[r];
      // a thin disc with free faces (plane stress): sigma_theta = E alpha
      // (T_mean - T) at r = a and r = b, T_mean from the stored heat
      const double rise =
        h.stored_heat() /
        (rock.body.density * rock.thermal.specific_heat * volume);
      const double t_boundary[2] = {inner_heated ? heat_boundary(h.step) : 0.,
                                    inner_heated ? 0. : heat_boundary(h.step)};
      for (unsigned int r = 0; r < 2; ++r)
        hoop_closed[r] = rock.mechanics.youngs_modulus *
                         rock.expansion.thermal_expansion *
                         (rise - t_boundary[r]);
    };
    // the stresses are taken every 10 coupled steps (the thermal stress
    // changes by about 2 kPa per step); the rings' hoop stress until the
    // first joint anywhere starts to soften
    bool                softening = false;
    std::vector<double> peak_sigma(m.n_joints, 0.); // every coupled step
    while (s.breaks().empty() && h.step < 40000)
      {
        if (h.step % 10 == 0)
          {
            const auto worst =
              std::max_element(m.joint_damage.begin(), m.joint_damage.end());
            if (!softening && *worst > 0)
              {
                const unsigned int j  = worst - m.joint_damage.begin();
                const auto         ca = centroid(m.joint_tets[2 * j]);
                std::cout << "first softening at coupled step " << h.step
                          << ": joint " << j
                          << " next to r = " << std::hypot(ca[0], ca[1])
                          << ", z = " << ca[2] << std::endl;
              }
            softening = softening || *worst > 0;
            record(!softening);
          }
        h.advance();
        s.start_coupled_step(h.step);
        sim.update_thermal_load();
        sim.relax_mechanics();
        for (unsigned int j = 0; j < m.n_joints; ++j)
          peak_sigma[j] = std::max(peak_sigma[j], m.joint_normal_stress[j]);
      }
    s.check_stability();
    CHECK(!s.breaks().empty());
    if (s.breaks().empty())
      return;
    const auto     first = s.breaks().front();
    const double   r1    = std::hypot(first.position[0], first.position[1]);
    const unsigned ta    = m.joint_tets[2 * first.joint],
                   tb    = m.joint_tets[2 * first.joint + 1];
    const double s_at    = std::max(s_max[ta], s_max[tb]);
    {
      // the broken face's normal and the two tets' normal stress on it now
      const auto   &jn = m.joint_nodes[first.joint];
      const double *p0 = &m.X0[3 * jn[0]], *p1 = &m.X0[3 * jn[1]],
                   *p2 = &m.X0[3 * jn[2]];
      Vec3         n   = cross(sub(p1, p0), sub(p2, p0));
      const double ln  = norm(n);
      for (auto &c : n)
        c /= ln;
      for (const unsigned int t : {ta, tb})
        {
          const Mat3 T   = s.stress(t);
          double     snn = 0;
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = 0; j < 3; ++j)
              snn += n[i] * T[3 * i + j] * n[j];
          const auto c = centroid(t);
          std::cout << "tet " << t << " at r = " << std::hypot(c[0], c[1])
                    << ", z = " << c[2] << ": s_max before " << s_max[t]
                    << ", normal stress on the face now " << snn << "\n";
        }
      std::cout << "face normal " << n[0] << " " << n[1] << " " << n[2] << "\n";
    }
    const unsigned long step1 = first.coupled_step;
    // run on to see where the cracking goes
    while (s.breaks().size() < 12 && h.step < step1 + 6000)
      {
        h.advance();
        s.start_coupled_step(h.step);
        sim.update_thermal_load();
        sim.relax_mechanics();
      }
    double r_last = 0;
    for (unsigned int i = 1; i < std::min<std::size_t>(12, s.breaks().size());
         ++i)
      {
        const double r =
          std::hypot(s.breaks()[i].position[0], s.breaks()[i].position[1]);
        r_last = inner_heated ? std::min(r_last > 0 ? r_last : 1., r) :
                                std::max(r_last, r);
      }
    std::cout << name << " heating: first break at coupled step " << step1
              << ", r = " << r1 << " m, mode " << int(first.mode)
              << "; before the first softening: hoop stress inner " << hoop[0]
              << ", outer " << hoop[1]
              << " Pa (closed form at r = a, b from the mean temperature: "
              << hoop_closed[0] << ", " << hoop_closed[1]
              << " Pa); max principal stress of its tets " << s_at << " Pa; "
              << s.breaks().size() << " breaks by step " << h.step
              << ", reaching r = " << r_last << " m" << std::endl;
    const double sign = inner_heated ? -1. : 1.;
    CHECK(sign * hoop[0] > 0); // eq 31-32: the cooler side in tension
    CHECK(sign * hoop[1] < 0);
    // the transient hoop stress of the boundary rings against the closed
    // form (measured 4-9% below it: the rings' constant-strain tets have
    // their centroids up to 16 mm inside the boundary, where it is smaller)
    for (unsigned int r = 0; r < 2; ++r)
      CHECK(std::abs(hoop[r] - hoop_closed[r]) <
            0.15 * std::abs(hoop_closed[r]));
    if (inner_heated)
      CHECK(r1 > b - 0.25 * (b - a));
    else
      CHECK(r1 < a + 0.25 * (b - a));
    CHECK(first.mode == FailureMode::mode_I);
    // the tets at the first broken joint carried f_t just before its joint
    // left the elastic range (measured 109% / 96% of f_t on the shipped
    // meshes, 8 mm at the hole; 53% on a uniform 16 mm mesh, where the
    // joint's mean opening at the hole ran ahead of its tets' stress)
    CHECK(std::abs(s_at - f_t) < 0.15 * f_t);
    // and the joint itself broke where its traction reached f_t (sampled at
    // the ends of the coupled steps)
    std::cout << "peak normal traction of the first broken joint "
              << peak_sigma[first.joint] << " Pa" << std::endl;
    CHECK(peak_sigma[first.joint] > 0.97 * f_t);
    CHECK(peak_sigma[first.joint] < f_t * (1 + 1e-9));
    CHECK(s.breaks().size() >= 12);
    // the cracks grow away from the boundary they started at
    if (inner_heated)
      CHECK(r_last < r1 - 0.01);
    else
      CHECK(r_last > r1 + 0.01);
  }

  void
  cracking_outer_heating()
  {
    cracking(false);
  }

  void
  cracking_inner_heating()
  {
    cracking(true);
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize           mpi(argc, argv, 1);
  const std::map<std::string, std::function<void()>> tests = {
    {"free_expansion", free_expansion},
    {"stop_when_settled", stop_when_settled},
    {"settled_damage", settled_damage},
    {"constrained_bar", constrained_bar},
    {"cylinder_plane_strain", cylinder_plane_strain},
    {"cracking_outer_heating", cracking_outer_heating},
    {"cracking_inner_heating", cracking_inner_heating}};
  return run_tests(tests, argc, argv);
}
