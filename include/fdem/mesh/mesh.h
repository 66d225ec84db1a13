#ifndef fdem_mesh_mesh_h
#define fdem_mesh_mesh_h

#include <deal.II/grid/tria.h>

#include <fdem/mesh/parameters.h>

#include <string>

namespace fdem
{
  /**
   * Fill @p tria with the tetrahedral mesh the parameters ask for: a built-in
   * box, a built-in hollow cylinder (meshed with gmsh's OpenCASCADE kernel),
   * a gmsh .msh file, or a .geo file meshed by gmsh on the fly (the .msh is
   * written to @p output_directory). Refuses non-tet cells, second-order
   * elements, inverted and degenerate tetrahedra with an InputError.
   * @p generate = false reads the .msh that an earlier call wrote there
   * (the other MPI processes, after process 0 meshed).
   */
  void
  create_mesh(const Parameters::Mesh   &prm,
              const std::string        &output_directory,
              dealii::Triangulation<3> &tria,
              bool                      generate = true);

  /**
   * Check a .msh file with the gmsh API before deal.II reads it (deal.II's
   * reader silently reorders inverted tetrahedra): every 3D element must be
   * a linear tet with positive volume.
   */
  void
  check_msh_file(const std::string &file_name);

  /**
   * Renumber the cells of @p tria in the Morton (Z-curve) order of their
   * centroids, and the vertices in the order the cells first use them; the
   * material and boundary ids stay with their cells and faces. The FDEM
   * nodes, joints and temperature DoFs follow the cell order, so that
   * neighbours lie close in memory.
   */
  void
  renumber_spatially(dealii::Triangulation<3> &tria);
} // namespace fdem

#endif
