#include <deal.II/numerics/rtree.h>

#include <fdem/base/exceptions.h>
#include <fdem/base/random.h>
#include <fdem/mesh/grains.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>
#include <sstream>

namespace fdem
{
  namespace
  {
    // streams of the draws
    constexpr std::uint64_t seed_tet_stream = 1, seed_point_stream = 2,
                            order_stream = 6;
  } // namespace

  GrainStructure
  assign_grains(const Parameters::Grains &prm, dealii::Triangulation<3> &tria)
  {
    GrainStructure g;
    if (!prm.enabled())
      return g;
    const unsigned int            n_cells = tria.n_active_cells();
    std::vector<dealii::Point<3>> centroid(n_cells);
    std::vector<std::array<dealii::Point<3>, 4>> corner(n_cells);
    std::vector<double>                          cumulative(n_cells);
    double                                       body_volume = 0;
    for (const auto &cell : tria.active_cell_iterators())
      {
        const unsigned int c = cell->active_cell_index();
        for (unsigned int v = 0; v < 4; ++v)
          {
            corner[c][v] = cell->vertex(v);
            centroid[c] += 0.25 * cell->vertex(v);
          }
        const auto e1 = corner[c][1] - corner[c][0],
                   e2 = corner[c][2] - corner[c][0],
                   e3 = corner[c][3] - corner[c][0];
        body_volume += std::abs(e1 * dealii::cross_product_3d(e2, e3)) / 6.;
        cumulative[c] = body_volume;
      }
    unsigned int n = prm.n_grains;
    if (prm.grain_size > 0)
      n = std::max(1u,
                   static_cast<unsigned int>(
                     std::lround(body_volume / std::pow(prm.grain_size, 3))));
    if (n > n_cells)
      throw InputError("The grain structure asks for " + std::to_string(n) +
                       " grains on a mesh of " + std::to_string(n_cells) +
                       " tets: lower 'grains/number of grains' (or raise "
                       "'grains/mean grain size') or refine the mesh; a "
                       "grain needs several tets.");

    // seeds: a tet drawn by volume, then a uniform point in it
    // (barycentric coordinates from 4 exponential draws: Dirichlet(1,1,1,1))
    std::vector<dealii::Point<3>> seeds(n);
    for (unsigned int i = 0; i < n; ++i)
      {
        const double       u  = uniform_draw(prm.seed, i, seed_tet_stream);
        const auto         it = std::lower_bound(cumulative.begin(),
                                         cumulative.end(),
                                         u * body_volume);
        const unsigned int c =
          std::min<std::size_t>(std::distance(cumulative.begin(), it),
                                n_cells - 1);
        double e[4], sum = 0;
        for (unsigned int k = 0; k < 4; ++k)
          {
            e[k] =
              -std::log(uniform_draw(prm.seed, 4 * i + k, seed_point_stream));
            sum += e[k];
          }
        for (unsigned int k = 0; k < 4; ++k)
          seeds[i] += (e[k] / sum) * corner[c][k];
      }

    // each cell in the grain of the nearest seed
    const auto                 tree = dealii::pack_rtree_of_indices(seeds);
    std::vector<std::uint32_t> seed_of_cell(n_cells);
    for (unsigned int c = 0; c < n_cells; ++c)
      {
        std::vector<unsigned int> nearest;
        tree.query(boost::geometry::index::nearest(centroid[c], 1),
                   std::back_inserter(nearest));
        seed_of_cell[c] = nearest.at(0);
      }

    // grains without a cell are dropped; the rest keep the seeds' order
    std::vector<int> grain_of_seed(n, -1);
    for (unsigned int c = 0; c < n_cells; ++c)
      grain_of_seed[seed_of_cell[c]] = 0;
    unsigned int n_grains = 0;
    for (auto &k : grain_of_seed)
      if (k == 0)
        k = n_grains++;
    g.grain_of_cell.resize(n_cells);
    g.grain_volume.assign(n_grains, 0.);
    for (unsigned int c = 0; c < n_cells; ++c)
      {
        g.grain_of_cell[c] = grain_of_seed[seed_of_cell[c]];
        g.grain_volume[g.grain_of_cell[c]] +=
          cumulative[c] - (c > 0 ? cumulative[c - 1] : 0.);
      }

    // minerals: the grains in a random order (sorted by a draw each), laid
    // end to end along [0, V]; a grain takes the mineral whose share of
    // [0, V] holds the middle of its own interval
    std::vector<unsigned int> order(n_grains);
    std::iota(order.begin(), order.end(), 0u);
    std::vector<double> key(n_grains);
    for (unsigned int k = 0; k < n_grains; ++k)
      key[k] = uniform_draw(prm.seed, k, order_stream);
    std::sort(order.begin(), order.end(), [&](unsigned a, unsigned b) {
      return key[a] < key[b] || (key[a] == key[b] && a < b);
    });
    g.mineral_of_grain.assign(n_grains, prm.minerals.back());
    double start = 0;
    for (const unsigned int k : order)
      {
        const double middle = (start + 0.5 * g.grain_volume[k]) / body_volume;
        start += g.grain_volume[k];
        double bound = 0;
        for (unsigned int m = 0; m < prm.minerals.size(); ++m)
          {
            bound += prm.fractions[m];
            if (middle < bound)
              {
                g.mineral_of_grain[k] = prm.minerals[m];
                break;
              }
          }
      }
    for (const auto &cell : tria.active_cell_iterators())
      cell->set_material_id(
        g.mineral_of_grain[g.grain_of_cell[cell->active_cell_index()]]);
    return g;
  }

  std::string
  GrainStructure::summary(const Parameters::Grains &prm) const
  {
    std::ostringstream s;
    const double       total =
      std::accumulate(grain_volume.begin(), grain_volume.end(), 0.);
    std::vector<unsigned int> cells_of_grain(grain_volume.size(), 0);
    for (const auto k : grain_of_cell)
      ++cells_of_grain[k];
    const auto minmax =
      std::minmax_element(cells_of_grain.begin(), cells_of_grain.end());
    s << "Grains: " << grain_volume.size() << " Voronoi grains (seed "
      << prm.seed << "), mean size " << std::cbrt(total / grain_volume.size())
      << " m, " << *minmax.first << " to " << *minmax.second
      << " tets per grain\n"
      << "        minerals (material: volume fraction asked / reached):";
    for (unsigned int m = 0; m < prm.minerals.size(); ++m)
      {
        double v = 0;
        for (unsigned int k = 0; k < grain_volume.size(); ++k)
          if (mineral_of_grain[k] == prm.minerals[m])
            v += grain_volume[k];
        s << " " << prm.minerals[m] << ": " << prm.fractions[m] << " / "
          << v / total;
      }
    return s.str();
  }
} // namespace fdem
