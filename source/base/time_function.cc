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

  TemperatureFactor::TemperatureFactor(const std::string &text,
                                       const std::string &parameter,
                                       const double       upper)
    : parser(std::make_unique<dealii::FunctionParser<1>>())
    , parameter_name(parameter)
    , expression(text)
    , largest(upper)
  {
    const auto first = text.find_first_not_of(" \t");
    const auto last  = text.find_last_not_of(" \t");
    one =
      first != std::string::npos && text.substr(first, last - first + 1) == "1";
    double f = 0;
    try
      {
        parser->initialize("T", text, {{"pi", M_PI}});
        f = parser->value(dealii::Point<1>(20.));
      }
    catch (...)
      {
        throw InputError("Parameter '" + parameter + "' = '" + text +
                         "': neither a number nor a valid function of the "
                         "temperature T.");
      }
    if (!std::isfinite(f) || !(f > 0) || f > largest)
      {
        std::ostringstream m;
        m << "Parameter '" << parameter << "' = '" << text << "' is " << f
          << " at T = 20 degC: it must be a finite factor > 0";
        if (largest < 1e300)
          m << " and <= " << largest;
        m << ".";
        throw InputError(m.str());
      }
  }

  double
  TemperatureFactor::operator()(const double T) const
  {
    if (one)
      return 1;
    const double f = parser->value(dealii::Point<1>(T));
    if (!std::isfinite(f) || !(f > 0) || f > largest)
      {
        std::ostringstream m;
        m << "Parameter '" << parameter_name << "' = '" << expression << "' is "
          << f << " at T = " << T
          << " degC, which the run has reached: the factor must be finite "
             "and > 0";
        if (largest < 1e300)
          m << " and <= " << largest
            << " (the stable step is set with the factor 1)";
        m << " over the temperatures of the run.";
        throw InstabilityError(m.str());
      }
    return f;
  }
} // namespace fdem
