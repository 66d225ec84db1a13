// Mesh-level verification of the explicit FDEM mechanics: each test builds a
// case from .prm text, runs the real solver and compares with a closed form
// or a conservation law.
#include <deal.II/base/hdf5.h>
#include <deal.II/base/mpi.h>

#include <fdem/base/exceptions.h>
#include <fdem/simulator/simulator.h>

#include "check.h"
#include "prm_blocks.h"
#include "test_case.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>

#include <omp.h>

using namespace fdem;

namespace
{
  using prm_blocks::box;

  // strong joints of Table 1's penalty (100 E): the tests that do not break
  // anything stay elastic
  const std::string box_material = prm_blocks::strong_material(0, "2000e9");

  std::string
  bc(unsigned int       slot,
     int                id,
     const std::string &type,
     const std::string &components = "x, y, z",
     const std::string &function   = "0; 0; 0")
  {
    return prm_blocks::boundary_conditions(
      prm_blocks::bc(slot, id, type, function, components));
  }

  std::string
  common(const std::string &name, double end_time, double mass_damping = 0)
  {
    std::ostringstream s;
    s << "subsection time\n set end time = " << end_time << "\nend\n"
      << "subsection mechanics\n set mass damping = " << mass_damping
      << "\nend\n"
      << "subsection output\n set directory = output_" << name << "\nend\n";
    return s.str();
  }

  void
  run_to_end(Simulator &sim, double end_time)
  {
    auto &s = sim.solver();
    while (s.time < end_time)
      s.advance();
    s.check_stability();
  }

  // output/field format = hdf5: every snapshot an .h5 file listed in
  // solution.xdmf at its time; the last one holds the displacement of the
  // state the run ended with, node for node.
  void
  hdf5_fields()
  {
    const std::string  dir = "output_hdf5_fields";
    std::ostringstream p;
    p << box("0.02, 0.02, 0.04", "1, 1, 2") << box_material << bc(0, 4, "fixed")
      << bc(1, 5, "velocity", "z", "0; 0; 0.05")
      << "subsection time\n set end time = 1e-5\nend\n"
      << "subsection output\n set directory = " << dir
      << "\n set field format = hdf5\n set vtu interval = 4e-6\n"
      << " set progress interval = 1000\nend\n";
    std::ostringstream log;
    Simulator          sim(Parameters::All::from_string(p.str(), "."), log);
    sim.run(false);
    std::ifstream     in(dir + "/solution.xdmf");
    const std::string xdmf((std::istreambuf_iterator<char>(in)),
                           std::istreambuf_iterator<char>());
    unsigned int      entries = 0;
    for (std::size_t at = 0;
         (at = xdmf.find("<Time Value=", at)) != std::string::npos;
         ++at)
      ++entries;
    std::cout << entries << " snapshots in solution.xdmf\n";
    CHECK(entries == 4); // t = 0, 4e-6, 8e-6 and the end
    CHECK(xdmf.find("solution_00003.h5:/displacement") != std::string::npos);
    CHECK(xdmf.find("TopologyType=\"Tetrahedron\"") != std::string::npos);
    dealii::HDF5::File f(dir + "/solution_00003.h5",
                         dealii::HDF5::File::FileAccessMode::open);
    const auto  u = f.open_dataset("displacement").read<std::vector<double>>();
    const auto &m = sim.model();
    CHECK(u.size() == 3 * m.n_nodes);
    double largest = 0, error = 0;
    for (unsigned int i = 0; i < 3 * m.n_nodes && i < u.size(); ++i)
      {
        largest = std::max(largest, std::abs(m.x[i] - m.X0[i]));
        error   = std::max(error, std::abs(u[i] - (m.x[i] - m.X0[i])));
      }
    std::cout << "largest displacement " << largest << " m, difference "
              << error << " m\n";
    CHECK(largest > 1e-7);
    CHECK(error <= 1e-6 * largest); // the patches hold floats
  }

  // Uniaxial stress patch test: a traction on top, rollers on three faces;
  // after dynamic relaxation every tet has sigma_zz = p, the other stresses
  // zero, eps_zz = p / E and eps_xx = eps_yy = -nu p / E (within 0.5%).
  void
  patch_uniaxial()
  {
    const double       p = 1e6, E = 20e9, nu = 0.2, T = 6e-3;
    std::ostringstream s;
    s << box("1, 1, 1", "3, 3, 3") << box_material << common("patch", T, 5000)
      << bc(0, 0, "fixed", "x") << bc(1, 2, "fixed", "y")
      << bc(2, 4, "fixed", "z")
      << bc(3, 5, "traction", "x", "0; 0; 1e6*min(t/1e-3, 1)");
    TestCase sim(s.str());
    run_to_end(sim, T);
    const auto &m = sim.model();
    for (unsigned int t = 0; t < m.n_tets; ++t)
      {
        const Mat3 S = sim.solver().stress(t);
        const Mat3 e = tet_strain(&m.x[12 * t], m.reference_inverse[t]);
        CHECK_CLOSE(S[8], p, 5e-3 * p);
        CHECK_CLOSE(S[0], 0., 5e-3 * p);
        CHECK_CLOSE(S[4], 0., 5e-3 * p);
        CHECK_CLOSE(S[1], 0., 5e-3 * p);
        CHECK_CLOSE(S[5], 0., 5e-3 * p);
        CHECK_CLOSE(e[8], p / E, 5e-3 * p / E);
        CHECK_CLOSE(e[0], -nu * p / E, 5e-3 * p / E);
        CHECK_CLOSE(e[4], -nu * p / E, 5e-3 * p / E);
      }
  }

