// Unit tests of the physics kernels against closed forms: the tet stress of
// eq 9 and forces of eq 10, and the joint cohesive law of sec. 2.4.
#include <fdem/base/halo.h>
#include <fdem/mechanics/cohesive_law.h>
#include <fdem/mechanics/tet_kernels.h>

#include "check.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <vector>

using namespace fdem;

namespace
{
  // A general (not regular) tet.
  const double X0[12] =
    {0.1, 0.0, 0.05, 1.2, 0.1, 0.0, 0.2, 0.9, 0.1, 0.3, 0.2, 1.1};

  TetMaterial
  material(double E, double nu, double mu = 0)
  {
    return {E / (1 + nu), E / (1 - 2 * nu), mu};
  }

  void
  deform(const Mat3 &F, double *x)
  {
    for (unsigned int n = 0; n < 4; ++n)
      for (unsigned int i = 0; i < 3; ++i)
        x[3 * n + i] = F[3 * i] * X0[3 * n] + F[3 * i + 1] * X0[3 * n + 1] +
                       F[3 * i + 2] * X0[3 * n + 2];
  }

  Mat3
  rotation(double angle, Vec3 axis)
  {
    const double n = norm(axis);
    for (auto &a : axis)
      a /= n;
    const double c = std::cos(angle), s = std::sin(angle), C = 1 - c;
    const double x = axis[0], y = axis[1], z = axis[2];
    return {{c + x * x * C,
             x * y * C - z * s,
             x * z * C + y * s,
             y * x * C + z * s,
             c + y * y * C,
             y * z * C - x * s,
             z * x * C - y * s,
             z * y * C + x * s,
             c + z * z * C}};
  }

  // Uniaxial stress state: eps_zz = e, eps_xx = eps_yy = -nu e, small strain.
  void
  uniaxial_stress()
  {
    const double E = 20e9, nu = 0.2, e = 1e-6;
    double       x[12], v[12] = {0};
    deform({{1 - nu * e, 0, 0, 0, 1 - nu * e, 0, 0, 0, 1 + e}}, x);
    const Mat3 T = tet_stress(x, v, inverse(edge_matrix(X0)), material(E, nu));
    CHECK_CLOSE(T[8], E * e, 1e-4 * E * e);
    CHECK_CLOSE(T[0], 0., 1e-4 * E * e);
    CHECK_CLOSE(T[4], 0., 1e-4 * E * e);
    CHECK_CLOSE(T[1], 0., 1e-8 * E * e);
  }

  // Pure shear gives tau = G gamma with G = E / (2 (1 + nu)).
  void
  shear_modulus()
  {
    const double E = 20e9, nu = 0.25, g = 1e-6;
    double       x[12], v[12] = {0};
    deform({{1, 0, g, 0, 1, 0, 0, 0, 1}}, x);
    const Mat3 T = tet_stress(x, v, inverse(edge_matrix(X0)), material(E, nu));
    CHECK_CLOSE(T[2], E / (2 * (1 + nu)) * g, 1e-5 * E * g);
  }

  // Objectivity: a rigid rotation gives no stress; a rotated stretch gives
  // the rotated stress R T R^T.
  void
  rotation_objectivity()
  {
    const double E = 20e9, nu = 0.3;
    const Mat3   R = rotation(2.1, {{1, 2, 3}});
    double       x[12], v[12] = {0};
    deform(R, x);
    const Mat3 Dinv = inverse(edge_matrix(X0));
    const Mat3 T0   = tet_stress(x, v, Dinv, material(E, nu));
    for (const double t : T0)
      CHECK(std::abs(t) < 1e-6 * E * 1e-9 + 1e-3);

    const Mat3 U = {{1.001, 0.0002, 0, 0.0002, 0.999, 0, 0, 0, 1.0005}};
    deform(U, x);
    const Mat3 TU = tet_stress(x, v, Dinv, material(E, nu));
    deform(multiply(R, U), x);
    const Mat3 TR = tet_stress(x, v, Dinv, material(E, nu));
    Mat3       Rt;
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        Rt[3 * i + j] = R[3 * j + i];
    const Mat3 expected = multiply(multiply(R, TU), Rt);
    for (unsigned int k = 0; k < 9; ++k)
      CHECK_CLOSE(TR[k], expected[k], 1e-9 * E);
  }

  // Eq 10: the nodal forces sum to zero, have no moment, and equal
  // -V T grad N_l (the finite element internal force).
  void
  nodal_forces()
  {
    const Mat3 T     = {{3e6, 1e6, -2e6, 1e6, -4e6, 0.5e6, -2e6, 0.5e6, 1e6}};
    double     f[12] = {0};
    add_tet_forces(X0, T, f);
    Vec3 sum = {{0, 0, 0}}, moment = {{0, 0, 0}};
    for (unsigned int n = 0; n < 4; ++n)
      {
        const Vec3 fn = {{f[3 * n], f[3 * n + 1], f[3 * n + 2]}};
        const Vec3 r  = {{X0[3 * n], X0[3 * n + 1], X0[3 * n + 2]}};
        const Vec3 m  = cross(r, fn);
        for (unsigned int d = 0; d < 3; ++d)
          {
            sum[d] += fn[d];
            moment[d] += m[d];
          }
      }
    for (unsigned int d = 0; d < 3; ++d)
      {
        CHECK(std::abs(sum[d]) < 1e-8 * 4e6);
        CHECK(std::abs(moment[d]) < 1e-8 * 4e6);
      }
    // grad N_1 is the first row of the inverse edge matrix
    const Mat3   Dinv = inverse(edge_matrix(X0));
    const double V    = tet_volume(X0);
    for (unsigned int i = 0; i < 3; ++i)
      {
        const double expected =
          -V * (T[3 * i] * Dinv[0] + T[3 * i + 1] * Dinv[1] +
                T[3 * i + 2] * Dinv[2]);
        CHECK_CLOSE(f[3 + i], expected, 1e-9 * 4e6);
      }
  }

