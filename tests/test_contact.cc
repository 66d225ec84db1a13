// Verification of the contact between tets that broke apart (sec. 2.2,
// eq 2-8): the potential force against a volume integral of eq 2, the broad
// phase against all pairs, and whole runs against conservation laws and the
// closed forms of resting, bouncing and sliding blocks.
#include <deal.II/base/mpi.h>

#include <fdem/contact/contact_solver.h>
#include <fdem/simulator/simulator.h>

#include "check.h"
#include "prm_blocks.h"
#include "test_case.h"

#include <cmath>
#include <random>
#include <sstream>

using namespace fdem;

namespace
{
  std::string
  material(unsigned int       id,
           const std::string &motion  = "free",
           const std::string &extra   = "",
           double             penalty = 200e9)
  {
    std::ostringstream s;
    s << "  set normal contact penalty = " << penalty << "\n"
      << "  set motion = " << motion << "\n"
      << extra;
    return prm_blocks::strong_material(id, "200e9", s.str());
  }

  std::string
  contact_case(const std::string &name,
               const std::string &geo,
               const std::string &gravity,
               double             mass_damping,
               double             end_time)
  {
    std::ostringstream s;
    s << prm_blocks::test_mesh(geo)
      << "subsection time\n set end time = " << end_time << "\nend\n"
      << "subsection mechanics\n set gravity = " << gravity
      << "\n set mass damping = " << mass_damping
      << "\n set broken material interfaces = true\nend\n"
      << "subsection contact\n set enable = true\nend\n"
      << "subsection output\n set directory = output_contact_" << name
      << "\nend\n";
    return s.str();
  }

  // Mass scaling (mechanics/mass scaling), with a smaller fraction of the
  // larger stable step it allows.
  const std::string scaled_masses =
    "subsection mechanics\n set mass scaling = true\nend\n"
    "subsection time\n set safety factor = 0.25\nend\n";

  // The unit box of @p subdivisions cubes with contact on.
  std::string
  contact_box(const std::string &output,
              const std::string &subdivisions = "3, 3, 3")
  {
    return prm_blocks::box("1, 1, 1", subdivisions) +
           "subsection contact\n set enable = true\nend\n"
           "subsection output\n set directory = " +
           output + "\nend\n";
  }

  double
  body_mass(const FDEMModel &m, unsigned int mat)
  {
    double s = 0;
    for (unsigned int n = 0; n < m.n_nodes; ++n)
      if (m.material[n / 4] == mat)
        s += m.mass[n];
    return s;
  }

  /// Mean of component d of the nodal field y (x or v) over a material.
  double
  body_mean(const FDEMModel           &m,
            const std::vector<double> &y,
            unsigned int               mat,
            unsigned int               d)
  {
    double s = 0, w = 0;
    for (unsigned int n = 0; n < m.n_nodes; ++n)
      if (m.material[n / 4] == mat)
        {
          s += m.mass[n] * y[3 * n + d];
          w += m.mass[n];
        }
    return s / w;
  }

  // ------------------------------------------------------------------
  // Eq 3 (surface integral, exact by clipping) against eq 2 (volume
  // integral of p (grad phi_c - grad phi_t) over the overlap, by a fine
  // midpoint rule), with Newton's third law and no net moment.
  void
  potential_volume_integral()
  {
    const double xa[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.1, 0.1);
    for (unsigned int trial = 0; trial < 4; ++trial)
      {
        // b: a distorted tet pushed into a's slanted face, or (last) a
        // deep overlap that crosses all four faces and sub-tets of a
        double xb[12] = {
          0.3, 0.3, 0.2, 1.0, 0.4, 0.5, 0.4, 1.0, 0.5, 0.5, 0.5, 1.0};
        const double deep[12] = {
          0.5, 0.5, 0.5, -0.3, 0.45, 0.5, 0.5, -0.3, 0.55, 0.45, 0.5, -0.3};
        for (unsigned int i = 0; i < 12; ++i)
          xb[i] = trial == 3 ? deep[i] : xb[i] + u(rng);
        const double p = 1e9;
        const auto   c = potential_contact(xa, xb, p);
        CHECK(c.touching);
        // reference: eq 2 on a grid of the unit cube
        const Mat3 ia = inverse(edge_matrix(xa)), ib = inverse(edge_matrix(xb));
        auto       grad_phi =
          [](const double *x, const Mat3 &inv, const double *q, Vec3 &g) {
            double l[4];
            for (unsigned int k = 0; k < 3; ++k)
              {
                l[k + 1] = 0;
                for (unsigned int i = 0; i < 3; ++i)
                  l[k + 1] += inv[3 * k + i] * (q[i] - x[i]);
              }
            l[0]              = 1 - l[1] - l[2] - l[3];
            unsigned int kmin = 0;
            for (unsigned int k = 1; k < 4; ++k)
              if (l[k] < l[kmin])
                kmin = k;
            if (l[kmin] < 0)
              return false;
            for (unsigned int i = 0; i < 3; ++i)
              {
                double gk = 0;
                if (kmin == 0)
                  for (unsigned int k = 0; k < 3; ++k)
                    gk -= inv[3 * k + i];
                else
                  gk = inv[3 * (kmin - 1) + i];
                g[i] = 4 * gk;
              }
            return true;
          };
        const unsigned int n = 240;
        const double       h = 1.0 / n;
        Vec3               ref{{0, 0, 0}};
        for (unsigned int i = 0; i < n; ++i)
          for (unsigned int j = 0; j < n; ++j)
            for (unsigned int k = 0; k < n; ++k)
              {
                const double q[3] = {(i + 0.5) * h,
                                     (j + 0.5) * h,
                                     (k + 0.5) * h};
                Vec3         ga, gb;
                if (grad_phi(xa, ia, q, ga) && grad_phi(xb, ib, q, gb))
                  for (unsigned int d = 0; d < 3; ++d)
                    ref[d] += p * (ga[d] - gb[d]) * h * h * h;
              }
        std::cout << "trial " << trial << ": eq 3 " << c.force[0] << ' '
                  << c.force[1] << ' ' << c.force[2] << ", eq 2 " << ref[0]
                  << ' ' << ref[1] << ' ' << ref[2] << std::endl;
        for (unsigned int d = 0; d < 3; ++d)
          CHECK_CLOSE(c.force[d], ref[d], 0.02 * norm(ref));
        // the force pushes a away from b: the centroids separate
        Vec3 ca{{0, 0, 0}}, cb{{0, 0, 0}};
        for (unsigned int v = 0; v < 4; ++v)
          for (unsigned int d = 0; d < 3; ++d)
            {
              ca[d] += xa[3 * v + d] / 4;
              cb[d] += xb[3 * v + d] / 4;
            }
        CHECK(dot(c.force, sub(ca.data(), cb.data())) > 0);
        // equal and opposite, no net moment
        Vec3 fsum{{0, 0, 0}}, msum{{0, 0, 0}}, fa{{0, 0, 0}};
        for (unsigned int v = 0; v < 4; ++v)
          {
            const Vec3 ra{{xa[3 * v], xa[3 * v + 1], xa[3 * v + 2]}};
            const Vec3 rb{{xb[3 * v], xb[3 * v + 1], xb[3 * v + 2]}};
            const Vec3 f1{{c.fa[3 * v], c.fa[3 * v + 1], c.fa[3 * v + 2]}};
            const Vec3 f2{{c.fb[3 * v], c.fb[3 * v + 1], c.fb[3 * v + 2]}};
            const Vec3 m1 = cross(ra, f1), m2 = cross(rb, f2);
            for (unsigned int d = 0; d < 3; ++d)
              {
                fsum[d] += f1[d] + f2[d];
                fa[d] += f1[d];
                msum[d] += m1[d] + m2[d];
              }
          }
        CHECK(norm(fsum) < 1e-12 * norm(c.force));
        CHECK(norm(msum) < 1e-12 * norm(c.force));
        for (unsigned int d = 0; d < 3; ++d)
          CHECK_CLOSE(fa[d], c.force[d], 1e-12 * norm(c.force));
        // the same pair with the roles swapped: the opposite force
        const auto s = potential_contact(xb, xa, p);
        for (unsigned int d = 0; d < 3; ++d)
          CHECK_CLOSE(s.force[d], -c.force[d], 1e-12 * norm(c.force));
      }
    // apart: no force
    const double far[12] = {2, 0, 0, 3, 0, 0, 2, 1, 0, 2, 0, 1};
    CHECK(!potential_contact(xa, far, 1e9).touching);
  }