  // Objectivity of eq 9 on a mesh: a body stretched and then rotated by a
  // large angle carries the rotated stress; rotated alone it carries none,
  // and no node feels a force.
  void
  rigid_rotation()
  {
    std::ostringstream s;
    s << box("1, 2, 1", "2, 3, 2") << box_material << common("rotation", 1);
    TestCase     sim(s.str());
    auto        &m = sim.model();
    const double c = std::cos(1.3), sn = std::sin(1.3);
    const Mat3   R = {{c, -sn, 0, sn, c, 0, 0, 0, 1}}; // 74.5 degrees about z
    const Mat3   U = {{1 + 2e-4, 0, 0, 0, 1, 0, 0, 0, 1 - 1e-4}};
    auto         place = [&](const Mat3 &F) {
      for (unsigned int n = 0; n < m.n_nodes; ++n)
        for (unsigned int i = 0; i < 3; ++i)
          m.x[3 * n + i] = F[3 * i] * m.X0[3 * n] +
                           F[3 * i + 1] * m.X0[3 * n + 1] +
                           F[3 * i + 2] * m.X0[3 * n + 2];
    };
    place(U);
    const Mat3 SU = sim.solver().stress(0);
    place(multiply(R, U));
    for (unsigned int t = 0; t < m.n_tets; ++t)
      {
        const Mat3 S = sim.solver().stress(t);
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            {
              double expected = 0;
              for (unsigned int k = 0; k < 3; ++k)
                for (unsigned int l = 0; l < 3; ++l)
                  expected += R[3 * i + k] * SU[3 * k + l] * R[3 * j + l];
              CHECK_CLOSE(S[3 * i + j], expected, 1e-6 * 4e6);
            }
      }
    place(R);
    sim.solver().advance();
    double fmax = 0;
    for (const double f : m.f)
      fmax = std::max(fmax, std::abs(f));
    // 1 Pa on faces of ~0.1 m^2: round-off is far below
    CHECK(fmax < 1e-1);
    for (unsigned int t = 0; t < m.n_tets; ++t)
      for (const double x : sim.solver().stress(t))
        CHECK(std::abs(x) < 1.0);
  }

  // P-wave in a laterally constrained bar (1D strain): a velocity step at
  // one end travels at c_p = sqrt(E (1 - nu) / (rho (1 + nu)(1 - 2 nu))).
  void
  p_wave(const std::string &penalty, const double tolerance)
  {
    const double E = 20e9, nu = 0.2, rho = 2300, V = 0.1, L = 1.0;
    const double cp = std::sqrt(E * (1 - nu) / (rho * (1 + nu) * (1 - 2 * nu)));
    std::ostringstream s;
    const std::string  material = prm_blocks::strong_material(0, penalty);
    s << box("0.0125, 0.0125, 1", "1, 1, 80") << material << common("pwave", 1)
      << bc(0, 0, "fixed", "x") << bc(1, 1, "fixed", "x")
      << bc(2, 2, "fixed", "y") << bc(3, 3, "fixed", "y")
      << bc(4, 4, "velocity", "z", "0; 0; 0.1");
    TestCase                  sim(s.str());
    auto                     &m  = sim.model();
    const double              z1 = 0.25 * L, z2 = 0.75 * L;
    std::vector<unsigned int> n1, n2;
    for (unsigned int n = 0; n < m.n_nodes; ++n)
      {
        if (std::abs(m.X0[3 * n + 2] - z1) < 1e-9)
          n1.push_back(n);
        if (std::abs(m.X0[3 * n + 2] - z2) < 1e-9)
          n2.push_back(n);
      }
    auto mean_vz = [&](const std::vector<unsigned int> &nodes) {
      double sum = 0;
      for (const auto n : nodes)
        sum += m.v[3 * n + 2];
      return sum / nodes.size();
    };
    auto  &s_ = sim.solver();
    double t1 = -1, t2 = -1, v1_old = 0, v2_old = 0;
    while (t2 < 0 && s_.time < 2 * L / cp)
      {
        s_.advance();
        const double v1 = mean_vz(n1), v2 = mean_vz(n2);
        // linear interpolation of the time of half amplitude
        if (t1 < 0 && v1 >= 0.5 * V)
          t1 = s_.time - s_.time_step() * (v1 - 0.5 * V) / (v1 - v1_old);
        if (t2 < 0 && v2 >= 0.5 * V)
          t2 = s_.time - s_.time_step() * (v2 - 0.5 * V) / (v2 - v2_old);
        v1_old = v1;
        v2_old = v2;
      }
    CHECK(t1 > 0 && t2 > t1);
    const double c = (z2 - z1) / (t2 - t1);
    std::cout << "p_f = " << penalty << " Pa: P-wave speed " << c
              << " m/s, closed form " << cp << " m/s (" << 100 * (c / cp - 1)
              << "%)\n";
    CHECK_CLOSE(c, cp, tolerance * cp);
  }

  /**
   * A bar pulled (or sheared) across one plane of weak joints at half its
   * height; all other joints are strong. Returns the interface joints.
   */
  std::vector<unsigned int>
  weaken_plane(FDEMModel &m, double z)
  {
    std::vector<unsigned int> plane;
    for (unsigned int j = 0; j < m.n_joints; ++j)
      {
        bool in = true;
        for (const auto n : m.joint_nodes[j])
          in = in && std::abs(m.X0[3 * n + 2] - z) < 1e-9;
        if (in)
          {
            m.joint_material[j] = 1;
            plane.push_back(j);
          }
      }
    return plane;
  }

