// The distributed model: each MPI process's part of the mesh
// (LocalModel, on deal.II's fully distributed triangulation) against the
// whole model of the same mesh, value by value through the global ids.
// Run by ctest under mpirun with 1 to 4 processes.
#include <deal.II/base/mpi.h>

#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>
#include <fdem/discretization/local_model.h>
#include <fdem/discretization/partition.h>
#include <fdem/mesh/mesh.h>
#include <fdem/simulator/simulator.h>

#include "check.h"
#include "prm_blocks.h"

#include <array>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>
#include <string>

#include <omp.h>

using namespace fdem;

namespace
{
  template <typename T>
  bool
  same_bits(const T &a, const T &b)
  {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
  }

  /// Every array of @p part against @p whole through the global ids.
  void
  compare(const LocalModel &part, FDEMModel &whole, const MPI_Comm comm)
  {
    const FDEMModel &m = part.model;
    const TetRanges  ranges(whole.n_tets, comm);
    CHECK(part.n_global_tets == whole.n_tets);
    CHECK(part.n_global_joints == whole.n_joints);
    CHECK(part.own_end - part.own_begin == ranges.tet_end - ranges.tet_begin);
    CHECK(part.global_tet[part.own_begin] == ranges.tet_begin);
    if (n_processes(comm) > 1)
      CHECK(m.n_tets < whole.n_tets);
    unsigned int bad_tets = 0, bad_faces = 0, bad_joints = 0;
    for (unsigned int t = 0; t < m.n_tets; ++t)
      {
        const unsigned int g  = part.global_tet[t];
        bool               ok = m.material[t] == whole.material[g] &&
                  same_bits(m.volume0[t], whole.volume0[g]) &&
                  same_bits(m.reference_inverse[t], whole.reference_inverse[g]);
        for (unsigned int i = 0; i < 12; ++i)
          ok = ok && same_bits(m.X0[12 * t + i], whole.X0[12 * g + i]) &&
               m.dof[12 * t + i] == whole.dof[12 * g + i];
        for (unsigned int v = 0; v < 4; ++v)
          ok = ok && same_bits(m.mass[4 * t + v], whole.mass[4 * g + v]);
        bad_tets += !ok;
        // a face's joint: the same (global) joint and side; a ghost's face
        // may lack its joint where the other tet is outside the part
        const bool own = t >= part.own_begin && t < part.own_end;
        for (unsigned int fc = 0; fc < 4; ++fc)
          {
            const int code = m.face_joint[4 * t + fc];
            const int want = whole.face_joint[4 * g + fc];
            if (code < 0)
              bad_faces += own && want >= 0;
            else
              bad_faces +=
                int(2 * part.global_joint[code >> 1] + (code & 1)) != want;
          }
      }
    std::set<unsigned int> held;
    for (unsigned int j = 0; j < m.n_joints; ++j)
      {
        const unsigned int G = part.global_joint[j];
        held.insert(G);
        bool ok = same_bits(m.joint_size[j], whole.joint_size[G]) &&
                  same_bits(m.joint_area0[j], whole.joint_area0[G]) &&
                  m.joint_material[j] == whole.joint_material[G] &&
                  m.joint_state[j] == whole.joint_state[G];
        for (unsigned int s = 0; s < 2; ++s)
          ok = ok && part.global_tet[m.joint_tets[2 * j + s]] ==
                       whole.joint_tets[2 * G + s];
        for (unsigned int p = 0; p < 6; ++p)
          ok = ok &&
               part.global_node(m.joint_nodes[j][p]) == whole.joint_nodes[G][p];
        bad_joints += !ok;
      }
    // every joint with a tet of this process's is here
    unsigned int missing = 0;
    for (unsigned int j = 0; j < whole.n_joints; ++j)
      if ((ranges.owns_tet(whole.joint_tets[2 * j]) ||
           ranges.owns_tet(whole.joint_tets[2 * j + 1])) &&
          held.count(j) == 0)
        ++missing;
    // the outer faces of the own tets, in the whole model's order
    std::vector<const BoundaryFace *> own_faces;
    for (const auto &bf : whole.boundary_faces)
      if (ranges.owns_tet(bf.tet))
        own_faces.push_back(&bf);
    CHECK(m.boundary_faces.size() == own_faces.size());
    unsigned int bad_boundary = 0;
    for (std::size_t i = 0;
         i < std::min(m.boundary_faces.size(), own_faces.size());
         ++i)
      {
        const BoundaryFace &a = m.boundary_faces[i], &b = *own_faces[i];
        bool                ok = part.global_tet[a.tet] == b.tet &&
                  a.boundary_id == b.boundary_id &&
                  same_bits(a.reference_area, b.reference_area);
        for (unsigned int k = 0; k < 3; ++k)
          ok = ok && part.global_node(a.nodes[k]) == b.nodes[k];
        bad_boundary += !ok;
      }
    std::cout << "process " << this_process(comm) << ": " << m.n_tets
              << " tets (" << part.own_end - part.own_begin << " own) of "
              << whole.n_tets << ", " << m.n_joints << " joints of "
              << whole.n_joints << "; " << part.memory_consumption() / 1024
              << " KiB; differing: tets " << bad_tets << ", faces " << bad_faces
              << ", joints " << bad_joints << ", missing joints " << missing
              << ", outer faces " << bad_boundary << std::endl;
    CHECK(bad_tets == 0);
    CHECK(bad_faces == 0);
    CHECK(bad_joints == 0);
    CHECK(missing == 0);
    CHECK(bad_boundary == 0);
  }

