#ifndef fdem_coupling_parameters_h
#define fdem_coupling_parameters_h

#include <deal.II/base/parameter_handler.h>

#include <fdem/thermal/parameters.h>

#include <algorithm>
#include <cmath>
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
      /// thermal nodes split where joints break; heat crosses a crack only
      /// where its faces touch, with the conductance below
      bool   cracks_hinder_heat;
      double crack_conductance;          ///< h_c (W/(m^2 K))
      double crack_conductance_pressure; ///< p_ref (Pa); 0: h_c on contact
      double crack_conductance_exponent; ///< n

      /// h = h_c min(1, p / p_ref)^n for a contact pressure p > 0, else 0.
      double
      crack_conductance_at(const double p) const
      {
        if (!(p > 0))
          return 0;
        if (crack_conductance_pressure <= 0)
          return crack_conductance;
        const double r = std::min(1., p / crack_conductance_pressure);
        return crack_conductance * std::pow(r, crack_conductance_exponent);
      }

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      /// The checks against the other blocks: cracks that hinder heat need
      /// a @p coupled run, @p contact and the explicit @p heat solver.
      void
      check(bool coupled, bool contact, const Heat &heat) const;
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