  const std::string weak_material =
    "subsection material 1\n"
    "  set density = 2300\n  set young's modulus = 20e9\n"
    "  set poisson's ratio = 0.2\n  set fracture penalty = 2000e9\n"
    "  set tensile strength = 10e6\n  set cohesion = 5e6\n"
    "  set internal friction angle = 30\n"
    "  set mode I fracture energy = 2\n  set mode II fracture energy = 10\n"
    "end\n";

  struct PlaneResult
  {
    double peak_normal = 0, peak_shear = 0, energy_per_area = 0;
    std::array<unsigned int, 4> modes            = {{0, 0, 0, 0}};
    unsigned int                broken_elsewhere = 0;
  };

  PlaneResult
  load_plane(const std::string &prm, double z_plane, double t_max)
  {
    TestCase   sim(prm);
    auto      &m     = sim.model();
    const auto plane = weaken_plane(m, z_plane);
    sim.solver().assign_joint_strengths();
    CHECK(!plane.empty());
    double area = 0;
    for (const auto j : plane)
      area += m.joint_area0[j];
    PlaneResult  r;
    auto        &s        = sim.solver();
    unsigned int n_broken = 0;
    s.record_joint_diagnostics(true); // the plane's tau at every step
    while (n_broken < plane.size() && s.time < t_max)
      {
        s.advance();
        double sig = 0, tau = 0;
        n_broken = 0;
        for (const auto j : plane)
          {
            sig += m.joint_normal_stress[j] * m.joint_area0[j] / area;
            tau += m.joint_shear_stress[j] * m.joint_area0[j] / area;
            n_broken += m.joint_state[j] != FailureMode::intact;
          }
        r.peak_normal = std::max(r.peak_normal, sig);
        r.peak_shear  = std::max(r.peak_shear, tau);
      }
    s.check_stability();
    CHECK(n_broken == plane.size());
    for (const auto j : plane)
      {
        r.energy_per_area += m.joint_work[j] / area;
        ++r.modes[static_cast<unsigned int>(m.joint_state[j])];
      }
    for (unsigned int j = 0; j < m.n_joints; ++j)
      if (m.joint_material[j] == 0 && m.joint_state[j] != FailureMode::intact)
        ++r.broken_elsewhere;
    return r;
  }

  // Mode I: peak traction = f_t within 2%, work per unit crack area = G_I
  // within 3%, every joint of the plane broken in mode I.
  void
  mode_I_pull(const std::string &law)
  {
    std::ostringstream s;
    s << box("0.02, 0.02, 0.04", "2, 2, 4") << box_material << weak_material
      << common("modeI_" + law, 1, 2e4) << bc(0, 4, "fixed", "z")
      << bc(1, 0, "fixed", "x") << bc(2, 2, "fixed", "y")
      << bc(3, 5, "velocity", "z", "0; 0; 0.02*min(t/1e-4, 1)")
      << "subsection mechanics\n set softening law = " << law << "\nend\n";
    const auto r = load_plane(s.str(), 0.02, 3e-3);
    std::cout << law << ": peak traction " << r.peak_normal << " Pa, energy "
              << r.energy_per_area << " J/m^2\n";
    CHECK_CLOSE(r.peak_normal, 10e6, 0.02 * 10e6);
    CHECK_CLOSE(r.energy_per_area, 2.0, 0.03 * 2.0);
    CHECK(r.modes[1] > 0 && r.modes[2] == 0 && r.modes[3] == 0);
    CHECK(r.broken_elsewhere == 0);
  }

  // Mode I softening, then an elastic unload: the plane is pulled to about
  // half-way down its softening branch (a weak plane, f_t = 1 MPa, so that
  // the bar is stiffer than the softening and the pull stays stable), held,
  // then brought back to its start. At a fixed damage the joint gives back
  // z (f_t o_p / 2 + f_t (o - o_p)) per area (not the secant z f_t o / 2),
  // so the dissipated energy reported at the turn must not change during
  // the unload, and nothing stays stored at the end.
  void
  mode_I_unload()
  {
    std::string plane_material = weak_material;
    plane_material.replace(plane_material.find("10e6"), 4, "1e6");
    plane_material.replace(plane_material.find("5e6"), 3, "1e9");
    std::ostringstream s;
    s << box("0.02, 0.02, 0.04", "2, 2, 4") << box_material << plane_material
      << common("modeI_unload", 1, 2e4) << bc(0, 4, "fixed", "z")
      << bc(1, 0, "fixed", "x") << bc(2, 2, "fixed", "y")
      << bc(3,
            5,
            "velocity",
            "z",
            "0; 0; 0.005*(t<6e-4) - 0.005*(t>=8e-4)*(t<1.4e-3)");
    TestCase   sim(s.str());
    auto      &m     = sim.model();
    const auto plane = weaken_plane(m, 0.02);
    sim.solver().assign_joint_strengths();
    CHECK(!plane.empty());
    auto &s_ = sim.solver();
    run_to_end(sim, 8e-4);
    const Energies      turn = s_.energies();
    std::vector<double> damage;
    double              d_min = 1, d_max = 0;
    for (const auto j : plane)
      {
        CHECK(m.joint_state[j] == FailureMode::intact);
        damage.push_back(m.joint_damage[j]);
        d_min = std::min(d_min, m.joint_damage[j]);
        d_max = std::max(d_max, m.joint_damage[j]);
      }
    run_to_end(sim, 1.6e-3);
    const Energies end = s_.energies();
    std::cout << "damage at the turn " << d_min << " to " << d_max
              << "; joints dissipated " << turn.joint_dissipated
              << " J, stored " << turn.joint_elastic
              << " J; after the unload dissipated " << end.joint_dissipated
              << " J, stored " << end.joint_elastic << " J\n";
    // half-way down the softening branch
    CHECK(d_min > 0.3 && d_max < 0.7);
    for (unsigned int i = 0; i < plane.size(); ++i)
      CHECK_CLOSE(m.joint_damage[plane[i]], damage[i], 1e-3);
    CHECK(turn.joint_dissipated > 0);
    CHECK_CLOSE(end.joint_dissipated,
                turn.joint_dissipated,
                0.03 * turn.joint_dissipated);
    CHECK(std::abs(end.joint_elastic) < 0.03 * turn.joint_elastic);
  }

