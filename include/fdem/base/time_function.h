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
} // namespace fdem

#endif
