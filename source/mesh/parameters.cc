#include <fdem/base/parameter_tools.h>
#include <fdem/mesh/parameters.h>

#include <cmath>
#include <filesystem>

namespace fdem
{
  namespace Parameters
  {
    namespace
    {
      /// The names of MeshSource, in its order.
      constexpr std::array<const char *, 3> mesh_sources = {
        {"box", "hollow cylinder", "gmsh"}};
    } // namespace

    // ---------------------------------------------------------------- mesh
    void
    Mesh::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("mesh");
      prm.declare_entry(
        "source",
        "box",
        Patterns::Selection(selection_names(mesh_sources)),
        "Where the tetrahedral mesh comes from: a built-in box, "
        "a built-in hollow cylinder (meshed with gmsh), or a "
        "gmsh file (see 'file').");
      prm.declare_entry("file",
                        "",
                        Patterns::Anything(),
                        "For source = gmsh: a .msh file (volume physical tags "
                        "become material ids, surface physical tags boundary "
                        "ids) or a .geo file that gmsh meshes in 3D. Relative "
                        "to the .prm file's folder.");
      prm.declare_entry("gmsh mesh size",
                        "0",
                        Patterns::Double(0),
                        "For a .geo file: the largest element size gmsh may "
                        "use; 0 keeps the sizes set in the file. Units: m.");
      prm.declare_entry("spatial order",
                        "true",
                        Patterns::Bool(),
                        "Renumber the tetrahedra of a gmsh mesh (hollow "
                        "cylinder, .msh, .geo; and with them the nodes, "
                        "joints and temperatures) in the Morton order of "
                        "their centroids (one scale for the three axes: a "
                        "thin disc splits into halves, not layers): "
                        "neighbours then lie close in memory, threads and "
                        "processes get compact pieces and the time loop runs "
                        "faster. The mesh is the same; "
                        "results differ only by the round-off of sums taken "
                        "in another order. The box keeps its own order (its "
                        "cubes in lexicographic order, faster still). false "
                        "keeps the order of the source.");
      prm.declare_entry(
        "distributed",
        "true",
        Patterns::Bool(),
        "Deprecated, without effect: every run gives each process only its "
        "own part of the mesh (its contiguous range of the tets, cut at "
        "blocks of 64, and a layer of ghost tets around it, on deal.II's "
        "fully distributed triangulation; one process holds the whole "
        "mesh). false, which gave every process the whole model, is "
        "accepted with a warning; the results were the same bits.");
      prm.enter_subsection("box");
      prm.declare_entry("lower corner",
                        "0, 0, 0",
                        Patterns::Anything(),
                        "Lower corner x, y, z. Units: m.");
      prm.declare_entry("upper corner",
                        "1, 1, 1",
                        Patterns::Anything(),
                        "Upper corner x, y, z. Units: m.");
      prm.declare_entry("subdivisions",
                        "2, 2, 2",
                        Patterns::Anything(),
                        "Number of cubes along x, y, z; each cube is split "
                        "into 5 tetrahedra. Boundary ids: 0/1 at x min/max, "
                        "2/3 at y min/max, 4/5 at z min/max. Material id 0.");
      prm.leave_subsection();
      prm.enter_subsection("hollow cylinder");
      prm.declare_entry("inner radius",
                        "0.02",
                        Patterns::Double(0),
                        "Inner radius a. Units: m.");
      prm.declare_entry("outer radius",
                        "0.15",
                        Patterns::Double(0),
                        "Outer radius b. Units: m.");
      prm.declare_entry("height",
                        "0.02",
                        Patterns::Double(0),
                        "Height along z (from z = 0). Units: m.");
      prm.declare_entry("inner mesh size",
                        "0",
                        Patterns::Double(0),
                        "Element size at the inner surface, graded to 'mesh "
                        "size' over a third of the wall; 0 uses 'mesh size' "
                        "everywhere. Units: m.");
      prm.declare_entry("mesh size",
                        "0.008",
                        Patterns::Double(0),
                        "Element size gmsh aims at. Units: m. Boundary ids: "
                        "0 inner surface, 1 outer surface, 2 bottom (z = 0), "
                        "3 top. Material id 0.");
      prm.leave_subsection();
      prm.leave_subsection();
    }

    void
    Mesh::parse_parameters(ParameterHandler  &prm,
                           const std::string &input_directory)
    {
      prm.enter_subsection("mesh");
      source = to_enum<MeshSource>(prm.get("source"), mesh_sources);
      file   = prm.get("file");
      if (!file.empty() && std::filesystem::path(file).is_relative())
        file = (std::filesystem::path(input_directory) / file).string();
      gmsh_mesh_size = prm.get_double("gmsh mesh size");
      spatial_order  = prm.get_bool("spatial order");
      distributed    = prm.get_bool("distributed");
      prm.enter_subsection("box");
      const auto lo =
        parse_doubles(prm.get("lower corner"), 3, "mesh/box/lower corner");
      const auto hi =
        parse_doubles(prm.get("upper corner"), 3, "mesh/box/upper corner");
      const auto n =
        parse_doubles(prm.get("subdivisions"), 3, "mesh/box/subdivisions");
      for (unsigned int d = 0; d < 3; ++d)
        {
          box_lower[d] = lo[d];
          box_upper[d] = hi[d];
          require(n[d] >= 1 && n[d] == std::floor(n[d]),
                  "Parameter 'mesh/box/subdivisions': each entry must be a "
                  "positive integer.");
          box_subdivisions[d] = static_cast<unsigned int>(n[d]);
        }
      prm.leave_subsection();
      prm.enter_subsection("hollow cylinder");
      cylinder_inner_radius    = prm.get_double("inner radius");
      cylinder_outer_radius    = prm.get_double("outer radius");
      cylinder_height          = prm.get_double("height");
      cylinder_mesh_size       = prm.get_double("mesh size");
      cylinder_inner_mesh_size = prm.get_double("inner mesh size");
      prm.leave_subsection();
      prm.leave_subsection();
    }