  // Mode II: a block sheared across a weak plane, top held in z. Peak shear
  // traction = c, energy per area = G_II (3%), breaks in mode II.
  void
  mode_II_shear()
  {
    std::ostringstream s;
    s << box("0.04, 0.04, 0.02", "4, 4, 2") << box_material << weak_material
      << common("modeII", 1, 2e4) << bc(0, 4, "fixed", "x, y, z")
      << bc(1, 5, "velocity", "x, y, z", "0.02*min(t/1e-4, 1); 0; 0");
    const auto r = load_plane(s.str(), 0.01, 3e-3);
    std::cout << "mode II: peak shear " << r.peak_shear << " Pa, energy "
              << r.energy_per_area << " J/m^2, modes I/II/I-II " << r.modes[1]
              << "/" << r.modes[2] << "/" << r.modes[3] << "\n";
    CHECK_CLOSE(r.peak_shear, 5e6, 0.05 * 5e6);
    CHECK(r.modes[2] >= 0.8 * (r.modes[1] + r.modes[2] + r.modes[3]));
    CHECK_CLOSE(r.energy_per_area, 10.0, 0.05 * 10.0);
    CHECK(r.broken_elsewhere == 0);
  }

  // Mohr-Coulomb under normal compression: the block is first compressed to
  // about -8 MPa, then sheared. Each joint of the plane peaks at
  // f_s = c - sigma tan(phi) with its own normal stress.
  void
  mohr_coulomb_shear()
  {
    std::ostringstream s;
    s << box("0.04, 0.04, 0.02", "4, 4, 2") << box_material << weak_material
      << common("mohr_coulomb", 1, 2e4) << bc(0, 4, "fixed", "x, y, z")
      << bc(1,
            5,
            "velocity",
            "x, y, z",
            "0.02*min(max(t-3e-4,0)/1e-4, 1); 0; -0.03*min(t/1e-4,1)*(t<3e-4)");
    TestCase   sim(s.str());
    auto      &m     = sim.model();
    const auto plane = weaken_plane(m, 0.01);
    sim.solver().assign_joint_strengths();
    std::vector<double> peak(m.n_joints, 0), sigma_at_peak(m.n_joints, 0);
    auto               &s_      = sim.solver();
    double              t_check = 2.5e-4;
    s_.record_joint_diagnostics(true); // each joint's tau at every step
    while (s_.time < 2e-3)
      {
        s_.advance();
        if (s_.time >= t_check)
          {
            // shear under compression: the joints only take energy (their
            // plastic slip kept), and the balance closes
            const Energies e   = s_.energies();
            const double   sum = e.kinetic + e.strain + e.joint_elastic +
                               e.joint_dissipated + e.damping + e.contact +
                               e.friction;
            std::cout << "t = " << s_.time << ": boundary work "
                      << e.boundary_work << " J, stored + dissipated " << sum
                      << " J (joints dissipated " << e.joint_dissipated
                      << ")\n";
            CHECK(e.joint_dissipated >= -1e-9 * std::abs(e.boundary_work));
            CHECK_CLOSE(sum, e.boundary_work, 0.02 * std::abs(e.boundary_work));
            t_check *= 2;
          }
        for (const auto j : plane)
          if (m.joint_state[j] == FailureMode::intact &&
              m.joint_shear_stress[j] > peak[j])
            {
              peak[j]          = m.joint_shear_stress[j];
              sigma_at_peak[j] = m.joint_normal_stress[j];
            }
      }
    unsigned int checked    = 0;
    double       sigma_mean = 0;
    const double tan_phi    = std::tan(30 * M_PI / 180);
    for (const auto j : plane)
      if (m.joint_state[j] == FailureMode::mode_II && sigma_at_peak[j] < -1e6)
        {
          const double f_s = 5e6 - sigma_at_peak[j] * tan_phi;
          CHECK_CLOSE(peak[j], f_s, 0.02 * f_s);
          sigma_mean += sigma_at_peak[j];
          ++checked;
        }
    std::cout << "Mohr-Coulomb: " << checked << " of " << plane.size()
              << " joints broke in mode II under compression, mean sigma "
              << sigma_mean / std::max(checked, 1u) << " Pa\n";
    CHECK(checked >= plane.size() / 2);
  }

  // Pulled and sheared at once: the plane breaks by the elliptical
  // mixed-mode criterion.
  void
  mixed_mode_pull()
  {
    std::ostringstream s;
    s << box("0.04, 0.04, 0.02", "4, 4, 2") << box_material << weak_material
      << common("mixed", 1, 2e4) << bc(0, 4, "fixed", "x, y, z")
      << bc(1,
            5,
            "velocity",
            "x, y, z",
            "0.02*min(t/1e-4, 1); 0; 0.006*min(t/1e-4, 1)");
    const auto r = load_plane(s.str(), 0.01, 3e-3);
    std::cout << "mixed: modes I/II/I-II " << r.modes[1] << "/" << r.modes[2]
              << "/" << r.modes[3] << "\n";
    CHECK(r.modes[3] >= 0.5 * (r.modes[1] + r.modes[2] + r.modes[3]));
  }

