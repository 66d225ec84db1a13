#ifndef fdem_base_time_function_h
#define fdem_base_time_function_h

#include <deal.II/base/function_parser.h>

#include <memory>
#include <string>

namespace fdem
{
  /**
   * A vector function of position (x, y, z) and time t given as muParser
   * expressions separated by ';' (deal.II FunctionParser). The one helper
   * the program uses for every prescribed value. Knows whether the
   * expressions use the position at all, so that the time loop can evaluate
   * a spatially uniform function once per step instead of once per node.
   */
  class TimeFunction
  {
  public:
    /**
     * @param step_length if positive, the expressions may use 'step', the
     *        number of steps of this length so far (step = t / step_length)
     */
    TimeFunction(const std::string &expressions,
                 unsigned int       n_components,
                 const std::string &parameter_name,
                 double             step_length = 0);

    double
    value(const double *point, double time, unsigned int component) const;

    bool
    is_uniform() const
    {
      return uniform;
    }

    unsigned int
    n_components() const;

    /// Is every component finite at @p point and @p time?
    bool
    is_finite_at(const double *point, double time) const;

    /// Throws InputError naming the parameter, the point and the time if a
    /// component is NaN or infinite there (set-up checks, e.g. at t = 0).
    void
    require_finite_at(const double *point, double time) const;

    /// The parameter this function was read from.
    const std::string &
    name() const
    {
      return parameter_name;
    }

  private:
    std::unique_ptr<dealii::FunctionParser<3>> parser;
    bool                                       uniform;
    std::string                                parameter_name, expressions;
  };

  /**
   * A material property's factor f(T): a number or a muParser expression of
   * the temperature T (degC), for the temperature dependence of a modulus,
   * a conductivity or a heat capacity (property(T) = property * f(T)).
   */
  class TemperatureFactor
  {
  public:
    /// Refuses (InputError, naming @p parameter) an expression that does not
    /// parse or is not finite at 20 degC.
    TemperatureFactor(const std::string &expression,
                      const std::string &parameter,
                      double             largest = 1e300);

    /// The factor at @p T; InstabilityError naming the parameter if it is
    /// not finite, <= 0 or above the largest allowed value there.
    double
    operator()(double T) const;

    /// The expression is the number 1: the property does not depend on T.
    bool
    is_one() const
    {
      return one;
    }

  private:
    std::unique_ptr<dealii::FunctionParser<1>> parser;
    std::string                                parameter_name, expression;
    double                                     largest;
    bool                                       one;
  };
} // namespace fdem

#endif
