// Rock beyond the paper: Weibull-distributed joint strengths, Voronoi grains
// of several minerals, temperature-dependent expansion and a prescribed
// temperature field, each against a closed form or a statistic.
#include <deal.II/base/mpi.h>

#include <fdem/base/random.h>
#include <fdem/coupling/thermal_load.h>
#include <fdem/simulator/simulator.h>

#include "check.h"
#include "prm_blocks.h"
#include "test_case.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>

using namespace fdem;

namespace
{
  using prm_blocks::box;

  // Maximum-likelihood Weibull modulus of a sample: the root of
  // sum x^m ln x / sum x^m - 1/m - mean(ln x) (increasing in m).
  double
  weibull_modulus_ml(const std::vector<double> &x)
  {
    double mean_log = 0;
    for (const double v : x)
      mean_log += std::log(v) / x.size();
    auto g = [&](const double m) {
      double a = 0, b = 0;
      for (const double v : x)
        {
          const double p = std::pow(v / x[0], m); // scaled: no overflow
          a += p * std::log(v);
          b += p;
        }
      return a / b - 1 / m - mean_log;
    };
    double lo = 0.1, hi = 100;
    for (int i = 0; i < 100; ++i)
      {
        const double mid       = 0.5 * (lo + hi);
        (g(mid) > 0 ? hi : lo) = mid;
      }
    return 0.5 * (lo + hi);
  }

  std::string
  weibull_case(const unsigned int seed)
  {
    std::ostringstream s;
    s << box(1, 1, 1, 10, 10, 10)
      << "subsection mechanics\n set strength seed = " << seed << "\nend\n"
      << "subsection material 0\n set tensile strength = 10e6\n"
      << " set cohesion = 20e6\n set weibull modulus = 6\nend\n"
      << "subsection output\n set directory = output_rock_weibull\nend\n";
    return s.str();
  }

  // Weibull strengths: the mean and the maximum-likelihood modulus of the
  // 9,400 joints' draws, a Kolmogorov-Smirnov test against the distribution,
  // independent tensile strength and cohesion, the same draws for the same
  // seed and other draws for another.
  void
  weibull_sampling()
  {
    TestCase            a(weibull_case(7));
    const auto         &m  = a.model();
    const double        mw = 6, scale_t = 10e6, scale_c = 20e6;
    std::vector<double> ft = m.joint_tensile_strength, c = m.joint_cohesion;
    const double        n      = ft.size();
    const double        mean_t = std::accumulate(ft.begin(), ft.end(), 0.) / n;
    const double        mean_c = std::accumulate(c.begin(), c.end(), 0.) / n;
    const double        g      = std::tgamma(1 + 1 / mw);
    std::cout << n << " joints: mean f_t " << mean_t << " Pa (closed form "
              << scale_t * g << "), mean c " << mean_c << " (" << scale_c * g
              << ")\n";
    CHECK(n > 9000);
    CHECK_CLOSE(mean_t, scale_t * g, 0.01 * scale_t * g);
    CHECK_CLOSE(mean_c, scale_c * g, 0.01 * scale_c * g);
    const double m_t = weibull_modulus_ml(ft), m_c = weibull_modulus_ml(c);
    std::cout << "maximum-likelihood modulus: f_t " << m_t << ", c " << m_c
              << " (drawn with " << mw << ")\n";
    CHECK_CLOSE(m_t, mw, 0.05 * mw);
    CHECK_CLOSE(m_c, mw, 0.05 * mw);
    // Kolmogorov-Smirnov distance to F(x) = 1 - exp(-(x/s)^m), below the
    // 1% critical value 1.63 / sqrt(n)
    std::sort(ft.begin(), ft.end());
    double d = 0;
    for (std::size_t i = 0; i < ft.size(); ++i)
      {
        const double F = 1 - std::exp(-std::pow(ft[i] / scale_t, mw));
        d = std::max({d, std::abs(F - i / n), std::abs(F - (i + 1) / n)});
      }
    std::cout << "Kolmogorov-Smirnov distance " << d << " (1% critical "
              << 1.63 / std::sqrt(n) << ")\n";
    CHECK(d < 1.63 / std::sqrt(n));
    // the two draws of a joint are independent: correlation near 0
    double sxy = 0, sxx = 0, syy = 0;
    for (unsigned int j = 0; j < n; ++j)
      {
        const double dx = m.joint_tensile_strength[j] - mean_t,
                     dy = m.joint_cohesion[j] - mean_c;
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
      }
    const double r = sxy / std::sqrt(sxx * syy);
    std::cout << "correlation of f_t and c " << r << "\n";
    CHECK(std::abs(r) < 4 / std::sqrt(n));
    // reproducible: the same seed gives the same draws, another seed others
    TestCase b(weibull_case(7)), other(weibull_case(8));
    CHECK(b.model().joint_tensile_strength == m.joint_tensile_strength);
    CHECK(b.model().joint_cohesion == m.joint_cohesion);
    unsigned int same = 0;
    for (unsigned int j = 0; j < n; ++j)
      same +=
        other.model().joint_tensile_strength[j] == m.joint_tensile_strength[j];
    CHECK(same == 0);
  }

