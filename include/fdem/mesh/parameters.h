#ifndef fdem_mesh_parameters_h
#define fdem_mesh_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>

#include <array>
#include <string>
#include <vector>

namespace fdem
{
  namespace Parameters
  {
    /// Where the tetrahedral mesh comes from.
    enum class MeshSource
    {
      box,
      hollow_cylinder,
      gmsh
    };

    /// Where the mesh comes from (subsection "mesh").
    struct Mesh
    {
      MeshSource  source;
      std::string file; ///< .msh or .geo file for source = gmsh
      double      gmsh_mesh_size;
      /// renumber the tets in the Morton order of their centroids
      bool spatial_order;
      /// each MPI process holds only its own part of the mesh (LocalModel)
      bool distributed;
      // box
      dealii::Point<3>            box_lower, box_upper;
      std::array<unsigned int, 3> box_subdivisions;
      // hollow cylinder
      double cylinder_inner_radius, cylinder_outer_radius, cylinder_height,
        cylinder_mesh_size, cylinder_inner_mesh_size;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm,
                       const std::string        &input_directory);
      void
      check() const;
    };

    /**
     * A Voronoi grain structure over the mesh (subsection "grains"): seeds
     * drawn uniformly in the body, each tet in the grain of the seed nearest
     * its centroid, each grain a mineral (a material block) drawn so that the
     * minerals fill the given volume fractions.
     */
    struct Grains
    {
      unsigned int          n_grains;   ///< 0 (and no size): no grains
      double                grain_size; ///< m; > 0 sets the number
      unsigned int          seed;
      std::vector<unsigned> minerals;  ///< material ids
      std::vector<double>   fractions; ///< volume fractions, sum 1

      bool
      enabled() const
      {
        return n_grains > 0 || grain_size > 0;
      }

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check() const;
    };
  } // namespace Parameters
} // namespace fdem

#endif
