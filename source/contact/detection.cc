// The detection of the contact (sec. 2.2): which tets take part, the
// bonds of intact joints (a union-find over the nodes), the uniform-cell
// sort of the bounding boxes, the candidate pairs and their narrow-phase
// filter, the penalty scales across broken joints and the friction
// history carried over; with processes the tets and the pairs exchanged
// at a detection.
#include <fdem/contact/contact_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <omp.h>

namespace fdem
{
  namespace
  {
    /// Largest gap of a separating face plane between the tets (negative if
    /// no face plane separates them).
    double
    face_gap(const double *xa, const double *xb)
    {
      double gap = -std::numeric_limits<double>::max();
      for (unsigned int pass = 0; pass < 2; ++pass)
        {
          const double *x = pass == 0 ? xa : xb, *y = pass == 0 ? xb : xa;
          for (unsigned int o = 0; o < 4; ++o)
            {
              const unsigned int *q    = tet_face[o];
              const Vec3          n    = outward_face_normal(x, o);
              const double        l    = norm(n);
              double              dmin = std::numeric_limits<double>::max();
              for (unsigned int v = 0; v < 4; ++v)
                dmin = std::min(dmin, dot(n, sub(y + 3 * v, x + 3 * q[0])) / l);
              gap = std::max(gap, dmin);
            }
        }
      return gap;
    }


    /// Whether two boxes (min x, y, z, max x, y, z) overlap.
    bool
    boxes_meet(const double *p, const double *q)
    {
      return p[0] <= q[3] && q[0] <= p[3] && p[1] <= q[4] && q[1] <= p[4] &&
             p[2] <= q[5] && q[2] <= p[5];
    }

    std::uint64_t
    cell_hash(const std::int64_t i, const std::int64_t j, const std::int64_t k)
    {
      return (static_cast<std::uint64_t>(i) * 73856093ull) ^
             (static_cast<std::uint64_t>(j) * 19349663ull) ^
             (static_cast<std::uint64_t>(k) * 83492791ull);
    }
  } // namespace

  bool
  ContactSolver::takes_part(const FDEMModel &model, const unsigned int t) const
  {
    for (unsigned int f = 0; f < 4; ++f)
      {
        const int code = model.face_joint[4 * t + f];
        if (code < 0 || model.joint_state[code >> 1] != FailureMode::intact)
          return true;
      }
    return false;
  }