    void
    Mesh::check() const
    {
      if (source == MeshSource::box)
        for (unsigned int d = 0; d < 3; ++d)
          require(box_upper[d] > box_lower[d],
                  "Parameter 'mesh/box/upper corner' must exceed 'lower "
                  "corner' in every coordinate.");
      if (source == MeshSource::hollow_cylinder)
        {
          require(cylinder_inner_radius > 0 &&
                    cylinder_outer_radius > cylinder_inner_radius,
                  "Parameters 'mesh/hollow cylinder/inner radius' and 'outer "
                  "radius': need 0 < inner radius < outer radius.");
          require(cylinder_height > 0 && cylinder_mesh_size > 0,
                  "Parameters 'mesh/hollow cylinder/height' and 'mesh size' "
                  "must be positive.");
        }
      if (source == MeshSource::gmsh)
        {
          require(!file.empty(),
                  "Parameter 'mesh/file' is empty: name the .msh or .geo file "
                  "for source = gmsh.");
          require(std::filesystem::exists(file),
                  "Mesh file '" + file +
                    "' does not exist (parameter 'mesh/file'; relative paths "
                    "start at the .prm file's folder).");
          const auto ext = std::filesystem::path(file).extension().string();
          require(ext == ".msh" || ext == ".geo",
                  "Parameter 'mesh/file' = '" + file +
                    "': the file must end in .msh or .geo.");
        }
    }

    // -------------------------------------------------------------- grains
    void
    Grains::declare_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("grains");
      prm.declare_entry("number of grains",
                        "0",
                        Patterns::Integer(0),
                        "Voronoi grains over the mesh: seeds drawn uniformly "
                        "in the body, each tet belongs to the grain of the "
                        "seed nearest its centroid, and each grain is one of "
                        "'minerals'. The tets' material ids are replaced by "
                        "their grain's mineral. 0 (with 'mean grain size' 0): "
                        "no grains, the mesh's material ids stay.");
      prm.declare_entry("mean grain size",
                        "0",
                        Patterns::Double(0),
                        "Instead of 'number of grains': the number becomes "
                        "the body's volume / size^3 (the size is the cube "
                        "root of the mean grain volume). Units: m.");
      prm.declare_entry("seed",
                        "1",
                        Patterns::Integer(0),
                        "Seed of the grain seeds and of the minerals' draw: "
                        "the same seed gives the same grains on any machine "
                        "and thread count.");
      prm.declare_entry("minerals",
                        "0",
                        Patterns::Anything(),
                        "Material ids of the minerals, comma separated: each "
                        "is a 'material N' block with the mineral's "
                        "density, elastic constants, expansion, conductivity "
                        "and heat capacity, and the strengths of the joints "
                        "inside its grains.");
      prm.declare_entry("volume fractions",
                        "1",
                        Patterns::Anything(),
                        "Volume fraction of each mineral, in the order of "
                        "'minerals' (they must add up to 1). Whole grains "
                        "are drawn, so the fractions are met to within about "
                        "one grain's volume.");
      prm.leave_subsection();
    }

    void
    Grains::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("grains");
      n_grains   = prm.get_integer("number of grains");
      grain_size = prm.get_double("mean grain size");
      seed       = prm.get_integer("seed");
      minerals.clear();
      for (const double m :
           parse_doubles(prm.get("minerals"), 0, "grains/minerals"))
        {
          require(m >= 0 && m <= 127 && m == std::floor(m),
                  "Parameter 'grains/minerals': each entry must be a "
                  "material id from 0 to 127 (got " +
                    std::to_string(m) + ").");
          minerals.push_back(static_cast<unsigned>(m));
        }
      fractions = parse_doubles(prm.get("volume fractions"),
                                0,
                                "grains/volume fractions");
      prm.leave_subsection();
    }

    void
    Grains::check() const
    {
      if (!enabled())
        return;
      require(n_grains == 0 || grain_size == 0,
              "Parameters 'grains/number of grains' and 'grains/mean grain "
              "size' are both set: set one of them (the other 0).");
      require(!minerals.empty(),
              "Parameter 'grains/minerals' is empty: list the material ids "
              "of the minerals.");
      require(fractions.size() == minerals.size(),
              "Parameter 'grains/volume fractions' has " +
                std::to_string(fractions.size()) + " entries for " +
                std::to_string(minerals.size()) +
                " minerals: give one fraction per mineral.");
      double sum = 0;
      for (const double f : fractions)
        {
          require(f >= 0,
                  "Parameter 'grains/volume fractions': fractions must be "
                  ">= 0.");
          sum += f;
        }
      require(std::abs(sum - 1) <= 1e-6,
              "Parameter 'grains/volume fractions' adds up to " +
                std::to_string(sum) + ": the fractions must add up to 1.");
      for (unsigned int i = 0; i < minerals.size(); ++i)
        for (unsigned int k = 0; k < i; ++k)
          require(minerals[i] != minerals[k],
                  "Parameter 'grains/minerals' lists material " +
                    std::to_string(minerals[i]) + " twice.");
    }
  } // namespace Parameters
} // namespace fdem
