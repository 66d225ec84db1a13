#include <fdem/base/parameter_tools.h>
#include <fdem/discretization/parameters.h>

namespace fdem
{
  namespace Parameters
  {
    void
    Body::declare_parameters(ParameterHandler &prm)
    {
      prm.declare_entry("density",
                        "2300",
                        Patterns::Double(),
                        "Bulk density rho. Units: kg/m^3.");
    }

    void
    Body::parse_parameters(ParameterHandler &prm)
    {
      density = prm.get_double("density");
    }

    void
    Body::check(const std::string &s) const
    {
      require(density > 0, "Parameter '" + s + "/density' must be positive.");
    }
  } // namespace Parameters
} // namespace fdem