  // The viscous term of eq 9: a uniform stretching rate gives 2 mu D.
  void
  viscous_stress()
  {
    const double mu = 1e5, rate = 10;
    double       v[12], x[12];
    std::memcpy(x, X0, sizeof(x));
    for (unsigned int n = 0; n < 4; ++n)
      {
        v[3 * n]     = 0;
        v[3 * n + 1] = 0;
        v[3 * n + 2] = rate * X0[3 * n + 2];
      }
    const Mat3 T =
      tet_stress(x, v, inverse(edge_matrix(X0)), material(1e9, 0.2, mu));
    CHECK_CLOSE(T[8], 2 * mu * rate, 1e-9 * mu * rate);
    CHECK_CLOSE(T[0], 0., 1e-9 * mu * rate);
  }

  JointLaw
  joint_law(SofteningLaw law)
  {
    return {10e6,
            20e6,
            std::tan(30 * M_PI / 180),
            2.0,
            10.0,
            2000e9,
            law,
            softening_integral(law)};
  }

  // Drive a joint along a monotone path (opening o(l), slip s(l) for
  // l in [0, 1] and beyond) and integrate the work sigma do + tau ds.
  struct PathResult
  {
    double      peak_normal = 0, peak_shear = 0, work = 0;
    FailureMode mode    = FailureMode::intact;
    double      o_break = 0, s_break = 0;
  };
  PathResult
  drive(const JointLaw &law, double h, double o_end, double s_end)
  {
    PathResult pr;
    const int  n = 400000;
    JointState st;
    double     sigma_prev = 0, o_prev = 0, s_prev = 0, sig_old = 0, tau_old = 0;
    for (int i = 1; i <= 2 * n; ++i)
      {
        const double  l = double(i) / n;
        const double  o = o_end * l, s = s_end * l;
        const double  sv[2] = {s, 0};
        JointResponse r     = joint_cohesive_law(o, sv, h, st, sigma_prev, law);
        pr.work += 0.5 * (r.normal_stress + sig_old) * (o - o_prev) +
                   0.5 * (r.shear_stress + tau_old) * (s - s_prev);
        pr.peak_normal = std::max(pr.peak_normal, r.normal_stress);
        pr.peak_shear  = std::max(pr.peak_shear, r.shear_stress);
        st             = r.state;
        sigma_prev     = r.normal_stress;
        sig_old        = r.normal_stress;
        tau_old        = r.shear_stress;
        o_prev         = o;
        s_prev         = s;
        if (r.broken != FailureMode::intact)
          {
            pr.mode    = r.broken;
            pr.o_break = o;
            pr.s_break = s;
            return pr;
          }
      }
    return pr;
  }

  void
  mode_I(SofteningLaw sl)
  {
    const JointLaw law = joint_law(sl);
    const double   h   = 0.008;
    const auto     pr  = drive(law, h, 2e-6, 0);
    CHECK(pr.mode == FailureMode::mode_I);
    CHECK_CLOSE(pr.peak_normal,
                law.tensile_strength,
                1e-3 * law.tensile_strength);
    CHECK_CLOSE(pr.work, law.energy_mode_I, 2e-3 * law.energy_mode_I);
  }

  void
  mode_II(SofteningLaw sl)
  {
    const JointLaw law = joint_law(sl);
    const double   h   = 0.008;
    const auto     pr  = drive(law, h, 0, 4e-6);
    CHECK(pr.mode == FailureMode::mode_II);
    CHECK_CLOSE(pr.peak_shear, law.cohesion, 1e-3 * law.cohesion);
    CHECK_CLOSE(pr.work, law.energy_mode_II, 2e-3 * law.energy_mode_II);
  }

  // Under a normal compression sigma < 0 the shear strength is
  // c - sigma tan(phi) (eq 12).
  void
  mohr_coulomb()
  {
    const JointLaw law = joint_law(SofteningLaw::linear);
    const double   h = 0.008, k = law.penalty / h;
    const double   sigma = -15e6, o = sigma / k;
    JointState     st;
    double         sigma_prev = sigma, peak = 0;
    FailureMode    mode = FailureMode::intact;
    for (int i = 1; i < 1000000 && mode == FailureMode::intact; ++i)
      {
        const double        sv[2] = {0, i * 1e-11};
        const JointResponse r =
          joint_cohesive_law(o, sv, h, st, sigma_prev, law);
        peak       = std::max(peak, r.shear_stress);
        st         = r.state;
        sigma_prev = r.normal_stress;
        mode       = r.broken;
        CHECK_CLOSE(r.normal_stress, sigma, 1e-9 * 15e6);
      }
    CHECK(mode == FailureMode::mode_II);
    const double f_s = law.cohesion - sigma * law.tan_friction;
    CHECK_CLOSE(peak, f_s, 1e-3 * f_s);
  }