  void
  ContactSolver::update_bonds(const FDEMModel &model)
  {
    if (bond_root.size() != model.n_nodes)
      {
        bond_root  = model.bonded_roots();
        bond_state = model.joint_state;
        return;
      }
    // A joint ties the nodes of its two tets at each of its 3 mesh
    // vertices, so the bonds (chains of intact joints) never leave a mesh
    // vertex: only the vertices of the joints that changed are found anew.
    std::vector<std::uint32_t> vertices;
    for (unsigned int j = 0; j < model.n_joints; ++j)
      if (model.joint_state[j] != bond_state[j])
        {
          bond_state[j] = model.joint_state[j];
          for (unsigned int k = 0; k < 3; ++k)
            vertices.push_back(model.tet_vertex[model.joint_nodes[j][k]]);
        }
    if (vertices.empty())
      return;
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()),
                   vertices.end());
    auto      &root = bond_root;
    const auto find = [&root](std::uint32_t i) {
      while (root[i] != i)
        {
          root[i] = root[root[i]];
          i       = root[i];
        }
      return i;
    };
    for (const auto vertex : vertices)
      {
        const auto first =
                     vertex_nodes.nodes.begin() + vertex_nodes.offset[vertex],
                   last = vertex_nodes.nodes.begin() +
                          vertex_nodes.offset[vertex + 1];
        for (auto n = first; n != last; ++n)
          root[*n] = *n;
        // each intact joint on a face of the node's tet through this
        // vertex ties it to the other tet's node there (the union keeps
        // the smallest node as the root, as bonded_roots)
        for (auto n = first; n != last; ++n)
          {
            const unsigned int t = *n / 4;
            for (unsigned int o = 0; o < 4; ++o)
              {
                const int code = model.face_joint[4 * t + o];
                if (code < 0 ||
                    model.joint_state[code >> 1] != FailureMode::intact)
                  continue;
                const auto  &jn   = model.joint_nodes[code >> 1];
                const auto   side = code & 1;
                unsigned int k    = 0;
                while (k < 3 && jn[3 * side + k] != *n)
                  ++k;
                if (k == 3) // the face does not hold this vertex
                  continue;
                const auto ra = find(*n), rb = find(jn[3 * (1 - side) + k]);
                if (ra != rb)
                  root[std::max(ra, rb)] = std::min(ra, rb);
              }
          }
        for (auto n = first; n != last; ++n)
          root[*n] = find(*n);
      }
  }

  int
  ContactSolver::shared_joint(const FDEMModel   &model,
                              const unsigned int a,
                              const unsigned int b) const
  {
    for (unsigned int f = 0; f < 4; ++f)
      {
        const int code = model.face_joint[4 * a + f];
        if (code >= 0 &&
            model.joint_tets[2 * (code >> 1) + 1 - (code & 1)] == b)
          return code >> 1;
      }
    return -1;
  }

  bool
  ContactSolver::bonded(const FDEMModel   &model,
                        const unsigned int a,
                        const unsigned int b) const
  {
    // Two tets across a broken joint always meet in contact: the broken
    // face carries no force, so without contact it would close through
    // itself under compression while the tets stay tied around its edges.
    const int j = shared_joint(model, a, b);
    if (j >= 0)
      return model.joint_state[j] == FailureMode::intact;
    // (a far tet, beyond a part's ghost layer, shares no vertex with a's)
    if (b >= n_tets)
      return false;
    unsigned int shared = 0, tied = 0;
    for (unsigned int k = 0; k < 4; ++k)
      for (unsigned int l = 0; l < 4; ++l)
        if (model.tet_vertex[4 * a + k] == model.tet_vertex[4 * b + l])
          {
            ++shared;
            tied += bond_root[4 * a + k] == bond_root[4 * b + l];
          }
    return shared > 0 && tied == shared;
  }

  bool
  ContactSolver::boxes_overlap(const unsigned int i, const unsigned int j) const
  {
    return boxes_meet(&box[6 * i], &box[6 * j]);
  }

  void
  ContactSolver::compute_boxes(const FDEMModel                  &model,
                               const std::vector<std::uint32_t> &tets)
  {
    const int    n    = tets.size();
    const double half = 0.5 * search_buffer;
    box.resize(6 * n);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i)
      {
        const double *x = position(model, tets[i]);
        double       *b = &box[6 * i];
        for (unsigned int d = 0; d < 3; ++d)
          {
            b[d]     = std::min({x[d], x[3 + d], x[6 + d], x[9 + d]}) - half;
            b[3 + d] = std::max({x[d], x[3 + d], x[6 + d], x[9 + d]}) + half;
          }
      }
  }

  /// Uniform cells of one edge from a corner, hashed into buckets (a power
  /// of 2, at least twice the boxes): the boxes whose centres lie in each
  /// bucket, in their order (CSR). With cells as large as the largest box,
  /// a box overlaps only boxes whose centres lie in the 27 cells around
  /// its own.
  struct ContactSolver::CellGrid
  {
    /// @p corners(i): box i of @p n (min x, y, z, max x, y, z); @p corner:
    /// the cells' lower corner, @p edge: their size.
    template <typename Corners>
    CellGrid(const std::size_t n,
             const double     *corner,
             const double      edge,
             const Corners    &corners)
      : lo{corner[0], corner[1], corner[2]}
      , size(edge)
      , cells(3 * n)
      , entries(n)
    {
      while (n_buckets < 2 * static_cast<std::uint64_t>(n))
        n_buckets *= 2;
      start.assign(n_buckets + 1, 0);
      std::vector<std::uint64_t> bucket_of(n);
      for (std::size_t i = 0; i < n; ++i)
        {
          const double *b = corners(i);
          for (unsigned int d = 0; d < 3; ++d)
            cells[3 * i + d] = cell_of(b, d);
          bucket_of[i] =
            bucket(cells[3 * i], cells[3 * i + 1], cells[3 * i + 2]);
          ++start[bucket_of[i] + 1];
        }
      for (std::uint64_t b = 0; b < n_buckets; ++b)
        start[b + 1] += start[b];
      std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
      for (std::size_t i = 0; i < n; ++i)
        entries[fill[bucket_of[i]]++] = i;
    }

    /// The cell of the centre of box @p b along axis @p d.
    std::int64_t
    cell_of(const double *b, const unsigned int d) const
    {
      return static_cast<std::int64_t>(
        std::floor((0.5 * (b[d] + b[3 + d]) - lo[d]) / size));
    }

    std::uint64_t
    bucket(const std::int64_t i,
           const std::int64_t j,
           const std::int64_t k) const
    {
      return cell_hash(i, j, k) & (n_buckets - 1);
    }

    double                     lo[3], size;
    std::uint64_t              n_buckets = 1;
    std::vector<std::int64_t>  cells; ///< 3 per box: the cell of its centre
    std::vector<std::uint32_t> start, entries;
  };

  void
  ContactSolver::own_block_boxes(std::vector<double>       &mine,
                                 std::vector<unsigned int> &own_start) const
  {
    const Partition                  &P    = *partition;
    const std::vector<std::uint32_t> &own  = active_tets;
    const auto                        grow = [](double *b, const double *q) {
      for (unsigned int d = 0; d < 3; ++d)
        {
          b[d]     = std::min(b[d], q[d]);
          b[3 + d] = std::max(b[3 + d], q[3 + d]);
        }
    };
    constexpr double big = std::numeric_limits<double>::max();
    // (blocks of the whole mesh's numbering)
    for (std::size_t k = 0; k < own.size(); ++k)
      {
        if (k == 0 || P.block_of(own[k]) != P.block_of(own[k - 1]))
          {
            own_start.push_back(k);
            mine.insert(
              mine.end(),
              {double(P.block_of(own[k])), big, big, big, -big, -big, -big});
          }
        grow(&mine[mine.size() - 6], &box[6 * k]);
      }
    own_start.push_back(own.size());
  }

  std::vector<std::vector<std::uint32_t>>
  ContactSolver::tets_to_send(const std::vector<double>       &mine,
                              const std::vector<unsigned int> &own_start,
                              const std::vector<double>       &all) const
  {
    const Partition                  &P   = *partition;
    constexpr auto                    B   = Partition::block;
    const std::vector<std::uint32_t> &own = active_tets;
    constexpr double                  big = std::numeric_limits<double>::max();
    // the others' block boxes in uniform cells as large as the largest box
    // (own or theirs): a box overlaps only those in the 27 cells around it
    std::vector<unsigned int> theirs;
    double                    cell         = 0;
    double                    lo_corner[3] = {big, big, big};
    for (std::size_t e = 0; e < all.size(); e += 7)
      {
        const bool here = P.owns_block(static_cast<unsigned int>(all[e]));
        for (unsigned int d = 0; d < 3; ++d)
          {
            cell         = std::max(cell, all[e + 4 + d] - all[e + 1 + d]);
            lo_corner[d] = std::min(lo_corner[d], all[e + 1 + d]);
          }
        if (!here)
          theirs.push_back(e);
      }
    std::vector<std::vector<std::uint32_t>> send(P.n_ranks);
    if (theirs.empty() || own.empty())
      return send;
    const CellGrid grid(theirs.size(),
                        lo_corner,
                        cell,
                        [&](const std::size_t i) {
                          return &all[theirs[i] + 1];
                        });
    for (std::size_t ob = 0; ob + 1 < own_start.size(); ++ob)
      {
        const double      *b    = &mine[7 * ob + 1];
        const std::int64_t c[3] = {grid.cell_of(b, 0),
                                   grid.cell_of(b, 1),
                                   grid.cell_of(b, 2)};
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz)
              {
                const auto h = grid.bucket(c[0] + dx, c[1] + dy, c[2] + dz);
                for (auto e = grid.start[h]; e < grid.start[h + 1]; ++e)
                  {
                    const double *q = &all[theirs[grid.entries[e]]];
                    if (!boxes_meet(b, q + 1))
                      continue;
                    const unsigned int r =
                      P.global_owner(static_cast<std::uint64_t>(q[0]) * B);
                    for (auto k = own_start[ob]; k < own_start[ob + 1]; ++k)
                      if (boxes_meet(&box[6 * k], q + 1))
                        send[r].push_back(own[k]);
                  }
              }
      }
    for (auto &list : send)
      {
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
      }
    return send;
  }

  namespace
  {
    /// A tet as it travels: global id, material, 12 positions, 12
    /// velocities.
    constexpr unsigned int tet_record = 26;
  } // namespace

  std::vector<std::uint32_t>
  ContactSolver::send_tets(const std::vector<std::vector<std::uint32_t>> &send,
                           FDEMModel                                     &model)
  {
    const Partition                 &P = *partition;
    std::vector<std::vector<double>> out(P.n_ranks);
    for (unsigned int r = 0; r < P.n_ranks; ++r)
      if (r != P.rank)
        for (const auto t : send[r])
          {
            auto &b = out[r];
            b.push_back(P.global_tet(t));
            b.push_back(model.material[t]);
            b.insert(b.end(), &model.x[12 * t], &model.x[12 * t] + 12);
            b.insert(b.end(), &model.v[12 * t], &model.v[12 * t] + 12);
          }
    const auto in = P.all_to_all(out, 13, "the contact's detection");
    // a tet the model has (the whole model, or a part's ghost) is
    // written into it, the others into far slots in the order of their
    // global ids
    std::vector<const double *> records;
    for (const auto &from : in)
      for (std::size_t k = 0; k + tet_record <= from.size(); k += tet_record)
        records.push_back(&from[k]);
    std::sort(records.begin(),
              records.end(),
              [](const double *a, const double *b) { return a[0] < b[0]; });
    far_gid.clear();
    far_material.clear();
    far_x.clear();
    far_v.clear();
    std::vector<std::uint32_t> received;
    for (const double *b : records)
      {
        const auto g = static_cast<std::uint32_t>(b[0]);
        if (const int t = P.local_tet(g); t >= 0)
          {
            std::copy_n(b + 2, 12, &model.x[12 * t]);
            std::copy_n(b + 14, 12, &model.v[12 * t]);
            received.push_back(t);
            continue;
          }
        received.push_back(n_tets + far_gid.size());
        far_gid.push_back(g);
        far_material.push_back(static_cast<unsigned int>(b[1]));
        far_x.insert(far_x.end(), b + 2, b + 14);
        far_v.insert(far_v.end(), b + 14, b + 26);
      }
    return received;
  }

  std::vector<std::uint32_t>
  ContactSolver::reaching_tets(FDEMModel &model)
  {
    const std::vector<std::uint32_t> &own = active_tets;
    compute_boxes(model, own);
    // the box around the taking-part tets of each own block of tets: its
    // number and the box, 7 numbers; own_start: its first tet in own
    std::vector<double>       mine;
    std::vector<unsigned int> own_start;
    own_block_boxes(mine, own_start);
    const std::vector<double> all = partition->all_gather(mine);
    const auto received = send_tets(tets_to_send(mine, own_start, all), model);
    std::vector<std::uint32_t> tets(own.size() + received.size());
    std::merge(own.begin(),
               own.end(),
               received.begin(),
               received.end(),
               tets.begin(),
               [&](const std::uint32_t a, const std::uint32_t b) {
                 return global_of(a) < global_of(b);
               });
    return tets;
  }

  std::array<int, 2>
  ContactSolver::own_stretch(const std::vector<std::uint32_t> &tets) const
  {
    // (in the order of the global ids)
    const auto first  = tets.begin();
    const auto before = [&](const std::uint32_t s, const std::uint32_t g) {
      return global_of(s) < g;
    };
    const int i0 =
      std::lower_bound(first, tets.end(), partition->global_begin(), before) -
      first;
    const int i1 =
      std::lower_bound(first, tets.end(), partition->global_end(), before) -
      first;
    return {{i0, i1}};
  }

  void
  ContactSolver::find_candidates(const FDEMModel                  &model,
                                 const std::vector<std::uint32_t> &tets,
                                 const CellGrid                   &grid,
                                 const std::array<int, 2>          stretch,
                                 FoundPairs                       &found) const
  {
    const std::int64_t  *cells          = grid.cells.data();
    const std::uint32_t *bucket_start   = grid.start.data();
    const std::uint32_t *bucket_entries = grid.entries.data();
    const std::uint64_t  n_buckets      = grid.n_buckets;
    // Pairs (i < j) in two passes: count, then fill, both in parallel.
    const double gap_limit = search_buffer;
    auto         visit     = [&](const int i, auto &&emit) {
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz)
            {
              const std::int64_t c[3] = {cells[3 * i] + dx,
                                         cells[3 * i + 1] + dy,
                                         cells[3 * i + 2] + dz};
              const auto b = cell_hash(c[0], c[1], c[2]) & (n_buckets - 1);
              for (auto e = bucket_start[b]; e < bucket_start[b + 1]; ++e)
                {
                  const int j = bucket_entries[e];
                  if (j <= i || cells[3 * j] != c[0] ||
                      cells[3 * j + 1] != c[1] || cells[3 * j + 2] != c[2] ||
                      !boxes_overlap(i, j))
                    continue;
                  const auto ta = tets[i], tb = tets[j];
                  if (bonded(model, ta, tb) ||
                      face_gap(position(model, ta), position(model, tb)) >
                        gap_limit)
                    continue;
                  emit(j);
                }
            }
    };
    const int                  i0 = stretch[0], i1 = stretch[1];
    std::vector<std::uint32_t> count(i1 - i0 + 1, 0);