  // Peak mean stress of a bar of 2 x 2 x nz cubes (5 mm) pulled along z at
  // a strain rate of 2/s, its joints' strengths Weibull of modulus 4.
  double
  bar_peak(const unsigned int nz, const unsigned int seed, double modulus = 4)
  {
    const double       L = 0.005 * nz;
    std::ostringstream pull, s;
    pull << "0; 0; " << 2 * L << " * min(t / 2e-5, 1)";
    s << box(0.01, 0.01, L, 2, 2, nz)
      << "subsection time\n set end time = 1e-3\nend\n"
      << "subsection mechanics\n set softening law = linear\n"
      << " set strength seed = " << seed << "\nend\n"
      << "subsection material 0\n set density = 2300\n"
      << " set young's modulus = 20e9\n set viscous damping = 2000\n"
      << " set tensile strength = 10e6\n set weibull modulus = " << modulus
      << "\n"
      << " set fracture penalty = 200e9\nend\n"
      << prm_blocks::bar_on_rollers(
           prm_blocks::bc(1, 5, "velocity", pull.str(), "z"))
      << "subsection output\n set directory = output_rock_bar\nend\n";
    TestCase    sim(s.str());
    auto       &solver = sim.solver();
    const auto &m      = sim.model();
    double      volume = 0;
    for (unsigned int t = 0; t < m.n_tets; ++t)
      volume += m.volume0[t];
    double peak = 0;
    while (solver.time < 1e-3)
      {
        for (int i = 0; i < 10; ++i)
          solver.advance();
        double mean = 0;
        for (unsigned int t = 0; t < m.n_tets; ++t)
          mean += solver.stress(t)[8] * m.volume0[t] / volume;
        peak = std::max(peak, mean);
        if (!solver.breaks().empty() && mean < 0.5 * peak)
          break;
      }
    solver.check_stability();
    return peak;
  }

  // Weakest link: a bar four times longer has about four times the joints
  // across the load, so its mean peak stress is lower, by about
  // 4^(-1/m) = 0.71 for m = 4 in the closed form of a chain.
  void
  weakest_link()
  {
    double             short_sum = 0, long_sum = 0;
    const unsigned int n = 8;
    for (unsigned int seed = 1; seed <= n; ++seed)
      {
        const double ps = bar_peak(4, seed), pl = bar_peak(16, seed);
        std::cout << "seed " << seed << ": peak " << ps << " Pa (20 mm), " << pl
                  << " Pa (80 mm)\n";
        short_sum += ps;
        long_sum += pl;
      }
    const double ratio = long_sum / short_sum;
    std::cout << "mean peak ratio long / short " << ratio
              << " (chain of Weibull links: " << std::pow(4., -0.25) << ")\n";
    CHECK(ratio < 0.97);
    CHECK(ratio > std::pow(4., -0.25) - 0.15);
    // with one strength for all joints the length does not matter
    const double ps = bar_peak(4, 1, 0), pl = bar_peak(16, 1, 0);
    std::cout << "uniform strength: peak " << ps << " Pa (20 mm), " << pl
              << " Pa (80 mm)\n";
    CHECK_CLOSE(pl / ps, 1., 0.03);
  }

  std::string
  grain_case(const unsigned int seed, const std::string &extra = "")
  {
    std::ostringstream s;
    s << box(0.01, 0.01, 0.01, 10, 10, 10) << "subsection grains\n"
      << " set number of grains = 30\n set seed = " << seed << "\n"
      << " set minerals = 1, 2\n set volume fractions = 0.3, 0.7\n"
      << " set boundary tensile strength = 3e6\n"
      << " set boundary cohesion = 9e6\nend\n"
      << "subsection material 1\n set tensile strength = 12e6\n"
      << " set cohesion = 30e6\nend\n"
      << "subsection material 2\n set tensile strength = 8e6\n"
      << " set cohesion = 25e6\nend\n"
      << "subsection output\n set directory = output_rock_grains\nend\n"
      << extra;
    return s.str();
  }

