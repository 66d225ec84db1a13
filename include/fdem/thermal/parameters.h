#ifndef fdem_thermal_parameters_h
#define fdem_thermal_parameters_h

#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

namespace fdem
{
  namespace Parameters
  {
    /// The solvers of heat conduction.
    enum class HeatSolverType
    {
      explicit_nodal, ///< the paper's explicit nodal scheme
      implicit,       ///< theta scheme, Trilinos CG + AMG
      steady,         ///< the steady state in one solve
      prescribed      ///< no equation: a given field T(x, y, z, t)
    };

    struct ThermalBoundary;

    /// Heat conduction (subsection "heat").
    struct Heat
    {
      HeatSolverType solver;
      double         end_time;
      double         time_step; ///< 0: automatic (explicit only)
      double         safety_factor;
      bool           sub_stepping;
      double         theta;
      std::string    initial_temperature; ///< function of x, y, z
      std::string    prescribed;          ///< function of x, y, z, t
      double         solver_tolerance;
      unsigned int   output_interval; ///< steps between VTU snapshots (0: ends)
      unsigned int   statistics_interval;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check() const;
      /// The check against the thermal boundary conditions: a prescribed
      /// field takes none.
      void
      check(const std::vector<ThermalBoundary> &boundaries) const;
    };

    enum class ThermalBoundaryType
    {
      none,
      temperature,
      convection,
      flux
    };

    /// One thermal boundary condition (subsection "thermal boundary
    /// conditions/bc N").
    struct ThermalBoundary
    {
      int                 boundary_id;
      ThermalBoundaryType type;
      std::string         function;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check(const std::string &section) const;
      unsigned int
      n_function_components() const
      {
        return type == ThermalBoundaryType::convection ? 2 : 1;
      }
    };

    /// The heat conduction's entries of a material block (subsection
    /// "material N").
    struct ThermalMaterial
    {
      double thermal_conductivity; ///< W/(m K)
      double specific_heat;        ///< J/(kg K)
      /// full conductivity tensor kxx, kyy, kzz, kxy, kyz, kxz (empty:
      /// isotropic)
      std::vector<double> conductivity_tensor;
      /// f(T) of k(T) = k f(T) and C_p(T) = C_p f(T) ("1": constant)
      std::string conductivity_factor, specific_heat_factor;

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