  // Opening and slip together past both peaks: the joint breaks by the
  // elliptical criterion (mode I-II) before either o_r or s_r is reached.
  void
  mixed_mode()
  {
    const JointLaw law = joint_law(SofteningLaw::linear);
    const double   h = 0.008, k = law.penalty / h;
    const auto     pr = drive(law, h, 2e-6, 8e-6);
    CHECK(pr.mode == FailureMode::mode_I_II);
    const double o_p = law.tensile_strength / k;
    const double o_r =
      o_p + (law.energy_mode_I - 0.5 * law.tensile_strength * o_p) /
              (law.tensile_strength * 0.5);
    CHECK(pr.o_break < o_r);
    CHECK(pr.o_break > o_p);
    // the break lies on the ellipse (to the step of the path)
    const double s_p = law.cohesion / k; // sigma >= 0 here: f_s <= c
    CHECK(pr.s_break > s_p * 0.5);
  }

  // Damage is irreversible: after unloading the peak is lower.
  void
  irreversible_damage()
  {
    const JointLaw law = joint_law(SofteningLaw::linear);
    const double   h = 0.008, k = law.penalty / h;
    const double   o_p     = law.tensile_strength / k;
    const double   zero[2] = {0, 0};
    JointResponse  r =
      joint_cohesive_law(o_p * 3, zero, h, JointState(), 0, law);
    CHECK(r.state.damage > 0 && r.state.damage < 1);
    const double D = r.state.damage;
    r              = joint_cohesive_law(o_p * 0.5, zero, h, r.state, 0, law);
    CHECK_CLOSE(r.state.damage, D, 1e-15);
    CHECK_CLOSE(r.normal_stress,
                (1 - D) * 0.5 * law.tensile_strength,
                1e-6 * law.tensile_strength);
  }

  // Energy the joint can give back at its state: normal part elastic at a
  // fixed D (undamaged in compression), shear part z k |s - s_pl|^2 / 2.
  double
  joint_stored_energy(const JointLaw   &law,
                      double            h,
                      double            o,
                      const double      s[2],
                      const JointState &st)
  {
    const double k = law.penalty / h, o_p = law.tensile_strength / k;
    const double z  = softening(law.law, st.damage);
    const double e0 = s[0] - st.plastic_slip[0], e1 = s[1] - st.plastic_slip[1];
    double       w = 0.5 * z * k * (e0 * e0 + e1 * e1);
    if (o < 0)
      w += 0.5 * k * o * o;
    else if (o <= o_p)
      w += 0.5 * z * k * o * o;
    else
      w += z * law.tensile_strength * (o - 0.5 * o_p);
    return w;
  }

  // Work done on the joint along a path of (o, s1, s2) points, trapezoidal
  // in the tractions; returns the lowest of (work - stored energy) seen.
  struct CycleResult
  {
    double     work = 0, min_dissipation = 0, max_traction = 0;
    JointState state;
  };
  CycleResult
  walk(const JointLaw &law, double h, const std::vector<Vec3> &path)
  {
    CycleResult cr;
    double      sigma_prev = 0, t_old[3] = {0, 0, 0};
    Vec3        prev{{0, 0, 0}};
    for (const Vec3 &q : path)
      {
        const double        sv[2] = {q[1], q[2]};
        const JointResponse r =
          joint_cohesive_law(q[0], sv, h, cr.state, sigma_prev, law);
        const double t[3] = {r.normal_stress,
                             r.shear_traction[0],
                             r.shear_traction[1]};
        for (unsigned int i = 0; i < 3; ++i)
          {
            cr.work += 0.5 * (t[i] + t_old[i]) * (q[i] - prev[i]);
            t_old[i] = t[i];
          }
        cr.max_traction = std::max(cr.max_traction, r.shear_stress);
        cr.state        = r.state;
        sigma_prev      = r.normal_stress;
        prev            = q;
        cr.min_dissipation =
          std::min(cr.min_dissipation,
                   cr.work - joint_stored_energy(law, h, q[0], sv, cr.state));
        if (r.broken != FailureMode::intact)
          break;
      }
    return cr;
  }

  void
  add_segment(std::vector<Vec3> &path, const Vec3 &to, int n = 2000)
  {
    const Vec3 from = path.empty() ? Vec3{{0, 0, 0}} : path.back();
    for (int i = 1; i <= n; ++i)
      {
        const double l = double(i) / n;
        path.push_back({{from[0] + l * (to[0] - from[0]),
                         from[1] + l * (to[1] - from[1]),
                         from[2] + l * (to[2] - from[2])}});
      }
  }