  // Voronoi grains: every tet in the grain of the seed nearest it (grains
  // are connected through faces), the minerals' volume fractions within
  // one grain's volume, grain-boundary joints with the boundary's law and
  // joints inside a grain with their mineral's, the same grains for the
  // same seed and others for another.
  void
  grain_structure()
  {
    TestCase           sim(grain_case(5));
    const auto        &m        = sim.model();
    const auto        &g        = sim.grain_structure();
    const unsigned int n_grains = g.grain_volume.size();
    std::cout << sim.screen.str();
    CHECK(n_grains > 20 && n_grains <= 30);
    CHECK(m.grain.size() == m.n_tets);
    double total = 0, largest = 0, v1 = 0;
    for (unsigned int k = 0; k < n_grains; ++k)
      {
        total += g.grain_volume[k];
        largest = std::max(largest, g.grain_volume[k]);
        if (g.mineral_of_grain[k] == 1)
          v1 += g.grain_volume[k];
      }
    CHECK_CLOSE(total, 1e-6, 1e-12);
    std::cout << "mineral 1: volume fraction " << v1 / total
              << " (asked 0.3), largest grain " << largest / total << "\n";
    CHECK(std::abs(v1 / total - 0.3) <= largest / total);
    // each tet's material is its grain's mineral
    for (unsigned int t = 0; t < m.n_tets; ++t)
      CHECK(m.material[t] == g.mineral_of_grain[m.grain[t]]);
    // grains are compact: a Voronoi cell is convex, and its tets (taken by
    // centroid) hang together face to face but for single tets at the cell's
    // edges, which touch the rest along an edge only
    std::vector<unsigned int> parent(m.n_tets);
    std::iota(parent.begin(), parent.end(), 0u);
    std::function<unsigned int(unsigned int)> root = [&](unsigned int i) {
      return parent[i] == i ? i : parent[i] = root(parent[i]);
    };
    for (unsigned int j = 0; j < m.n_joints; ++j)
      if (!m.grain_boundary(j))
        parent[root(m.joint_tets[2 * j])] = root(m.joint_tets[2 * j + 1]);
    std::map<unsigned int, double> piece_volume;
    for (unsigned int t = 0; t < m.n_tets; ++t)
      piece_volume[root(t)] += m.volume0[t];
    std::vector<double> main_piece(n_grains, 0.);
    for (const auto &p : piece_volume)
      main_piece[m.grain[p.first]] =
        std::max(main_piece[m.grain[p.first]], p.second);
    double in_main = 0;
    for (unsigned int k = 0; k < n_grains; ++k)
      {
        CHECK(main_piece[k] >= 0.8 * g.grain_volume[k]);
        in_main += main_piece[k];
      }
    std::cout << n_grains << " grains in " << piece_volume.size()
              << " face-connected pieces; the largest piece of each holds "
              << in_main / total << " of the volume\n";
    CHECK(in_main > 0.97 * total);
    // the joints' laws
    unsigned int n_boundary = 0;
    for (unsigned int j = 0; j < m.n_joints; ++j)
      {
        const unsigned int a = m.material[m.joint_tets[2 * j]],
                           b = m.material[m.joint_tets[2 * j + 1]];
        if (m.grain_boundary(j))
          {
            ++n_boundary;
            CHECK(m.joint_tensile_strength[j] == 3e6);
            CHECK(m.joint_cohesion[j] == 9e6);
            CHECK(m.joint_material[j] >= 3); // the boundary slots
          }
        else
          {
            CHECK(a == b);
            CHECK(m.joint_tensile_strength[j] == (a == 1 ? 12e6 : 8e6));
            CHECK(m.joint_cohesion[j] == (a == 1 ? 30e6 : 25e6));
          }
      }
    std::cout << n_boundary << " of " << m.n_joints
              << " joints on grain boundaries\n";
    CHECK(n_boundary > 0.1 * m.n_joints && n_boundary < 0.5 * m.n_joints);
    // reproducible
    TestCase same(grain_case(5)), other(grain_case(6));
    CHECK(same.model().grain == m.grain);
    CHECK(same.model().material == m.material);
    CHECK(other.model().grain != m.grain);
  }

  // The strain of alpha(T): exact for a polynomial alpha, within the jump
  // times the 0.01 K grid for a step.
  void
  expansion_integral()
  {
    const ExpansionStrain poly("1e-5 + 2e-8 * T", "alpha");
    for (const double T : {-50., 0., 0.004, 20., 123.456, 600.})
      CHECK_CLOSE(poly(T), 1e-5 * T + 1e-8 * T * T, 1e-12 * (1 + T * T));
    const ExpansionStrain step("T < 573 ? 1e-5 : 3e-5", "alpha");
    const double          exact = 1e-5 * 573 + 3e-5 * 27;
    CHECK_CLOSE(step(600) - step(0), exact, 2e-5 * 0.01);
    CHECK_CLOSE(step(300) - step(20), 1e-5 * 280, 1e-14);
  }

  // A free cube heated uniformly from 0 to 400 degC with alpha stepping from
  // 1e-5 to 3e-5 at 300 degC reaches the integrated strain
  // eps = 1e-5 * 300 + 3e-5 * 100 = 6e-3 (not alpha(400) * 400 = 1.2e-2 nor
  // alpha(0) * 400 = 4e-3), without stress. The tets' law (eq 9) balances
  // the thermal stress 3 kappa eps with 3 kappa E_s / lambda^2: at rest the
  // Green strain is E_s = eps / (1 - 2 eps).
  void
  expansion_step()
  {
    std::ostringstream s;
    s << box(1, 1, 1, 2, 2, 2) << "set physics = thermo-mechanical\n"
      << "subsection heat\n set solver = prescribed\n"
      << " set prescribed temperature = 400\n set time step = 1\nend\n"
      << "subsection coupling\n set reference temperature = 0\nend\n"
      << "subsection mechanics\n set mass damping = 5000\nend\n"
      << "subsection material 0\n set young's modulus = 20e9\n"
      << " set thermal expansion = T < 300 ? 1e-5 : 3e-5\n"
      << " set tensile strength = 1e9\n set cohesion = 1e9\n"
      << " set fracture penalty = 20000e9\nend\n"
      << "subsection output\n set directory = output_rock_expansion\nend\n";
    TestCase sim(s.str());
    sim.update_thermal_load();
    auto &solver = sim.solver();
    while (solver.time < 2e-2)
      solver.advance();
    solver.check_stability();
    const auto  &m   = sim.model();
    const double eps = 1e-5 * 300 + 3e-5 * 100, green = eps / (1 - 2 * eps);
    double       worst = 0;
    for (unsigned int t = 0; t < m.n_tets; ++t)
      {
        const Mat3 e = tet_strain(&m.x[12 * t], m.reference_inverse[t]);
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            worst =
              std::max(worst, std::abs(e[3 * i + j] - (i == j ? green : 0.)));
      }
    std::cout << "integrated strain " << eps << ", Green strain " << green
              << ", largest deviation of a tet's strain " << worst << "\n";
    CHECK(worst < 1e-3 * green);
  }

