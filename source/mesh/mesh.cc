#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>

#include <fdem/base/exceptions.h>
#include <fdem/base/geometry.h>
#include <fdem/mesh/mesh.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include <gmsh.h>

namespace fdem
{
  namespace
  {
    /// RAII session of the gmsh API, quiet unless gmsh fails.
    struct GmshSession
    {
      GmshSession()
      {
        gmsh::initialize();
        gmsh::option::setNumber("General.Terminal", 0);
        gmsh::option::setNumber("General.Verbosity", 1);
      }
      ~GmshSession()
      {
        gmsh::finalize();
      }
    };

    std::string
    element_name(const int type)
    {
      switch (type)
        {
          case 4:
            return "linear tetrahedron";
          case 5:
            return "hexahedron";
          case 6:
            return "prism";
          case 7:
            return "pyramid";
          case 11:
            return "second-order tetrahedron";
          default:
            return "gmsh element type " + std::to_string(type);
        }
    }

    /// Boundary ids of the box from the face centres (deal.II's colorize).
    void
    color_box(dealii::Triangulation<3> &tria,
              const dealii::Point<3>   &lo,
              const dealii::Point<3>   &hi)
    {
      const double tol = 1e-8 * (hi - lo).norm();
      for (const auto &cell : tria.active_cell_iterators())
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            {
              const auto c = cell->face(f)->center();
              for (unsigned int d = 0; d < 3; ++d)
                {
                  if (std::abs(c[d] - lo[d]) < tol)
                    cell->face(f)->set_boundary_id(2 * d);
                  else if (std::abs(c[d] - hi[d]) < tol)
                    cell->face(f)->set_boundary_id(2 * d + 1);
                }
            }
    }

    /// Boundary ids of the hollow cylinder: 0 inner, 1 outer, 2 bottom, 3 top.
    void
    color_cylinder(dealii::Triangulation<3> &tria, const Parameters::Mesh &prm)
    {
      const double a = prm.cylinder_inner_radius, b = prm.cylinder_outer_radius;
      const double tol = 1e-6 * b;
      for (const auto &cell : tria.active_cell_iterators())
        {
          cell->set_material_id(0);
          for (const unsigned int f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                const auto c = cell->face(f)->center();
                if (std::abs(c[2]) < tol)
                  cell->face(f)->set_boundary_id(2);
                else if (std::abs(c[2] - prm.cylinder_height) < tol)
                  cell->face(f)->set_boundary_id(3);
                else
                  {
                    const double r = std::hypot(c[0], c[1]);
                    cell->face(f)->set_boundary_id(r < 0.5 * (a + b) ? 0 : 1);
                  }
              }
        }
    }

    void
    read_msh(const std::string &file, dealii::Triangulation<3> &tria)
    {
      check_msh_file(file);
      dealii::GridIn<3> grid_in;
      grid_in.attach_triangulation(tria);
      // deal.II's stream reader (ASCII msh 2.2 and 4.1) maps the physical
      // tags to material and boundary ids
      std::ifstream in(file);
      try
        {
          grid_in.read_msh(in);
        }
      catch (const std::exception &e)
        {
          throw InputError("deal.II cannot read the mesh file '" + file +
                           "': " + deal_ii_message(e) +
                           " (Give physical surfaces to outer faces only, and "
                           "write ASCII msh 2.2 or 4.1.)");
        }
    }

    std::string
    mesh_geo_with_gmsh(const std::string &geo,
                       const double       mesh_size,
                       const std::string &output_directory)
    {
      const std::string msh =
        (std::filesystem::path(output_directory) /
         (std::filesystem::path(geo).stem().string() + ".msh"))
          .string();
      GmshSession gmsh_session;
      try
        {
          gmsh::open(geo);
          gmsh::option::setNumber("Mesh.Binary", 0);
          if (mesh_size > 0)
            gmsh::option::setNumber("Mesh.MeshSizeMax", mesh_size);
          gmsh::model::mesh::generate(3);
          gmsh::write(msh);
        }
      catch (const std::exception &e)
        {
          throw InputError("gmsh failed to mesh '" + geo + "': " + e.what());
        }
      catch (...)
        {
          throw InputError("gmsh failed to mesh '" + geo +
                           "': check the .geo file with 'gmsh -3 " + geo +
                           "'.");
        }
      return msh;
    }

