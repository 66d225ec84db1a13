#ifndef fdem_mesh_grains_h
#define fdem_mesh_grains_h

#include <deal.II/grid/tria.h>

#include <fdem/mesh/parameters.h>

#include <cstdint>
#include <string>
#include <vector>

namespace fdem
{
  /// The grain structure that assign_grains() laid over a mesh.
  struct GrainStructure
  {
    /// grain of each active cell (by active cell index); empty: no grains
    std::vector<std::uint32_t> grain_of_cell;
    /// mineral (material id) of each grain
    std::vector<unsigned int> mineral_of_grain;
    /// volume of each grain (m^3)
    std::vector<double> grain_volume;

    /// One-paragraph summary: grains, their sizes, the minerals' volume
    /// fractions reached.
    std::string
    summary(const Parameters::Grains &prm) const;
  };

  /**
   * Lay Voronoi grains over @p tria and set each cell's material id to its
   * grain's mineral. The seeds are drawn uniformly in the body (a tet drawn
   * by volume, then a uniform point in it), each cell belongs to the seed
   * nearest its centroid (deal.II's R-tree), grains without a cell are
   * dropped, and the minerals go to the grains in a seeded random order so
   * that each fills its volume fraction to within one grain. Everything
   * follows from 'grains/seed' alone (the counter-based draws of
   * base/random.h): the same grains on any machine and thread count.
   */
  GrainStructure
  assign_grains(const Parameters::Grains &prm, dealii::Triangulation<3> &tria);
} // namespace fdem

#endif
