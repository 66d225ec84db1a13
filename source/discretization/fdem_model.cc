#include <deal.II/fe/fe.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>

#include <fdem/base/exceptions.h>
#include <fdem/discretization/fdem_model.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace fdem
{
  namespace
  {
    /// The nodes of each tet (4 per tet: their positions, DoFs and mesh
    /// vertices), its material and reference data, and the mesh's edge
    /// lengths and smallest height; a degenerate or inverted tet is refused.
    void
    read_tets(FDEMModel &m, const dealii::DoFHandler<3> &dh)
    {
      const auto                                  &fe = dh.get_fe();
      std::vector<dealii::types::global_dof_index> dofs(fe.n_dofs_per_cell());

      for (const auto &cell : dh.active_cell_iterators())
        {
          // a fully distributed triangulation holds its own and ghost tets
          if (cell->is_artificial())
            throw std::logic_error("FDEMModel::build: an artificial cell");
          const unsigned int t = cell->active_cell_index();
          // ids above 255 are refused by the set-up (Simulator::setup)
          m.material[t] = cell->material_id();
          for (unsigned int v = 0; v < 4; ++v)
            {
              m.tet_vertex[4 * t + v] = cell->vertex_index(v);
              for (unsigned int d = 0; d < 3; ++d)
                m.X0[3 * (4 * t + v) + d] = cell->vertex(v)[d];
            }
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < dofs.size(); ++i)
            {
              const auto ci = fe.system_to_component_index(i);
              m.dof[3 * (4 * t + ci.second) + ci.first] = dofs[i];
            }

          const double *xt   = &m.X0[12 * t];
          const Mat3    dX   = edge_matrix(xt);
          const double  vol  = determinant(dX) / 6.0;
          double        lmax = 0, lmin = std::numeric_limits<double>::max();
          for (unsigned int a = 0; a < 4; ++a)
            for (unsigned int b = a + 1; b < 4; ++b)
              {
                const double l = norm(sub(xt + 3 * b, xt + 3 * a));
                lmax           = std::max(lmax, l);
                lmin           = std::min(lmin, l);
              }
          std::ostringstream where;
          where << "tetrahedron " << t << " at " << cell->center();
          if (std::abs(vol) < 1e-9 * lmax * lmax * lmax)
            throw InputError("The mesh has a degenerate " + where.str() +
                             " (zero volume): fix or remesh.");
          if (vol < 0)
            throw InputError(
              "The mesh has an inverted " + where.str() +
              " (negative volume): fix the node order or remesh.");
          m.min_edge = std::min(m.min_edge, lmin);
          m.max_edge = std::max(m.max_edge, lmax);
          // smallest height: 3 V / largest face area
          double amax = 0;
          for (unsigned int o = 0; o < 4; ++o)
            amax = std::max(amax, 0.5 * norm(outward_face_normal(xt, o)));
          m.min_height = std::min(m.min_height, 3 * vol / amax);

          m.reference_inverse[t] = inverse(dX);
          m.volume0[t]           = vol;
        }
    }

    /// The joints on interior faces and the boundary faces on the outer
    /// boundary, each face ordered so that its normal points out of its
    /// (first) tet.
    void
    make_joints_and_faces(FDEMModel &m, const dealii::Triangulation<3> &tria)
    {
      m.joint_nodes.clear();
      m.joint_tets.clear();
      m.joint_size.clear();
      m.joint_area0.clear();
      m.joint_material.clear();
      m.boundary_faces.clear();
      auto local_vertex = [](const auto &cell, const unsigned int global) {
        for (unsigned int v = 0; v < 4; ++v)
          if (cell->vertex_index(v) == global)
            return v;
        return 4u;
      };
      for (const auto &cell : tria.active_cell_iterators())
        {
          const unsigned int a = cell->active_cell_index();
          for (unsigned int f = 0; f < 4; ++f)
            {
              unsigned int gv[3], la[3];
              for (unsigned int k = 0; k < 3; ++k)
                {
                  gv[k] = cell->face(f)->vertex_index(k);
                  la[k] = local_vertex(cell, gv[k]);
                }
              // Order the face so that its normal points out of tet a.
              const double *xa       = &m.X0[12 * a];
              unsigned int  opposite = 6 - la[0] - la[1] - la[2];
              const Vec3    n = cross(sub(xa + 3 * la[1], xa + 3 * la[0]),
                                   sub(xa + 3 * la[2], xa + 3 * la[0]));
              if (dot(n, sub(xa + 3 * la[0], xa + 3 * opposite)) < 0)
                {
                  std::swap(gv[1], gv[2]);
                  std::swap(la[1], la[2]);
                }
              const double area =
                0.5 * norm(cross(sub(xa + 3 * la[1], xa + 3 * la[0]),
                                 sub(xa + 3 * la[2], xa + 3 * la[0])));

              if (cell->at_boundary(f))
                {
                  // a ghost tet's face at the edge of a process's layer of
                  // ghosts (LocalModel) is no outer face: the owners of the
                  // tets of the outer faces keep them
                  if (!cell->is_locally_owned())
                    continue;
                  m.boundary_faces.push_back(
                    {a,
                     {{4 * a + la[0], 4 * a + la[1], 4 * a + la[2]}},
                     static_cast<unsigned int>(cell->face(f)->boundary_id()),
                     area});
                  continue;
                }
              const auto         nb = cell->neighbor(f);
              const unsigned int b  = nb->active_cell_index();
              if (b < a)
                continue; // the joint was made from the other side
              const unsigned int           fb = cell->neighbor_of_neighbor(f);
              const unsigned int           j  = m.joint_nodes.size();
              std::array<std::uint32_t, 6> nodes;
              for (unsigned int k = 0; k < 3; ++k)
                {
                  nodes[k]     = 4 * a + la[k];
                  nodes[3 + k] = 4 * b + local_vertex(nb, gv[k]);
                }
              m.joint_nodes.push_back(nodes);
              m.joint_tets.push_back(a);
              m.joint_tets.push_back(b);
              m.face_joint[4 * a + f]  = 2 * j;
              m.face_joint[4 * b + fb] = 2 * j + 1;
              // characteristic size h: the mean edge length of the face
              double h = 0;
              for (unsigned int k = 0; k < 3; ++k)
                h += norm(sub(xa + 3 * la[(k + 1) % 3], xa + 3 * la[k])) / 3.;
              m.joint_size.push_back(h);
              m.joint_area0.push_back(area);
              m.joint_material.push_back(
                m.material[a]); // the solver picks the weaker
            }
        }
    }
  } // namespace

  void
  FDEMModel::build(const dealii::Triangulation<3> &tria,
                   const dealii::DoFHandler<3>    &dh)
  {
    n_tets  = tria.n_active_cells();
    n_nodes = 4 * n_tets;
    X0.assign(3 * n_nodes, 0.);
    mass.assign(n_nodes, 0.);
    dof.assign(3 * n_nodes, 0);
    reference_inverse.resize(n_tets);
    volume0.resize(n_tets);
    material.resize(n_tets);
    face_joint.assign(4 * n_tets, -1);
    tet_vertex.assign(4 * n_tets, 0);

    min_edge   = std::numeric_limits<double>::max();
    max_edge   = 0;
    min_height = std::numeric_limits<double>::max();

    read_tets(*this, dh);
    make_joints_and_faces(*this, tria);
    n_joints = joint_nodes.size();
    joint_damage.assign(n_joints, 0.);
    joint_plastic_slip.assign(2 * n_joints, 0.);
    joint_plastic_length.assign(n_joints, 0.);
    joint_normal_stress.assign(n_joints, 0.);
    joint_shear_stress.assign(n_joints, 0.);
    joint_opening.assign(n_joints, 0.);
    joint_slip.assign(n_joints, 0.);
    joint_work.assign(n_joints, 0.);
    const std::size_t n_pair_values =
      std::size_t(9) * pair_group * ((n_joints + pair_group - 1) / pair_group);
    joint_delta.assign(n_pair_values, 0.);
    joint_state.assign(n_joints, FailureMode::intact);
    joint_force.assign(n_pair_values, 0.);

    x = X0;
    v.assign(3 * n_nodes, 0.);
    f.assign(3 * n_nodes, 0.);
  }

  void
  FDEMModel::build(const dealii::Triangulation<3> &tria)
  {
    const dealii::FESystem<3> fe(dealii::FE_SimplexDGP<3>(1), 3);
    dealii::DoFHandler<3>     dh(tria);
    dh.distribute_dofs(fe);
    build(tria, dh);
  }

  std::size_t
  FDEMModel::memory_consumption() const
  {
    const auto bytes = [](const auto &...a) {
      return ((a.capacity() * sizeof(a[0])) + ...);
    };
    return bytes(X0, x, v, f, mass, dof) +
           bytes(reference_inverse,
                 volume0,
                 material,
                 face_joint,
                 tet_vertex,
                 grain) +
           bytes(joint_nodes,
                 joint_tets,
                 joint_size,
                 joint_area0,
                 joint_material,
                 joint_tensile_strength,
                 joint_cohesion) +
           bytes(joint_damage,
                 joint_plastic_slip,
                 joint_plastic_length,
                 joint_normal_stress,
                 joint_shear_stress,
                 joint_opening,
                 joint_slip,
                 joint_work) +
           bytes(joint_delta, joint_state, joint_force, boundary_faces);
  }

  std::vector<std::uint32_t>
  FDEMModel::bonded_roots() const
  {
    std::vector<std::uint32_t> root(n_nodes);
    std::iota(root.begin(), root.end(), 0u);
    const auto find = [&root](std::uint32_t i) {
      while (root[i] != i)
        {
          root[i] = root[root[i]];
          i       = root[i];
        }
      return i;
    };
    for (unsigned int j = 0; j < n_joints; ++j)
      if (joint_state[j] == FailureMode::intact)
        for (unsigned int k = 0; k < 3; ++k)
          {
            const auto ra = find(joint_nodes[j][k]);
            const auto rb = find(joint_nodes[j][3 + k]);
            if (ra != rb)
              root[std::max(ra, rb)] = std::min(ra, rb);
          }
    for (unsigned int i = 0; i < n_nodes; ++i)
      root[i] = find(i);
    return root;
  }

  FDEMModel::VertexNodes
  FDEMModel::vertex_nodes() const
  {
    VertexNodes  vn;
    unsigned int n_vertices = 0;
    for (const auto w : tet_vertex)
      n_vertices = std::max(n_vertices, w + 1);
    vn.offset.assign(n_vertices + 1, 0);
    for (const auto w : tet_vertex)
      ++vn.offset[w + 1];
    for (unsigned int w = 0; w < n_vertices; ++w)
      vn.offset[w + 1] += vn.offset[w];
    vn.nodes.resize(tet_vertex.size());
    std::vector<std::uint32_t> fill(vn.offset.begin(), vn.offset.end() - 1);
    for (std::size_t n = 0; n < tet_vertex.size(); ++n)
      vn.nodes[fill[tet_vertex[n]]++] = n;
    return vn;
  }

  std::string
  FDEMModel::summary() const
  {
    std::ostringstream s;
    s << "Mesh: " << n_tets << " tetrahedra, " << n_joints
      << " joint elements, " << boundary_faces.size() << " boundary faces, "
      << n_nodes << " FDEM nodes\n"
      << "      edge length " << min_edge << " .. " << max_edge
      << " m, smallest element height " << min_height << " m";
    return s.str();
  }

  unsigned int
  FDEMModel::n_material_ids() const
  {
    unsigned int n = 0;
    for (const auto m : material)
      n = std::max<unsigned int>(n, m + 1);
    return n;
  }

  void
  FDEMModel::assign_materials(const std::vector<double> &density,
                              const std::vector<double> &tensile_strength,
                              const bool broken_material_interfaces)
  {
    // Lumped nodal masses, eq 13: a quarter of the tet's mass.
    for (unsigned int t = 0; t < n_tets; ++t)
      for (unsigned int i = 0; i < 4; ++i)
        mass[4 * t + i] = density[material[t]] * volume0[t] / 4.;

    // A joint between two materials follows the weaker one's law.
    for (unsigned int j = 0; j < n_joints; ++j)
      {
        const auto ma = material[joint_tets[2 * j]];
        const auto mb = material[joint_tets[2 * j + 1]];
        joint_material[j] =
          tensile_strength[mb] < tensile_strength[ma] ? mb : ma;
        if (grain_boundary(j))
          joint_material[j] += density.size();
      }

    // Pre-existing fractures: joints between materials start broken.
    if (broken_material_interfaces)
      for (unsigned int j = 0; j < n_joints; ++j)
        if (material[joint_tets[2 * j]] != material[joint_tets[2 * j + 1]])
          {
            joint_state[j]  = FailureMode::pre_existing;
            joint_damage[j] = 1;
          }
  }

  void
  FDEMModel::state(Checkpoint               &c,
                   const Checkpoint::Pieces &nodes,
                   const Checkpoint::Pieces &joints)
  {
    // values per node or joint
    c.item("model.x", x, nodes, 3);
    c.item("model.v", v, nodes, 3);
    c.item("model.joint_damage", joint_damage, joints, 1);
    c.item("model.joint_plastic_slip", joint_plastic_slip, joints, 2);
    c.item("model.joint_plastic_length", joint_plastic_length, joints, 1);
    c.item("model.joint_normal_stress", joint_normal_stress, joints, 1);
    // the joint law's last tau, o and s: of the damaged and broken joints
    // (those of undamaged ones depend on which steps took the elastic path,
    // which depends on the joints' groups: 0 in the file)
    for (auto *a : {&joint_shear_stress, &joint_opening, &joint_slip})
      {
        const char *name = a == &joint_shear_stress ?
                             "model.joint_shear_stress" :
                           a == &joint_opening ? "model.joint_opening" :
                                                 "model.joint_slip";
        if (!c.writing())
          {
            c.item(name, *a, joints, 1);
            continue;
          }
        std::vector<double> kept(*a);
        for (std::size_t j = 0; j < kept.size(); ++j)
          if (joint_damage[j] == 0 && joint_state[j] == FailureMode::intact)
            kept[j] = 0;
        c.item(name, kept, joints, 1);
      }
    c.item("model.joint_work", joint_work, joints, 1);
    // the pair values joint by joint (pair_value())
    for (auto *a : {&joint_delta, &joint_force})
      {
        std::vector<double> natural(9 * std::size_t(n_joints));
        for (unsigned int j = 0; j < n_joints; ++j)
          for (unsigned int k = 0; k < 9; ++k)
            natural[9 * std::size_t(j) + k] = (*a)[pair_value(j, k)];
        c.item(a == &joint_delta ? "model.joint_delta" : "model.joint_force",
               natural,
               joints,
               9);
        for (unsigned int j = 0; j < n_joints; ++j)
          for (unsigned int k = 0; k < 9; ++k)
            (*a)[pair_value(j, k)] = natural[9 * std::size_t(j) + k];
      }
    std::vector<std::uint8_t> states(joint_state.size());
    for (std::size_t j = 0; j < states.size(); ++j)
      states[j] = static_cast<std::uint8_t>(joint_state[j]);
    c.item("model.joint_state", states, joints, 1);
    for (std::size_t j = 0; j < states.size(); ++j)
      joint_state[j] = static_cast<FailureMode>(states[j]);
  }
} // namespace fdem