  // A free body with random velocities: total linear momentum is conserved
  // to round-off (tet and joint forces are equal and opposite).
  void
  momentum()
  {
    std::ostringstream s;
    s << box("1, 1, 1", "2, 2, 2") << box_material << common("momentum", 1);
    TestCase                               sim(s.str());
    auto                                  &m = sim.model();
    std::mt19937                           gen(42);
    std::uniform_real_distribution<double> u(-1, 1);
    for (auto &v : m.v)
      v = u(gen);
    auto momentum = [&](unsigned int d) {
      double p = 0;
      for (unsigned int n = 0; n < m.n_nodes; ++n)
        p += m.mass[n] * m.v[3 * n + d];
      return p;
    };
    double scale = 0;
    for (unsigned int n = 0; n < m.n_nodes; ++n)
      scale += m.mass[n] * std::sqrt(m.v[3 * n] * m.v[3 * n] +
                                     m.v[3 * n + 1] * m.v[3 * n + 1] +
                                     m.v[3 * n + 2] * m.v[3 * n + 2]);
    const double p0[3] = {momentum(0), momentum(1), momentum(2)};
    for (unsigned int i = 0; i < 500; ++i)
      sim.solver().advance();
    for (unsigned int d = 0; d < 3; ++d)
      CHECK_CLOSE(momentum(d), p0[d], 1e-12 * scale);
  }

