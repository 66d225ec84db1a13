#include <fdem/contact/contact_solver.h>
#include <fdem/contact/friction.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <omp.h>

namespace fdem
{
  namespace
  {
    /// Sum of f(i) for i in [0, n) in fixed blocks: the same for any number
    /// of threads.
    template <typename F>
    double
    block_sum(const int n, const int block, std::vector<double> &buffer, F f)
    {
      const int nb = (n + block - 1) / block;
      buffer.assign(nb, 0.);
#pragma omp parallel for schedule(static)
      for (int b = 0; b < nb; ++b)
        {
          double s = 0;
          for (int i = b * block; i < std::min(n, (b + 1) * block); ++i)
            s += f(i);
          buffer[b] = s;
        }
      double s = 0;
      for (const double v : buffer)
        s += v;
      return s;
    }

  } // namespace

  ContactSolver::ContactSolver(
    const FDEMModel                                &model,
    const Parameters::Contact                      &prm,
    const std::vector<Parameters::ContactMaterial> &materials,
    const std::vector<double>                      &joint_penalty)
  {
    const unsigned int nm = materials.size();
    n_materials           = nm;
    normal_penalty.resize(nm * nm);
    tangential_penalty.resize(nm * nm);
    friction.resize(nm * nm);
    fracture_penalty = joint_penalty;
    for (unsigned int a = 0; a < nm; ++a)
      for (unsigned int b = 0; b < nm; ++b)
        {
          const auto &ma = materials[a], &mb = materials[b];
          normal_penalty[a * nm + b] =
            std::min(ma.normal_contact_penalty, mb.normal_contact_penalty);
          tangential_penalty[a * nm + b] =
            std::min(ma.tangential_contact_penalty,
                     mb.tangential_contact_penalty);
          friction[a * nm + b] = std::tan(
            std::min(ma.fracture_friction_angle, mb.fracture_friction_angle) *
            M_PI / 180.);
        }
    search_buffer = prm.search_buffer;
    if (!(search_buffer > 0))
      {
        double sum = 0;
        for (unsigned int t = 0; t < model.n_tets; ++t)
          {
            const double *x = &model.X0[12 * t];
            for (unsigned int a = 0; a < 4; ++a)
              for (unsigned int b = a + 1; b < 4; ++b)
                sum += norm(sub(x + 3 * b, x + 3 * a));
          }
        search_buffer = 0.2 * sum / (6. * std::max(1u, model.n_tets));
      }
    x_detect.assign(3 * model.n_nodes, 0.);
  }

  double
  ContactSolver::face_stiffness(const FDEMModel   &model,
                                const unsigned int t,
                                const unsigned int o) const
  {
    // Contact on a face of area A: a penetration d puts the face at
    // potential 4 d / H in the other tet and that tet's face at 4 d / H
    // in this one (H = 3 V / A: the height over the face), so the
    // normal stiffness is about 8 p A / H, a third on each face node.
    const unsigned int m = model.material[t];
    const double       p = normal_penalty[m * n_materials + m];
    const double A = 0.5 * norm(outward_face_normal(&model.X0[12 * t], o));
    const double H = 3 * model.volume0[t] / A;
    return 8 * p * A / H / 3.;
  }

  void
  ContactSolver::add_stiffness(const FDEMModel     &model,
                               std::vector<double> &omega2) const
  {
    // counted twice for the motion of the other tet; any face may come
    // into contact once its joint breaks
    for (unsigned int t = 0; t < model.n_tets; ++t)
      for (unsigned int o = 0; o < 4; ++o)
        {
          const double kc = face_stiffness(model, t, o);
          for (const unsigned int i : tet_face[o])
            omega2[4 * t + i] += 2 * kc / model.mass[4 * t + i];
        }
  }