  void
  prepare(dealii::Triangulation<3> &tria)
  {
    renumber_spatially(tria);
    // two materials, so that the joints' weaker side and the masses differ
    for (const auto &cell : tria.active_cell_iterators())
      cell->set_material_id(cell->center()[0] > cell->center()[1] ? 1 : 0);
  }

  /// The parts of @p serial (prepare()d here) against its whole model, and
  /// @p made_on_first, the parts of the same mesh made on process 0 alone.
  void
  check_mesh(dealii::Triangulation<3> &serial,
             LocalModel               *made_on_first = nullptr)
  {
    const MPI_Comm comm = MPI_COMM_WORLD;
    prepare(serial);
    const std::vector<double> density = {2600, 2900}, strength = {5e6, 3e6};

    FDEMModel whole;
    whole.build(serial);
    whole.assign_materials(density, strength, true);

    // from the mesh on every process, and from the mesh on the first
    // process only (its copy of the serial mesh)
    for (const bool in_groups : {false, true})
      {
        const auto make = [&serial](dealii::Triangulation<3> &tria) {
          tria.copy_triangulation(serial);
        };
        LocalModel part =
          in_groups ? LocalModel(make, comm) : LocalModel(serial, comm);
        part.model.assign_materials(density, strength, true);
        compare(part, whole, comm);
      }
    if (made_on_first)
      {
        made_on_first->model.assign_materials(density, strength, true);
        compare(*made_on_first, whole, comm);
      }
    LocalModel        part(serial, comm);
    const std::size_t all =
      dealii::Utilities::MPI::sum(part.model.n_tets - 0ul, comm);
    if (this_process(comm) == 0)
      std::cout << "tets held over all processes: " << all << " for "
                << whole.n_tets << " (" << double(all) / whole.n_tets
                << "x); the whole model " << whole.memory_consumption() / 1024
                << " KiB, with its triangulation "
                << (whole.memory_consumption() + serial.memory_consumption()) /
                     1024
                << " KiB" << std::endl;
  }

  /// The built-in box from the origin to @p upper, @p n cubes a side.
  void
  make_box(dealii::Triangulation<3>          &tria,
           const dealii::Point<3>            &upper,
           const std::array<unsigned int, 3> &n)
  {
    Parameters::Mesh prm;
    prm.source           = Parameters::MeshSource::box;
    prm.box_lower        = dealii::Point<3>(0, 0, 0);
    prm.box_upper        = upper;
    prm.box_subdivisions = n;
    prm.spatial_order    = false;
    create_mesh(prm, ".", tria);
  }