  // ------------------------------------------------------------------
  // The broad phase finds exactly the pairs of an all-pairs check, on a
  // box whose joints are broken at random and whose nodes are shaken.
  void
  detection_brute_force()
  {
    std::ostringstream s;
    s << contact_box("output_contact_detection", "5, 5, 5");
    std::mt19937 rng(3);
    for (const double fraction : {0.3, 1.0})
      {
        TestCase                               sim(s.str());
        auto                                  &m = sim.model();
        std::uniform_real_distribution<double> u(0, 1), shake(-0.06, 0.06);
        for (unsigned int j = 0; j < m.n_joints; ++j)
          if (u(rng) < fraction)
            m.joint_state[j] = FailureMode::mode_I;
        for (auto &c : m.x)
          c += shake(rng);
        auto &contact = *sim.solver().contact();
        contact.detect(m);
        const auto brute = contact.brute_force_candidates(m);
        std::cout << "broken fraction " << fraction << ": "
                  << contact.candidates().size() << " candidates, brute force "
                  << brute.size() << std::endl;
        CHECK(contact.candidates() == brute);
        CHECK(brute.size() > 100);
      }
  }

  // ------------------------------------------------------------------
  // The bonds kept from detection to detection (only the mesh vertices of
  // the joints that changed found anew) are those found from scratch,
  // FDEMModel::bonded_roots, after every round of breaks: few, many, one
  // joint at a time, and a joint made intact again (a state read back).
  void
  incremental_bonds()
  {
    std::ostringstream s;
    s << contact_box("output_contact_bonds", "4, 4, 4");
    TestCase                               sim(s.str());
    auto                                  &m       = sim.model();
    auto                                  &contact = *sim.solver().contact();
    std::mt19937                           rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    contact.detect(m);
    CHECK(contact.bonds() == m.bonded_roots());
    unsigned int rounds = 0, differ_from_start = 0;
    const auto   start = m.bonded_roots();
    for (const double fraction : {0.002, 0.01, 0.05, 0.2, 0.6})
      for (unsigned int round = 0; round < 3; ++round)
        {
          for (unsigned int j = 0; j < m.n_joints; ++j)
            if (m.joint_state[j] == FailureMode::intact && u(rng) < fraction)
              m.joint_state[j] = FailureMode::mode_I;
          contact.detect(m);
          ++rounds;
          CHECK(contact.bonds() == m.bonded_roots());
        }
    differ_from_start = contact.bonds() != start;
    CHECK(differ_from_start);
    // one joint at a time, then one healed
    for (unsigned int j = 0; j < m.n_joints; j += m.n_joints / 7)
      {
        m.joint_state[j] = FailureMode::mode_II;
        contact.detect(m);
        CHECK(contact.bonds() == m.bonded_roots());
      }
    for (unsigned int j = 0; j < m.n_joints; ++j)
      if (m.joint_state[j] != FailureMode::intact && u(rng) < 0.3)
        m.joint_state[j] = FailureMode::intact;
    contact.detect(m);
    CHECK(contact.bonds() == m.bonded_roots());
    std::cout << rounds << " rounds of breaks, the bonds as found from scratch"
              << std::endl;
  }