  void
  ContactSolver::add_forces(FDEMModel &model, const double dt, const bool broke)
  {
    const bool shared = partition && partition->distributed();
    bool       redo   = broke || statistics.detections == 0;
    if (!redo)
      {
        // has a node of a taking-part tet moved more than half the buffer?
        // (with processes: each its own tets, then the largest of all)
        const int    n     = active_tets.size();
        const double limit = 0.25 * search_buffer * search_buffer;
        double       worst = 0;
#pragma omp parallel for schedule(static) reduction(max : worst)
        for (int i = 0; i < n; ++i)
          {
            if (shared && !partition->owns_tet(active_tets[i]))
              continue;
            const double *x = &model.x[12 * active_tets[i]];
            const double *y = &x_detect[12 * active_tets[i]];
            for (unsigned int k = 0; k < 4; ++k)
              {
                const double d0 = x[3 * k] - y[3 * k],
                             d1 = x[3 * k + 1] - y[3 * k + 1],
                             d2 = x[3 * k + 2] - y[3 * k + 2];
                worst           = std::max(worst, d0 * d0 + d1 * d1 + d2 * d2);
              }
          }
        if (shared)
          worst = partition->max(worst);
        redo = worst > limit;
      }
    if (redo)
      {
        if (shared)
          partition->synchronize_nodes(model);
        detect(model);
      }

    const int          np = pairs.size();
    const unsigned int nm = n_materials;
    const double      *x  = model.x.data();
    const double      *v  = model.v.data();
#pragma omp parallel for schedule(dynamic, 64)
    for (int p = 0; p < np; ++p)
      {
        const auto             a = pairs[p][0], b = pairs[p][1];
        const auto             mp = model.material[a] * nm + model.material[b];
        const PotentialContact c =
          potential_contact(x + 12 * a,
                            x + 12 * b,
                            normal_penalty[mp] * penalty_scale[p]);
        double *h = &history[3 * p];
        if (!c.touching)
          {
            pair_active[p] = 0;
            h[0] = h[1] = h[2] = 0; // separated: the history is dropped
            continue;
          }
        pair_active[p] = 1;
        std::copy(c.fa, c.fa + 12, &pair_force[24 * p]);
        std::copy(c.fb, c.fb + 12, &pair_force[24 * p + 12]);
        std::copy(c.la, c.la + 4, &pair_weights[8 * p]);
        std::copy(c.lb, c.lb + 4, &pair_weights[8 * p + 4]);

        // Friction, eq 6-8: the history turned into the current tangent
        // plane, the trial force from the tangential slip increment, capped
        // by Coulomb.
        const double fn = norm(c.force);
        Vec3         n;
        for (unsigned int d = 0; d < 3; ++d)
          n[d] = c.force[d] / fn;
        Vec3 vrel = {{0, 0, 0}};
        for (unsigned int i = 0; i < 4; ++i)
          for (unsigned int d = 0; d < 3; ++d)
            vrel[d] +=
              c.la[i] * v[12 * a + 3 * i + d] - c.lb[i] * v[12 * b + 3 * i + d];
        const double k = tangential_penalty[mp] * c.area;
        coulomb_friction(h, n, vrel, k, dt, friction[mp] * fn);
        std::copy(h, h + 3, &pair_friction[3 * p]);
        spring[p] = k;
      }

    // Each taking-part tet gathers the forces of its pairs.
    double   *f  = model.f.data();
    const int na = active_tets.size();
#pragma omp parallel for schedule(static)
    for (int i = 0; i < na; ++i)
      {
        const auto t = active_tets[i];
        for (auto e = tet_offset[t]; e < tet_offset[t + 1]; ++e)
          {
            const auto p = tet_entries[e] >> 1, side = tet_entries[e] & 1;
            if (!pair_active[p])
              continue;
            const double *fp   = &pair_force[24 * p + 12 * side];
            const double *w    = &pair_weights[8 * p + 4 * side];
            const double *ft   = &pair_friction[3 * p];
            const double  sign = side == 0 ? 1. : -1.;
            for (unsigned int k = 0; k < 4; ++k)
              for (unsigned int d = 0; d < 3; ++d)
                f[12 * t + 3 * k + d] += fp[3 * k + d] + sign * w[k] * ft[d];
          }
      }
    // First half of the work of this step's forces: with v(t - dt/2).
    finish_step(model, dt);
  }

  void
  ContactSolver::collect_pair_tets()
  {
    pair_tets.clear();
    for (const auto &pr : pairs)
      pair_tets.insert(pair_tets.end(), pr.begin(), pr.end());
    std::sort(pair_tets.begin(), pair_tets.end());
    pair_tets.erase(std::unique(pair_tets.begin(), pair_tets.end()),
                    pair_tets.end());
  }

  void
  ContactSolver::synchronize_pairs(FDEMModel &model) const
  {
    if (partition && partition->distributed())
      partition->synchronize_tets(model, pair_tets);
  }

