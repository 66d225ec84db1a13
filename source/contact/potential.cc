#include <fdem/contact/potential.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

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
} // namespace fdem