  // heat/solver = prescribed: the nodes take the field at every step, the
  // last step lands on the end time, and the heat the field takes counts
  // as entered through the boundary.
  void
  prescribed_temperature()
  {
    std::ostringstream s;
    s << box(0.1, 0.1, 0.1, 3, 3, 3) << "set physics = thermal\n"
      << "subsection heat\n set solver = prescribed\n"
      << " set prescribed temperature = 20 + 0.5 * t * (1 + x)\n"
      << " set time step = 0.3\n set end time = 10\nend\n"
      << "subsection output\n set directory = output_rock_prescribed\nend\n";
    TestCase sim(s.str());
    auto    &h = sim.heat();
    for (unsigned int n = 0; n < h.temperatures().size(); ++n)
      CHECK(h.temperatures()[n] == 20);
    while (h.time < 10)
      h.advance();
    CHECK_CLOSE(h.time, 10, 1e-12);
    for (unsigned int n = 0; n < h.temperatures().size(); ++n)
      CHECK_CLOSE(h.temperatures()[n],
                  20 + 5 * (1 + h.node_positions()[3 * n]),
                  1e-12);
    CHECK_CLOSE(h.boundary_heat(), h.stored_heat(), 1e-9 * h.stored_heat());
    CHECK(h.stored_heat() > 0);
  }

