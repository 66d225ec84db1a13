#ifndef fdem_mechanics_cohesive_law_h
#define fdem_mechanics_cohesive_law_h

/**
 * @file
 * The joint element (sec. 2.4): kinematics of the 6-node joint (eq 11), the
 * cohesive law for mode I, II and I-II failure with its softening curves
 * (eq 12, Fig. 5) and the pair forces; inline functions that the time loop
 * calls over flat arrays and the unit tests call directly.
 * Equation numbers refer to the paper the code implements (Yan et al.,
 * "A 3D thermal cracking model for rock based on the combined
 * finite-discrete element method").
 */

#include <fdem/base/geometry.h>
#include <fdem/base/lanes.h>
#include <fdem/discretization/failure_mode.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace fdem
{
  /// Which softening curve the joints follow past the peak (Fig. 5).
  enum class SofteningLaw
  {
    linear,
    munjiza
  };

  /**
   * Munjiza's softening curve z(D) (Munjiza, The Combined Finite-Discrete
   * Element Method, 2004), fitted to experiments on concrete: z(0) = 1,
   * z(1) = 0.
   */
  FDEM_KERNEL double
  munjiza_softening(const double D)
  {
    constexpr double a = 0.63, b = 1.8, c = 6.0;
    const double     r  = 1.0 - D;
    const double     r2 = r * r, r6 = r2 * r2 * r2;
    return (1.0 - (a + b - 1.0) / (a + b) *
                    std::exp(D * (a + c * b) / ((a + b) * (1.0 - a - b)))) *
           (a * r + b * r6);
  }

  FDEM_KERNEL double
  softening(const SofteningLaw law, const double D)
  {
    return law == SofteningLaw::linear ? 1.0 - D : munjiza_softening(D);
  }

  /// Integral of z(D) over [0, 1] (1/2 for the linear law).
  double
  softening_integral(SofteningLaw law);

  /// Properties of a joint's cohesive law (sec. 2.4, eq 11-12, Fig. 5).
  struct JointLaw
  {
    double       tensile_strength; ///< f_t (Pa)
    double       cohesion;         ///< c (Pa)
    double       tan_friction;     ///< tan(phi) of intact material
    double       energy_mode_I;    ///< G_I (J/m^2)
    double       energy_mode_II;   ///< G_II (J/m^2)
    double       penalty;          ///< fracture penalty p_f (Pa)
    SofteningLaw law;
    double       softening_area; ///< softening_integral(law)
  };


  /// History of a joint's integration point that the cohesive law updates.
  struct JointState
  {
    double damage          = 0;      ///< D in [0, 1], never decreases
    double plastic_slip[2] = {0, 0}; ///< s_pl in the joint's own frame (m)
    double plastic_length  = 0;      ///< kappa = accumulated |d s_pl| (m)
  };

  /// What the cohesive law returns for the current opening and slip.
  struct JointResponse
  {
    double normal_stress;     ///< sigma, tension positive (Pa)
    double shear_stress;      ///< |tau| (Pa)
    double shear_traction[2]; ///< tau in the joint's frame (Pa)
    double shear_factor;      ///< z: tau = z (p_f / h) (s - s_pl)
    /// stiffness factor of the springs that resist a relative tilt of the
    /// faces: z o_p / (o_p + D (o_r - o_p)), a function of D alone
    double      rotation_factor;
    JointState  state;  ///< history after this evaluation
    FailureMode broken; ///< intact unless the joint broke now
  };

  /// The elastic range of a joint's law (sec. 2.4, eq 12).
  template <typename T>
  struct JointElasticLimits
  {
    T k;   ///< p_f / h, the elastic stiffness per area
    T f_s; ///< Mohr-Coulomb shear strength c - sigma tan(phi), kept > 0
    T o_p; ///< the peak opening f_t / k
    T s_p; ///< the peak elastic slip f_s / k
  };

  /**
   * The elastic range of a joint of size @p h with the strengths f_t, c and
   * tan(phi), under the normal stress of the previous step (eq 12,
   * compression negative); a template, so that the time loop evaluates it
   * on Lanes of joints too.
   */
  template <typename T>
  FDEM_KERNEL JointElasticLimits<T>
              joint_elastic_limits(const T &penalty,
                                   const T &h,
                                   const T &f_t,
                                   const T &cohesion,
                                   const T &tan_friction,
                                   const T &normal_stress_before)
  {
    JointElasticLimits<T> lim;
    lim.k = penalty / h;
    lim.f_s =
      max(cohesion - normal_stress_before * tan_friction, 1e-6 * cohesion);
    lim.o_p = f_t / lim.k;
    lim.s_p = lim.f_s / lim.k;
    return lim;
  }

  /**
   * The stresses of a joint at a fixed softening factor z (the last part of
   * the cohesive law below, and all of it for a joint inside its elastic
   * range): sigma = sigma_trial in compression, z min(sigma_trial, f_t) in
   * tension; tau = z k s_e, |tau| = z k min(|s_e|, s_p). A template, so that
   * the time loop evaluates it on Lanes of joints (base/lanes.h).
   */
  template <typename T>
  FDEM_KERNEL void
  joint_tractions(const T &o,
                  const T &sigma_trial,
                  const T &f_t,
                  const T &z,
                  const T &k,
                  const T  se[2],
                  const T &se_n,
                  const T &s_p,
                  T       &normal_stress,
                  T        shear_traction[2],
                  T       &shear_stress)
  {
    normal_stress     = select(o < 0, sigma_trial, z * min(sigma_trial, f_t));
    shear_traction[0] = z * k * se[0];
    shear_traction[1] = z * k * se[1];
    shear_stress      = z * k * min(se_n, s_p);
  }

  /**
   * The cohesive law of a joint element at its integration point (sec. 2.4).
   *
   * Elastic bonding: sigma = p_f o / h and tau = p_f (s - s_pl) / h, h being
   * the joint's characteristic size, s the slip vector in the joint's plane
   * and s_pl its plastic part. The peaks o_p = f_t h / p_f and
   * s_p = f_s h / p_f, with the Mohr-Coulomb shear strength
   * f_s = c - sigma tan(phi) (eq 12, compression negative).
   *
   * Normal direction: past o_p the stress follows f_t z(D) with
   * d_n = (o - o_p)/(o_r - o_p); under compression (o < 0) it is the
   * undamaged penalty stress. At a fixed D the normal response is elastic.
   *
   * Shear direction: the elastic slip s - s_pl is limited to s_p (a return
   * map onto the Mohr-Coulomb surface |tau| <= z f_s); what goes past it is
   * plastic slip, kappa is its accumulated length and d_s = kappa/(s_r - s_p).
   * Under a monotone slip at a constant sigma, kappa = s - s_p and
   * tau = f_s z(D): the curve of Fig. 5b. The plastic slip keeps the law
   * dissipative on any path: a joint that slips at a low compression and
   * slides back at a higher one cannot give back more work than it took
   * (without it, tau = z min(k s, f_s(sigma)) is a non-symmetric elastic law
   * that pumps energy into the mesh on such cycles).
   *
   * The damage D is the maximum over history of sqrt(d_n^2 + d_s^2). o_r and
   * s_r are chosen so that the work done on the joint until it breaks under
   * pure mode I (II) is exactly G_I (G_II) per unit area, elastic part
   * included: f_t o_p / 2 + f_t (o_r - o_p) int_0^1 z = G_I. Where the
   * elastic energy at the peak is already above G (o_r < o_p: a joint too
   * large for its strength, or f_s raised by a high compression) the joint
   * breaks at the peak, releasing more than G.
   *
   * The joint breaks when D reaches 1 (the elliptical criterion
   * d_n^2 + d_s^2 >= 1, Fig. 5c): mode I-II if both d_n and d_s are at least
   * 0.01 (each mode has gone 1% of its way to its own break), else mode I
   * or II after the larger one (o >= o_r or kappa >= s_r - s_p alone).
   *
   * @param o normal opening (m), eq 11
   * @param s tangential slip (m) in the joint's frame, eq 11
   * @param h characteristic size of the joint (m)
   * @param before history of the previous evaluation
   * @param normal_stress_before sigma of the previous step (used in eq 12)
   */
  FDEM_KERNEL JointResponse
  joint_cohesive_law(const double      o,
                     const double      s[2],
                     const double      h,
                     const JointState &before,
                     const double      normal_stress_before,
                     const JointLaw   &p)
  {
    JointResponse r;
    r.state          = before;
    const auto   lim = joint_elastic_limits(p.penalty,
                                          h,
                                          p.tensile_strength,
                                          p.cohesion,
                                          p.tan_friction,
                                          normal_stress_before);
    const double k = lim.k, f_t = p.tensile_strength, f_s = lim.f_s;
    const double sigma_trial = k * o;
    const double o_p         = lim.o_p;
    const double s_p         = lim.s_p;
    double       se[2]       = {s[0] - before.plastic_slip[0],
                                s[1] - before.plastic_slip[1]};
    const double se_n        = std::sqrt(se[0] * se[0] + se[1] * se[1]);
    r.broken                 = FailureMode::intact;
    double z, rotation;
    if (before.damage == 0 && before.plastic_length == 0 && o <= o_p &&
        se_n <= s_p)
      {
        // intact and inside the elastic range (most joints, most steps):
        // D = 0, no return map, no softening lengths; the same numbers as
        // the general path gives
        z        = softening(p.law, 0.0);
        rotation = z * o_p / o_p;
      }
    else
      {
        // softening lengths; where the elastic energy at the peak already
        // exceeds G (a joint too large for its strength, or f_s raised by a
        // high compression) there is no softening branch: the joint breaks
        // at the peak (a tiny length instead of a negative one)
        constexpr double tiny   = 1e-300;
        const double     o_span = std::max((p.energy_mode_I - 0.5 * f_t * o_p) /
                                         (f_t * p.softening_area),
                                       tiny);
        const double s_span = std::max((p.energy_mode_II - 0.5 * f_s * s_p) /
                                         (f_s * p.softening_area),
                                       tiny);

        // elastic predictor about the plastic slip, return onto |s_e| <= s_p
        if (se_n > s_p)
          {
            const double dp = se_n - s_p, scale = s_p / se_n;
            for (unsigned int i = 0; i < 2; ++i)
              {
                r.state.plastic_slip[i] += dp * se[i] / se_n;
                se[i] *= scale;
              }
            r.state.plastic_length += dp;
          }

        const double d_n = o > o_p ? std::min((o - o_p) / o_span, 1e150) : 0.0;
        const double d_s = std::min(r.state.plastic_length / s_span, 1e150);
        const double d   = std::sqrt(d_n * d_n + d_s * d_s);

        r.state.damage = std::max(before.damage, std::min(d, 1.0));
        if (d >= 1.0)
          {
            // a mode counts once it has gone 1% of its way to its own
            // break: under tension f_s can fall to ~0, and round-off slips
            // of 1e-15 m would otherwise make every mode I break I-II
            constexpr double counts = 0.01;
            r.broken                = (d_n >= counts && d_s >= counts) ?
                                        FailureMode::mode_I_II :
                                      (d_n >= d_s) ? FailureMode::mode_I :
                                                     FailureMode::mode_II;
            r.state.damage          = 1.0;
            r.normal_stress         = o < 0 ? sigma_trial : 0.0;
            r.shear_stress          = 0.0;
            r.shear_traction[0] = r.shear_traction[1] = 0.0;
            r.shear_factor                            = 0.0;
            r.rotation_factor                         = 0.0;
            return r;
          }
        z        = softening(p.law, r.state.damage);
        rotation = z * o_p / (o_p + r.state.damage * o_span);
      }
    r.shear_factor    = z;
    r.rotation_factor = rotation;
    joint_tractions(o,
                    sigma_trial,
                    f_t,
                    z,
                    k,
                    se,
                    se_n,
                    s_p,
                    r.normal_stress,
                    r.shear_traction,
                    r.shear_stress);
    return r;
  }

  /// Kinematics of a joint element at its integration point (eq 11); T is
  /// double, or Lanes of joints in the time loop.
  template <typename T>
  struct JointKinematicsOf
  {
    using V = std::array<T, 3>;
    V normal;        ///< unit normal of the mid-surface, from side a to b
    V tangent[2];    ///< the joint's frame in its plane: e1 along edge 01
    V mean_delta;    ///< mean relative displacement of the node pairs
    V delta[3];      ///< relative displacement x(P'_k) - x(P_k)
    T opening;       ///< o = mean_delta . n
    T slip_local[2]; ///< the slip vector in (e1, e2)
    T slip;          ///< s = |mean_delta - o n|
    T area;          ///< area of the mid-surface
  };

  using JointKinematics = JointKinematicsOf<double>;

  /**
   * Opening and slip of a 6-node joint (eq 11): the mid-surface has the
   * midpoints of the node pairs as vertices; its unit normal n points from
   * face a to face b (a's node order is set up so that it does). The slip is
   * given in a frame that turns with the mid-surface (e1 along its first
   * edge, e2 = n x e1), so that a plastic slip kept in it does not see rigid
   * rotations.
   * @param xa the 3 nodes of face a: xa[k][i] is coordinate i of node k
   *        (pointers to the node arrays, or Lanes of joints)
   */
  template <typename T, typename Nodes>
  FDEM_KERNEL JointKinematicsOf<T>
              joint_kinematics_of(const Nodes &xa, const Nodes &xb)
  {
    using std::sqrt;
    JointKinematicsOf<T> jk;
    T                    m[3][3];
    for (unsigned int k = 0; k < 3; ++k)
      for (unsigned int i = 0; i < 3; ++i)
        {
          m[k][i]        = 0.5 * (xa[k][i] + xb[k][i]);
          jk.delta[k][i] = xb[k][i] - xa[k][i];
        }
    const std::array<T, 3> e1 = sub(m[1], m[0]);
    const std::array<T, 3> n  = cross(e1, sub(m[2], m[0]));
    const T                nn = norm(n), le = norm(e1);
    jk.area = 0.5 * nn;
    for (unsigned int i = 0; i < 3; ++i)
      {
        jk.normal[i]     = n[i] / nn;
        jk.tangent[0][i] = e1[i] / le;
        jk.mean_delta[i] =
          (jk.delta[0][i] + jk.delta[1][i] + jk.delta[2][i]) / 3.;
      }
    jk.tangent[1]    = cross(jk.normal, jk.tangent[0]);
    jk.opening       = dot(jk.mean_delta, jk.normal);
    jk.slip_local[0] = dot(jk.mean_delta, jk.tangent[0]);
    jk.slip_local[1] = dot(jk.mean_delta, jk.tangent[1]);
    jk.slip          = sqrt(jk.slip_local[0] * jk.slip_local[0] +
                   jk.slip_local[1] * jk.slip_local[1]);
    return jk;
  }

  /// joint_kinematics_of() for one joint, its nodes given by pointers.
  FDEM_KERNEL JointKinematics
  joint_kinematics(const double *const xa[3], const double *const xb[3])
  {
    return joint_kinematics_of<double>(xa, xb);
  }

  /// The plastic slip of a joint state as a vector in space.
  FDEM_KERNEL Vec3
  plastic_slip_vector(const JointKinematics &jk, const JointState &st)
  {
    Vec3 v;
    for (unsigned int i = 0; i < 3; ++i)
      v[i] = st.plastic_slip[0] * jk.tangent[0][i] +
             st.plastic_slip[1] * jk.tangent[1][i];
    return v;
  }

  /**
   * Force on node pair k of a joint, acting on face a (face b gets minus it).
   * The cohesive law is evaluated once, at the integration point; each pair
   * carries the mean normal stress sigma(o) plus r k times its own normal
   * relative displacement less the mean one (r = rotation_factor), and z k
   * times its own
   * tangential one less the plastic slip, so that the mean traction is
   * exactly (sigma n + tau) and a relative rotation of the two faces is
   * resisted as well. The tilt springs' stiffness depends on D alone (it is
   * the normal secant at the largest opening of a pure mode I history): with
   * a stiffness that followed the current opening (1 in compression, the
   * secant in tension) a damaged joint rocking about o = 0 would give back
   * more work than it took.
   * @param plastic_slip the joint's plastic slip as a vector in space
   */
  template <typename T>
  FDEM_KERNEL std::array<T, 3>
              joint_pair_force_of(const JointKinematicsOf<T> &jk,
                                  const T                    &normal_stress,
                                  const T                    &rotation_factor,
                                  const T                    &shear_factor,
                                  const std::array<T, 3>     &plastic_slip,
                                  const T                    &stiffness_per_area, // p_f / h
                                  const unsigned int          k)
  {
    const T dn  = dot(jk.delta[k], jk.normal);
    const T fac = stiffness_per_area * jk.area / 3.0;
    const T fn =
      jk.area / 3.0 * normal_stress + fac * rotation_factor * (dn - jk.opening);
    std::array<T, 3> f;
    for (unsigned int i = 0; i < 3; ++i)
      f[i] = fn * jk.normal[i] +
             fac * shear_factor *
               (jk.delta[k][i] - dn * jk.normal[i] - plastic_slip[i]);
    return f;
  }

  /// joint_pair_force_of() with the response of joint_cohesive_law().
  FDEM_KERNEL Vec3
  joint_pair_force(const JointKinematics &jk,
                   const JointResponse   &r,
                   const Vec3            &plastic_slip,
                   const double           stiffness_per_area, // p_f / h
                   const unsigned int     k)
  {
    return joint_pair_force_of(jk,
                               r.normal_stress,
                               r.rotation_factor,
                               r.shear_factor,
                               plastic_slip,
                               stiffness_per_area,
                               k);
  }
} // namespace fdem

#endif
