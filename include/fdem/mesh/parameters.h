#ifndef fdem_mesh_parameters_h
#define fdem_mesh_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>

#include <array>
#include <string>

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
  } // namespace Parameters
} // namespace fdem

#endif