    std::string
    mesh_hollow_cylinder(const Parameters::Mesh &prm,
                         const std::string      &output_directory)
    {
      const std::string msh =
        (std::filesystem::path(output_directory) / "hollow_cylinder.msh")
          .string();
      GmshSession gmsh_session;
      try
        {
          gmsh::model::add("hollow_cylinder");
          const int outer = gmsh::model::occ::addCylinder(
            0, 0, 0, 0, 0, prm.cylinder_height, prm.cylinder_outer_radius);
          const int inner = gmsh::model::occ::addCylinder(
            0, 0, 0, 0, 0, prm.cylinder_height, prm.cylinder_inner_radius);
          std::vector<std::pair<int, int>>              out;
          std::vector<std::vector<std::pair<int, int>>> map;
          gmsh::model::occ::cut({{3, outer}}, {{3, inner}}, out, map);
          gmsh::model::occ::synchronize();
          std::vector<int> volumes;
          for (const auto &e : out)
            if (e.first == 3)
              volumes.push_back(e.second);
          gmsh::model::addPhysicalGroup(3, volumes, 1);
          const double h = prm.cylinder_mesh_size;
          const double h_in =
            prm.cylinder_inner_mesh_size > 0 ? prm.cylinder_inner_mesh_size : h;
          gmsh::option::setNumber("Mesh.MeshSizeMax", h);
          gmsh::option::setNumber("Mesh.MeshSizeMin", 0.5 * std::min(h, h_in));
          if (h_in < h)
            {
              // grade from h_in on the inner surface to h at a distance of
              // (b - a) / 3 from it
              std::vector<int>                 inner;
              std::vector<std::pair<int, int>> surfaces;
              gmsh::model::getEntities(surfaces, 2);
              for (const auto &sf : surfaces)
                {
                  double x0, y0, z0, x1, y1, z1;
                  gmsh::model::getBoundingBox(
                    2, sf.second, x0, y0, z0, x1, y1, z1);
                  if (x1 < 0.5 * (prm.cylinder_inner_radius +
                                  prm.cylinder_outer_radius) &&
                      z1 - z0 > 0.5 * prm.cylinder_height)
                    inner.push_back(sf.second);
                }
              const int dist = gmsh::model::mesh::field::add("Distance");
              gmsh::model::mesh::field::setNumbers(
                dist,
                "FacesList",
                std::vector<double>(inner.begin(), inner.end()));
              const int thr = gmsh::model::mesh::field::add("Threshold");
              gmsh::model::mesh::field::setNumber(thr, "IField", dist);
              gmsh::model::mesh::field::setNumber(thr, "LcMin", h_in);
              gmsh::model::mesh::field::setNumber(thr, "LcMax", h);
              gmsh::model::mesh::field::setNumber(thr, "DistMin", 0);
              gmsh::model::mesh::field::setNumber(
                thr,
                "DistMax",
                (prm.cylinder_outer_radius - prm.cylinder_inner_radius) / 3);
              gmsh::model::mesh::field::setAsBackgroundMesh(thr);
              gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
              gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
              gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
            }
          gmsh::model::mesh::generate(3);
          gmsh::write(msh);
        }
      catch (...)
        {
          throw InputError("gmsh failed to mesh the hollow cylinder: check "
                           "the parameters in 'mesh/hollow cylinder'.");
        }
      return msh;
    }
  } // namespace