  // Eshelby's inclusion: a sphere of radius a whose expansion exceeds the
  // matrix's by eps* (the same elastic constants), heated uniformly. In a
  // concentric sphere of radius b with a free surface (Lame's solution:
  // u = A1 r inside, u = A2 r + B2 / r^2 outside) the inclusion's stress is
  // uniform and hydrostatic, 3 K (A1 - eps*), -2 E eps* / (3 (1 - nu)) as
  // b -> infinity, and the matrix's radial and hoop stresses
  // 3 K A2 - 4 mu B2 / r^3 and 3 K A2 + 2 mu B2 / r^3 decay as (a/r)^3.
  // One octant, symmetry planes on three faces, the free cube of side 4 a
  // taken as the sphere of its volume; 8 elements per radius.
  void
  eshelby_inclusion()
  {
    const double       a = 0.01, E = 50e9, nu = 0.25, dT = 100;
    const double       alpha_m = 1e-5, alpha_i = 2e-5;
    const double       eps = (alpha_i - alpha_m) * dT;
    std::ostringstream s;
    s << "set physics = thermo-mechanical\n"
      << prm_blocks::test_mesh("spherical_inclusion.geo")
      << "subsection heat\n set solver = prescribed\n"
      << " set prescribed temperature = " << dT << "\n set time step = 1\nend\n"
      << "subsection coupling\n set reference temperature = 0\nend\n"
      << "subsection mechanics\n set mass damping = 3e5\nend\n";
    for (unsigned int k = 0; k < 2; ++k)
      s << "subsection material " << k << "\n set young's modulus = " << E
        << "\n set poisson's ratio = " << nu
        << "\n set thermal expansion = " << (k == 0 ? alpha_m : alpha_i)
        << "\n set density = 2500\n set tensile strength = 1e10\n"
        << " set cohesion = 1e10\n set fracture penalty = " << 1000 * E
        << "\nend\n";
    std::string symmetry_planes;
    for (unsigned int d = 0; d < 3; ++d)
      symmetry_planes += prm_blocks::fixed(d, 2 * d, std::string(1, "xyz"[d]));
    s << prm_blocks::boundary_conditions(symmetry_planes)
      << "subsection output\n set directory = output_rock_eshelby\nend\n";
    TestCase sim(s.str());
    sim.update_thermal_load();
    auto       &solver = sim.solver();
    const auto &m      = sim.model();
    // relax: about seven wave crossings of the cube, the damping near the
    // critical one of its lowest mode
    while (solver.time < 6e-5)
      solver.advance();
    solver.check_stability();
    const Energies en = solver.energies();
    std::cout << m.n_tets << " tets; kinetic / strain energy "
              << en.kinetic / en.strain << "\n";
    CHECK(en.kinetic < 1e-4 * en.strain);

    // Lame's concentric spheres
    const double K = E / (3 * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
    const double b = std::cbrt(6 / M_PI) * 4 * a; // octant: (pi/6) b^3 = L^3
    // u continuous and sigma_rr continuous at a, free at b:
    // B = 3K eps a^3 / (3K + 4 mu), A2 = 4 mu B / (3K b^3), A1 = A2 + B/a^3
    const double B          = 3 * K * eps * a * a * a / (3 * K + 4 * mu);
    const double A2         = 4 * mu * B / (3 * K * b * b * b);
    const double A1         = A2 + B / (a * a * a);
    const double s_i        = 3 * K * (A1 - eps);
    const double s_infinite = -2 * E * eps / (3 * (1 - nu));
    std::cout << "inclusion stress: closed form " << s_i
              << " Pa (infinite matrix " << s_infinite << ")\n";

    // the inclusion, away from its surface (r < 0.7 a)
    double     sum[3] = {0, 0, 0}, vol = 0, worst_shear = 0;
    const auto centre = [&](unsigned int t) {
      Vec3 c{{0, 0, 0}};
      for (unsigned int v = 0; v < 4; ++v)
        for (unsigned int d = 0; d < 3; ++d)
          c[d] += 0.25 * m.X0[12 * t + 3 * v + d];
      return c;
    };
    const unsigned int  n_bins = 5; // matrix shells 1.25 a .. 2.5 a
    std::vector<double> rr(n_bins, 0.), hoop(n_bins, 0.), bin_vol(n_bins, 0.),
      bin_r(n_bins, 0.);
    for (unsigned int t = 0; t < m.n_tets; ++t)
      {
        const Vec3   c = centre(t);
        const double r = norm(c);
        const Mat3   T = solver.stress(t);
        if (m.material[t] == 1 && r < 0.7 * a)
          {
            for (unsigned int d = 0; d < 3; ++d)
              sum[d] += T[4 * d] * m.volume0[t];
            vol += m.volume0[t];
            worst_shear = std::max(
              {worst_shear, std::abs(T[1]), std::abs(T[2]), std::abs(T[5])});
          }
        const double x = (r / a - 1.25) / 0.25;
        if (m.material[t] == 0 && x >= 0 && x < n_bins)
          {
            const unsigned int k = static_cast<unsigned int>(x);
            // radial unit vector n: sigma_rr = n.T.n, hoop = (tr T - rr) / 2
            double srr = 0;
            for (unsigned int i = 0; i < 3; ++i)
              for (unsigned int j = 0; j < 3; ++j)
                srr += c[i] * T[3 * i + j] * c[j] / (r * r);
            rr[k] += srr * m.volume0[t];
            hoop[k] += 0.5 * (T[0] + T[4] + T[8] - srr) * m.volume0[t];
            bin_vol[k] += m.volume0[t];
            bin_r[k] += r * m.volume0[t];
          }
      }
    for (unsigned int d = 0; d < 3; ++d)
      {
        std::cout << "inclusion sigma_"
                  << "xyz"[d] << ""
                  << "xyz"[d] << " " << sum[d] / vol << " Pa\n";
        CHECK_CLOSE(sum[d] / vol, s_i, 0.05 * std::abs(s_i));
      }
    std::cout << "largest shear stress of an inner inclusion tet "
              << worst_shear << " Pa\n";
    for (unsigned int k = 0; k < n_bins; ++k)
      {
        const double r           = bin_r[k] / bin_vol[k];
        const double rr_closed   = 3 * K * A2 - 4 * mu * B / (r * r * r),
                     hoop_closed = 3 * K * A2 + 2 * mu * B / (r * r * r);
        std::cout << "r = " << r / a << " a: sigma_rr " << rr[k] / bin_vol[k]
                  << " (closed form " << rr_closed << "), hoop "
                  << hoop[k] / bin_vol[k] << " (" << hoop_closed << ")\n";
        CHECK_CLOSE(rr[k] / bin_vol[k], rr_closed, 0.05 * std::abs(s_i));
        CHECK_CLOSE(hoop[k] / bin_vol[k], hoop_closed, 0.05 * std::abs(s_i));
      }
  }

  // The shipped granite case (prm/granite_heating.prm) heated to 60 degC:
  // its first cracks open in tension at grain boundaries of the least
  // expanding mineral (feldspar, material 1): around a quartz grain that
  // expands more, the matrix is in hoop tension (Eshelby: sigma_theta > 0,
  // sigma_rr < 0 outside an expanding inclusion), so feldspar boundaries
  // radial to the quartz open while the quartz-feldspar interfaces are
  // pressed together. They open before any crack inside a grain, and most
  // cracks to 60 degC are grain-boundary cracks.
  void
  granite_first_cracks()
  {
    std::ostringstream log;
    Simulator          sim(Parameters::All::from_file(
                    std::string(FDEM_SOURCE_DIR) + "/prm/granite_heating.prm",
                    {"heat/end time=2400",
                              "output/directory=output_rock_granite",
                              "coupling/output interval=0"}),
                  log);
    sim.run();
    const auto &m      = sim.model();
    const auto &events = sim.solver().breaks();
    CHECK(events.size() >= 10);
    if (events.empty())
      return;
    unsigned int boundary     = 0;
    int          first_inside = -1;
    for (unsigned int i = 0; i < events.size(); ++i)
      {
        if (m.grain_boundary(events[i].joint))
          ++boundary;
        else if (first_inside < 0)
          first_inside = i;
      }
    const auto        &first = events.front();
    const unsigned int a     = m.material[m.joint_tets[2 * first.joint]],
                       b     = m.material[m.joint_tets[2 * first.joint + 1]];
    std::cout << events.size() << " breaks to 60 degC, " << boundary
              << " on grain boundaries; the first at coupled step "
              << first.coupled_step << " (" << 20 + first.coupled_step
              << " degC) between materials " << a << " and " << b
              << "; the first inside a grain: "
              << (first_inside < 0 ?
                    std::string("none") :
                    std::to_string(events[first_inside].coupled_step))
              << "\n";
    CHECK(m.grain_boundary(first.joint));
    CHECK(a == 1 || b == 1);
    CHECK(first.mode == FailureMode::mode_I ||
          first.mode == FailureMode::mode_I_II);
    CHECK(first_inside < 0 ||
          events[first_inside].coupled_step > first.coupled_step);
    CHECK(boundary > 0.8 * events.size());
    // breaks.csv carries each break's joint strength and grain-boundary flag
    std::ifstream csv("output_rock_granite/breaks.csv");
    std::string   line;
    std::getline(csv, line);
    CHECK(line == "step,coupled_step,time,joint,mode,x,y,z,tensile_strength,"
                  "grain_boundary");
    unsigned int rows = 0;
    while (std::getline(csv, line))
      {
        std::vector<std::string> f;
        std::stringstream        ls(line);
        for (std::string x; std::getline(ls, x, ',');)
          f.push_back(x);
        CHECK(f.size() == 10);
        if (f.size() != 10)
          break;
        const unsigned int j = std::stoul(f[3]);
        CHECK(j == events[rows].joint);
        CHECK_CLOSE(std::stod(f[8]),
                    m.joint_tensile_strength[j],
                    1e-9 * m.joint_tensile_strength[j]);
        CHECK(std::stoi(f[9]) == int(m.grain_boundary(j)));
        ++rows;
      }
    CHECK(rows == events.size());
  }
  // ------------------------------------------------------------------
  // Cracks that hinder heat: the case of tests/inputs/crack_heat.prm, the
  // unit cube of split_cube.geo cut at z = 0.5 by broken joints (materials
  // 1 below, 2 above), held at 100 degC at z = 0 and 0 degC at z = 1,
  // insulated at the sides, without thermal expansion. With the crack
  // closed by a load, the steady state is the series of k, h and k: flux
  // q = 100 / (0.5/k + 1/h + 0.5/k) and a jump q / h at the crack; the
  // linear fields on both sides are in the finite element space, so the
  // discrete steady state is that closed form.
  /// That case as @p name: its top (boundary 2) under the traction
  /// @p top_traction, its material interfaces @p broken or not, the crack
  /// hindering the heat (@p hinder) or not, and the further @p overrides.
  Parameters::All
  crack_heat_case(const std::string       &name,
                  const std::string       &top_traction,
                  const bool               broken,
                  const bool               hinder,
                  std::vector<std::string> overrides = {})
  {
    const std::string flag[2] = {"false", "true"};
    overrides.insert(overrides.begin(),
                     {"heat/statistics interval=100",
                      "output/directory=output_rock_" + name,
                      "mechanics/broken material interfaces=" + flag[broken],
                      "coupling/cracks hinder heat=" + flag[hinder],
                      "boundary conditions/bc 3/function=" + top_traction});
    return Parameters::All::from_file(FDEM_TEST_SOURCE_DIR
                                      "/inputs/crack_heat.prm",
                                      overrides);
  }

  // the file's load: pressed shut
  const std::string crack_pressed = "0; 0; -10e6";
  // a gentle pull: the upper block moves off as a rigid body
  const std::string crack_pulled = "0; 0; 1e5";

  /// The largest difference of the temperature of every tet corner from
  /// @p closed(z, material).
  template <typename Closed>
  double
  worst_corner(TestCase &sim, const Closed &closed)
  {
    const auto &m     = sim.model();
    const auto &h     = sim.heat();
    double      worst = 0;
    for (unsigned int c = 0; c < 4 * m.n_tets; ++c)
      worst = std::max(worst,
                       std::abs(h.temperatures()[h.corner_nodes()[c]] -
                                closed(m.X0[3 * c + 2], m.material[c / 4])));
    return worst;
  }

  void
  crack_conductance()
  {
    TestCase sim(crack_heat_case("crack_closed", crack_pressed, true, true));
    sim.run();
    const double k = 1, h_c = 4, q = 100 / (0.5 / k + 1 / h_c + 0.5 / k);
    const auto   closed = [&](const double z, const unsigned int mat) {
      return mat == 1 ? 100 - q * z / k : q * (1 - z) / k;
    };
    const double worst = worst_corner(sim, closed);
    const auto  &heat  = sim.heat();
    std::cout << "closed crack: flux " << q << " W/m^2, jump " << q / h_c
              << " degC; largest corner error " << worst << " degC; "
              << heat.n_thermal_nodes() << " thermal nodes; stored "
              << heat.stored_heat() << " J, entered " << heat.boundary_heat()
              << " J, across the crack " << heat.crack_heat() << " J\n";
    CHECK(heat.split());
    CHECK(worst < 0.01 * q / h_c); // 1% of the jump
    // the links move heat, they neither make nor lose it
    CHECK_CLOSE(heat.stored_heat(),
                heat.boundary_heat(),
                1e-9 * std::abs(heat.boundary_heat()) + 1e-12);
    CHECK(heat.crack_heat() > 0);
  }

  void
  crack_open_insulates()
  {
    // the faces touch (at round-off pressure) until the pull parts them:
    // a run to 1 s and one to 2 s pass the same heat, none after
    double across_at_1s = 0;
    {
      TestCase sim(crack_heat_case(
        "crack_open_1s", crack_pulled, true, true, {"heat/end time=1"}));
      sim.run();
      across_at_1s = sim.heat().crack_heat();
    }
    TestCase sim(crack_heat_case("crack_open", crack_pulled, true, true));
    sim.run();
    const double worst = worst_corner(sim, [](double, unsigned int mat) {
      return mat == 1 ? 100. : 0.;
    });
    std::cout << "open crack: largest corner error " << worst
              << " degC; across the crack by 1 s " << across_at_1s
              << " J, by 2 s " << sim.heat().crack_heat() << " J\n";
    CHECK(sim.heat().crack_heat() == across_at_1s);
    CHECK(worst < 1e-5);
  }

  // Intact material conducts as without the option: the same cube, no
  // broken joint, bitwise the same temperatures with it on and off.
  void
  crack_intact_unchanged()
  {
    std::vector<double> T[2];
    for (const bool hinder : {false, true})
      {
        TestCase sim(crack_heat_case(
          hinder ? "intact_on" : "intact_off", crack_pressed, false, hinder));
        sim.run();
        CHECK(!sim.heat().split());
        T[hinder] = sim.heat().temperatures();
      }
    CHECK(T[0] == T[1]);
  }
  // ------------------------------------------------------------------
  // k(T): a slab 0 < x < 1 held at 100 and 0 degC with k = 1 + 0.01 T.
  // The Kirchhoff transform phi = T + 0.005 T^2 is linear in x at steady
  // state: T(x) = (sqrt(1 + 0.02 phi) - 1) / 0.01, phi = 150 (1 - x)
  // (58.1 degC at x = 0.5, where a constant k gives 50).
  void
  conductivity_of_temperature()
  {
    std::ostringstream s;
    s << "set physics = thermal\n"
      << box(1, 0.1, 0.1, 20, 1, 1)
      << "subsection material 0\n set density = 2500\n"
      << " set specific heat = 4e-4\n set thermal conductivity = 1\n"
      << " set conductivity factor = 1 + 0.01 * T\nend\n"
      << "subsection heat\n set end time = 4\n set initial temperature = 0\n"
      << " set statistics interval = 1000\nend\n"
      << prm_blocks::thermal_boundary_conditions(
           prm_blocks::bc(0, 0, "temperature", "100") +
           prm_blocks::bc(1, 1, "temperature", "0"))
      << "subsection output\n set directory = output_rock_k_of_T\nend\n";
    TestCase sim(s.str());
    sim.run();
    const auto &h     = sim.heat();
    double      worst = 0, at_half = 0;
    for (unsigned int n = 0; n < h.temperatures().size(); ++n)
      {
        const double x      = h.node_positions()[3 * n];
        const double phi    = 150 * (1 - x);
        const double closed = (std::sqrt(1 + 0.02 * phi) - 1) / 0.01;
        worst = std::max(worst, std::abs(h.temperatures()[n] - closed));
        if (std::abs(x - 0.5) < 1e-9)
          at_half = h.temperatures()[n];
      }
    std::cout << "k(T) slab: T(0.5) = " << at_half
              << " degC (closed form 58.11, constant k 50); largest error "
              << worst << " degC\n";
    CHECK(worst < 0.2); // 0.2% of the 100 degC drop
  }

  // C_p(T): a small cube with a conductivity so high that it stays uniform
  // (Biot number 1e-3), cooled by convection h = 1 to 0 degC, with
  // C_p = C_0 (1 + 0.01 T): (1 + 0.01 T) dT/dt = -T / tau, tau = rho C_0
  // V / (h A), so ln T + 0.01 T = ln T_0 + 0.01 T_0 - t / tau.
  void
  specific_heat_of_temperature()
  {
    std::ostringstream s;
    s << "set physics = thermal\n"
      << box(1, 1, 1, 1, 1, 1) << "subsection material 0\n set density = 2500\n"
      << " set specific heat = 4e-4\n set thermal conductivity = 1000\n"
      << " set specific heat factor = 1 + 0.01 * T\nend\n"
      << "subsection heat\n set end time = 0.3\n set initial temperature = "
         "100\n"
      << " set statistics interval = 1000\nend\n";
    s << prm_blocks::thermal_boundary_conditions(
           prm_blocks::on_box_faces("convection", "1; 0"))
      << "subsection output\n set directory = output_rock_cp_of_T\nend\n";
    TestCase sim(s.str());
    sim.run();
    const auto  &h   = sim.heat();
    const double tau = 1. / 6, t = h.time;
    const double rhs = std::log(100.) + 1 - t / tau;
    double       T   = 50; // Newton on ln T + 0.01 T = rhs
    for (int i = 0; i < 50; ++i)
      T -= (std::log(T) + 0.01 * T - rhs) / (1 / T + 0.01);
    const double constant_cp = 100 * std::exp(-t / tau);
    double       lo = 1e9, hi = -1e9;
    for (const double x : h.temperatures())
      {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    std::cout << "C_p(T) cube at t = " << t << " s: " << lo << " .. " << hi
              << " degC, closed form " << T << " (constant C_p " << constant_cp
              << "); stored " << h.stored_heat() << " J, entered "
              << h.boundary_heat() << " J\n";
    CHECK_CLOSE(lo, T, 0.005 * T);
    CHECK_CLOSE(hi, T, 0.005 * T);
    // the stored heat sums C(T) dT over the steps: it balances the
    // convection exactly, and is rho C_0 V int_100^T (1 + 0.01 T) dT
    CHECK_CLOSE(h.stored_heat(),
                h.boundary_heat(),
                1e-9 * std::abs(h.boundary_heat()));
    const double enthalpy = (T - 100) + 0.005 * (T * T - 100 * 100);
    CHECK_CLOSE(h.stored_heat(), enthalpy, 0.01 * std::abs(enthalpy));
  }

  // E(T): a bar held at both ends, free laterally, uniformly at T with the
  // reference 0 degC: sigma_zz = -E f(T) alpha T with f = 1 - 0.002 T
  // (0.8 at 100 degC, 0.6 at 200 degC); after the jump to 200 degC the
  // energy balance, with the change of the strain energy at fixed strain
  // counted in the thermal work, still closes.
  void
  modulus_of_temperature()
  {
    const double       E = 20e9, alpha = 1e-5;
    std::ostringstream s;
    s << "set physics = thermo-mechanical\n"
      << box(0.1, 0.1, 1, 1, 1, 10)
      << "subsection heat\n set initial temperature = 100\nend\n"
      << "subsection coupling\n set reference temperature = 0\nend\n"
      << "subsection output\n set directory = output_rock_E_of_T\nend\n"
      << prm_blocks::stiff_rock(" set young's modulus factor = 1 - 0.002 * T\n")
      << "subsection mechanics\n set mass damping = 5000\nend\n"
      << prm_blocks::bar_on_rollers(prm_blocks::fixed(1, 5, "z"));
    TestCase sim(s.str());
    auto    &solver = sim.solver();
    for (const double T : {100., 200.})
      {
        sim.heat().set_uniform_temperature(T);
        sim.update_thermal_load();
        const double t_end = solver.time + 8e-3;
        while (solver.time < t_end)
          solver.advance();
        solver.check_stability();
        const double s0   = -E * (1 - 0.002 * T) * alpha * T;
        double       mean = 0, worst = 0;
        for (unsigned int t = 0; t < sim.model().n_tets; ++t)
          {
            const double szz = solver.stress(t)[8];
            mean += szz / sim.model().n_tets;
            worst = std::max(worst, std::abs(szz - s0));
          }
        const Energies en     = solver.energies();
        const double   stored = en.kinetic + en.strain + en.joint_elastic +
                              en.joint_dissipated + en.damping;
        std::cout << "E(T) bar at " << T << " degC: sigma_zz " << mean
                  << " Pa (closed form " << s0 << "), largest deviation "
                  << worst << "; thermal work " << en.thermal_work
                  << " J, stored + damped " << stored << " J\n";
        CHECK(worst < 0.01 * std::abs(s0));
        CHECK_CLOSE(stored,
                    en.thermal_work + en.boundary_work,
                    0.005 * std::abs(en.thermal_work));
      }
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize           mpi(argc, argv, 1);
  const std::map<std::string, std::function<void()>> tests = {
    {"weibull_sampling", weibull_sampling},
    {"weakest_link", weakest_link},
    {"grain_structure", grain_structure},
    {"expansion_integral", expansion_integral},
    {"expansion_step", expansion_step},
    {"prescribed_temperature", prescribed_temperature},
    {"granite_first_cracks", granite_first_cracks},
    {"eshelby_inclusion", eshelby_inclusion},
    {"crack_conductance", crack_conductance},
    {"crack_open_insulates", crack_open_insulates},
    {"crack_intact_unchanged", crack_intact_unchanged},
    {"conductivity_of_temperature", conductivity_of_temperature},
    {"specific_heat_of_temperature", specific_heat_of_temperature},
    {"modulus_of_temperature", modulus_of_temperature}};
  return run_tests(tests, argc, argv);
}
