#include <fdem/base/parameter_tools.h>
#include <fdem/mechanics/boundary_conditions.h>

#include <map>

namespace fdem
{
  BoundaryConditions::BoundaryConditions(
    const FDEMModel                                   &model,
    const std::vector<Parameters::Boundary>           &boundaries,
    const std::vector<Parameters::MechanicalMaterial> &materials,
    const std::vector<unsigned int>                   &mesh_ids)
  {
    // Boundary conditions.
    std::map<unsigned int, bool> ids_in_mesh;
    for (const auto &bf : model.boundary_faces)
      ids_in_mesh[bf.boundary_id] = true;
    for (const unsigned int id : mesh_ids)
      ids_in_mesh[id] = true;
    std::map<std::pair<std::uint32_t, unsigned int>, std::uint8_t> constrained;
    for (unsigned int b = 0; b < boundaries.size(); ++b)
      {
        const auto &bc   = boundaries[b];
        const auto  name = "boundary conditions/bc " + std::to_string(b);
        bc_type.push_back(bc.boundary_id < 0 ? Parameters::BoundaryType::none :
                                               bc.type);
        bc_function.emplace_back();
        if (bc_type.back() == Parameters::BoundaryType::none)
          continue;
        require_boundary_id_in_mesh(ids_in_mesh, bc.boundary_id, name);
        const auto &kind = Parameters::boundary_kind(bc.type);
        if (kind.n_components > 0)
          bc_function.back() =
            std::make_unique<TimeFunction>(bc.function,
                                           bc.n_function_components(),
                                           name + "/function");
        for (unsigned int i = 0; i < model.boundary_faces.size(); ++i)
          {
            const auto &bf = model.boundary_faces[i];
            if (bf.boundary_id != static_cast<unsigned int>(bc.boundary_id))
              continue;
            if (kind.acts == Parameters::BoundaryKind::Acts::faces)
              loaded_faces.push_back(
                {i, static_cast<std::uint8_t>(b), model.boundary_faces[i].tet});
            else
              for (const auto n : bf.nodes)
                for (unsigned int c = 0; c < 3; ++c)
                  if (bc.components[c])
                    constrained[{n, c}] = b; // a later slot wins
          }
      }
    // Fixed and rigidly moved materials (platens): every node is held, by
    // a condition slot of its own after the boundary slots.
    for (unsigned int m = 0; m < materials.size(); ++m)
      {
        const auto &mat = materials[m];
        if (mat.motion == Parameters::Motion::free)
          continue;
        const unsigned int slot = bc_type.size();
        bc_type.push_back(mat.motion == Parameters::Motion::fixed ?
                            Parameters::BoundaryType::fixed :
                            Parameters::BoundaryType::velocity);
        bc_function.emplace_back();
        if (mat.motion == Parameters::Motion::velocity)
          bc_function.back() = std::make_unique<TimeFunction>(
            mat.velocity, 3, "material " + std::to_string(m) + "/velocity");
        for (unsigned int t = 0; t < model.n_tets; ++t)
          if (model.material[t] == m)
            for (unsigned int i = 0; i < 4; ++i)
              for (unsigned int c = 0; c < 3; ++c)
                constrained[{4 * t + i, c}] = slot;
      }
    for (const auto &c : constrained)
      constraints.push_back(
        {c.first.first, static_cast<std::uint8_t>(c.first.second), c.second});
    face_work.assign(loaded_faces.size(), 0.);
    constraint_work.assign(constraints.size(), 0.);
    // every function finite where it acts, from t = 0
    const std::string bad = non_finite_function(model, 0);
    if (!bad.empty())
      for (unsigned int b = 0; b < bc_function.size(); ++b)
        if (bc_function[b] && bc_function[b]->name() == bad)
          {
            for (const auto &lf : loaded_faces)
              if (lf.bc == b)
                {
                  const double c0[3] = {face_centre(model, lf.face, 0),
                                        face_centre(model, lf.face, 1),
                                        face_centre(model, lf.face, 2)};
                  bc_function[b]->require_finite_at(c0, 0);
                }
            for (const auto &c : constraints)
              if (c.bc == b)
                bc_function[b]->require_finite_at(&model.X0[3 * c.node], 0);
          }
  }

  double
  BoundaryConditions::face_centre(const FDEMModel   &model,
                                  const unsigned int face,
                                  const unsigned int d)
  {
    const auto &bf = model.boundary_faces[face];
    return (model.X0[3 * bf.nodes[0] + d] + model.X0[3 * bf.nodes[1] + d] +
            model.X0[3 * bf.nodes[2] + d]) /
           3.;
  }

  std::string
  BoundaryConditions::non_finite_function(const FDEMModel &model,
                                          const double     time) const
  {
    for (const auto &lf : loaded_faces)
      {
        const double c0[3] = {face_centre(model, lf.face, 0),
                              face_centre(model, lf.face, 1),
                              face_centre(model, lf.face, 2)};
        if (!bc_function[lf.bc]->is_finite_at(c0, time))
          return bc_function[lf.bc]->name();
      }
    for (const auto &c : constraints)
      if (bc_function[c.bc] &&
          !bc_function[c.bc]->is_finite_at(&model.X0[3 * c.node], time))
        return bc_function[c.bc]->name();
    return "";
  }

  BoundaryConditions::~BoundaryConditions() = default;