  void
  check_msh_file(const std::string &file)
  {
    if (!std::filesystem::exists(file))
      throw InputError("Mesh file '" + file + "' does not exist.");
    GmshSession gmsh_session;
    try
      {
        gmsh::open(file);
      }
    catch (...)
      {
        throw InputError("gmsh cannot read the mesh file '" + file + "'.");
      }
    std::vector<std::size_t> node_tags;
    std::vector<double>      coords, parametric;
    gmsh::model::mesh::getNodes(
      node_tags, coords, parametric, -1, -1, false, false);
    std::unordered_map<std::size_t, std::size_t> index;
    for (std::size_t i = 0; i < node_tags.size(); ++i)
      index[node_tags[i]] = i;

    std::vector<int>                      types;
    std::vector<std::vector<std::size_t>> element_tags, element_nodes;
    gmsh::model::mesh::getElements(types, element_tags, element_nodes, 3, -1);
    std::size_t n_tets = 0;
    for (unsigned int t = 0; t < types.size(); ++t)
      {
        if (types[t] != 4)
          throw InputError("Mesh file '" + file + "' contains " +
                           std::to_string(element_tags[t].size()) + " " +
                           element_name(types[t]) +
                           " element(s): FDEM-TM3D needs linear tetrahedra "
                           "only (in gmsh: 'Mesh.ElementOrder = 1;' and no "
                           "'Recombine').");
        for (std::size_t e = 0; e < element_tags[t].size(); ++e)
          {
            double x[12];
            for (unsigned int v = 0; v < 4; ++v)
              for (unsigned int d = 0; d < 3; ++d)
                x[3 * v + d] =
                  coords[3 * index.at(element_nodes[t][4 * e + v]) + d];
            const double vol = tet_volume(x);
            double       h   = 0;
            for (unsigned int v = 1; v < 4; ++v)
              h = std::max(h, norm(sub(x + 3 * v, x)));
            std::ostringstream where;
            where << "tetrahedron " << element_tags[t][e] << " (first node at "
                  << x[0] << ", " << x[1] << ", " << x[2] << ")";
            if (std::abs(vol) < 1e-9 * h * h * h)
              throw InputError("Mesh file '" + file + "': " + where.str() +
                               " is degenerate (zero volume): fix or remesh.");
            if (vol < 0)
              throw InputError("Mesh file '" + file + "': " + where.str() +
                               " is inverted (negative volume in gmsh's node "
                               "order): remesh, or fix the node order.");
          }
        n_tets += element_tags[t].size();
      }
    if (n_tets == 0)
      throw InputError("Mesh file '" + file +
                       "' has no tetrahedra: mesh it in 3D (gmsh -3) and "
                       "keep the volume elements (a physical volume).");
  }

  void
  create_mesh(const Parameters::Mesh   &prm,
              const std::string        &output_directory,
              dealii::Triangulation<3> &tria,
              const bool                generate)
  {
    const auto written = [&output_directory](const std::string &stem) {
      return (std::filesystem::path(output_directory) / (stem + ".msh"))
        .string();
    };
    if (prm.source == Parameters::MeshSource::box)
      {
        dealii::GridGenerator::subdivided_hyper_rectangle_with_simplices(
          tria,
          {prm.box_subdivisions[0],
           prm.box_subdivisions[1],
           prm.box_subdivisions[2]},
          prm.box_lower,
          prm.box_upper);
        color_box(tria, prm.box_lower, prm.box_upper);
      }
    else if (prm.source == Parameters::MeshSource::hollow_cylinder)
      {
        read_msh(generate ? mesh_hollow_cylinder(prm, output_directory) :
                            written("hollow_cylinder"),
                 tria);
        color_cylinder(tria, prm);
      }
    else
      {
        const auto ext = std::filesystem::path(prm.file).extension().string();
        const std::string msh =
          ext != ".geo" ?
            prm.file :
          generate ?
            mesh_geo_with_gmsh(prm.file, prm.gmsh_mesh_size, output_directory) :
            written(std::filesystem::path(prm.file).stem().string());
        read_msh(msh, tria);
      }

    for (const auto &cell : tria.active_cell_iterators())
      if (cell->reference_cell() != dealii::ReferenceCells::Tetrahedron)
        throw InputError("The mesh has a cell that is not a tetrahedron.");
    // the box comes in the lexicographic order of its cubes, which ran
    // faster than the Morton order (doc/benchmark.md)
    if (prm.spatial_order && prm.source != Parameters::MeshSource::box)
      renumber_spatially(tria);
  }