  // The same breaking run on 1 and on 2 threads is bitwise identical:
  // with the threads' shares as measured, and with shares that change at
  // every step (from 5% / 95% to 95% / 5% of the items).
  void
  thread_determinism()
  {
    std::vector<double> x[3];
    std::size_t         n_events[3];
    for (unsigned int k = 0; k < 3; ++k)
      {
        std::ostringstream s;
        s << "set number of threads = " << std::min(k + 1, 2u) << "\n"
          << box("0.02, 0.02, 0.04", "3, 3, 6") << common("threads", 1, 1e4)
          << "subsection material 0\n set fracture penalty = 200e9\nend\n"
          << bc(0, 4, "fixed", "x, y, z")
          << bc(1,
                5,
                "velocity",
                "x, y, z",
                "0.05*min(t/2e-5,1); 0; 0.2*min(t/2e-5, 1)");
        TestCase sim(s.str());
        CHECK(omp_get_max_threads() == int(std::min(k + 1, 2u)));
        for (unsigned int i = 0; sim.solver().time < 3e-4; ++i)
          {
            if (k == 2)
              {
                const double a = 0.05 + 0.9 * ((i * 37) % 101) / 100.;
                sim.solver().fix_thread_shares({a, 1 - a});
              }
            sim.solver().advance();
          }
        x[k]        = sim.model().x;
        n_events[k] = sim.solver().breaks().size();
        std::cout << "shares of the tets:";
        for (const double a : sim.solver().tet_thread_shares().shares())
          std::cout << " " << a;
        std::cout << "\n";
      }
    std::cout << n_events[0] << " breaks\n";
    CHECK(n_events[0] > 10);
    for (unsigned int k = 1; k < 3; ++k)
      {
        CHECK(n_events[0] == n_events[k]);
        CHECK(x[0] == x[k]);
      }
  }
  // The tets and joints computed lanes at a time (advance_tets(),
  // advance_elastic_joints(): the lanes filled from the model's arrays by
  // transposes, vector loads, shuffles and gathers), and the gather and the
  // update on vectors, give every value the bits of each element and node
  // alone (advance_tet(), advance_joint(), the one-value loops), state by
  // state:
  // grains of 3 minerals (several joint laws in a group of lanes), one
  // mineral viscous (lanes that disagree), Weibull strengths, a thermal
  // stress per tet, a modulus factor per tet from half way on, and plastic
  // slips on every joint (no physical state holds them without a plastic
  // length, so they are set by hand: the elastic path reads them for its
  // elastic range and the shear stress, which the joints' diagnostics
  // write in the first half), in a box pulled apart and sheared until
  // joints soften and break.
  void
  lanes_same_as_one_by_one()
  {
    std::ostringstream s;
    s << "set number of threads = 1\n"
      << box("0.006, 0.006, 0.006", "6, 6, 6") << common("lanes", 1, 3e6)
      << "subsection grains\n set number of grains = 20\n set seed = 1\n"
         " set minerals = 0, 1, 2\n set volume fractions = 0.3, 0.6, 0.1\n"
         " set boundary tensile strength = 4e6\n"
         " set boundary cohesion = 15e6\n"
         " set boundary internal friction angle = 30\n"
         " set boundary mode I fracture energy = 3\n"
         " set boundary mode II fracture energy = 15\nend\n";
    const char *E[3] = {"95e9", "70e9", "40e9"},
               *K[3] = {"950e9", "700e9", "400e9"};
    for (unsigned int m = 0; m < 3; ++m)
      s << "subsection material " << m << "\n set density = 2650\n"
        << " set young's modulus = " << E[m]
        << "\n set poisson's ratio = 0.2\n"
           " set tensile strength = 10e6\n set cohesion = 35e6\n"
           " set mode I fracture energy = 5\n set mode II fracture energy = "
           "25\n"
        << " set fracture penalty = " << K[m] << "\n"
        << (m == 0 ? " set weibull modulus = 6\n" : "")
        << (m == 1 ? " set viscous damping = 0.1\n" : "") << "end\n";
    s << bc(0, 4, "fixed", "x, y, z")
      << bc(1,
            5,
            "velocity",
            "x, y, z",
            "0.3*min(t/2e-6,1); 0; 1*min(t/2e-6,1)");
    TestCase a(s.str()), b(s.str());
    b.solver().compute_in_lanes(false);
    a.solver().record_joint_diagnostics(true);
    b.solver().record_joint_diagnostics(true);
    std::mt19937_64                        gen(3);
    std::uniform_real_distribution<double> u(-1, 1);
    FDEMModel                             &ma = a.model(), &mb = b.model();
    for (auto &sl : ma.joint_plastic_slip)
      sl = 1e-8 * u(gen); // of the elastic range's 5e-8 m
    mb.joint_plastic_slip = ma.joint_plastic_slip;
    std::vector<double> stress(ma.n_tets), factor(ma.n_tets);
    const auto          bits = [](const auto &p, const auto &q) {
      return p.size() == q.size() &&
             std::memcmp(p.data(), q.data(), p.size() * sizeof(p[0])) == 0;
    };
    const unsigned int n_steps = 4000;
    unsigned int       differ  = 0;
    for (unsigned int i = 0; i < n_steps; ++i)
      {
        if (i % 1000 == 0)
          {
            for (auto &st : stress)
              st = 2e6 * u(gen);
            a.solver().set_thermal_stress(stress);
            b.solver().set_thermal_stress(stress);
          }
        if (i == n_steps / 2)
          {
            for (auto &fa : factor)
              fa = 1 + 0.1 * u(gen);
            a.solver().set_modulus_factor(factor);
            b.solver().set_modulus_factor(factor);
            a.solver().record_joint_diagnostics(false);
            b.solver().record_joint_diagnostics(false);
          }
        a.solver().advance();
        b.solver().advance();
        if (i % 50 != 49)
          continue;
        const bool same =
          bits(ma.x, mb.x) && bits(ma.v, mb.v) && bits(ma.f, mb.f) &&
          bits(ma.joint_state, mb.joint_state) &&
          bits(ma.joint_damage, mb.joint_damage) &&
          bits(ma.joint_plastic_slip, mb.joint_plastic_slip) &&
          bits(ma.joint_plastic_length, mb.joint_plastic_length) &&
          bits(ma.joint_normal_stress, mb.joint_normal_stress) &&
          bits(ma.joint_work, mb.joint_work) &&
          bits(ma.joint_force, mb.joint_force) &&
          bits(ma.joint_delta, mb.joint_delta) &&
          (i >= n_steps / 2 ||
           (bits(ma.joint_shear_stress, mb.joint_shear_stress) &&
            bits(ma.joint_opening, mb.joint_opening) &&
            bits(ma.joint_slip, mb.joint_slip)));
        const Energies ea = a.solver().energies(), eb = b.solver().energies();
        const double   pa[4] = {ea.kinetic,
                                ea.joint_dissipated,
                                ea.damping,
                                ea.thermal_work},
                     pb[4]   = {eb.kinetic,
                                eb.joint_dissipated,
                                eb.damping,
                                eb.thermal_work};
        if (!same || std::memcmp(pa, pb, sizeof(pa)) != 0)
          {
            if (differ == 0)
              std::cout << "first difference after step " << i + 1 << "\n";
            ++differ;
          }
      }
    unsigned int damaged = 0, plastic = 0;
    for (unsigned int j = 0; j < ma.n_joints; ++j)
      {
        damaged += ma.joint_damage[j] > 0;
        plastic += ma.joint_plastic_length[j] > 0;
      }
    std::cout << ma.n_tets << " tets, " << ma.n_joints
              << " joints: " << a.solver().breaks().size() << " broken, "
              << damaged << " damaged, " << plastic << " with plastic slip; "
              << differ << " of " << n_steps / 50 << " states differ\n";
    CHECK(differ == 0);
    CHECK(a.solver().breaks().size() == b.solver().breaks().size());
    // the run takes the lanes' paths and the others: breaks, softening
    CHECK(a.solver().breaks().size() > 10);
    CHECK(damaged > a.solver().breaks().size());
  }
  // The threads' shares follow their speeds: thread 1 twice as fast as
  // thread 0 (busy times share / speed, as a loop split by the shares
  // takes) ends with shares 1/3 and 2/3; a team of one takes everything.
  void
  thread_shares()
  {
    ThreadShares shares(2);
    const double speed[2] = {1, 2};
    for (unsigned int step = 0; step < 400; ++step)
      {
        for (int i = 0; i < 2; ++i)
          shares.end_stretch(
            {0, 0, i, omp_get_wtime() - 1e-3 * shares.shares()[i] / speed[i]});
        shares.after_step();
      }
    std::cout << "shares " << shares.shares()[0] << " " << shares.shares()[1]
              << "\n";
    CHECK_CLOSE(shares.shares()[0], 1. / 3, 1e-3);
    CHECK_CLOSE(shares.shares()[1], 2. / 3, 1e-3);
    // equal cores, one of them taken by another process now and then
    // (one step in 5 waits 5 ms): the shares stay even
    ThreadShares taken(2);
    for (unsigned int step = 0; step < 400; ++step)
      {
        const double wait = step % 5 == 0 ? 5e-3 : 0;
        taken.end_stretch({0, 0, 0, omp_get_wtime() - 1e-3 - wait});
        taken.end_stretch({0, 0, 1, omp_get_wtime() - 1e-3});
        taken.after_step();
      }
    std::cout << "shares with waits " << taken.shares()[0] << "\n";
    CHECK_CLOSE(taken.shares()[0], 0.5, 0.01);
    // the stretches cut the items in thread order, with nothing left out
    ThreadShares::Stretch st[2] = {};
    int                   team  = 0;
#pragma omp parallel num_threads(2)
    {
      st[omp_get_thread_num()] = shares.begin_stretch(10, 310);
      team                     = omp_get_num_threads();
    }
    if (team == 2)
      {
        std::cout << "stretches [" << st[0].begin << ", " << st[0].end << ") ["
                  << st[1].begin << ", " << st[1].end << ")\n";
        CHECK(st[0].begin == 10 && st[0].end == st[1].begin &&
              st[1].end == 310);
        CHECK(st[0].end == 110);
      }
    // a thread that takes 20x longer is held at the smallest share (10% of
    // an even one), not starved
    ThreadShares slow(2);
    for (unsigned int step = 0; step < 400; ++step)
      {
        slow.end_stretch({0, 0, 0, omp_get_wtime() - 2e-2});
        slow.end_stretch({0, 0, 1, omp_get_wtime() - 1e-3});
        slow.after_step();
      }
    std::cout << "slow thread's share " << slow.shares()[0] << "\n";
    CHECK(slow.shares()[0] > 0.04 && slow.shares()[0] < 0.06);
  }