  // ------------------------------------------------------------------
  // The work of the potential contact force round closed paths of two
  // overlapping tets: zero for rigid motions of one tet (translation in a
  // plane, out of it, with a rotation), as for a conservative force; for a
  // tet that deforms in contact a small remainder, reported and bounded.
  void
  closed_loop_work()
  {
    const double xa0[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    const double xb0[12] = {
      0.3, 0.3, 0.25, 1.2, 0.35, 0.3, 0.35, 1.1, 0.2, 0.3, 0.3, -0.7};
    Vec3 cb = {{0, 0, 0}};
    for (unsigned int k = 0; k < 4; ++k)
      for (unsigned int d = 0; d < 3; ++d)
        cb[d] += xb0[3 * k + d] / 4;
    // the positions of both tets at s in [0, 1] of loop `mode`
    auto place = [&](const int mode, const double s, double *xa, double *xb) {
      const double th = 2 * M_PI * s;
      std::copy(xa0, xa0 + 12, xa);
      std::copy(xb0, xb0 + 12, xb);
      if (mode < 3) // rigid motion of b
        {
          const double dx = 0.15 * std::cos(th) - 0.15,
                       dy = 0.15 * std::sin(th),
                       dz = mode == 1 ? 0.05 * std::sin(2 * th) : 0,
                       q  = mode == 2 ? 0.3 * std::sin(th) : 0;
          for (unsigned int k = 0; k < 4; ++k)
            {
              const double x = xb0[3 * k] - cb[0], y = xb0[3 * k + 1] - cb[1];
              xb[3 * k]     = cb[0] + std::cos(q) * x - std::sin(q) * y + dx;
              xb[3 * k + 1] = cb[1] + std::sin(q) * x + std::cos(q) * y + dy;
              xb[3 * k + 2] = xb0[3 * k + 2] + dz;
            }
          return;
        }
      if (mode != 4) // one node of b goes round a loop
        {
          xb[0] += 0.1 * std::cos(th) - 0.1;
          xb[1] += 0.1 * std::sin(th);
          xb[2] += 0.05 * std::sin(th);
        }
      if (mode != 3) // one node of a
        {
          xa[3] += 0.1 * std::cos(th) - 0.1;
          xa[5] += 0.1 * std::sin(th);
          xa[4] += 0.05 * std::sin(2 * th);
        }
    };
    for (int mode = 0; mode < 6; ++mode)
      {
        const int n    = 100000;
        double    work = 0, path = 0, xa[12], xb[12], ya[12], yb[12];
        place(mode, 0, xa, xb);
        PotentialContact c = potential_contact(xa, xb, 1.0);
        CHECK(c.touching);
        for (int step = 1; step <= n; ++step)
          {
            place(mode, double(step) / n, ya, yb);
            const PotentialContact e = potential_contact(ya, yb, 1.0);
            for (unsigned int i = 0; i < 12; ++i)
              {
                // trapezoidal work of the nodal forces on both tets
                const double dw = 0.5 * (c.fa[i] + e.fa[i]) * (ya[i] - xa[i]) +
                                  0.5 * (c.fb[i] + e.fb[i]) * (yb[i] - xb[i]);
                work += dw;
                path += std::abs(dw);
              }
            std::copy(ya, ya + 12, xa);
            std::copy(yb, yb + 12, xb);
            c = e;
          }
        std::cout << (mode < 3 ? "rigid" : "deforming") << " loop " << mode
                  << ": net work " << work << ", work on the way " << path
                  << ", ratio " << work / path << std::endl;
        if (mode < 3)
          CHECK(std::abs(work) < 1e-9 * path);
        else
          CHECK(std::abs(work) < 0.02 * path);
      }
  }

  // ------------------------------------------------------------------
  // One broken joint inside an intact box: its two tets stay tied at the
  // face's edges through the joints around them, yet they are a contact
  // pair, and pressing one into the other gives a force that pushes them
  // apart (a broken face carries no joint force: without contact it would
  // close through itself under compression).
  Vec3
  tet_centre(const FDEMModel &m, const unsigned int t)
  {
    Vec3 c = {{0, 0, 0}};
    for (unsigned int v = 0; v < 4; ++v)
      for (unsigned int d = 0; d < 3; ++d)
        c[d] += m.x[12 * t + 3 * v + d] / 4;
    return c;
  }

  // The joint nearest the centre of the unit box.
  unsigned int
  central_joint(const FDEMModel &m)
  {
    unsigned int j    = 0;
    double       best = 1e300;
    for (unsigned int i = 0; i < m.n_joints; ++i)
      {
        const Vec3 ca = tet_centre(m, m.joint_tets[2 * i]),
                   cb = tet_centre(m, m.joint_tets[2 * i + 1]);
        double r2     = 0;
        for (unsigned int d = 0; d < 3; ++d)
          r2 += std::pow(0.5 * (ca[d] + cb[d]) - 0.5, 2);
        if (r2 < best)
          {
            best = r2;
            j    = i;
          }
      }
    return j;
  }

  // Unit normal of joint j's face a, pointing from its tet a to tet b.
  Vec3
  joint_normal(const FDEMModel &m, const unsigned int j)
  {
    const auto  &jn = m.joint_nodes[j];
    Vec3         n  = cross(sub(&m.X0[3 * jn[1]], &m.X0[3 * jn[0]]),
                   sub(&m.X0[3 * jn[2]], &m.X0[3 * jn[0]]));
    const Vec3   ab = sub(tet_centre(m, m.joint_tets[2 * j + 1]).data(),
                        tet_centre(m, m.joint_tets[2 * j]).data());
    const double ln = norm(n) * (dot(n, ab) < 0 ? -1 : 1);
    for (auto &c : n)
      c /= ln;
    return n;
  }

  // Everything the mechanics stores or has dissipated (J).
  double
  energy_sum(const Energies &e)
  {
    return e.kinetic + e.strain + e.joint_elastic + e.joint_dissipated +
           e.damping + e.contact + e.friction;
  }

  // A joint that breaks while compressed hands its elastic energy to the
  // contact across it: an undamped free body keeps its energy, the broken
  // joint dissipated nothing and the contact energy starts at the joint's.
  void
  compressive_break_hand_over()
  {
    std::ostringstream s;
    s << contact_box("output_contact_hand_over")
      // a small step: the central-difference energy error of the fastest
      // (penalty) modes stays well below the 1% checked
      << "subsection time\n set safety factor = 0.05\nend\n";
    TestCase           sim(s.str());
    auto              &m = sim.model();
    const unsigned int j = central_joint(m);
    const unsigned int b = m.joint_tets[2 * j + 1];
    const Vec3         n = joint_normal(m, j);
    // close the joint by a fifth of its tensile peak opening
    const auto   prm = Parameters::All::from_string(s.str());
    const double p_f = prm.materials[0].mechanics.fracture_penalty;
    const double h = m.joint_size[j], A = m.joint_area0[j];
    const double closure =
      0.2 * prm.materials[0].mechanics.tensile_strength * h / p_f;
    for (unsigned int v = 0; v < 4; ++v)
      for (unsigned int d = 0; d < 3; ++d)
        m.x[12 * b + 3 * v + d] -= closure * n[d];
    auto &solver = sim.solver();
    solver.advance();
    const double E_j = 0.5 * p_f * A * closure * closure / h;
    const double E0  = energy_sum(solver.energies());
    // past its shear break length: it breaks (mode II) at the next step
    m.joint_plastic_length[j] = 1e3;
    solver.advance();
    CHECK(m.joint_state[j] == FailureMode::mode_II);
    CHECK(!solver.breaks().empty() && solver.breaks().back().joint == j);
    const double handed = solver.breaks().back().handed_to_contact;
    std::cout << "closure " << closure << " m: joint energy p_f A d^2 / 2h "
              << E_j << " J, handed to contact " << handed << " J\n";
    CHECK_CLOSE(handed, E_j, 0.05 * E_j);
    for (int i = 0; i < 4000; ++i)
      solver.advance();
    const Energies e = solver.energies();
    std::cout << "after 4000 steps: energy " << energy_sum(e) << " J (start "
              << E0 << "), contact " << e.contact << " J, joints dissipated "
              << e.joint_dissipated << " J, kinetic " << e.kinetic << " J\n";
    CHECK_CLOSE(energy_sum(e), E0, 0.01 * E0);
    CHECK(std::abs(e.joint_dissipated) < 0.02 * E_j);
    CHECK(e.contact > 0);
    CHECK(e.kinetic > 0.1 * E0); // it did move
  }

  void
  broken_face_inside_a_body()
  {
    std::ostringstream s;
    s << contact_box("output_contact_broken_face");
    TestCase           sim(s.str());
    auto              &m = sim.model();
    const unsigned int j = central_joint(m);
    const unsigned int a = m.joint_tets[2 * j], b = m.joint_tets[2 * j + 1];
    m.joint_state[j] = FailureMode::mode_II;
    // press b into a by 1% of the box along the line of their centres
    const Vec3   ca = tet_centre(m, a), cb = tet_centre(m, b);
    Vec3         u  = sub(cb.data(), ca.data());
    const double lu = norm(u);
    for (auto &c : u)
      c /= lu;
    for (unsigned int v = 0; v < 4; ++v)
      for (unsigned int d = 0; d < 3; ++d)
        m.x[12 * b + 3 * v + d] -= 0.01 * u[d];
    auto &contact = *sim.solver().contact();
    contact.detect(m);
    const std::array<std::uint32_t, 2> pair = {
      {std::min(a, b), std::max(a, b)}};
    const auto &c     = contact.candidates();
    const bool  found = std::find(c.begin(), c.end(), pair) != c.end();
    std::fill(m.f.begin(), m.f.end(), 0.);
    contact.add_forces(m, 1e-9, false);
    double push = 0; // force on b along u
    for (unsigned int v = 0; v < 4; ++v)
      for (unsigned int d = 0; d < 3; ++d)
        push += m.f[12 * b + 3 * v + d] * u[d];
    std::cout << "joint " << j << " between tets " << a << " and " << b
              << ": a contact pair " << found << ", force on b along the "
              << "line of centres " << push << " N, " << c.size()
              << " candidates" << std::endl;
    CHECK(found);
    CHECK(push > 0);
    CHECK(contact.brute_force_candidates(m) == c);

    // A small uniform closure d along the face normal: the contact across
    // the broken face is as stiff as the joint was, p_f A d / h, so a joint
    // that breaks in compression hands its force over without a jump.
    for (unsigned int v = 0; v < 4; ++v)
      for (unsigned int d = 0; d < 3; ++d)
        m.x[12 * b + 3 * v + d] = m.X0[12 * b + 3 * v + d];
    const Vec3   n       = joint_normal(m, j);
    const double closure = 1e-7;
    for (unsigned int v = 0; v < 4; ++v)
      for (unsigned int d = 0; d < 3; ++d)
        m.x[12 * b + 3 * v + d] -= closure * n[d];
    contact.detect(m);
    std::fill(m.f.begin(), m.f.end(), 0.);
    contact.add_forces(m, 1e-9, false);
    double fn = 0;
    for (unsigned int v = 0; v < 4; ++v)
      for (unsigned int d = 0; d < 3; ++d)
        fn += m.f[12 * b + 3 * v + d] * n[d];
    const double p_f = Parameters::All::from_string(s.str())
                         .materials[0]
                         .mechanics.fracture_penalty;
    const double joint_force =
      p_f * m.joint_area0[j] * closure / m.joint_size[j];
    std::cout << "closure " << closure << " m: contact force " << fn
              << " N, the joint's p_f A d / h " << joint_force << " N"
              << std::endl;
    CHECK_CLOSE(fn, joint_force, 0.05 * joint_force);
  }

  // ------------------------------------------------------------------
  // A block on a fixed base under gravity comes to rest: the contact
  // carries its weight and the penetration is of the order p_n predicts,
  // d = q / (4 p (1/H_a + 1/H_b)) (q: the weight per area, H: the heights
  // of the two tets over their touching faces).
  void
  block_at_rest()
  {
    const double       p = 20e9, g = 1000;
    std::ostringstream s;
    s << contact_case("rest", "block_on_plane.geo", "0, 0, -1000", 1e4, 0.01)
      << material(1, "fixed", "", p) << material(2, "free", "", p);
    TestCase sim(s.str());
    auto    &m      = sim.model();
    auto    &solver = sim.solver();
    while (solver.time < 0.01)
      solver.advance();
    solver.check_stability();
    const double weight = body_mass(m, 2) * g;
    const auto   cs     = solver.contact()->statistics_now();
    // mean penetration over the node pairs of the interface, and the
    // prediction from the tets' heights
    double       depth = 0, predicted = 0;
    unsigned int n = 0;
    for (unsigned int j = 0; j < m.n_joints; ++j)
      if (m.joint_state[j] == FailureMode::pre_existing)
        {
          const unsigned int ta = m.joint_tets[2 * j],
                             tb = m.joint_tets[2 * j + 1];
          const double A        = m.joint_area0[j];
          const double Ha = 3 * m.volume0[ta] / A, Hb = 3 * m.volume0[tb] / A;
          predicted += weight / 0.25 / (4 * p * (1 / Ha + 1 / Hb));
          for (unsigned int k = 0; k < 3; ++k)
            {
              const auto na = m.joint_node(j, 0, k), nb = m.joint_node(j, 1, k);
              const double up = m.material[na / 4] == 2 ? 1. : -1.;
              depth += up * (m.x[3 * nb + 2] - m.x[3 * na + 2]) / 3.;
            }
          ++n;
        }
    depth /= n;
    predicted /= n;
    std::cout << "weight " << weight << " N, contact force "
              << cs.total_normal_force << " N in " << cs.active_pairs
              << " pairs; penetration " << depth << " m, predicted "
              << predicted << " m; vertical velocity "
              << body_mean(m, m.v, 2, 2) << " m/s" << std::endl;
    CHECK_CLOSE(cs.total_normal_force, weight, 0.002 * weight);
    CHECK(depth > 0.5 * predicted && depth < 2 * predicted);
    CHECK(std::abs(body_mean(m, m.v, 2, 2)) < 1e-4);
  }

  // ------------------------------------------------------------------
  // An undamped elastic cube falls onto a fixed base and bounces: no energy
  // gain (kinetic energy after at most 1% above before) and the energy
  // balance closes with the contact energy back to zero.
  /// The undamped cube (material 2) above a fixed base (material 1).
  std::string
  falling_cube_case(const std::string &name, const std::string &extra = "")
  {
    std::ostringstream s;
    s << contact_case(name, "two_bodies.geo", "0, 0, 0", 0, 1)
      << material(1, "fixed") << material(2, "free") << extra;
    return s.str();
  }

  /// Set the cube of falling_cube_case falling at @p v0 (m/s, along z).
  void
  drop_cube(FDEMModel &m, const double v0)
  {
    for (unsigned int n = 0; n < m.n_nodes; ++n)
      if (m.material[n / 4] == 2)
        m.v[3 * n + 2] = v0;
  }

  void
  elastic_bounce()
  {
    TestCase     sim(falling_cube_case("bounce"));
    auto        &m      = sim.model();
    auto        &solver = sim.solver();
    const double v0     = -5.0;
    drop_cube(m, v0);
    const double ke0       = solver.energies().kinetic;
    double       max_pairs = 0;
    // falls 5 mm in 1 ms, bounces, and flies off
    unsigned int free_steps = 0;
    while (free_steps < 200 && solver.time < 0.01)
      {
        solver.advance();
        const double n = solver.contact()->statistics_now().active_pairs;
        max_pairs      = std::max(max_pairs, n);
        free_steps     = (max_pairs > 0 && n == 0) ? free_steps + 1 : 0;
      }
    solver.check_stability();
    const auto e = solver.energies();
    std::cout << "kinetic before " << ke0 << " J, after " << e.kinetic
              << " J, strain " << e.strain << " J, joints " << e.joint_elastic
              << " J, contact " << e.contact << " J, friction " << e.friction
              << " J, up velocity " << body_mean(m, m.v, 2, 2) << " m/s, up to "
              << max_pairs << " pairs, t = " << solver.time
              << ", joint dissipated " << e.joint_dissipated << " J, damping "
              << e.damping << " J, steps " << solver.step << ", dt "
              << solver.time_step() << ", detections "
              << solver.contact()->statistics.detections << std::endl;
    CHECK(max_pairs > 0);
    CHECK(body_mean(m, m.v, 2, 2) > 0.5 * std::abs(v0)); // it bounced
    CHECK(e.kinetic <= 1.01 * ke0);
    const double total =
      e.kinetic + e.strain + e.joint_elastic + e.contact + e.friction;
    CHECK_CLOSE(total, ke0, 0.01 * ke0);
    CHECK(std::abs(e.contact) < 1e-3 * ke0);
  }

  // ------------------------------------------------------------------
  // A block on an inclined plane (gravity tilted by theta): it sticks for
  // tan(theta) < mu and slides with a = g (sin theta - mu cos theta) for
  // tan(theta) > mu (mu = tan 30 deg).
  void
  inclined_plane()
  {
    const double mu = std::tan(30 * M_PI / 180), g = 9.81;
    for (const double theta_deg : {20., 40.})
      {
        const double       th = theta_deg * M_PI / 180;
        std::ostringstream grav, s;
        grav << "0, 0, " << -g * std::cos(th);
        s << contact_case("incline_" + std::to_string(int(theta_deg)),
                          "block_on_plane.geo",
                          grav.str(),
                          1e4,
                          1)
          << material(1, "fixed") << material(2, "free");
        TestCase sim(s.str());
        auto    &m      = sim.model();
        auto    &solver = sim.solver();
        // settle under the normal part of gravity with damping, then tilt
        // gravity smoothly over 1 ms (a sudden tilt rings the block) and let
        // the block go undamped
        while (solver.time < 0.003)
          solver.advance();
        solver.set_mass_damping(0);
        const double t0 = solver.time, ramp = 0.001;
        while (solver.time < t0 + ramp)
          {
            const double r =
              0.5 * (1 - std::cos(M_PI * (solver.time - t0) / ramp));
            solver.set_gravity({{r * g * std::sin(th), 0, -g * std::cos(th)}});
            solver.advance();
          }
        solver.set_gravity({{g * std::sin(th), 0, -g * std::cos(th)}});
        // A block that starts sliding from rest creeps at mm/s, slower than
        // the vibrations of its base face, so the direction of slip (and of
        // friction) flickers; kinetic friction is measured on a block sent
        // off at 0.2 m/s.
        if (std::tan(th) > mu)
          for (unsigned int n = 0; n < m.n_nodes; ++n)
            if (m.material[n / 4] == 2)
              m.v[3 * n] += 0.2;
        while (solver.time < t0 + ramp + 0.0005)
          solver.advance();
        // least-squares slope of the block's mean velocity over the window:
        // the vibrations the start excites average out
        const double x1 = body_mean(m, m.x, 2, 0);
        double       st = 0, sv = 0, stt = 0, stv = 0, ns = 0, sN = 0, sT = 0;
        while (solver.time < t0 + ramp + 0.0065)
          {
            solver.advance();
            const double t = solver.time - t0, vx = body_mean(m, m.v, 2, 0);
            st += t;
            sv += vx;
            stt += t * t;
            stv += t * vx;
            ++ns;
            const auto cs = solver.contact()->statistics_now();
            sN += cs.total_normal_force;
            sT += cs.total_friction_force;
          }
        solver.check_stability();
        const double x2       = body_mean(m, m.x, 2, 0);
        const double a        = (ns * stv - st * sv) / (ns * stt - st * st);
        const double expected = g * (std::sin(th) - mu * std::cos(th));
        std::cout << "theta " << theta_deg << ": a = " << a
                  << " m/s^2 (Coulomb: " << std::max(0., expected) << "), slid "
                  << x2 - x1 << " m, mean normal force " << sN / ns
                  << " N (m g cos theta " << body_mass(m, 2) * g * std::cos(th)
                  << "), friction / normal " << sT / sN
                  << ", friction dissipation " << solver.energies().friction
                  << " J" << std::endl;
        if (expected < 0)
          {
            CHECK(std::abs(x2 - x1) < 1e-6);
            CHECK(std::abs(a) < 0.01 * g);
          }
        else
          {
            CHECK_CLOSE(a, expected, 0.02 * expected);
            // the work of friction is the dissipation, mu N times the slip
            const double N = body_mass(m, 2) * g * std::cos(th);
            CHECK(solver.energies().friction > 0.9 * mu * N * (x2 - x1));
            CHECK_CLOSE(sT / sN, mu, 0.01 * mu);
          }
      }
  }

  // ------------------------------------------------------------------
  // Two free bodies collide obliquely (friction active): linear and angular
  // momentum are conserved to round-off.
  void
  momentum_collision()
  {
    std::ostringstream s;
    s << contact_case("momentum", "two_bodies.geo", "0, 0, 0", 0, 1)
      << material(1) << material(2);
    TestCase sim(s.str());
    auto    &m      = sim.model();
    auto    &solver = sim.solver();
    for (unsigned int n = 0; n < m.n_nodes; ++n)
      if (m.material[n / 4] == 2)
        {
          m.v[3 * n]     = 1.5;
          m.v[3 * n + 2] = -3.0;
        }
    auto momenta = [&]() {
      std::array<double, 6> p{{0, 0, 0, 0, 0, 0}};
      for (unsigned int n = 0; n < m.n_nodes; ++n)
        {
          const double *x = &m.x[3 * n], *v = &m.v[3 * n];
          for (unsigned int d = 0; d < 3; ++d)
            p[d] += m.mass[n] * v[d];
          p[3] += m.mass[n] * (x[1] * v[2] - x[2] * v[1]);
          p[4] += m.mass[n] * (x[2] * v[0] - x[0] * v[2]);
          p[5] += m.mass[n] * (x[0] * v[1] - x[1] * v[0]);
        }
      return p;
    };
    const auto   p0     = momenta();
    unsigned int active = 0;
    while (solver.time < 0.004)
      {
        solver.advance();
        active =
          std::max(active, solver.contact()->statistics_now().active_pairs);
      }
    const auto   p1    = momenta();
    const double scale = std::abs(p0[2]);
    std::cout << "momentum before " << p0[0] << ' ' << p0[1] << ' ' << p0[2]
              << ", after " << p1[0] << ' ' << p1[1] << ' ' << p1[2]
              << "; up to " << active << " pairs; friction dissipation "
              << solver.energies().friction << " J" << std::endl;
    CHECK(active > 0);
    for (unsigned int d = 0; d < 6; ++d)
      CHECK_CLOSE(p1[d], p0[d], 1e-10 * scale);
    CHECK(solver.energies().friction >= 0);
  }

  // ------------------------------------------------------------------
  // A cube cut in two by broken joints and compressed: the crack closes and
  // carries the load through contact; the stress on both sides and in the
  // tets at the crack equals the applied pressure within 5%.
  /// The split cube (broken joints at z = 0.5) on rollers, its top
  /// pressed by q: the case of closed_crack and mass_scaling.
  std::string
  pressed_crack_case(const double q, const std::string &name, bool scaled)
  {
    std::ostringstream pressure, s;
    pressure << "0; 0; -" << q << "*min(1, t/0.002)";
    s << contact_case(name, "split_cube.geo", "0, 0, 0", 8000, 0.005)
      << material(1) << material(2)
      << prm_blocks::boundary_conditions(
           prm_blocks::fixed(0, 1, "z") + prm_blocks::fixed(1, 3, "y") +
           prm_blocks::fixed(2, 4, "x") +
           prm_blocks::bc(3, 2, "traction", pressure.str()));
    if (scaled) // a smaller fraction of the larger step (see mass_scaling)
      s << scaled_masses;
    return s.str();
  }

  void
  closed_crack()
  {
    const double q = 10e6;
    TestCase     sim(pressed_crack_case(q, "crack", false));
    auto        &m      = sim.model();
    auto        &solver = sim.solver();
    while (solver.time < 0.005)
      solver.advance();
    solver.check_stability();
    double            worst = 0, worst_away = 0, mean_crack = 0;
    double            side_mean[2]  = {0, 0};
    unsigned int      side_count[2] = {0, 0};
    unsigned int      n_crack       = 0;
    std::vector<bool> at_crack(m.n_tets, false);
    for (unsigned int j = 0; j < m.n_joints; ++j)
      if (m.joint_state[j] == FailureMode::pre_existing)
        at_crack[m.joint_tets[2 * j]] = at_crack[m.joint_tets[2 * j + 1]] =
          true;
    for (unsigned int t = 0; t < m.n_tets; ++t)
      {
        const double szz = solver.stress(t)[8];
        (at_crack[t] ? worst : worst_away) =
          std::max(at_crack[t] ? worst : worst_away, std::abs(szz + q));
        side_mean[m.material[t] - 1] += at_crack[t] ? szz : 0;
        side_count[m.material[t] - 1] += at_crack[t];
        if (at_crack[t])
          {
            mean_crack += szz;
            ++n_crack;
          }
      }
    mean_crack /= n_crack;
    const auto cs = solver.contact()->statistics_now();
    std::cout << "sigma_zz at the crack " << mean_crack << " (applied " << -q
              << "), sides " << side_mean[0] / side_count[0] << " "
              << side_mean[1] / side_count[1]
              << ", worst tet error at the crack " << worst / q * 100
              << "%, away " << worst_away / q * 100 << "%, contact force "
              << cs.total_normal_force << " N in " << cs.active_pairs
              << " pairs, " << n_crack << " tets at the crack" << std::endl;
    CHECK(n_crack > 20);
    // the two faces of the crack carry the load alike, and the crack adds
    // no stress concentration beyond the discretisation's scatter
    CHECK_CLOSE(side_mean[0] / side_count[0], -q, 0.05 * q);
    CHECK_CLOSE(side_mean[1] / side_count[1], -q, 0.05 * q);
    CHECK_CLOSE(side_mean[0] / side_count[0],
                side_mean[1] / side_count[1],
                0.05 * q);
    CHECK(worst < worst_away + 0.05 * q);
    CHECK_CLOSE(cs.total_normal_force, q * 1.0, 0.01 * q);
  }

  // Selective mass scaling (mechanics/mass scaling): the step is the tets'
  // and joints' alone, the nodes of the faces that can touch (the crack's
  // and the free faces of the tets in contact pairs) get the mass their
  // contact stiffness needs at that step, and nothing else does.
  // 1. The pressed crack reaches the same quasi-static state as without
  //    it, in fewer steps, and its energy balance closes. (The contact's
  //    energy error grows as dt^2 with the step: 0.8% of the boundary work
  //    at the safety factor 0.5, 0.17% at 0.25, which the scaled run uses.)
  // 2. The undamped cube falling onto the base: its bottom nodes get their
  //    mass while it moves, with its momentum kept; the kinetic energy that
  //    costs is damping work, and the balance closes with it (0.9% at the
  //    safety factor 0.5, from the contact at the 6x larger step).
  void
  mass_scaling()
  {
    const double q = 10e6;
    TestCase     plain(pressed_crack_case(q, "mass_plain", false));
    TestCase     scaled(pressed_crack_case(q, "mass_scaled", true));
    auto        &sp = plain.solver(), &ss = scaled.solver();
    const auto  &m = scaled.model();
    std::cout << "step " << sp.time_step() << " s without, " << ss.time_step()
              << " s with mass scaling" << std::endl;
    CHECK(ss.time_step() > 2 * sp.time_step());
    CHECK(ss.added_mass_fraction() == 0); // nothing can touch yet
    for (auto *s : {&sp, &ss})
      while (s->time < 0.005)
        s->advance();
    sp.check_stability();
    ss.check_stability();

    // mass only at the nodes of free faces of contact candidates
    std::vector<bool> candidate(m.n_tets, false), on_free_face(m.n_nodes);
    for (const auto &pr : ss.contact()->candidates())
      candidate[pr[0]] = candidate[pr[1]] = true;
    for (unsigned int t = 0; t < m.n_tets; ++t)
      for (unsigned int o = 0; o < 4; ++o)
        {
          const int code = m.face_joint[4 * t + o];
          if (candidate[t] &&
              (code < 0 || m.joint_state[code >> 1] != FailureMode::intact))
            for (const unsigned int i : tet_face[o])
              on_free_face[4 * t + i] = true;
        }
    unsigned int heavier = 0, misplaced = 0;
    for (unsigned int n = 0; n < m.n_nodes; ++n)
      if (ss.dynamic_mass()[n] > m.mass[n])
        {
          ++heavier;
          misplaced += !on_free_face[n];
        }
    const double fraction = ss.added_mass_fraction();
    std::cout << heavier << " of " << m.n_nodes << " nodes heavier, added "
              << 100 * fraction << "% of the mass, " << misplaced
              << " away from a free face; steps " << sp.step << " / " << ss.step
              << std::endl;
    CHECK(heavier > 0 && misplaced == 0);
    CHECK(fraction > 0 && fraction < 1);
    // every node's own limit with its mass and its faces' contact
    // stiffness holds the step over the safety factor (0.25 here), the
    // heavier ones exactly: the closed-form inverse of the damped limit
    const double dc     = ss.time_step() / 0.25;
    double       lowest = 1e300, worst_heavy = 0;
    for (unsigned int n = 0; n < m.n_nodes; ++n)
      {
        lowest = std::min(lowest, ss.node_stable_step(n));
        if (ss.dynamic_mass()[n] > m.mass[n])
          worst_heavy =
            std::max(worst_heavy, std::abs(ss.node_stable_step(n) / dc - 1));
      }
    std::cout << "smallest node limit " << lowest / dc
              << " of step / safety; heavier nodes off it by " << worst_heavy
              << std::endl;
    CHECK(lowest >= dc * (1 - 1e-12));
    CHECK(worst_heavy < 1e-12);

    // the same quasi-static state: stresses and the contact force
    double worst = 0;
    for (unsigned int t = 0; t < m.n_tets; ++t)
      worst = std::max(worst, std::abs(ss.stress(t)[8] - sp.stress(t)[8]));
    const auto cs = ss.contact()->statistics_now();
    std::cout << "largest sigma_zz difference " << worst / q * 100
              << "% of q, contact force " << cs.total_normal_force << " N"
              << std::endl;
    CHECK(worst < 0.01 * q);
    CHECK_CLOSE(cs.total_normal_force, q * 1.0, 0.01 * q);
    for (auto *s : {&sp, &ss})
      {
        const Energies e       = s->energies();
        const double   balance = energy_sum(e) - e.boundary_work;
        std::cout << "energy balance " << balance << " J of " << e.boundary_work
                  << " J boundary work" << std::endl;
        CHECK(std::abs(balance) < 5e-3 * e.boundary_work);
      }

    // 2. the falling cube
    TestCase     bounce(falling_cube_case("mass_bounce", scaled_masses));
    auto        &mb = bounce.model();
    auto        &sb = bounce.solver();
    const double v0 = -5.0;
    drop_cube(mb, v0);
    const double ke0 = sb.energies().kinetic;
    double       p0  = 0;
    for (unsigned int n = 0; n < mb.n_nodes; ++n)
      p0 += mb.mass[n] * mb.v[3 * n + 2];
    while (sb.added_mass_fraction() == 0 && sb.time < 0.01)
      sb.advance();
    double p1 = 0; // before the base pushes: the momentum kept
    for (unsigned int n = 0; n < mb.n_nodes; ++n)
      p1 += sb.dynamic_mass()[n] * mb.v[3 * n + 2];
    const double lost = sb.energies().damping;
    for (unsigned int i = 0; i < 2000; ++i)
      sb.advance();
    sb.check_stability();
    const Energies e = sb.energies();
    std::cout << "falling cube: " << 100 * sb.added_mass_fraction()
              << "% added at t = " << sb.time << " s, momentum " << p0 << " -> "
              << p1 << ", kinetic energy taken " << lost << " J of " << ke0
              << " J; kinetic " << e.kinetic << ", strain " << e.strain
              << ", joints " << e.joint_elastic << " (dissipated "
              << e.joint_dissipated << "), contact " << e.contact
              << ", friction " << e.friction << ", damping " << e.damping
              << " J" << std::endl;
    CHECK(lost > 1e-3 * ke0);
    CHECK_CLOSE(p1, p0, 1e-9 * std::abs(p0));
    CHECK_CLOSE(energy_sum(e), ke0, 5e-3 * ke0);
  }

  // A material with motion = velocity is a rigid platen: its nodes follow the
  // prescribed velocity exactly, and it pushes a free block ahead of it
  // through contact without passing through it.
  void
  platen_velocity()
  {
    const double       v = 0.5, t_end = 0.002;
    std::ostringstream s;
    s << contact_case("platen", "block_on_plane.geo", "0, 0, 0", 0, t_end)
      << material(1, "velocity", "  set velocity = 0; 0; 0.5\n") << material(2);
    TestCase sim(s.str());
    auto    &m      = sim.model();
    auto    &solver = sim.solver();
    while (solver.time < t_end)
      solver.advance();
    solver.check_stability();
    double platen_error = 0, lowest_block = 1e300;
    for (unsigned int n = 0; n < m.n_nodes; ++n)
      if (m.material[n / 4] == 1)
        {
          platen_error = std::max(platen_error,
                                  std::abs(m.x[3 * n + 2] - m.X0[3 * n + 2] -
                                           v * solver.time));
          platen_error =
            std::max(platen_error, std::abs(m.x[3 * n] - m.X0[3 * n]));
        }
      else
        lowest_block = std::min(lowest_block, m.x[3 * n + 2]);
    const double platen_top = 0.25 + v * solver.time;
    std::cout << "platen moved " << v * solver.time << " m (node error "
              << platen_error << " m); block mean velocity "
              << body_mean(m, m.v, 2, 2) << " m/s; block bottom "
              << lowest_block - platen_top << " m from the platen top"
              << std::endl;
    CHECK(platen_error < 1e-12);
    CHECK(body_mean(m, m.v, 2, 2) > 0.5 * v);
    CHECK(lowest_block > platen_top - 1e-5);
  }
} // namespace

int
main(int argc, char **argv)
{
  // the runs of a case are runs on parts, which speak MPI (one process)
  dealii::Utilities::MPI::MPI_InitFinalize           mpi(argc, argv, 1);
  const std::map<std::string, std::function<void()>> tests = {
    {"potential_volume_integral", potential_volume_integral},
    {"detection_brute_force", detection_brute_force},
    {"incremental_bonds", incremental_bonds},
    {"broken_face_inside_a_body", broken_face_inside_a_body},
    {"compressive_break_hand_over", compressive_break_hand_over},
    {"closed_loop_work", closed_loop_work},
    {"block_at_rest", block_at_rest},
    {"elastic_bounce", elastic_bounce},
    {"inclined_plane", inclined_plane},
    {"momentum_collision", momentum_collision},
    {"closed_crack", closed_crack},
    {"mass_scaling", mass_scaling},
    {"platen_velocity", platen_velocity}};
  return run_tests(tests, argc, argv);
}
