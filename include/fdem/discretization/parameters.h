#ifndef fdem_discretization_parameters_h
#define fdem_discretization_parameters_h

#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

namespace fdem
{
  namespace Parameters
  {
    /**
     * The solid a material id stands for, as every module sees it: its
     * density, which the lumped masses (eq 13) and the heat capacity (eq 15)
     * both need (subsection "material N").
     */
    struct Body
    {
      double density; ///< kg/m^3

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check(const std::string &section) const;
    };
  } // namespace Parameters
} // namespace fdem

#endif