  void
  local_model_box()
  {
    dealii::Triangulation<3> serial;
    make_box(serial, dealii::Point<3>(0.3, 0.2, 0.1), {{9, 6, 3}});
    check_mesh(serial);
  }

  void
  local_model_cylinder()
  {
    // an unstructured mesh (gmsh), meshed by process 0
    const MPI_Comm    comm = MPI_COMM_WORLD;
    const std::string dir =
      "local_model_cylinder_np" + std::to_string(n_processes(comm));
    Parameters::Mesh prm;
    prm.source                   = Parameters::MeshSource::hollow_cylinder;
    prm.cylinder_inner_radius    = 0.01;
    prm.cylinder_outer_radius    = 0.05;
    prm.cylinder_height          = 0.02;
    prm.cylinder_mesh_size       = 0.008;
    prm.cylinder_inner_mesh_size = 0;
    prm.spatial_order            = false;
    // the parts from the mesh that gmsh makes on process 0 alone
    LocalModel on_first(
      [&](dealii::Triangulation<3> &tria) {
        std::filesystem::create_directories(dir);
        create_mesh(prm, dir, tria);
        prepare(tria);
      },
      comm);
    // the whole mesh for the reference: every process reads the .msh
    dealii::Triangulation<3> serial;
    create_mesh(prm, dir, serial, false);
    check_mesh(serial, &on_first);
  }

  // A mesh that fails on the process that makes it, and a mesh of fewer
  // blocks than processes, stop every process with the same InputError
  // (none waits for the others).
  void
  local_model_refusals()
  {
    const MPI_Comm comm    = MPI_COMM_WORLD;
    const auto     refused = [&](const auto &make_mesh) -> std::string {
      try
        {
          LocalModel part(make_mesh, comm);
        }
      catch (const InputError &e)
        {
          return e.what();
        }
      return "";
    };
    const std::string bad = refused([](dealii::Triangulation<3> &) {
      throw InputError("no such mesh here");
    });
    std::cout << "process " << this_process(comm) << ": '" << bad << "'\n";
    CHECK(bad == "no such mesh here");
    // one cube of 5 or 6 tets: one block
    const std::string tiny = refused([](dealii::Triangulation<3> &tria) {
      make_box(tria, dealii::Point<3>(1, 1, 1), {{1, 1, 1}});
    });
    std::cout << "process " << this_process(comm) << ": '" << tiny << "'\n";
    if (n_processes(comm) > 1)
      CHECK(tiny.find("it can be shared by at most 1 processes") !=
            std::string::npos);
    else
      CHECK(tiny.empty());
  }

  // The mechanical step on the parts (LocalModel, each process its own
  // tets and the ghosts' positions from their owners) against the step on
  // one process (on each, MPI_COMM_SELF: one part, the whole mesh, no
  // ghosts): a box pulled until
  // it breaks, with viscous damping, gravity and Weibull strengths (drawn by
  // the joints' global numbers), on 2 threads with one process; after
  // every step the own nodes' positions and velocities, and the joints'
  // states and damage, bit for bit, the merged breaks the same list, and
  // every 100 steps the energies of a statistics row and the recovered
  // stress of the own nodes.
  /// The model of @p serial on this process alone (the reference: one
  /// part, the whole mesh, its local numbers the global ones) and this
  /// process's part of it on @p comm, each with its mechanics; two
  /// threads on one process (more would oversubscribe the cores of a
  /// small machine; the bits do not depend on them).
  struct WholeAndParts
  {
    WholeAndParts(const dealii::Triangulation<3> &serial,
                  const Parameters::All          &prm,
                  const MPI_Comm                  comm)
      : alone(serial, MPI_COMM_SELF)
      , whole(alone.model)
      , part(serial, comm)
    {
      for (unsigned int t = 0; t < whole.n_tets; ++t)
        CHECK(alone.global_tet[t] == t);
      for (unsigned int j = 0; j < whole.n_joints; ++j)
        CHECK(alone.global_joint[j] == j);
      ref    = make_mechanics(alone, prm, MPI_COMM_SELF);
      solver = make_mechanics(part, prm, comm);
      omp_set_num_threads(n_processes(comm) == 1 ? 2 : 1);
    }
    LocalModel                      alone;
    FDEMModel                      &whole;
    LocalModel                      part;
    std::unique_ptr<ExplicitSolver> ref, solver;
  };