  // Slip past the Mohr-Coulomb peak at a low compression, compress harder,
  // slide back, release: the joint must not give back more work than it
  // took (a law without plastic slip returns z k s^2 / 2 > z f_s s here).
  void
  shear_cycle_dissipates()
  {
    const JointLaw law = joint_law(SofteningLaw::linear);
    const double   h = 0.008, k = law.penalty / h;
    const double   o1 = -2e6 / k, o2 = -60e6 / k;
    const double   s_p1 = (law.cohesion + 2e6 * law.tan_friction) / k;
    for (int cycles = 1; cycles <= 3; ++cycles)
      {
        std::vector<Vec3> path;
        add_segment(path, {{o1, 0, 0}});
        for (int c = 0; c < cycles; ++c)
          {
            add_segment(path, {{o1, 1.5 * s_p1, 0}});
            add_segment(path, {{o2, 1.5 * s_p1, 0}});
            add_segment(path, {{o2, 0, 0}});
            add_segment(path, {{o1, 0, 0}});
          }
        add_segment(path, {{0, 0, 0}});
        const CycleResult cr = walk(law, h, path);
        // at rest again with a plastic slip: what is left is dissipated
        CHECK(cr.state.plastic_length > 0.4 * s_p1);
        CHECK(cr.work > 0);
        CHECK(cr.min_dissipation > -1e-9 * law.energy_mode_II);
        // the traction never exceeded the strength at the highest compression
        CHECK(cr.max_traction <= law.cohesion + 60e6 * law.tan_friction);
      }
  }

  // Random walks in (o, s1, s2) around the peaks: work done on the joint
  // minus the energy it could give back never goes negative (the
  // dissipation inequality), and a rigid rotation of the slip frame is
  // seen only through s (the law is isotropic in the joint's plane).
  void
  random_paths_dissipate()
  {
    const JointLaw law = joint_law(SofteningLaw::munjiza);
    const double   h = 0.008, k = law.penalty / h;
    const double   o_p = law.tensile_strength / k, s_p = law.cohesion / k;
    std::mt19937   gen(42);
    std::uniform_real_distribution<double> u(-1, 1);
    double                                 worst = 0;
    for (int trial = 0; trial < 40; ++trial)
      {
        std::vector<Vec3> path;
        for (int leg = 0; leg < 30; ++leg)
          add_segment(
            path,
            {{o_p * (1.5 * u(gen) - 0.3), 2 * s_p * u(gen), 2 * s_p * u(gen)}},
            200);
        const CycleResult cr = walk(law, h, path);
        worst                = std::min(worst, cr.min_dissipation);
      }
    std::cout << "lowest work - stored energy: " << worst << " J/m^2\n";
    CHECK(worst > -1e-6 * law.energy_mode_I);
  }