  void
  ContactSolver::finish_step(const FDEMModel &model, const double dt)
  {
    // Called twice per step, with v(t - dt/2) and v(t + dt/2): the
    // trapezoidal work of the contact forces over the step, dt/2 each.
    const int     np = pairs.size();
    const double *v  = model.v.data();
    normal_work +=
      0.5 * dt * block_sum(np, block_size, block_sum_buffer, [&](int p) {
        if (!pair_active[p])
          return 0.;
        const auto a = pairs[p][0], b = pairs[p][1];
        double     w = 0;
        for (unsigned int i = 0; i < 12; ++i)
          w += pair_force[24 * p + i] * v[12 * a + i] +
               pair_force[24 * p + 12 + i] * v[12 * b + i];
        return w;
      });
    friction_work +=
      0.5 * dt * block_sum(np, block_size, block_sum_buffer, [&](int p) {
        if (!pair_active[p])
          return 0.;
        const auto    a = pairs[p][0], b = pairs[p][1];
        const double *w = &pair_weights[8 * p];
        double        s = 0;
        for (unsigned int d = 0; d < 3; ++d)
          {
            double vr = 0;
            for (unsigned int i = 0; i < 4; ++i)
              vr +=
                w[i] * v[12 * a + 3 * i + d] - w[4 + i] * v[12 * b + 3 * i + d];
            s += pair_friction[3 * p + d] * vr;
          }
        return s;
      });
  }

  double
  ContactSolver::friction_dissipation() const
  {
    double stored = 0;
    for (std::size_t p = 0; p < pairs.size(); ++p)
      if (pair_active[p] && spring[p] > 0)
        {
          const double *h = &history[3 * p];
          stored += 0.5 * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]) / spring[p];
        }
    return -friction_work - stored;
  }

  void
  ContactSolver::normal_force_across_joints(const FDEMModel     &model,
                                            std::vector<double> &force) const
  {
    force.assign(model.n_joints, 0.);
    for (std::size_t p = 0; p < pairs.size(); ++p)
      if (pair_active[p])
        {
          const int j = shared_joint(model, pairs[p][0], pairs[p][1]);
          if (j < 0 || model.joint_state[j] == FailureMode::intact)
            continue;
          Vec3 fa = {{0, 0, 0}};
          for (unsigned int i = 0; i < 4; ++i)
            for (unsigned int d = 0; d < 3; ++d)
              fa[d] += pair_force[24 * p + 3 * i + d];
          force[j] = norm(fa);
        }
  }

  ContactStatistics
  ContactSolver::statistics_now() const
  {
    unsigned int active = 0;
    double       sum = 0, friction_sum = 0;
    for (std::size_t p = 0; p < pairs.size(); ++p)
      if (pair_active[p])
        {
          ++active;
          Vec3 fa = {{0, 0, 0}};
          for (unsigned int i = 0; i < 4; ++i)
            for (unsigned int d = 0; d < 3; ++d)
              fa[d] += pair_force[24 * p + 3 * i + d];
          sum += norm(fa);
          const double *ft = &pair_friction[3 * p];
          friction_sum +=
            std::sqrt(ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2]);
        }
    ContactStatistics s    = statistics;
    s.active_pairs         = active;
    s.total_normal_force   = sum;
    s.total_friction_force = friction_sum;
    return s;
  }

  void
  ContactSolver::state(Checkpoint &c)
  {
    c.item("contact.bond_root", bond_root);
    c.item("contact.bonds_broken", bonds_broken);
    c.item("contact.active_tets", active_tets);
    c.item("contact.x_detect", x_detect);
    c.item("contact.pairs", pairs);
    if (c.reading())
      collect_pair_tets();
    c.item("contact.penalty_scale", penalty_scale);
    c.item("contact.history", history);
    c.item("contact.spring", spring);
    c.item("contact.pair_force", pair_force);
    c.item("contact.pair_friction", pair_friction);
    c.item("contact.pair_weights", pair_weights);
    c.item("contact.pair_active", pair_active);
    c.item("contact.tet_offset", tet_offset);
    c.item("contact.tet_entries", tet_entries);
    c.item("contact.normal_work", normal_work);
    c.item("contact.friction_work", friction_work);
    c.item("contact.candidate_pairs", statistics.candidate_pairs);
    c.item("contact.active_pairs", statistics.active_pairs);
    std::uint64_t detections = statistics.detections;
    c.item("contact.detections", detections);
    statistics.detections = detections;
    c.item("contact.total_normal_force", statistics.total_normal_force);
    c.item("contact.total_friction_force", statistics.total_friction_force);
  }
} // namespace fdem