  /// Whether every own node of @p part (partition @p P) has the position
  /// and velocity of its node in @p whole, bit for bit.
  bool
  same_own_nodes(const LocalModel &part,
                 const Partition  &P,
                 const FDEMModel  &whole)
  {
    const FDEMModel &m = part.model;
    for (unsigned int n = P.node_begin(); n < P.node_end(); ++n)
      for (unsigned int d = 0; d < 3; ++d)
        {
          const std::uint64_t g = 3 * part.global_node(n) + d;
          if (!same_bits(m.x[3 * n + d], whole.x[g]) ||
              !same_bits(m.v[3 * n + d], whole.v[g]))
            return false;
        }
    return true;
  }

  void
  mechanics_step()
  {
    const MPI_Comm     comm = MPI_COMM_WORLD;
    std::ostringstream text;
    text << prm_blocks::box("0.02, 0.02, 0.04", "4, 4, 8")
         << "subsection time\n set end time = 1\nend\n"
         << "subsection mechanics\n set mass damping = 1e4\n"
         << " set gravity = 0, 0, -9.81\nend\n"
         << "subsection material 0\n set fracture penalty = 200e9\n"
         << " set viscous damping = 0.5\n set weibull modulus = 6\nend\n"
         << "subsection boundary conditions\n subsection bc 0\n"
         << "  set boundary id = 4\n  set type = fixed\n end\n"
         << " subsection bc 1\n  set boundary id = 5\n  set type = velocity\n"
         << "  set function = 0.5*min(t/2e-5,1); 0; 2*min(t/2e-5, 1)\n"
         << " end\nend\n";
    Parameters::All          prm = Parameters::All::from_string(text.str());
    dealii::Triangulation<3> serial;
    create_mesh(prm.mesh, ".", serial);
    prm.cover_material_ids(1);
    WholeAndParts     both(serial, prm, comm);
    ExplicitSolver   &ref = *both.ref, &solver = *both.solver;
    const FDEMModel  &whole = both.whole;
    const LocalModel &part  = both.part;
    CHECK(same_bits(solver.time_step(), ref.time_step()));

    const FDEMModel &m = part.model, &w = whole;
    const Partition &P         = solver.partition();
    unsigned int     bad_steps = 0, steps = 0, bad_energies = 0, bad_stress = 0,
                 bad_states = 0;
    while (ref.time < 3e-4)
      {
        ref.advance();
        solver.advance();
        ++steps;
        bool ok = same_own_nodes(part, P, w);
        for (unsigned int j = 0; j < m.n_joints; ++j)
          if (P.owns_tet(m.joint_tets[2 * j]) ||
              P.owns_tet(m.joint_tets[2 * j + 1]))
            {
              const unsigned int g = part.global_joint[j];
              ok = ok && m.joint_state[j] == w.joint_state[g] &&
                   same_bits(m.joint_damage[j], w.joint_damage[g]);
            }
        bad_steps += !ok;
        // a statistics row's energies (collective), every 100 steps
        if (steps % 100 == 0)
          {
            const Energies a = solver.energies(), b = ref.energies();
            bad_energies += !same_bits(a, b);
            // the recovered stress of the own nodes (their bonded groups'
            // tets from the owners of the tets at their mesh vertices),
            // with the breaks merged
            solver.synchronize_breaks();
            const std::vector<Mat3> ra = solver.recovered_stress(),
                                    rb = ref.recovered_stress();
            for (unsigned int n = P.node_begin(); n < P.node_end(); ++n)
              bad_stress += !same_bits(ra[n], rb[part.global_node(n)]);
            // with the breaks merged, every joint of the part has the
            // state of the whole model's, those between two ghosts too
            for (unsigned int j = 0; j < m.n_joints; ++j)
              bad_states +=
                m.joint_state[j] != w.joint_state[part.global_joint[j]];
            if (steps == 2800 && this_process(comm) == 0)
              std::cout << "energies at step 2800: kinetic " << a.kinetic
                        << " J, joints dissipated " << a.joint_dissipated
                        << " J, boundary work " << a.boundary_work
                        << " J, damping " << a.damping << " J" << std::endl;
          }
      }
    solver.synchronize_breaks();
    bool same_breaks = solver.breaks().size() == ref.breaks().size();
    for (std::size_t i = 0; same_breaks && i < solver.breaks().size(); ++i)
      same_breaks = solver.breaks()[i].step == ref.breaks()[i].step &&
                    solver.breaks()[i].joint == ref.breaks()[i].joint &&
                    solver.breaks()[i].mode == ref.breaks()[i].mode;
    if (this_process(comm) == 0)
      std::cout << steps << " steps, " << ref.breaks().size() << " breaks; "
                << "steps with a difference: " << bad_steps
                << ", energies that differ: " << bad_energies
                << ", recovered stresses that differ here: " << bad_stress
                << ", joint states after a merge: " << bad_states << std::endl;
    CHECK(ref.breaks().size() > 10);
    CHECK(same_breaks);
    CHECK(bad_energies == 0);
    CHECK(dealii::Utilities::MPI::sum(bad_stress, comm) == 0);
    CHECK(dealii::Utilities::MPI::sum(bad_states, comm) == 0);
    CHECK(dealii::Utilities::MPI::sum(bad_steps, comm) == 0);
  }

