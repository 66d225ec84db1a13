#include <deal.II/base/point.h>

#include <fdem/base/exceptions.h>
#include <fdem/base/time_function.h>

#include <cmath>
#include <iomanip>
#include <regex>
#include <sstream>

namespace fdem
{
  TimeFunction::TimeFunction(const std::string &expressions,
                             const unsigned int n_components,
                             const std::string &parameter_name,
                             const double       step_length)
    : parser(std::make_unique<dealii::FunctionParser<3>>(n_components))
    , parameter_name(parameter_name)
    , expressions(expressions)
  {
    std::string text = expressions;
    if (std::regex_search(text, std::regex("\\bstep\\b")))
      {
        if (!(step_length > 0))
          throw InputError("Parameter '" + parameter_name + "' = '" +
                           expressions +
                           "': 'step' counts thermal steps, so it needs a "
                           "thermal boundary condition and a fixed 'heat/time "
                           "step' (> 0).");
        std::ostringstream s;
        s << std::setprecision(17) << "(t/" << step_length << ")";
        text = std::regex_replace(text, std::regex("\\bstep\\b"), s.str());
      }
    try
      {
        parser->initialize("x,y,z,t",
                           text,
                           {{"pi", M_PI}},
                           /*time_dependent=*/true);
        // evaluate once so that syntax errors surface now, not in the loop
        parser->set_time(0);
        for (unsigned int c = 0; c < n_components; ++c)
          parser->value(dealii::Point<3>(), c);
      }
    catch (const std::exception &e)
      {
        throw InputError(
          "Parameter '" + parameter_name + "' = '" + expressions +
          "': not a valid function of x, y, z, t with " +
          std::to_string(n_components) + " component(s) separated by ';'.");
      }
    uniform = !std::regex_search(text, std::regex("\\b[xyz]\\b"));
  }

  double
  TimeFunction::value(const double      *p,
                      const double       time,
                      const unsigned int c) const
  {
    parser->set_time(time);
    return parser->value(dealii::Point<3>(p[0], p[1], p[2]), c);
  }

  unsigned int
  TimeFunction::n_components() const
  {
    return parser->n_components;
  }

  bool
  TimeFunction::is_finite_at(const double *p, const double time) const
  {
    for (unsigned int c = 0; c < parser->n_components; ++c)
      if (!std::isfinite(value(p, time, c)))
        return false;
    return true;
  }

  void
  TimeFunction::require_finite_at(const double *p, const double time) const
  {
    for (unsigned int c = 0; c < parser->n_components; ++c)
      {
        const double v = value(p, time, c);
        if (std::isfinite(v))
          continue;
        std::ostringstream s;
        s << "Parameter '" << parameter_name << "' = '" << expressions
          << "': component " << c + 1 << " is " << v << " at x = (" << p[0]
          << ", " << p[1] << ", " << p[2] << "), t = " << time
          << " s; the function must be finite wherever and whenever it "
             "acts, from t = 0 (a division by zero, or log or sqrt outside "
             "their range?).";
        throw InputError(s.str());
      }
  }
} // namespace fdem