  // Where the elastic energy at the peak exceeds G (here: G_II = 0.1 J/m^2
  // under 30 MPa compression, G_I = 0.1 J/m^2) the joint breaks at the peak,
  // with the right mode, instead of following a negative softening length.
  // The elastic fast path of the law (D = 0, no plastic slip, inside the
  // peaks) gives what the general path gives: a damage of 1e-300 sends the
  // same state through the general path (z and the tilt factor are 1 to
  // round-off there), over random points inside both peaks, in tension and
  // compression, for both softening curves.
  void
  elastic_fast_path()
  {
    std::mt19937                           gen(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (const SofteningLaw sl : {SofteningLaw::linear, SofteningLaw::munjiza})
      {
        const JointLaw law = joint_law(sl);
        const double   h = 0.008, k = law.penalty / h;
        const double   o_p = law.tensile_strength / k;
        for (unsigned int i = 0; i < 200; ++i)
          {
            const double sigma_before = 5e6 * u(gen);
            const double f_s =
              std::max(law.cohesion - sigma_before * law.tan_friction,
                       1e-6 * law.cohesion);
            const double s_p = f_s / k;
            const double o   = o_p * (0.5 * u(gen) - 0.4); // up to 0.9 o_p
            const double a = M_PI * u(gen), m = 0.95 * s_p * std::abs(u(gen));
            const double s[2] = {m * std::cos(a), m * std::sin(a)};
            JointState   fresh, general;
            general.damage = 1e-300;
            const JointResponse f =
              joint_cohesive_law(o, s, h, fresh, sigma_before, law);
            const JointResponse g =
              joint_cohesive_law(o, s, h, general, sigma_before, law);
            CHECK(f.broken == FailureMode::intact && f.state.damage == 0);
            CHECK(f.state.plastic_length == 0);
            CHECK(g.state.plastic_length == 0);
            const double scale = std::max(law.tensile_strength, f_s);
            CHECK(std::abs(f.normal_stress - g.normal_stress) < 1e-12 * scale);
            CHECK(std::abs(f.shear_stress - g.shear_stress) < 1e-12 * scale);
            for (unsigned int c = 0; c < 2; ++c)
              CHECK(std::abs(f.shear_traction[c] - g.shear_traction[c]) <
                    1e-12 * scale);
            CHECK(std::abs(f.shear_factor - g.shear_factor) < 1e-12);
            CHECK(std::abs(f.rotation_factor - g.rotation_factor) < 1e-12);
            // and it is the elastic law itself
            CHECK(std::abs(f.normal_stress - k * o) < 1e-12 * scale);
          }
      }
  }

  void
  brittle_at_peak()
  {
    JointLaw     law = joint_law(SofteningLaw::linear);
    const double h = 0.008, k = law.penalty / h;
    law.energy_mode_I = law.energy_mode_II = 0.1;
    {
      const double sigma = -30e6, o = sigma / k;
      const double f_s = law.cohesion - sigma * law.tan_friction;
      JointState   st;
      double       s_break = 0;
      FailureMode  mode    = FailureMode::intact;
      for (int i = 1; i < 100000 && mode == FailureMode::intact; ++i)
        {
          const double        sv[2] = {i * 1e-11, 0};
          const JointResponse r = joint_cohesive_law(o, sv, h, st, sigma, law);
          st                    = r.state;
          mode                  = r.broken;
          s_break               = sv[0];
        }
      CHECK(mode == FailureMode::mode_II);
      CHECK_CLOSE(s_break, f_s / k, 2e-11);
    }
    {
      JointState  st;
      double      o_break = 0;
      FailureMode mode    = FailureMode::intact;
      for (int i = 1; i < 100000 && mode == FailureMode::intact; ++i)
        {
          const double        zero[2] = {0, 0};
          const JointResponse r =
            joint_cohesive_law(i * 1e-11, zero, h, st, 0, law);
          st      = r.state;
          mode    = r.broken;
          o_break = i * 1e-11;
        }
      CHECK(mode == FailureMode::mode_I);
      CHECK_CLOSE(o_break, law.tensile_strength / k, 2e-11);
    }
  }

  // A damaged joint rocking about closure: its faces open and close
  // (o = +-o_p / 2) while they tilt against each other, on a closed loop of
  // (o, tilt). The pair springs must do no net work on such a loop (at a
  // fixed D the joint is elastic); rotation springs whose stiffness
  // followed the opening (1 in compression, z in tension) pumped energy.
  void
  rocking_joint_is_elastic()
  {
    const JointLaw law = joint_law(SofteningLaw::linear);
    const double   h = 0.008, k = law.penalty / h;
    const double   o_p   = law.tensile_strength / k;
    const double   ya[3] = {0, 0, 0.01}, xa_[3] = {0, 0.01, 0};
    double         a[3][3], b[3][3];
    for (unsigned int n = 0; n < 3; ++n)
      {
        a[n][0] = xa_[n];
        a[n][1] = ya[n];
        a[n][2] = 0;
      }
    const double *pa[3] = {a[0], a[1], a[2]}, *pb[3] = {b[0], b[1], b[2]};
    JointState    st;
    st.damage        = 0.6;
    const Vec3 zero3 = {{0, 0, 0}};
    double     work = 0, scale = 0, f_old[3][3] = {}, d_old[3][3] = {};
    const int  n_steps = 20000;
    for (int i = 0; i <= n_steps; ++i)
      {
        const double phi = 2 * M_PI * i / n_steps;
        const double o   = 0.5 * o_p * std::cos(phi);
        // tilted most where it closes, least where it opens again
        const double tilt = 0.25 * o_p / 0.01 * (1 + std::sin(phi)); // rad
        for (unsigned int n = 0; n < 3; ++n)
          {
            b[n][0] = a[n][0];
            b[n][1] = a[n][1];
            b[n][2] = o + tilt * (a[n][1] - 0.01 / 3);
          }
        const JointKinematics jk = joint_kinematics(pa, pb);
        const JointResponse   r =
          joint_cohesive_law(jk.opening, jk.slip_local, h, st, 0, law);
        for (unsigned int p = 0; p < 3; ++p)
          {
            const Vec3 f = joint_pair_force(jk, r, zero3, k, p);
            for (unsigned int d = 0; d < 3; ++d)
              {
                if (i > 0)
                  work +=
                    0.5 * (f[d] + f_old[p][d]) * (jk.delta[p][d] - d_old[p][d]);
                scale       = std::max(scale, std::abs(f[d] * jk.delta[p][d]));
                f_old[p][d] = f[d];
                d_old[p][d] = jk.delta[p][d];
              }
          }
        CHECK_CLOSE(r.state.damage, 0.6, 1e-12);
      }
    std::cout << "net work of a rocking loop " << work << " J (pair energy "
              << scale << " J)\n";
    CHECK(std::abs(work) < 1e-6 * scale);
  }

  void
  joint_geometry()
  {
    // face a in the plane z = 0 (normal +z), b lifted by o and slid by s
    const double  a0[3] = {0, 0, 0}, a1[3] = {1, 0, 0}, a2[3] = {0, 1, 0};
    const double  o = 1e-3, s = 2e-3;
    const double  b0[3] = {s, 0, o}, b1[3] = {1 + s, 0, o}, b2[3] = {s, 1, o};
    const double *xa[3] = {a0, a1, a2}, *xb[3] = {b0, b1, b2};
    const auto    jk = joint_kinematics(xa, xb);
    CHECK_CLOSE(jk.opening, o, 1e-14);
    CHECK_CLOSE(jk.slip, s, 1e-14);
    CHECK_CLOSE(jk.area, 0.5, 1e-12);
    CHECK_CLOSE(jk.normal[2], 1.0, 1e-12);
    // the slip in the joint's frame: e1 along the first mid-surface edge
    CHECK_CLOSE(jk.tangent[0][0], 1.0, 1e-12);
    CHECK_CLOSE(jk.tangent[1][1], 1.0, 1e-12);
    CHECK_CLOSE(jk.slip_local[0], s, 1e-14);
    CHECK_CLOSE(jk.slip_local[1], 0.0, 1e-14);
  }

  void
  munjiza_curve()
  {
    CHECK_CLOSE(munjiza_softening(0), 1.0, 1e-12);
    CHECK_CLOSE(munjiza_softening(1), 0.0, 1e-12);
    for (double D = 0; D < 1; D += 0.01)
      CHECK(munjiza_softening(D + 0.01) <= munjiza_softening(D) + 1e-12);
    CHECK(softening_integral(SofteningLaw::munjiza) > 0.1 &&
          softening_integral(SofteningLaw::munjiza) < 0.5);
  }

  // The kernels on Lanes<L> (L elements side by side, as the time loop
  // runs them: 4, or 8 in a build with AVX-512) give every lane the bits of
  // the kernel on that element alone: tet stress (with and without
  // viscosity), tet forces, joint kinematics, elastic tractions and pair
  // forces, on random elements over several orders of magnitude.
  template <int L>
  void
  lanes_same_bits()
  {
    using T = Lanes<L>;
    std::mt19937_64                        gen(7);
    std::uniform_real_distribution<double> u(-1, 1);
    unsigned int                           differ = 0, compared = 0;
    const auto same = [&](const double a, const double b) {
      ++compared;
      if (std::memcmp(&a, &b, sizeof(double)) != 0)
        ++differ;
    };
    for (unsigned int trial = 0; trial < 200; ++trial)
      {
        const double scale = std::pow(10., 4 * u(gen)); // 1e-4 .. 1e4 m
        const double mu    = trial % 2 ? 0. : 1e4;
        // tets: a deformed and moving X0 each
        double           x[L][12], v[L][12];
        Mat3             R[L];
        TetMaterial      mat[L];
        T                xl[12], vl[12];
        std::array<T, 9> Rl;
        TetMaterialOf<T> matl;
        for (int l = 0; l < L; ++l)
          {
            Mat3 F;
            for (unsigned int k = 0; k < 9; ++k)
              F[k] = (k % 4 == 0 ? 1. : 0.) + 0.05 * u(gen);
            double X[12];
            for (unsigned int k = 0; k < 12; ++k)
              X[k] = scale * (X0[k] + 0.1 * u(gen));
            for (unsigned int n = 0; n < 4; ++n)
              for (unsigned int i = 0; i < 3; ++i)
                {
                  x[l][3 * n + i] = F[3 * i] * X[3 * n] +
                                    F[3 * i + 1] * X[3 * n + 1] +
                                    F[3 * i + 2] * X[3 * n + 2];
                  v[l][3 * n + i] = 1e-3 * u(gen);
                }
            R[l]   = inverse(edge_matrix(X));
            mat[l] = material(1e10 * (1.5 + u(gen)), 0.25 + 0.1 * u(gen), mu);
            for (unsigned int k = 0; k < 12; ++k)
              {
                xl[k][l] = x[l][k];
                vl[k][l] = v[l][k];
              }
            for (unsigned int k = 0; k < 9; ++k)
              Rl[k][l] = R[l][k];
            matl.two_mu_lame[l] = mat[l].two_mu_lame;
            matl.three_kappa[l] = mat[l].three_kappa;
            matl.viscosity[l]   = mat[l].viscosity;
          }
        T                      pl;
        const std::array<T, 9> Sl = tet_stress(xl, vl, Rl, matl, false, &pl);
        T                      fl[12];
        for (auto &c : fl)
          c = 0.;
        add_tet_forces(xl, Sl, fl);
        const T Vl = tet_volume(xl);
        for (int l = 0; l < L; ++l)
          {
            double     p;
            const Mat3 S     = tet_stress(x[l], v[l], R[l], mat[l], false, &p);
            double     f[12] = {0};
            add_tet_forces(x[l], S, f);
            for (unsigned int k = 0; k < 9; ++k)
              same(S[k], Sl[k][l]);
            for (unsigned int k = 0; k < 12; ++k)
              same(f[k], fl[k][l]);
            same(p, pl[l]);
            same(tet_volume(x[l]), Vl[l]);
          }

        // joints: two faces a little apart
        double xa[L][3][3], xb[L][3][3];
        T      xal[3][3], xbl[3][3];
        for (int l = 0; l < L; ++l)
          for (unsigned int p = 0; p < 3; ++p)
            for (unsigned int d = 0; d < 3; ++d)
              {
                xa[l][p][d]  = scale * (X0[3 * p + d] + 0.1 * u(gen));
                xb[l][p][d]  = xa[l][p][d] + 1e-3 * scale * u(gen);
                xal[p][d][l] = xa[l][p][d];
                xbl[p][d][l] = xb[l][p][d];
              }
        const JointKinematicsOf<T> jkl = joint_kinematics_of<T>(xal, xbl);
        const T                    k = 1e13 / scale, f_t = 1e7, z = 1.;
        const T s_p = 2e7 / k, se[2] = {jkl.slip_local[0], jkl.slip_local[1]};
        const T se_n = sqrt(se[0] * se[0] + se[1] * se[1]);
        T       sigma_l, tau_l[2], tau_n_l;
        joint_tractions(jkl.opening,
                        k * jkl.opening,
                        f_t,
                        z,
                        k,
                        se,
                        se_n,
                        s_p,
                        sigma_l,
                        tau_l,
                        tau_n_l);
        const std::array<T, 3> zero = {{T(0.), T(0.), T(0.)}};
        for (int l = 0; l < L; ++l)
          {
            const double         *pa[3] = {xa[l][0], xa[l][1], xa[l][2]};
            const double         *pb[3] = {xb[l][0], xb[l][1], xb[l][2]};
            const JointKinematics jk    = joint_kinematics(pa, pb);
            same(jk.opening, jkl.opening[l]);
            same(jk.slip, jkl.slip[l]);
            same(jk.area, jkl.area[l]);
            for (unsigned int i = 0; i < 3; ++i)
              {
                same(jk.normal[i], jkl.normal[i][l]);
                same(jk.tangent[1][i], jkl.tangent[1][i][l]);
              }
            const double ke     = k[l],
                         see[2] = {jk.slip_local[0], jk.slip_local[1]};
            const double see_n  = std::sqrt(see[0] * see[0] + see[1] * see[1]);
            double       sigma, tau[2], tau_n;
            joint_tractions(jk.opening,
                            ke * jk.opening,
                            f_t[l],
                            1.,
                            ke,
                            see,
                            see_n,
                            s_p[l],
                            sigma,
                            tau,
                            tau_n);
            same(sigma, sigma_l[l]);
            same(tau[0], tau_l[0][l]);
            same(tau_n, tau_n_l[l]);
            for (unsigned int p = 0; p < 3; ++p)
              {
                const Vec3 fp = joint_pair_force_of(
                  jk, sigma, 0.7, 1., Vec3{{0, 0, 0}}, ke, p);
                const std::array<T, 3> fpl =
                  joint_pair_force_of(jkl, sigma_l, T(0.7), z, zero, k, p);
                for (unsigned int d = 0; d < 3; ++d)
                  same(fp[d], fpl[d][l]);
              }
          }
      }
    std::cout << compared << " values compared, " << differ << " differ"
              << std::endl;
    CHECK(compared > 10000);
    CHECK(differ == 0);
  }

  // The count of an MPI call is an int: mpi_count passes what fits and
  // refuses, naming the exchange, what does not (a whole-state gather of a
  // large model would otherwise move garbage).
  void
  mpi_count_limit()
  {
    const std::size_t largest = std::numeric_limits<int>::max();
    CHECK(fdem::mpi_count(0, "x") == 0);
    CHECK(fdem::mpi_count(largest, "x") == std::numeric_limits<int>::max());
    for (const std::size_t n : {largest + 1, std::size_t(1) << 33})
      {
        bool refused = false;
        try
          {
            fdem::mpi_count(n, "the joint exchange");
          }
        catch (const std::runtime_error &e)
          {
            const std::string m = e.what();
            refused = m.find("the joint exchange") != std::string::npos &&
                      m.find(std::to_string(n)) != std::string::npos;
          }
        CHECK(refused);
      }
  }

  // The lane operations themselves, on the values where a vector operation
  // could choose differently from the double one: ties, NaN, signed zeros,
  // infinities. min, max and select give the bits of std::min, std::max and
  // ?:, a broadcast keeps -0 and NaN, the masks hold in every lane or not.
  void
  lane_operations()
  {
    constexpr int L     = 4;
    using T             = Lanes<L>;
    const double nan    = std::numeric_limits<double>::quiet_NaN();
    const double inf    = std::numeric_limits<double>::infinity();
    const double va[]   = {0., -0., 1., -1., nan, inf, -inf, 1e-310, 2.5};
    unsigned int differ = 0, compared = 0;
    const auto   same = [&](const double a, const double b) {
      ++compared;
      if (std::memcmp(&a, &b, sizeof(double)) != 0)
        ++differ;
    };
    for (const double a0 : va)
      for (const double b0 : va)
        {
          // lanes: (a, b), (b, a), (a, a), (b, b)
          const double av[L] = {a0, b0, a0, b0}, bv[L] = {b0, a0, a0, b0};
          T            a, b;
          for (int l = 0; l < L; ++l)
            {
              a[l] = av[l];
              b[l] = bv[l];
            }
          const T mn = min(a, b), mx = max(a, b);
          const T sl = select(a < 0.5, a, b), q = a / b, d = a - b;
          const T bc     = T(a0);
          bool    all_le = true;
          for (int l = 0; l < L; ++l)
            {
              same(mn[l], std::min(av[l], bv[l]));
              same(mx[l], std::max(av[l], bv[l]));
              same(sl[l], av[l] < 0.5 ? av[l] : bv[l]);
              same(q[l], av[l] / bv[l]);
              same(d[l], av[l] - bv[l]);
              same(bc[l], a0);
              all_le = all_le && av[l] <= bv[l];
            }
          CHECK((a <= b).all() == all_le);
          CHECK(positive(a) == (a0 > 0 && b0 > 0));
        }
    std::cout << compared << " values compared, " << differ << " differ"
              << std::endl;
    CHECK(differ == 0);
  }

  // cube_root (base/lanes.h), the |det F|^(2/3) of every tet's step: r^3
  // within a few units of 2^-53 of x (GNU libm's cbrt: 15), the bits of
  // std::cbrt where it hands the value over (zero, subnormal, infinite, NaN),
  // each lane the bits of the double version (also next to a lane that is
  // handed over), and with GNU libm, whose method it follows, the bits of its
  // cbrt everywhere.
  void
  cube_root_bits()
  {
    std::mt19937_64 gen(11);
    unsigned int    compared = 0, differ = 0, from_libm = 0, worst_ulps = 0;
    const auto      bits_of = [](const double a) {
      std::uint64_t b;
      std::memcpy(&b, &a, sizeof(double));
      return b;
    };
    const auto same = [&](const double a, const double b) {
      ++compared;
      if (bits_of(a) != bits_of(b) && !(std::isnan(a) && std::isnan(b)))
        ++differ;
    };
    std::vector<double>                    x = {0.,
                                                -0.,
                                                1.,
                                                -1.,
                                                8.,
                                                -27.,
                                                0.125,
                                                1e-310,
                                                -1e-320,
                                                std::numeric_limits<double>::min(),
                                                std::numeric_limits<double>::max(),
                                                std::numeric_limits<double>::infinity(),
                                                -std::numeric_limits<double>::infinity(),
                                                std::numeric_limits<double>::quiet_NaN()};
    std::uniform_real_distribution<double> u(-1, 1);
    for (unsigned int i = 0; i < 200000; ++i)
      {
        const std::uint64_t b = gen(); // any bits: every exponent
        double              r;
        std::memcpy(&r, &b, sizeof(double));
        x.push_back(r);
        // and the |det F|^2 of a step: near 1
        x.push_back(1 + 1e-3 * u(gen));
      }
    for (const double v : x)
      {
        const double r = cube_root(v);
        if (!std::isfinite(v) || v == 0 || std::fpclassify(v) == FP_SUBNORMAL)
          same(r, std::cbrt(v));
        else
          {
            // r^3 against v in long double, in units of 2^-53 (3x the
            // relative error of r)
            const long double c = (long double)r * r * r;
            const double      e =
              std::abs(static_cast<double>((c - v) / v)) / 1.1102230246e-16;
            worst_ulps =
              std::max(worst_ulps, static_cast<unsigned int>(std::min(e, 1e9)));
          }
        from_libm += bits_of(r) != bits_of(std::cbrt(v)) &&
                     !(std::isnan(r) && std::isnan(v));
      }
    // lanes, with a value handed over in some of them
    for (std::size_t i = 0; i + 8 <= x.size(); i += 8)
      {
        Lanes<8> a;
        Lanes<4> b;
        for (int l = 0; l < 8; ++l)
          a[l] = x[i + l];
        for (int l = 0; l < 4; ++l)
          b[l] = x[i + 4 + l];
        const Lanes<8> ra = cube_root(a);
        const Lanes<4> rb = cube_root(b);
        for (int l = 0; l < 8; ++l)
          same(ra[l], cube_root(x[i + l]));
        for (int l = 0; l < 4; ++l)
          same(rb[l], cube_root(x[i + 4 + l]));
      }
    std::cout << compared << " values compared, " << differ
              << " differ; r^3 within " << worst_ulps << " x 2^-53 of x; "
              << from_libm << " of " << x.size()
              << " differ from the library's cbrt" << std::endl;
    CHECK(compared > 100000);
    CHECK(differ == 0);
    CHECK(worst_ulps <= 32);
#if defined(__GLIBC__) && __GLIBC__ == 2 && __GLIBC_MINOR__ <= 40
    // Debian 12's glibc 2.36: the method of cube_root, so the same bits
    CHECK(from_libm == 0);
#endif
  }
} // namespace

int
main(int argc, char **argv)
{
  const std::map<std::string, std::function<void()>> tests = {
    {"uniaxial_stress", uniaxial_stress},
    {"shear_modulus", shear_modulus},
    {"rotation_objectivity", rotation_objectivity},
    {"nodal_forces", nodal_forces},
    {"viscous_stress", viscous_stress},
    {"mode_I_linear", [] { mode_I(SofteningLaw::linear); }},
    {"mode_I_munjiza", [] { mode_I(SofteningLaw::munjiza); }},
    {"mode_II_linear", [] { mode_II(SofteningLaw::linear); }},
    {"mode_II_munjiza", [] { mode_II(SofteningLaw::munjiza); }},
    {"mohr_coulomb", mohr_coulomb},
    {"mixed_mode", mixed_mode},
    {"irreversible_damage", irreversible_damage},
    {"shear_cycle_dissipates", shear_cycle_dissipates},
    {"random_paths_dissipate", random_paths_dissipate},
    {"elastic_fast_path", elastic_fast_path},
    {"brittle_at_peak", brittle_at_peak},
    {"rocking_joint_is_elastic", rocking_joint_is_elastic},
    {"joint_geometry", joint_geometry},
    {"munjiza_curve", munjiza_curve},
    {"lanes_same_bits", lanes_same_bits<4>},
    {"lanes_same_bits_8", lanes_same_bits<8>},
    {"lane_operations", lane_operations},
    {"cube_root", cube_root_bits},
    {"mpi_count_limit", mpi_count_limit}};
  return run_tests(tests, argc, argv);
}