  /// Contact between two bodies that share no mesh vertex (two stacked
  /// blocks, the upper one thrown obliquely onto the lower, friction
  /// active; the Morton order's first cut lies in the gap): on parts, the tets
  /// of the other body that reach a process's own are beyond its ghost layer
  /// (far tets, received at each detection and every step). Every own
  /// node's x and v, the energies and the contact's counters are the bits
  /// of the whole model's.
  void
  contact_run(const double buffer)
  {
    const MPI_Comm     comm = MPI_COMM_WORLD;
    std::ostringstream text;
    text << prm_blocks::test_mesh("stacked_bodies.geo")
         << "subsection time\n set end time = 1\nend\n"
         << "subsection mechanics\n set mass damping = 0\n"
         << " set broken material interfaces = true\nend\n"
         << "subsection contact\n set enable = true\n"
         << " set search buffer = " << buffer << "\nend\n"
         << "subsection output\n set directory = output_contact_step\nend\n";
    for (const unsigned int id : {1, 2})
      text << "subsection material " << id << "\n set density = 2300\n"
           << " set young's modulus = 20e9\n set poisson's ratio = 0.2\n"
           << " set fracture penalty = 200e9\n set tensile strength = 1e9\n"
           << " set cohesion = 1e9\n set normal contact penalty = 200e9\n"
           << "end\n";
    Parameters::All prm = Parameters::All::from_string(text.str());
    prm.cover_material_ids(3);
    dealii::Triangulation<3> serial;
    // process 0 meshes, the others read its .msh
    if (this_process(comm) == 0)
      create_mesh(prm.mesh, ".", serial);
    MPI_Barrier(comm);
    if (this_process(comm) != 0)
      create_mesh(prm.mesh, ".", serial, false);
    WholeAndParts     both(serial, prm, comm);
    ExplicitSolver   &ref = *both.ref, &solver = *both.solver;
    const LocalModel &part = both.part;
    CHECK(same_bits(solver.time_step(), ref.time_step()));
    CHECK(same_bits(solver.contact()->buffer(), ref.contact()->buffer()));
    // the upper block (material 2) thrown at the lower
    for (FDEMModel *m : {&both.whole, &both.part.model})
      for (unsigned int n = 0; n < m->n_nodes; ++n)
        if (m->material[n / 4] == 2)
          {
            m->v[3 * n]     = 1.5;
            m->v[3 * n + 2] = -3.0;
          }
    const FDEMModel &w     = both.whole;
    const Partition &P     = solver.partition();
    unsigned int bad_steps = 0, steps = 0, bad_energies = 0, bad_counters = 0,
                 most_active = 0;
    std::size_t most_far = 0, most_far_pairs = 0;
    while (ref.time < 0.004)
      {
        ref.advance();
        solver.advance();
        ++steps;
        bool ok = same_own_nodes(part, P, w);
        bad_steps += !ok;
        most_far = std::max(most_far, solver.contact()->far_tets());
        // the pairs held here with a tet beyond the part
        std::size_t n_far = 0;
        for (const auto &c : solver.contact()->candidates())
          n_far += P.local_tet(c[0]) < 0 || P.local_tet(c[1]) < 0;
        most_far_pairs = std::max(most_far_pairs, n_far);
        if (steps % 50 == 0)
          {
            bad_energies += !same_bits(solver.energies(), ref.energies());
            const auto a = solver.contact()->statistics_now(),
                       b = ref.contact()->statistics_now();
            bad_counters +=
              a.active_pairs != b.active_pairs ||
              a.candidate_pairs != b.candidate_pairs ||
              a.detections != b.detections ||
              !same_bits(a.total_normal_force, b.total_normal_force) ||
              !same_bits(a.total_friction_force, b.total_friction_force);
            most_active = std::max(most_active, b.active_pairs);
          }
      }
    const Energies e     = ref.energies();
    const auto     far   = dealii::Utilities::MPI::sum(most_far, comm);
    const auto far_pairs = dealii::Utilities::MPI::sum(most_far_pairs, comm);
    if (this_process(comm) == 0)
      std::cout << "search buffer " << ref.contact()->buffer()
                << " m: " << steps << " steps, "
                << ref.contact()->statistics.detections << " detections, up to "
                << most_active << " pairs in contact, friction dissipated "
                << e.friction
                << " J; far tets held (the most, summed over the processes): "
                << far << ", pairs with one: " << far_pairs
                << "; steps with a difference: " << bad_steps
                << ", energies that differ: " << bad_energies
                << ", counters that differ: " << bad_counters << std::endl;
    CHECK(most_active > 10);
    CHECK(buffer > 0 || ref.contact()->statistics.detections == 1);
    CHECK(buffer == 0 || ref.contact()->statistics.detections > 3);
    CHECK(e.friction > 0);
    CHECK(n_processes(comm) == 1 || (far > 0 && far_pairs > 0));
    CHECK(bad_energies == 0);
    CHECK(bad_counters == 0);
    CHECK(dealii::Utilities::MPI::sum(bad_steps, comm) == 0);
  }
  void
  contact_step()
  {
    // the search buffer from the mesh (0: the whole mesh's on every part),
    // and a small one: detection again and again while the cube moves
    for (const double buffer : {0., 0.003})
      contact_run(buffer);
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize           mpi(argc, argv, 1);
  const std::map<std::string, std::function<void()>> tests = {
    {"local_model_box", local_model_box},
    {"local_model_cylinder", local_model_cylinder},
    {"local_model_refusals", local_model_refusals},
    {"mechanics_step", mechanics_step},
    {"contact_step", contact_step}};
  const int failed = run_tests(tests, argc, argv);
  // every process's checks count
  return dealii::Utilities::MPI::max(failed, MPI_COMM_WORLD);
}
