#ifndef fdem_base_cell_fields_h
#define fdem_base_cell_fields_h

#include <string>
#include <vector>

namespace fdem
{
  /**
   * The cell data of a snapshot, filled by the modules that produce it
   * (each solver's cell_fields(): the mechanics' stresses and joint
   * damage, the heat's flux): named values, one per tet of the process's
   * part of the mesh, set for its own tets [first, last) (the others stay
   * 0). The output writes them in the order they were added, after the
   * nodal fields, as single precision.
   */
  struct CellFields
  {
    CellFields(const unsigned int n_tets,
               const unsigned int first,
               const unsigned int last)
      : n_tets(n_tets)
      , first(first)
      , last(last)
    {
    }

    /// A new field named @p name (all 0); returns its number.
    unsigned int
    add(const std::string &name)
    {
      names.push_back(name);
      values.emplace_back(n_tets, 0.);
      return values.size() - 1;
    }

    /// The value of field @p k at tet @p t.
    double &
    operator()(const unsigned int k, const unsigned int t)
    {
      return values[k][t];
    }

    unsigned int                     n_tets, first, last;
    std::vector<std::string>         names;
    std::vector<std::vector<double>> values;
  };
} // namespace fdem

#endif