  // Energy balance of a damped pull to failure: the work of the boundary
  // equals kinetic + strain + joint elastic + joint dissipated + damping.
  void
  energy_balance()
  {
    std::ostringstream s;
    s << box("0.02, 0.02, 0.04", "3, 3, 6") << common("energy", 1, 2e4)
      << "subsection material 0\n set fracture penalty = 200e9\n"
      << " set viscous damping = 2000\nend\n"
      << bc(0, 4, "fixed", "z") << bc(1, 0, "fixed", "x")
      << bc(2, 2, "fixed", "y")
      << bc(3, 5, "velocity", "z", "0; 0; 0.1*min(t/2e-5, 1)");
    TestCase sim(s.str());
    auto    &s_ = sim.solver();
    for (const double t_check : {1e-4, 2e-4, 4e-4})
      {
        while (s_.time < t_check)
          s_.advance();
        const Energies e   = s_.energies();
        const double   sum = e.kinetic + e.strain + e.joint_elastic +
                           e.joint_dissipated + e.damping;
        std::cout << "t = " << s_.time << ": boundary work " << e.boundary_work
                  << " J, stored + dissipated " << sum << " J (damping "
                  << e.damping << ", joints " << e.joint_dissipated << ")\n";
        CHECK_CLOSE(sum, e.boundary_work, 0.01 * e.boundary_work);
      }
    CHECK(s_.breaks().size() > 10); // it did break
  }

  // The boundary kinds' table: each name in a file gives its kind, whose
  // function has the table's components (one component more is refused),
  // and the table is in the order of BoundaryType.
  void
  boundary_kinds()
  {
    using Parameters::All;
    unsigned int i = 0;
    for (const auto &k : Parameters::boundary_kinds())
      {
        CHECK(static_cast<unsigned int>(k.type) == i++);
        CHECK(&Parameters::boundary_kind(k.type) == &k);
        const std::string bc =
          std::string("subsection boundary conditions\n subsection bc 0\n"
                      "  set boundary id = 0\n  set type = ") +
          k.name + "\n";
        // a function of as many components as the kind has (0: none)
        std::string f = "  set function = 0";
        for (unsigned int c = 1; c < k.n_components; ++c)
          f += "; 0";
        const All a = All::from_string(
          bc + (k.n_components > 0 ? f + "\n" : "") + " end\nend\n");
        CHECK(a.boundaries[0].type == k.type);
        CHECK(a.boundaries[0].n_function_components() == k.n_components);
        if (k.n_components == 0)
          continue;
        // one component more is refused
        bool refused = false;
        try
          {
            All::from_string(bc + f + "; 0\n end\nend\n");
          }
        catch (const InputError &)
          {
            refused = true;
          }
        CHECK(refused);
      }
    CHECK(i == 6);
  }

  // The numbered blocks are as many as the file (and the overrides) set;
  // mesh material ids without a block take the defaults (Table 1).
  void
  numbered_blocks()
  {
    using Parameters::All;
    const std::string bc15 = "subsection boundary conditions\n subsection bc "
                             "15\n  set boundary id = 7\n  set type = "
                             "fixed\n end\nend\n";
    const All         a    = All::from_string(bc15);
    CHECK(a.boundaries.size() == 16);
    CHECK(a.boundaries[15].boundary_id == 7);
    CHECK(a.boundaries[15].type == Parameters::BoundaryType::fixed);
    CHECK(a.boundaries[3].boundary_id == -1);
    CHECK(a.materials.size() == 1 && a.thermal_boundaries.size() == 1);
    // comments and other subsections' blocks do not count
    const All b =
      All::from_string("# subsection material 9\n"
                       "subsection heat\n # subsection bc 4\nend\n");
    CHECK(b.materials.size() == 1 && b.boundaries.size() == 1);
    // an override creates its block
    const All c = All::from_string("", ".", {"material 4/density=1234"});
    CHECK(c.materials.size() == 5);
    CHECK(c.materials[4].body.density == 1234);
    CHECK(c.materials[3].body.density == 2300);

    // two_blocks.geo has material ids 1 and 2; the file sets only 1, so
    // the blocks are 0 and 1, and id 2 takes the defaults
    std::ostringstream s;
    s << prm_blocks::test_mesh("two_blocks.geo")
      << "subsection material 1\n set density = 1000\nend\n"
      << "subsection output\n set directory = output_numbered_blocks\nend\n";
    TestCase    sim(s.str());
    const auto &m = sim.model();
    for (unsigned int t = 0; t < m.n_tets; ++t)
      CHECK_CLOSE(m.mass[4 * t],
                  (m.material[t] == 1 ? 1000. : 2300.) * m.volume0[t] / 4,
                  1e-12 * m.mass[4 * t]);
  }

