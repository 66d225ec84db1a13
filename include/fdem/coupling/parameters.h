#ifndef fdem_coupling_parameters_h
#define fdem_coupling_parameters_h

#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

namespace fdem
{
  namespace Parameters
  {
    /// The thermo-mechanical coupled step of Fig. 8 (subsection "coupling").
    struct Coupling
    {
      bool         reference_is_initial; ///< Delta T from the initial field
      double       reference_temperature;
      unsigned int mechanical_steps;  ///< per coupled step (at most)
      double       kinetic_tolerance; ///< 0: always run all the steps
      unsigned int check_interval;
      unsigned int output_interval; ///< coupled steps between VTU snapshots
      /// stop once nothing softens or breaks and the temperature is steady
      bool         stop_when_settled;
      unsigned int settled_steps;            ///< coupled steps without change
      double       settled_temperature_rate; ///< degC/s, the largest allowed
      double       settled_kinetic_ratio;    ///< kinetic / elastic energy

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
    };

    /// The coupling's entry of a material block (subsection "material N").
    struct ExpansionMaterial
    {
      /// alpha of eq 24 (1/K) when the entry is a number; NaN when it is a
      /// function of the temperature
      double      thermal_expansion;
      std::string expansion_function; ///< alpha(T), a muParser expression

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
