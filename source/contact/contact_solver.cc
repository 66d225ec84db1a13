#include <fdem/base/exceptions.h>
#include <fdem/contact/contact_solver.h>
#include <fdem/contact/friction.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <omp.h>

namespace fdem
{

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
    search_buffer = prm.search_buffer; // (0: set_partition finds it)
    buffer_given  = search_buffer > 0;
    n_tets = model.n_tets;
    // the nodes of each mesh vertex, for the bonds
    vertex_nodes = model.vertex_nodes();
    n_tet_blocks = (model.n_tets + Partition::block - 1) / Partition::block;
    normal_block_work.assign(n_tet_blocks, 0.);
    friction_block_work.assign(n_tet_blocks, 0.);
    assign_pairs();
  }

  void
  ContactSolver::set_partition(const FDEMModel &model, const Partition &P)
  {
    partition    = &P;
    n_tet_blocks = P.n_blocks();
    normal_block_work.assign(n_tet_blocks, 0.);
    friction_block_work.assign(n_tet_blocks, 0.);
    if (!buffer_given)
      {
        // the whole mesh's sum of edge lengths in tet order
        const double sum      = P.sum_in_process_order(1, [&](double *s) {
          for (unsigned int t = P.tet_begin; t < P.tet_end; ++t)
            {
              const double *x = &model.X0[12 * t];
              for (unsigned int a = 0; a < 4; ++a)
                for (unsigned int b = a + 1; b < 4; ++b)
                  s[0] += norm(sub(x + 3 * b, x + 3 * a));
            }
        })[0];
        const double n_global = P.tet_range.back();
        search_buffer         = 0.2 * sum / (6. * std::max(1., n_global));
      }
    assign_pairs();
  }

  void
  ContactSolver::assign_pairs()
  {
    const std::size_t  np = pairs.size();
    constexpr unsigned B  = Partition::block;
    block_pairs.assign(n_tet_blocks + 1, np);
    for (std::size_t p = np; p-- > 0;)
      block_pairs[pairs[p][0] / B] = p;
    for (unsigned int g = n_tet_blocks; g-- > 0;)
      block_pairs[g] = std::min(block_pairs[g], block_pairs[g + 1]);
    own_first  = 0;
    own_last   = np;
    pair_range = {0, static_cast<unsigned int>(np)};
    pair_halo  = Partition::Halo();
    if (!partition || !partition->distributed())
      return;
    const Partition &P    = *partition;
    const auto       from = [&](const unsigned int t) {
      return static_cast<std::size_t>(
        std::lower_bound(pairs.begin(),
                         pairs.end(),
                         std::array<std::uint32_t, 2>{{t, 0}}) -
        pairs.begin());
    };
    own_first = from(P.global_begin());
    own_last  = from(P.global_end());
    // the halo of the pairs between two processes: per other process this
    // process's tets of them and the other's, in the order of their global
    // ids on both sides, as slots
    std::vector<std::vector<std::uint32_t>> send(P.n_ranks), receive(P.n_ranks);
    for (const auto &p : pairs)
      {
        const bool mine_a = P.owns_global(p[0]), mine_b = P.owns_global(p[1]);
        if (mine_a == mine_b)
          continue;
        const std::uint32_t mine  = mine_a ? p[0] : p[1],
                            other = mine_a ? p[1] : p[0];
        const unsigned int r      = P.global_owner(other);
        send[r].push_back(mine);
        receive[r].push_back(other);
      }
    pair_halo.per_item = 24;
    pair_halo.tag      = 12;
    pair_halo.comm     = P.comm;
    for (unsigned int r = 0; r < P.n_ranks; ++r)
      {
        if (send[r].empty())
          continue;
        for (auto *list : {&send[r], &receive[r]})
          {
            std::sort(list->begin(), list->end());
            list->erase(std::unique(list->begin(), list->end()), list->end());
            for (auto &t : *list)
              t = slot_of(t);
          }
        pair_halo.add(r, std::move(send[r]), std::move(receive[r]));
      }
    // every process's number of owned pairs: the stretches of the list
    const std::vector<double> counts =
      P.all_gather({static_cast<double>(own_last - own_first)});
    pair_range.assign(P.n_ranks + 1, 0);
    for (unsigned int r = 0; r < P.n_ranks; ++r)
      pair_range[r + 1] = pair_range[r] + static_cast<unsigned int>(counts[r]);
  }

  std::uint32_t
  ContactSolver::slot_of(const std::uint32_t g) const
  {
    if (const int t = partition->local_tet(g); t >= 0)
      return t;
    const auto it = std::lower_bound(far_gid.begin(), far_gid.end(), g);
    if (it == far_gid.end() || *it != g)
      throw std::logic_error("ContactSolver: tet " + std::to_string(g) +
                             " of a pair is neither in the part nor "
                             "received");
    return n_tets + static_cast<std::uint32_t>(it - far_gid.begin());
  }

  void
  ContactSolver::find_pair_slots()
  {
    pair_slots.resize(pairs.size());
    for (std::size_t p = 0; p < pairs.size(); ++p)
      pair_slots[p] = {{slot_of(pairs[p][0]), slot_of(pairs[p][1])}};
  }

  void
  ContactSolver::fetch_pair_tets(FDEMModel &model)
  {
    // ask each owner for its tets of the pairs held here, in increasing
    // order; it sends them as at a detection
    const Partition                        &P = *partition;
    std::vector<std::vector<std::uint32_t>> ask(P.n_ranks);
    for (const auto &p : pairs)
      for (const auto g : p)
        if (const unsigned int r = P.global_owner(g); r != P.rank)
          ask[r].push_back(g);
    for (auto &list : ask)
      {
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
      }
    const auto asked = P.all_to_all(ask, 18, "the contact's resume");
    std::vector<std::vector<std::uint32_t>> send(P.n_ranks);
    for (unsigned int r = 0; r < P.n_ranks; ++r)
      for (const auto g : asked[r])
        {
          const int t = P.local_tet(g);
          if (t < 0 || !P.owns_tet(t))
            throw std::logic_error("ContactSolver: asked for a tet of "
                                   "another process");
          send[r].push_back(t);
        }
    send_tets(send, model);
  }

  void
  ContactSolver::build_tet_map()
  {
    // CSR map of this process's tets -> pair entries (2 p + side), in pair
    // order
    const bool shared = partition && partition->distributed();
    map_first         = shared ? partition->tet_begin : 0;
    const unsigned int n_map =
      (shared ? partition->tet_end : n_tets) - map_first;
    const auto here = [&](const std::uint32_t t) {
      return t >= map_first && t - map_first < n_map;
    };
    const std::size_t np = pairs.size();
    tet_offset.assign(n_map + 1, 0);
    for (const auto &p : pair_slots)
      for (const auto t : p)
        if (here(t))
          ++tet_offset[t - map_first + 1];
    for (unsigned int t = 0; t < n_map; ++t)
      tet_offset[t + 1] += tet_offset[t];
    tet_entries.resize(tet_offset[n_map]);
    std::vector<std::uint32_t> fill(tet_offset.begin(), tet_offset.end() - 1);
    for (std::size_t p = 0; p < np; ++p)
      for (unsigned int side = 0; side < 2; ++side)
        if (here(pair_slots[p][side]))
          tet_entries[fill[pair_slots[p][side] - map_first]++] = 2 * p + side;
  }

  void
  ContactSolver::block_values(const unsigned int b0,
                              const unsigned int b1,
                              double            *out,
                              const unsigned int stride) const
  {
    for (unsigned int g = b0; g < b1; ++g)
      {
        double *o     = out + stride * (g - b0);
        o[0]          = normal_block_work[g];
        o[1]          = friction_block_work[g];
        double stored = 0, active = 0, normal = 0, friction = 0;
        // the block's pairs (sorted by tet a), in pair order
        for (std::size_t p = block_pairs[g]; p < block_pairs[g + 1]; ++p)
          if (pair_active[p])
            {
              const double *h = &history[3 * p];
              if (spring[p] > 0)
                stored +=
                  0.5 * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]) / spring[p];
              ++active;
              Vec3 fa = {{0, 0, 0}};
              for (unsigned int i = 0; i < 4; ++i)
                for (unsigned int d = 0; d < 3; ++d)
                  fa[d] += pair_force[24 * p + 3 * i + d];
              normal += norm(fa);
              const double *ft = &pair_friction[3 * p];
              friction +=
                std::sqrt(ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2]);
            }
        o[2] = stored;
        o[3] = active;
        o[4] = normal;
        o[5] = friction;
      }
  }

  ContactSolver::Totals
  ContactSolver::totals(const double *v, const unsigned int stride) const
  {
    // each in block order (the same for any number of processes)
    Totals t;
    double normal_work = 0, friction_work = 0, stored = 0;
    double active        = 0;
    auto  &s             = t.statistics;
    s                    = statistics;
    s.total_normal_force = s.total_friction_force = 0;
    for (unsigned int g = 0; g < n_tet_blocks; ++g)
      {
        const double *o = v + stride * g;
        normal_work += o[0];
        friction_work += o[1];
        stored += o[2];
        active += o[3];
        s.total_normal_force += o[4];
        s.total_friction_force += o[5];
      }
    s.active_pairs         = static_cast<unsigned int>(active);
    t.normal_energy        = -normal_work;
    t.friction_dissipation = -friction_work - stored;
    return t;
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
            const double *x = &model.x[12 * active_tets[i]];
            const double *y = &x_detect[12 * i];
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
      detect(model);

    // the pairs held here: all with one process, else those with a tet of
    // this process's
    const int          np = pairs.size();
    const unsigned int nm = n_materials;
#pragma omp parallel for schedule(dynamic, 64)
    for (int i = 0; i < np; ++i)
      {
        const int     p = i;
        const auto    a = pair_slots[p][0], b = pair_slots[p][1];
        const auto    mp = material_of(model, a) * nm + material_of(model, b);
        const double *va = velocity(model, a), *vb = velocity(model, b);
        const PotentialContact c =
          potential_contact(position(model, a),
                            position(model, b),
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
            vrel[d] += c.la[i] * va[3 * i + d] - c.lb[i] * vb[3 * i + d];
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
        const auto k = t - map_first;
        for (auto e = tet_offset[k]; e < tet_offset[k + 1]; ++e)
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
  ContactSolver::synchronize_pairs(FDEMModel &model)
  {
    if (!partition || !partition->distributed())
      return;
    // (slots: a tet of the model or a far tet)
    const auto at = [&](const std::uint32_t s) {
      return s < n_tets ? std::make_pair(&model.x[12 * s], &model.v[12 * s]) :
                          std::make_pair(&far_x[12 * (s - n_tets)],
                                         &far_v[12 * (s - n_tets)]);
    };
    pair_halo.start(
      [&](const std::uint32_t s, double *p) {
        const auto [x, v] = at(s);
        std::copy_n(x, 12, p);
        std::copy_n(v, 12, p + 12);
      },
      "the contact's exchange");
    pair_halo.finish(
      [&](const std::uint32_t s, const double *p) {
        const auto [x, v] = at(s);
        std::copy_n(p, 12, x);
        std::copy_n(p + 12, 12, v);
      },
      "the contact's exchange");
  }

  void
  ContactSolver::finish_step(const FDEMModel &model, const double dt)
  {
    // Called twice per step, with v(t - dt/2) and v(t + dt/2): the
    // trapezoidal work of the contact forces over the step, dt/2 each, per
    // block of tets (this process's blocks: the pairs it owns).
    const bool shared = partition && partition->distributed();
    const int  g0     = shared ? partition->block_begin() : 0;
    const int  g1 =
      shared ? partition->block_end() : static_cast<int>(n_tet_blocks);
#pragma omp parallel for schedule(dynamic, 16)
    for (int g = g0; g < g1; ++g)
      {
        if (block_pairs[g] == block_pairs[g + 1])
          continue;
        double normal = 0, tangential = 0;
        for (auto p = block_pairs[g]; p < block_pairs[g + 1]; ++p)
          {
            if (!pair_active[p])
              continue;
            const double *va = velocity(model, pair_slots[p][0]),
                         *vb = velocity(model, pair_slots[p][1]);
            const double *fp = &pair_force[24 * p];
            double        w  = 0;
            for (unsigned int i = 0; i < 12; ++i)
              w += fp[i] * va[i] + fp[12 + i] * vb[i];
            normal += w;
            const double *lw = &pair_weights[8 * p];
            double        s  = 0;
            for (unsigned int d = 0; d < 3; ++d)
              {
                double vr = 0;
                for (unsigned int i = 0; i < 4; ++i)
                  vr += lw[i] * va[3 * i + d] - lw[4 + i] * vb[3 * i + d];
                s += pair_friction[3 * p + d] * vr;
              }
            tangential += s;
          }
        normal_block_work[g] += 0.5 * dt * normal;
        friction_block_work[g] += 0.5 * dt * tangential;
      }
  }

  void
  ContactSolver::normal_force_across_joints(const FDEMModel     &model,
                                            std::vector<double> &force) const
  {
    // each process its own pairs (one stretch of the list, those of its
    // tets a); a pair is the one across its joint, so each force comes
    // from one process, which has every tet at the joint's vertices (those
    // of its tet a) and sends the force to their owners
    force.assign(model.n_joints, 0.);
    const bool         distributed = partition && partition->distributed();
    const unsigned int P           = distributed ? partition->n_ranks : 1;
    std::vector<std::vector<double>> out(P); // joint, force
    std::vector<unsigned int>        to;
    for (std::size_t p = own_first; p < own_last; ++p)
      if (pair_active[p])
        {
          const int j = shared_joint(model, pair_slots[p][0], pair_slots[p][1]);
          if (j < 0 || model.joint_state[j] == FailureMode::intact)
            continue;
          Vec3 fa = {{0, 0, 0}};
          for (unsigned int i = 0; i < 4; ++i)
            for (unsigned int d = 0; d < 3; ++d)
              fa[d] += pair_force[24 * p + 3 * i + d];
          force[j] = norm(fa);
          if (!distributed)
            continue;
          to.clear();
          for (unsigned int k = 0; k < 3; ++k)
            {
              const auto v = model.tet_vertex[model.joint_nodes[j][k]];
              for (auto n = vertex_nodes.offset[v];
                   n < vertex_nodes.offset[v + 1];
                   ++n)
                to.push_back(partition->owner(vertex_nodes.nodes[n] / 4));
            }
          std::sort(to.begin(), to.end());
          to.erase(std::unique(to.begin(), to.end()), to.end());
          // (the joints' global numbers: a part has those of its tets)
          for (const auto r : to)
            if (r != partition->rank)
              out[r].insert(out[r].end(),
                            {static_cast<double>(partition->global_joint(j)),
                             force[j]});
        }
    if (!distributed)
      return;
    const auto in = partition->all_to_all(out, 19, "the forces across cracks");
    for (const auto &from : in)
      for (std::size_t i = 0; i + 1 < from.size(); i += 2)
        if (const int j =
              partition->local_joint(static_cast<unsigned int>(from[i]));
            j >= 0)
          force[j] = from[i + 1];
  }

  ContactStatistics
  ContactSolver::statistics_now() const
  {
    std::vector<double> v(values_per_block * n_tet_blocks, 0.);
    if (!partition || !partition->distributed())
      block_values(0, n_tet_blocks, v.data(), values_per_block);
    else
      {
        const Partition &P = *partition;
        block_values(P.block_begin(),
                     P.block_end(),
                     &v[values_per_block * P.block_begin()],
                     values_per_block);
        P.synchronize_blocks(v, values_per_block);
      }
    return totals(v.data(), values_per_block).statistics;
  }

  std::vector<std::uint32_t>
  ContactSolver::pair_tets_in_order() const
  {
    std::vector<std::uint8_t> seen(n_tets, 0);
    // The pairs held here are every pair with a tet of this process's in
    // the order of the whole list (those of the processes before it come
    // first, and no later process's pair holds its tets, whose ids are
    // lower): its own tets in the order the list meets them.
    std::vector<std::uint32_t> order;
    for (const auto &p : pair_slots)
      for (const auto t : p)
        if (partition->owns_tet(t) && !seen[t])
          {
            seen[t] = 1;
            order.push_back(t);
          }
    return order;
  }

  std::array<ContactSolver::PairArray, 6>
  ContactSolver::pair_arrays()
  {
    return {{{&penalty_scale, 1, "contact.penalty_scale"},
             {&history, 3, "contact.history"},
             {&spring, 1, "contact.spring"},
             {&pair_force, 24, "contact.pair_force"},
             {&pair_friction, 3, "contact.pair_friction"},
             {&pair_weights, 8, "contact.pair_weights"}}};
  }

  void
  ContactSolver::read_computed_pairs(Checkpoint                 &c,
                                     std::vector<std::uint32_t> &active_ids)
  {
    // the taking-part tets' and the pairs' global ids whole (4 and 8 B
    // each), then only the values of this process's (read from the file:
    // only those)
    const Partition &P = *partition;
    c.item("contact.active_tets", active_ids);
    c.item("contact.pairs", pairs);
    std::vector<std::uint64_t> tets, held;
    for (std::size_t i = 0; i < active_ids.size(); ++i)
      if (P.owns_global(active_ids[i]))
        tets.push_back(i);
    for (std::size_t p = 0; p < pairs.size(); ++p)
      if (P.owns_global(pairs[p][0]) || P.owns_global(pairs[p][1]))
        held.push_back(p);
    for (std::size_t k = 0; k < tets.size(); ++k)
      active_ids[k] = active_ids[tets[k]];
    active_ids.resize(tets.size());
    for (std::size_t k = 0; k < held.size(); ++k)
      pairs[k] = pairs[held[k]];
    pairs.resize(held.size());
    Checkpoint::Pieces of_tets, of_pairs;
    of_tets.whole_item =
      std::make_shared<const std::vector<std::uint64_t>>(std::move(tets));
    of_pairs.whole_item =
      std::make_shared<const std::vector<std::uint64_t>>(std::move(held));
    c.item("contact.x_at_detection", x_detect, of_tets, 12);
    c.item("contact.pair_active", pair_active, of_pairs, 1);
    for (const auto &[a, w, name] : pair_arrays())
      c.item(name, *a, of_pairs, w);
    for (const auto &[a, w, name] : pair_arrays())
      if (a->size() != w * pairs.size())
        throw InputError("Checkpoint '" + c.file() + "': the entry '" + name +
                         "' does not fit its pairs (a damaged file?).");
  }

  void
  ContactSolver::state(Checkpoint &c, FDEMModel &model)
  {
    // the bonds are built anew at the next detection (from the joints'
    // states, the same roots)
    if (c.reading())
      bond_root.clear();
    // With processes, a checkpoint is written in pieces: each process its
    // own pairs (a stretch of the whole list, the stretches in process
    // order) and its taking-part tets with their positions at the
    // detection; read back whole, this process's are kept.
    const bool whole = partition && partition->distributed() && !c.in_pieces();
    if (whole && c.writing())
      throw std::logic_error("ContactSolver::state: with processes, a "
                             "checkpoint is written in pieces");
    const auto own =
      Checkpoint::Pieces::concatenated(own_first, own_last - own_first);
    const auto taking_part =
      Checkpoint::Pieces::concatenated(0, active_tets.size());
    // (the tets' global ids in the file; the model's tets here)
    std::vector<std::uint32_t> active_ids;
    if (c.writing())
      for (const auto t : active_tets)
        active_ids.push_back(global_of(t));
    if (c.reading() && whole) // (this process's taking-part tets and pairs)
      read_computed_pairs(c, active_ids);
    else
      {
        c.item("contact.active_tets", active_ids, taking_part, 1);
        c.item("contact.x_at_detection", x_detect, taking_part, 12);
        c.item("contact.pairs", pairs, own, 1);
        c.item("contact.pair_active", pair_active, own, 1);
        for (const auto &[a, w, name] : pair_arrays())
          c.item(name, *a, own, w);
      }
    if (c.reading())
      {
        // (own tets: the model has them); the pairs' other tets from
        // their owners (into far slots)
        active_tets.resize(active_ids.size());
        for (std::size_t i = 0; i < active_ids.size(); ++i)
          active_tets[i] = slot_of(active_ids[i]);
        fetch_pair_tets(model);
        find_pair_slots();
        assign_pairs();
        build_tet_map();
      }
    const Checkpoint::Pieces blocks = partition->own_blocks();
    c.item("contact.normal_block_work", normal_block_work, blocks, 1);
    c.item("contact.friction_block_work", friction_block_work, blocks, 1);
    c.item("contact.candidate_pairs", statistics.candidate_pairs);
    c.item("contact.active_pairs", statistics.active_pairs);
    std::uint64_t detections = statistics.detections;
    c.item("contact.detections", detections);
    statistics.detections = detections;
    c.item("contact.total_normal_force", statistics.total_normal_force);
    c.item("contact.total_friction_force", statistics.total_friction_force);
  }
} // namespace fdem