  // The mesh sources: a .geo meshed by gmsh on the fly keeps its physical
  // tags; the built-in hollow cylinder has the right volume and boundary ids.
  void
  mesh_sources()
  {
    {
      std::ostringstream s;
      s << prm_blocks::test_mesh("two_blocks.geo") << common("geo", 1)
        << bc(0, 7, "fixed");
      TestCase     sim(s.str());
      const auto  &m  = sim.model();
      unsigned int n1 = 0, n2 = 0;
      double       v1 = 0, v2 = 0;
      for (unsigned int t = 0; t < m.n_tets; ++t)
        {
          (m.material[t] == 1 ? n1 : n2) += 1;
          (m.material[t] == 1 ? v1 : v2) += m.volume0[t];
          CHECK(m.material[t] == 1 || m.material[t] == 2);
        }
      CHECK(n1 > 0 && n2 > 0);
      CHECK_CLOSE(v1, 1.0, 1e-10);
      CHECK_CLOSE(v2, 1.0, 1e-10);
      // every interior face is a joint: 4 faces per tet = 2 joints + boundary
      CHECK(4 * m.n_tets == 2 * m.n_joints + m.boundary_faces.size());
    }
    {
      const double       a = 0.02, b = 0.15, H = 0.02;
      std::ostringstream s;
      s << "subsection mesh\n set source = hollow cylinder\n subsection hollow "
           "cylinder\n"
        << "  set mesh size = 0.015\n end\nend\n"
        << common("cylinder", 1);
      TestCase    sim(s.str());
      const auto &m      = sim.model();
      double      volume = 0;
      for (const double v : m.volume0)
        volume += v;
      CHECK_CLOSE(volume,
                  M_PI * (b * b - a * a) * H,
                  0.01 * M_PI * (b * b - a * a) * H);
      std::array<double, 4> area = {{0, 0, 0, 0}};
      for (const auto &f : m.boundary_faces)
        {
          CHECK(f.boundary_id < 4);
          area[std::min(f.boundary_id, 3u)] += f.reference_area;
        }
      CHECK_CLOSE(area[0], 2 * M_PI * a * H, 0.02 * 2 * M_PI * a * H);
      CHECK_CLOSE(area[1], 2 * M_PI * b * H, 0.01 * 2 * M_PI * b * H);
      CHECK_CLOSE(area[2],
                  M_PI * (b * b - a * a),
                  0.01 * M_PI * (b * b - a * a));
      CHECK_CLOSE(area[3], area[2], 1e-9);
    }
    {
      // 'inner mesh size' grades the elements towards the inner surface
      std::ostringstream s;
      s << "subsection mesh\n set source = hollow cylinder\n"
        << " subsection hollow cylinder\n  set mesh size = 0.015\n"
        << "  set inner mesh size = 0.005\n end\nend\n"
        << common("graded", 1);
      TestCase     sim(s.str());
      const auto  &m     = sim.model();
      double       inner = 0, outer = 0;
      unsigned int n_inner = 0, n_outer = 0;
      for (unsigned int t = 0; t < m.n_tets; ++t)
        {
          const double *x    = &m.X0[12 * t];
          const double  r    = std::hypot(0.25 * (x[0] + x[3] + x[6] + x[9]),
                                      0.25 * (x[1] + x[4] + x[7] + x[10]));
          const double  edge = norm(sub(x + 3, x));
          if (r < 0.025)
            {
              inner += edge;
              ++n_inner;
            }
          else if (r > 0.1)
            {
              outer += edge;
              ++n_outer;
            }
        }
      inner /= n_inner;
      outer /= n_outer;
      std::cout << "graded cylinder: mean edge " << inner << " m at the hole, "
                << outer << " m at the outside\n";
      CHECK(inner < 0.008);
      CHECK(outer > 0.01);
    }
  }
} // namespace

int
main(int argc, char **argv)
{
  // MPI (one process) for the HDF5 output
  dealii::Utilities::MPI::MPI_InitFinalize           mpi(argc, argv, 1);
  const std::map<std::string, std::function<void()>> tests = {
    {"hdf5_fields", hdf5_fields},
    {"boundary_kinds", boundary_kinds},
    {"patch_uniaxial", patch_uniaxial},
    {"rigid_rotation", rigid_rotation},
    // Table 1's penalty (100 E), and a stiffer one: the joint compliance
    // E / p_f is what slows the wave, so it converges to c_p as p_f grows
    {"p_wave", [] { p_wave("2000e9", 0.03); }},
    {"p_wave_stiff_joints", [] { p_wave("20000e9", 0.015); }},
    {"mode_I_pull_linear", [] { mode_I_pull("linear"); }},
    {"mode_I_pull_munjiza", [] { mode_I_pull("munjiza"); }},
    {"mode_I_unload", mode_I_unload},
    {"mode_II_shear", mode_II_shear},
    {"mohr_coulomb_shear", mohr_coulomb_shear},
    {"mixed_mode_pull", mixed_mode_pull},
    {"momentum", momentum},
    {"energy_balance", energy_balance},
    {"mesh_sources", mesh_sources},
    {"numbered_blocks", numbered_blocks},
    {"thread_determinism", thread_determinism},
    {"lanes_same_as_one_by_one", lanes_same_as_one_by_one},
    {"thread_shares", thread_shares}};
  return run_tests(tests, argc, argv);
}