  void
  BoundaryConditions::add_loads(FDEMModel       &model,
                                const double     time,
                                const double     dt,
                                const Partition &partition)
  {
    double *const f = model.f.data();
    face_work.resize(loaded_faces.size(), 0.);
    for (unsigned int i = 0; i < loaded_faces.size(); ++i)
      {
        const auto &lf = loaded_faces[i];
        const auto &bf = model.boundary_faces[lf.face];
        if (!partition.owns_tet(bf.tet))
          continue;
        const TimeFunction &fun   = *bc_function[lf.bc];
        const double        c0[3] = {face_centre(model, lf.face, 0),
                                     face_centre(model, lf.face, 1),
                                     face_centre(model, lf.face, 2)};
        Vec3                force;
        if (bc_type[lf.bc] == Parameters::BoundaryType::traction)
          for (unsigned int d = 0; d < 3; ++d)
            force[d] = fun.value(c0, time, d) * bf.reference_area / 3.;
        else
          {
            // follower pressure on the current face: -p n A
            const double *x = model.x.data();
            const Vec3    an =
              cross(sub(x + 3 * bf.nodes[1], x + 3 * bf.nodes[0]),
                    sub(x + 3 * bf.nodes[2], x + 3 * bf.nodes[0]));
            const double p = fun.value(c0, time, 0);
            for (unsigned int d = 0; d < 3; ++d)
              force[d] = -p * 0.5 * an[d] / 3.;
          }
        // work with the velocity of the previous half step (first order)
        for (const auto n : bf.nodes)
          for (unsigned int d = 0; d < 3; ++d)
            {
              f[3 * n + d] += force[d];
              face_work[i] += force[d] * model.v[3 * n + d] * dt;
            }
      }
  }

  void
  BoundaryConditions::apply_constraints(FDEMModel       &model,
                                        const double     time,
                                        const double     dt,
                                        const double    *mass,
                                        const Partition &partition)
  {
    constraint_work.resize(constraints.size(), 0.);
    double *const x = model.x.data();
    double *const v = model.v.data();
    // uniform functions are evaluated once per boundary condition
    auto &uniform = uniform_values;
    uniform.resize(bc_function.size());
    for (unsigned int b = 0; b < bc_function.size(); ++b)
      if (bc_function[b] && bc_function[b]->is_uniform() &&
          bc_function[b]->n_components() == 3)
        {
          const double origin[3] = {0, 0, 0};
          const double tb = bc_type[b] == Parameters::BoundaryType::velocity ?
                              time + 0.5 * dt :
                              time + dt;
          for (unsigned int c = 0; c < 3; ++c)
            uniform[b][c] = bc_function[b]->value(origin, tb, c);
        }
    for (unsigned int k = 0; k < constraints.size(); ++k)
      {
        const auto &c = constraints[k];
        if (!partition.owns_node(c.node))
          continue;
        const unsigned int i      = 3 * c.node + c.component;
        const double       x_old  = x[i] - dt * v[i];
        const double       v_free = v[i];
        const auto         type   = bc_type[c.bc];
        double             v_new  = 0;
        if (type == Parameters::BoundaryType::velocity)
          v_new = bc_function[c.bc]->is_uniform() ?
                    uniform[c.bc][c.component] :
                    bc_function[c.bc]->value(&model.X0[3 * c.node],
                                             time + 0.5 * dt,
                                             c.component);
        else if (type == Parameters::BoundaryType::displacement)
          {
            const double u = bc_function[c.bc]->is_uniform() ?
                               uniform[c.bc][c.component] :
                               bc_function[c.bc]->value(&model.X0[3 * c.node],
                                                        time + dt,
                                                        c.component);
            v_new          = (model.X0[i] + u - x_old) / dt;
          }
        v[i] = v_new;
        x[i] = x_old + dt * v_new;
        // reaction force that enforces the constraint, and its work
        const double reaction = mass[c.node] * (v_new - v_free) / dt;
        constraint_work[k] += reaction * v_new * dt;
      }
  }

  double
  BoundaryConditions::work(const Partition &partition) const
  {
    // each process's own faces and constraints follow each other in the
    // whole mesh's lists (by tet, by node), in process order, so the own
    // items of all processes in process order are the whole lists
    std::vector<double> faces, nodes;
    for (unsigned int i = 0; i < loaded_faces.size(); ++i)
      if (partition.owns_tet(loaded_faces[i].tet))
        faces.push_back(face_work[i]);
    for (unsigned int k = 0; k < constraints.size(); ++k)
      if (partition.owns_node(constraints[k].node))
        nodes.push_back(constraint_work[k]);
    double w = 0;
    for (const double x : partition.all_gather(faces))
      w += x;
    for (const double x : partition.all_gather(nodes))
      w += x;
    return w;
  }

  void
  BoundaryConditions::state(Checkpoint &c, const Partition &partition)
  {
    // each process's own items, at their places in the whole lists
    face_work.resize(loaded_faces.size(), 0.);
    constraint_work.resize(constraints.size(), 0.);
    std::vector<std::uint32_t> own_faces, own_constraints;
    for (unsigned int i = 0; i < loaded_faces.size(); ++i)
      if (partition.owns_tet(loaded_faces[i].tet))
        own_faces.push_back(i);
    for (unsigned int k = 0; k < constraints.size(); ++k)
      if (partition.owns_node(constraints[k].node))
        own_constraints.push_back(k);
    // the whole lists are the processes' own items in process order
    // (work())
    const auto piece = [&](const std::vector<std::uint32_t> &own,
                           const std::size_t                 n) {
      const auto [first, total] = partition.offset_and_total(own.size());
      std::vector<std::uint64_t> whole(n, 0); // (others' items: not read)
      for (std::size_t k = 0; k < own.size(); ++k)
        whole[own[k]] = first + k;
      return Checkpoint::Pieces::part(total, std::move(whole), own);
    };
    c.item("boundary_conditions.face_work",
           face_work,
           piece(own_faces, face_work.size()),
           1);
    c.item("boundary_conditions.constraint_work",
           constraint_work,
           piece(own_constraints, constraint_work.size()),
           1);
  }

} // namespace fdem