#pragma omp parallel for schedule(dynamic, 256)
    for (int i = i0; i < i1; ++i)
      {
        unsigned int c = 0;
        visit(i, [&](int) { ++c; });
        count[i - i0 + 1] = c;
      }
    for (int i = i0; i < i1; ++i)
      count[i - i0 + 1] += count[i - i0];
    // (the pairs in global ids, and their tets' slots here)
    auto &new_pairs = found.pairs, &new_slots = found.slots;
    new_pairs.resize(count[i1 - i0]);
    new_slots.resize(new_pairs.size());
#pragma omp parallel for schedule(dynamic, 256)
    for (int i = i0; i < i1; ++i)
      {
        auto pos = count[i - i0];
        visit(i, [&](int j) { new_slots[pos++] = {{tets[i], tets[j]}}; });
        // (tet a the same: by the global id of b)
        std::sort(new_slots.begin() + count[i - i0],
                  new_slots.begin() + count[i - i0 + 1],
                  [&](const auto &x, const auto &y) {
                    return global_of(x[1]) < global_of(y[1]);
                  });
        for (auto k = count[i - i0]; k < count[i - i0 + 1]; ++k)
          new_pairs[k] = {
            {global_of(new_slots[k][0]), global_of(new_slots[k][1])}};
      }
  }

  std::vector<double>
  ContactSolver::joint_scales(
    const FDEMModel                                 &model,
    const std::vector<std::array<std::uint32_t, 2>> &slots) const
  {
    // Across a broken joint the contact takes the joint's normal stiffness:
    // a uniform closure d of the face gives 4 p A d (1/H_a + 1/H_b) by the
    // potential (H: the tets' heights over the face) and p_f A d / h by the
    // joint, so a joint that breaks in compression hands its force over
    // without a jump (a stiffer contact would release the energy of the
    // difference at every such break).
    std::vector<double> new_scale(slots.size(), 1.);
    for (std::size_t p = 0; p < slots.size(); ++p)
      {
        // (tet a is this process's; b, across a joint, is in its model)
        const auto a = slots[p][0], b = slots[p][1];
        const int  j = shared_joint(model, a, b);
        if (j < 0)
          continue;
        const double area = model.joint_area0[j];
        const double inv_heights =
          area / (3 * model.volume0[a]) + area / (3 * model.volume0[b]);
        const double pn =
          normal_penalty[model.material[a] * n_materials + model.material[b]];
        new_scale[p] = std::min(1.,
                                fracture_penalty[model.joint_material[j]] /
                                  (4 * pn * model.joint_size[j] * inv_heights));
      }
    return new_scale;
  }

  std::vector<double>
  ContactSolver::carried_history(
    const std::vector<std::array<std::uint32_t, 2>> &new_pairs) const
  {
    // Carry the friction history of pairs that stay candidates (with
    // processes: the pairs of this process's tets a, whose histories are
    // its own).
    std::vector<double> new_history(3 * new_pairs.size(), 0.);
    for (std::size_t p = 0, q = 0; p < new_pairs.size() && q < pairs.size();)
      {
        if (pairs[q] < new_pairs[p])
          ++q;
        else if (new_pairs[p] < pairs[q])
          ++p;
        else
          {
            std::copy(&history[3 * q],
                      &history[3 * q] + 3,
                      &new_history[3 * p]);
            ++p;
            ++q;
          }
      }
    return new_history;
  }

  void
  ContactSolver::hand_over_pairs(FoundPairs &found) const
  {
    auto &new_pairs = found.pairs, &new_slots = found.slots;
    auto &new_scale = found.scale, &new_history = found.history;
    // A pair whose tet b is another process's goes to it too, with its
    // scale and history (a, b, scale, history: 6 numbers). What a process
    // receives from the others, in process order around its own pairs, is
    // its stretch of the whole list (sorted by a, and the processes' tets
    // a come in process order).
    const Partition                 &P = *partition;
    std::vector<std::vector<double>> out(P.n_ranks);
    for (std::size_t p = 0; p < new_pairs.size(); ++p)
      {
        const unsigned int r = P.global_owner(new_pairs[p][1]);
        if (r == P.rank)
          continue;
        const double *h = &new_history[3 * p];
        out[r].insert(out[r].end(),
                      {double(new_pairs[p][0]),
                       double(new_pairs[p][1]),
                       new_scale[p],
                       h[0],
                       h[1],
                       h[2]});
      }
    const auto in = P.all_to_all(out, 16, "the contact's detection");
    std::vector<std::array<std::uint32_t, 2>> held, held_slots;
    std::vector<double>                       held_scale, held_history;
    const auto take = [&](const std::vector<double> &from) {
      for (std::size_t k = 0; k + 5 < from.size(); k += 6)
        {
          held.push_back({{static_cast<std::uint32_t>(from[k]),
                           static_cast<std::uint32_t>(from[k + 1])}});
          held_slots.push_back(
            {{slot_of(held.back()[0]), slot_of(held.back()[1])}});
          held_scale.push_back(from[k + 2]);
          held_history.insert(held_history.end(), &from[k + 3], &from[k + 6]);
        }
    };
    for (unsigned int r = 0; r < P.rank; ++r)
      take(in[r]);
    held.insert(held.end(), new_pairs.begin(), new_pairs.end());
    held_slots.insert(held_slots.end(), new_slots.begin(), new_slots.end());
    held_scale.insert(held_scale.end(), new_scale.begin(), new_scale.end());
    held_history.insert(held_history.end(),
                        new_history.begin(),
                        new_history.end());
    for (unsigned int r = P.rank + 1; r < P.n_ranks; ++r)
      take(in[r]);
    new_pairs.swap(held);
    new_slots.swap(held_slots);
    new_scale.swap(held_scale);
    new_history.swap(held_history);
  }

  void
  ContactSolver::install_pairs(const FDEMModel &model, FoundPairs &found)
  {
    pairs.swap(found.pairs);
    history.swap(found.history);
    const std::size_t np = pairs.size();
    pair_force.assign(24 * np, 0.);
    pair_friction.assign(3 * np, 0.);
    pair_weights.assign(8 * np, 0.);
    pair_active.assign(np, 0);
    spring.assign(np, 0.);
    penalty_scale.swap(found.scale);
    pair_slots.swap(found.slots);
    build_tet_map();
    x_detect.resize(12 * active_tets.size());
    for (std::size_t i = 0; i < active_tets.size(); ++i)
      std::copy_n(&model.x[12 * active_tets[i]], 12, &x_detect[12 * i]);
    assign_pairs();
    statistics.candidate_pairs = pair_range.back();
    ++statistics.detections;
  }

  void
  ContactSolver::detect(FDEMModel &model)
  {
    update_bonds(model);
    // With processes: each looks for the pairs of its own tets among its
    // own and the others' tets that may reach them.
    const bool shared = partition && partition->distributed();
    active_tets.clear();
    for (unsigned int t   = shared ? partition->tet_begin : 0,
                      end = shared ? partition->tet_end : model.n_tets;
         t < end;
         ++t)
      if (takes_part(model, t))
        active_tets.push_back(t);
    const std::vector<std::uint32_t> tets =
      shared ? reaching_tets(model) : active_tets;
    const int n = tets.size();
    compute_boxes(model, tets);

    // Uniform cells as large as the largest box: a box overlaps only boxes
    // whose centres lie in the 27 cells around its own.
    double cell = 0, lo[3] = {std::numeric_limits<double>::max(),
                              std::numeric_limits<double>::max(),
                              std::numeric_limits<double>::max()};
    for (int i = 0; i < n; ++i)
      for (unsigned int d = 0; d < 3; ++d)
        {
          cell  = std::max(cell, box[6 * i + 3 + d] - box[6 * i + d]);
          lo[d] = std::min(lo[d], box[6 * i + d]);
        }
    const CellGrid grid(n, lo, cell, [&](const std::size_t i) {
      return &box[6 * i];
    });

    // With processes, each finds the pairs whose tet a is its own (the
    // tets are in increasing order, so its i are one stretch).
    FoundPairs found;
    find_candidates(model,
                    tets,
                    grid,
                    shared ? own_stretch(tets) : std::array<int, 2>{{0, n}},
                    found);
    found.scale   = joint_scales(model, found.slots);
    found.history = carried_history(found.pairs);
    if (shared)
      hand_over_pairs(found);
    install_pairs(model, found);
  }

  std::vector<std::array<std::uint32_t, 2>>
  ContactSolver::brute_force_candidates(const FDEMModel &model) const
  {
    std::vector<std::uint32_t> tets;
    for (unsigned int t = 0; t < model.n_tets; ++t)
      if (takes_part(model, t))
        tets.push_back(t);
    const double                              half = 0.5 * search_buffer;
    std::vector<std::array<std::uint32_t, 2>> result;
    for (std::size_t i = 0; i < tets.size(); ++i)
      for (std::size_t j = i + 1; j < tets.size(); ++j)
        {
          const double *xa = &model.x[12 * tets[i]],
                       *xb = &model.x[12 * tets[j]];
          bool overlap     = true;
          for (unsigned int d = 0; d < 3 && overlap; ++d)
            {
              const double amin =
                std::min({xa[d], xa[3 + d], xa[6 + d], xa[9 + d]}) - half;
              const double amax =
                std::max({xa[d], xa[3 + d], xa[6 + d], xa[9 + d]}) + half;
              const double bmin =
                std::min({xb[d], xb[3 + d], xb[6 + d], xb[9 + d]}) - half;
              const double bmax =
                std::max({xb[d], xb[3 + d], xb[6 + d], xb[9 + d]}) + half;
              overlap = amin <= bmax && bmin <= amax;
            }
          if (overlap && !bonded(model, tets[i], tets[j]) &&
              face_gap(xa, xb) <= search_buffer)
            result.push_back({{tets[i], tets[j]}});
        }
    return result;
  }
} // namespace fdem
