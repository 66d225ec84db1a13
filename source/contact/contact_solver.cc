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
    /// lambda_i(x) = c[i][0] + c[i][1] x + c[i][2] y + c[i][3] z
    struct Affine
    {
      double c[4][4];

      double
      operator()(const unsigned int i, const double *p) const
      {
        return c[i][0] + c[i][1] * p[0] + c[i][2] * p[1] + c[i][3] * p[2];
      }
    };

    /// The barycentric coordinates of a tet as affine functions of x.
    Affine
    barycentric_map(const double *x)
    {
      const Mat3 inv = inverse(edge_matrix(x));
      Affine     m;
      for (unsigned int k = 0; k < 3; ++k)
        {
          m.c[k + 1][0] = 0;
          for (unsigned int i = 0; i < 3; ++i)
            {
              m.c[k + 1][1 + i] = inv[3 * k + i];
              m.c[k + 1][0] -= inv[3 * k + i] * x[i];
            }
        }
      for (unsigned int j = 0; j < 4; ++j)
        m.c[0][j] = (j == 0 ? 1. : 0.) - m.c[1][j] - m.c[2][j] - m.c[3][j];
      return m;
    }

    constexpr unsigned int max_vertices = 12;

    /// A polygon vertex: its barycentric coordinates in the clipping tet
    /// (where every clipping plane is l_j >= 0 or l_j >= l_k) and its
    /// position.
    struct Vertex
    {
      double l[4];
      double x[3];
    };

    struct Polygon
    {
      unsigned int n = 0;
      Vertex       v[max_vertices];
    };

    /// Sutherland-Hodgman: the part of @p in where l_j - l_k >= 0 (k = 4:
    /// l_j >= 0). Returns the polygon to use: @p in itself when no vertex is
    /// cut off, else @p out.
    const Polygon &
    clip(const Polygon     &in,
         const unsigned int j,
         const unsigned int k,
         Polygon           &out)
    {
      double g[max_vertices];
      bool   all_in = true;
      for (unsigned int i = 0; i < in.n; ++i)
        {
          g[i]   = in.v[i].l[j] - (k < 4 ? in.v[i].l[k] : 0.);
          all_in = all_in && g[i] >= 0;
        }
      if (all_in)
        return in;
      out.n = 0;
      for (unsigned int i = 0; i < in.n; ++i)
        {
          const unsigned int i1 = i + 1 == in.n ? 0 : i + 1;
          const Vertex      &a  = in.v[i];
          const Vertex      &b  = in.v[i1];
          const double       ga = g[i], gb = g[i1];
          if (ga >= 0)
            out.v[out.n++] = a;
          if ((ga > 0 && gb < 0) || (ga < 0 && gb > 0))
            {
              const double s = ga / (ga - gb);
              Vertex      &c = out.v[out.n++];
              for (unsigned int d = 0; d < 4; ++d)
                c.l[d] = a.l[d] + s * (b.l[d] - a.l[d]);
              for (unsigned int d = 0; d < 3; ++d)
                c.x[d] = a.x[d] + s * (b.x[d] - a.x[d]);
            }
        }
      return out;
    }

    /// Integrals over a planar polygon of 1, phi = 4 l_k and phi x.
    void
    integrate(const Polygon     &poly,
              const unsigned int k,
              double            &area,
              double            &phi_integral,
              double            *phi_x_integral)
    {
      for (unsigned int i = 1; i + 1 < poly.n; ++i)
        {
          const double *p0 = poly.v[0].x, *p1 = poly.v[i].x,
                       *p2 = poly.v[i + 1].x;
          const double f0 = 4 * poly.v[0].l[k], f1 = 4 * poly.v[i].l[k],
                       f2 = 4 * poly.v[i + 1].l[k];
          const double A  = 0.5 * norm(cross(sub(p1, p0), sub(p2, p0)));
          const double s  = f0 + f1 + f2;
          area += A;
          phi_integral += A * s / 3.;
          // int phi x = A / 12 (sum phi_m x_m + sum phi_m sum x_m)
          for (unsigned int d = 0; d < 3; ++d)
            phi_x_integral[d] += A / 12. *
                                 (f0 * p0[d] + f1 * p1[d] + f2 * p2[d] +
                                  s * (p0[d] + p1[d] + p2[d]));
        }
    }

    /// Every vertex of tet @p x lies outside one face plane of @p lambda's
    /// tet: the two are apart (touching allowed).
    bool
    separated_by_face(const Affine &lambda, const double *x)
    {
      for (unsigned int j = 0; j < 4; ++j)
        {
          bool all_out = true;
          for (unsigned int v = 0; v < 4 && all_out; ++v)
            all_out = lambda(j, x + 3 * v) <= 0;
          if (all_out)
            return true;
        }
      return false;
    }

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

    std::uint64_t
    cell_hash(const std::int64_t i, const std::int64_t j, const std::int64_t k)
    {
      return (static_cast<std::uint64_t>(i) * 73856093ull) ^
             (static_cast<std::uint64_t>(j) * 19349663ull) ^
             (static_cast<std::uint64_t>(k) * 83492791ull);
    }
  } // namespace

  PotentialContact
  potential_contact(const double *xa, const double *xb, const double penalty)
  {
    PotentialContact r;
    std::fill(r.fa, r.fa + 12, 0.);
    std::fill(r.fb, r.fb + 12, 0.);
    r.force    = {{0, 0, 0}};
    r.point    = {{0, 0, 0}};
    r.area     = 0;
    r.integral = 0;
    // Disjoint bounding boxes: no overlap (the cheap reject of most
    // candidate pairs of an intact body, before the barycentric maps).
    for (unsigned int d = 0; d < 3; ++d)
      {
        const double a_lo = std::min({xa[d], xa[3 + d], xa[6 + d], xa[9 + d]});
        const double a_hi = std::max({xa[d], xa[3 + d], xa[6 + d], xa[9 + d]});
        const double b_lo = std::min({xb[d], xb[3 + d], xb[6 + d], xb[9 + d]});
        const double b_hi = std::max({xb[d], xb[3 + d], xb[6 + d], xb[9 + d]});
        if (a_hi <= b_lo || b_hi <= a_lo)
          return r;
      }
    const Affine La = barycentric_map(xa), Lb = barycentric_map(xb);
    if (separated_by_face(La, xb) || separated_by_face(Lb, xa))
      return r;

    double area[2] = {0, 0}, moment[3] = {0, 0, 0};
    // pass 0: faces of b inside a, +p int phi_a n_b on a;
    // pass 1: faces of a inside b, -p int phi_b n_a on a.
    for (unsigned int pass = 0; pass < 2; ++pass)
      {
        const double *src  = pass == 0 ? xb : xa;
        const Affine &L    = pass == 0 ? La : Lb;
        const double  sign = pass == 0 ? 1. : -1.;
        for (unsigned int o = 0; o < 4; ++o)
          {
            Polygon poly;
            for (unsigned int k = 0; k < 3; ++k)
              {
                Vertex            &w = poly.v[k];
                const unsigned int i = tet_face[o][k];
                std::copy(src + 3 * i, src + 3 * i + 3, w.x);
                for (unsigned int j = 0; j < 4; ++j)
                  w.l[j] = L(j, w.x);
              }
            poly.n = 3;
            // the face lies outside a face plane of the other tet
            bool outside = false;
            for (unsigned int j = 0; j < 4 && !outside; ++j)
              outside = poly.v[0].l[j] <= 0 && poly.v[1].l[j] <= 0 &&
                        poly.v[2].l[j] <= 0;
            if (outside)
              continue;
            Vec3         n  = outward_face_normal(src, o);
            const double ln = norm(n);
            for (auto &c : n)
              c /= ln;

            // the part of the face inside the other tet (ping-pong buffers)
            Polygon        buf[2];
            const Polygon *cur = &poly;
            for (unsigned int j = 0; j < 4 && cur->n >= 3; ++j)
              {
                Polygon &out = (cur == &buf[0]) ? buf[1] : buf[0];
                cur          = &clip(*cur, j, 4, out);
              }
            if (cur->n < 3)
              continue;
            const Polygon &in_tet = *cur;
            // split by the sub-tets, where phi = 4 l_k is linear; a polygon
            // whose vertices share the smallest coordinate lies in one
            double       A = 0, I = 0, Ix[3] = {0, 0, 0};
            unsigned int kmin[max_vertices];
            bool         one = true;
            for (unsigned int i = 0; i < in_tet.n; ++i)
              {
                const double *l = in_tet.v[i].l;
                kmin[i]         = std::min_element(l, l + 4) - l;
                one             = one && kmin[i] == kmin[0];
              }
            if (one)
              integrate(in_tet, kmin[0], A, I, Ix);
            else
              for (unsigned int kk = 0; kk < 4; ++kk)
                {
                  Polygon        pb[2];
                  const Polygon *piece = &in_tet;
                  for (unsigned int j = 0; j < 4 && piece->n >= 3; ++j)
                    {
                      if (j == kk)
                        continue;
                      Polygon &out = (piece == &pb[0]) ? pb[1] : pb[0];
                      piece        = &clip(*piece, j, kk, out);
                    }
                  if (piece->n >= 3)
                    integrate(*piece, kk, A, I, Ix);
                }
            area[pass] += A;
            if (!(I > 0))
              continue;
            double c[3];
            for (unsigned int d = 0; d < 3; ++d)
              c[d] = Ix[d] / I;
            Vec3 dF;
            for (unsigned int d = 0; d < 3; ++d)
              dF[d] = sign * penalty * I * n[d];
            for (unsigned int i = 0; i < 4; ++i)
              {
                const double wa = La(i, c), wb = Lb(i, c);
                for (unsigned int d = 0; d < 3; ++d)
                  {
                    r.fa[3 * i + d] += wa * dF[d];
                    r.fb[3 * i + d] -= wb * dF[d];
                  }
              }
            for (unsigned int d = 0; d < 3; ++d)
              {
                r.force[d] += dF[d];
                moment[d] += I * c[d];
              }
            r.integral += I;
          }
      }
    if (!(r.integral > 0))
      return r;
    r.touching = true;
    r.area     = 0.5 * (area[0] + area[1]);
    for (unsigned int d = 0; d < 3; ++d)
      r.point[d] = moment[d] / r.integral;
    for (unsigned int i = 0; i < 4; ++i)
      {
        r.la[i] = La(i, r.point.data());
        r.lb[i] = Lb(i, r.point.data());
      }
    return r;
  }

  ContactSolver::ContactSolver(const FDEMModel       &model,
                               const Parameters::All &prm)
  {
    const unsigned int nm = prm.materials.size();
    n_materials           = nm;
    normal_penalty.resize(nm * nm);
    tangential_penalty.resize(nm * nm);
    friction.resize(nm * nm);
    for (const auto &mat : prm.materials)
      fracture_penalty.push_back(mat.fracture_penalty);
    for (unsigned int a = 0; a < nm; ++a)
      for (unsigned int b = 0; b < nm; ++b)
        {
          const auto &ma = prm.materials[a], &mb = prm.materials[b];
          normal_penalty[a * nm + b] =
            std::min(ma.normal_contact_penalty, mb.normal_contact_penalty);
          tangential_penalty[a * nm + b] =
            std::min(ma.tangential_contact_penalty,
                     mb.tangential_contact_penalty);
          friction[a * nm + b] = std::tan(
            std::min(ma.fracture_friction_angle, mb.fracture_friction_angle) *
            M_PI / 180.);
        }
    search_buffer = prm.contact.search_buffer;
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
    unsigned int broken = 0;
    for (const auto s : model.joint_state)
      broken += s != FailureMode::intact;
    if (broken == bonds_broken && bond_root.size() == model.n_nodes)
      return;
    bonds_broken = broken;
    // union-find of the nodes tied by intact joints
    bond_root.resize(model.n_nodes);
    std::iota(bond_root.begin(), bond_root.end(), 0u);
    auto find = [&](std::uint32_t i) {
      while (bond_root[i] != i)
        {
          bond_root[i] = bond_root[bond_root[i]];
          i            = bond_root[i];
        }
      return i;
    };
    for (unsigned int j = 0; j < model.n_joints; ++j)
      if (model.joint_state[j] == FailureMode::intact)
        for (unsigned int k = 0; k < 3; ++k)
          {
            const auto ra = find(model.joint_nodes[j][k]);
            const auto rb = find(model.joint_nodes[j][3 + k]);
            if (ra != rb)
              bond_root[std::max(ra, rb)] = std::min(ra, rb);
          }
    for (unsigned int i = 0; i < model.n_nodes; ++i)
      bond_root[i] = find(i);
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
    const double *p = &box[6 * i], *q = &box[6 * j];
    return p[0] <= q[3] && q[0] <= p[3] && p[1] <= q[4] && q[1] <= p[4] &&
           p[2] <= q[5] && q[2] <= p[5];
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
        const double *x = &model.x[12 * tets[i]];
        double       *b = &box[6 * i];
        for (unsigned int d = 0; d < 3; ++d)
          {
            b[d]     = std::min({x[d], x[3 + d], x[6 + d], x[9 + d]}) - half;
            b[3 + d] = std::max({x[d], x[3 + d], x[6 + d], x[9 + d]}) + half;
          }
      }
  }

  void
  ContactSolver::detect(const FDEMModel &model)
  {
    update_bonds(model);
    active_tets.clear();
    for (unsigned int t = 0; t < model.n_tets; ++t)
      if (takes_part(model, t))
        active_tets.push_back(t);
    const int n = active_tets.size();
    compute_boxes(model, active_tets);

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
    std::vector<std::int64_t> cells(3 * n);
    std::uint64_t             n_buckets = 1;
    while (n_buckets < 2 * static_cast<std::uint64_t>(n))
      n_buckets *= 2;
    std::vector<std::uint32_t> bucket_of(n), bucket_start(n_buckets + 1, 0),
      bucket_entries(n);
    for (int i = 0; i < n; ++i)
      {
        for (unsigned int d = 0; d < 3; ++d)
          cells[3 * i + d] = static_cast<std::int64_t>(std::floor(
            (0.5 * (box[6 * i + d] + box[6 * i + 3 + d]) - lo[d]) / cell));
        bucket_of[i] =
          cell_hash(cells[3 * i], cells[3 * i + 1], cells[3 * i + 2]) &
          (n_buckets - 1);
        ++bucket_start[bucket_of[i] + 1];
      }
    for (std::uint64_t b = 0; b < n_buckets; ++b)
      bucket_start[b + 1] += bucket_start[b];
    {
      std::vector<std::uint32_t> fill(bucket_start.begin(),
                                      bucket_start.end() - 1);
      for (int i = 0; i < n; ++i)
        bucket_entries[fill[bucket_of[i]]++] = i;
    }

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
                  const auto ta = active_tets[i], tb = active_tets[j];
                  if (bonded(model, ta, tb) ||
                      face_gap(&model.x[12 * ta], &model.x[12 * tb]) >
                        gap_limit)
                    continue;
                  emit(j);
                }
            }
    };
    std::vector<std::uint32_t> count(n + 1, 0);