  namespace
  {
    /// The bits of a 21-bit integer spread to every third bit.
    std::uint64_t
    spread_bits(std::uint64_t v)
    {
      v &= 0x1fffff;
      v = (v | v << 32) & 0x1f00000000ffffull;
      v = (v | v << 16) & 0x1f0000ff0000ffull;
      v = (v | v << 8) & 0x100f00f00f00f00full;
      v = (v | v << 4) & 0x10c30c30c30c30c3ull;
      v = (v | v << 2) & 0x1249249249249249ull;
      return v;
    }
  } // namespace

  void
  renumber_spatially(dealii::Triangulation<3> &tria)
  {
    const auto &vertices = tria.get_vertices();
    const auto  box      = dealii::GridTools::compute_bounding_box(tria);
    const auto  lo       = box.get_boundary_points().first,
               hi        = box.get_boundary_points().second;
    // one scale for the three axes (a cube around the mesh): scaled per
    // axis, a thin disc would be cut first into its top and bottom layers,
    // and its blocks of tets would stretch across the whole disc
    const double span =
      std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    // the cells with their material ids, and the boundary faces with ids
    std::vector<dealii::CellData<3>> cells;
    std::vector<std::uint64_t>       key;
    dealii::SubCellData              faces;
    for (const auto &cell : tria.active_cell_iterators())
      {
        dealii::CellData<3> c(4);
        for (unsigned int v = 0; v < 4; ++v)
          c.vertices[v] = cell->vertex_index(v);
        c.material_id = cell->material_id();
        cells.push_back(c);
        const auto    centre = cell->center();
        std::uint64_t k      = 0;
        for (unsigned int d = 0; d < 3; ++d)
          {
            const double u = span > 0 ? (centre[d] - lo[d]) / span : 0;
            const auto   q    = static_cast<std::uint64_t>(
              std::min(std::max(u, 0.), 1.) * 2097151.);
            k |= spread_bits(q) << d;
          }
        key.push_back(k);
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() != 0)
            {
              dealii::CellData<2> face(3);
              for (unsigned int v = 0; v < 3; ++v)
                face.vertices[v] = cell->face(f)->vertex_index(v);
              face.boundary_id = cell->face(f)->boundary_id();
              faces.boundary_quads.push_back(face);
            }
      }
    std::vector<unsigned int> order(cells.size());
    for (unsigned int i = 0; i < order.size(); ++i)
      order[i] = i;
    std::stable_sort(order.begin(),
                     order.end(),
                     [&key](const unsigned int a, const unsigned int b) {
                       return key[a] < key[b];
                     });
    // the vertices in the order the sorted cells first use them
    std::vector<int>                 new_index(vertices.size(), -1);
    std::vector<dealii::Point<3>>    new_vertices;
    std::vector<dealii::CellData<3>> sorted;
    for (const unsigned int i : order)
      {
        auto c = cells[i];
        for (auto &v : c.vertices)
          {
            if (new_index[v] < 0)
              {
                new_index[v] = new_vertices.size();
                new_vertices.push_back(vertices[v]);
              }
            v = new_index[v];
          }
        sorted.push_back(c);
      }
    for (auto &face : faces.boundary_quads)
      for (auto &v : face.vertices)
        v = new_index[v];
    tria.clear();
    tria.create_triangulation(new_vertices, sorted, faces);
  }
} // namespace fdem