#pragma omp parallel for schedule(dynamic, 256)
    for (int i = 0; i < n; ++i)
      {
        unsigned int c = 0;
        visit(i, [&](int) { ++c; });
        count[i + 1] = c;
      }
    for (int i = 0; i < n; ++i)
      count[i + 1] += count[i];
    std::vector<std::array<std::uint32_t, 2>> new_pairs(count[n]);
#pragma omp parallel for schedule(dynamic, 256)
    for (int i = 0; i < n; ++i)
      {
        auto pos = count[i];
        visit(i, [&](int j) {
          new_pairs[pos++] = {{active_tets[i], active_tets[j]}};
        });
        std::sort(new_pairs.begin() + count[i],
                  new_pairs.begin() + count[i + 1]);
      }

    // Carry the friction history of pairs that stay candidates.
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
    pairs.swap(new_pairs);
    history.swap(new_history);
    const std::size_t np = pairs.size();
    pair_force.assign(24 * np, 0.);
    pair_friction.assign(3 * np, 0.);
    pair_weights.assign(8 * np, 0.);
    pair_active.assign(np, 0);
    spring.assign(np, 0.);
    // Across a broken joint the contact takes the joint's normal stiffness:
    // a uniform closure d of the face gives 4 p A d (1/H_a + 1/H_b) by the
    // potential (H: the tets' heights over the face) and p_f A d / h by the
    // joint, so a joint that breaks in compression hands its force over
    // without a jump (a stiffer contact would release the energy of the
    // difference at every such break).
    penalty_scale.assign(np, 1.);
    for (std::size_t p = 0; p < np; ++p)
      {
        const auto a = pairs[p][0], b = pairs[p][1];
        const int  j = shared_joint(model, a, b);
        if (j < 0)
          continue;
        const double area = model.joint_area0[j];
        const double inv_heights =
          area / (3 * model.volume0[a]) + area / (3 * model.volume0[b]);
        const double pn =
          normal_penalty[model.material[a] * n_materials + model.material[b]];
        penalty_scale[p] =
          std::min(1.,
                   fracture_penalty[model.joint_material[j]] /
                     (4 * pn * model.joint_size[j] * inv_heights));
      }

    // CSR map tet -> pair entries (2 p + side), in pair order.
    tet_offset.assign(model.n_tets + 1, 0);
    for (const auto &p : pairs)
      {
        ++tet_offset[p[0] + 1];
        ++tet_offset[p[1] + 1];
      }
    for (unsigned int t = 0; t < model.n_tets; ++t)
      tet_offset[t + 1] += tet_offset[t];
    tet_entries.resize(2 * np);
    {
      std::vector<std::uint32_t> fill(tet_offset.begin(), tet_offset.end() - 1);
      for (std::size_t p = 0; p < np; ++p)
        {
          tet_entries[fill[pairs[p][0]]++] = 2 * p;
          tet_entries[fill[pairs[p][1]]++] = 2 * p + 1;
        }
    }
    x_detect                   = model.x;
    statistics.candidate_pairs = np;
    ++statistics.detections;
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

  void
  ContactSolver::add_forces(FDEMModel &model, const double dt, const bool broke)
  {
    bool redo = broke || statistics.detections == 0;
    if (!redo)
      {
        // has a node of a taking-part tet moved more than half the buffer?
        const int    n     = active_tets.size();
        const double limit = 0.25 * search_buffer * search_buffer;
        double       worst = 0;
#pragma omp parallel for schedule(static) reduction(max : worst)
        for (int i = 0; i < n; ++i)
          {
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
        redo = worst > limit;
      }
    if (redo)
      detect(model);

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
        const double vn = dot(vrel, n);
        const double hn = h[0] * n[0] + h[1] * n[1] + h[2] * n[2];
        const double k  = tangential_penalty[mp] * c.area;
        double       trial[3], t2 = 0;
        for (unsigned int d = 0; d < 3; ++d)
          {
            trial[d] = h[d] - hn * n[d] - k * (vrel[d] - vn * n[d]) * dt;
            t2 += trial[d] * trial[d];
          }
        const double cap = friction[mp] * fn;
        if (t2 > cap * cap)
          {
            const double s = cap / std::sqrt(t2);
            for (auto &tr : trial)
              tr *= s;
          }
        std::copy(trial, trial + 3, h);
        std::copy(trial, trial + 3, &pair_friction[3 * p]);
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
} // namespace fdem
