#ifndef fdem_output_parameters_h
#define fdem_output_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <string>
#include <vector>

namespace fdem
{
  namespace Parameters
  {
    /// Named points where fields are recorded (subsection "monitors").
    struct Monitors
    {
      std::vector<std::string>      names;
      std::vector<dealii::Point<3>> points;
      unsigned int                  interval;
      bool                          cylindrical = false;
      dealii::Point<3>              axis_point;
      dealii::Tensor<1, 3>          axis_direction;
      /// the stress at a point: the tet's own (false) or the recovered
      /// nodal stress interpolated in the tet (true)
      bool recovered = false;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
    };

    /// How the field snapshots are written.
    enum class FieldFormat
    {
      vtu,  ///< one .vtu per snapshot, listed in a .pvd
      hdf5, ///< one .h5 per snapshot, listed in an .xdmf
    };

    /// The zlib level of the VTU snapshots.
    enum class VtuCompression
    {
      fast,     ///< level 1
      standard, ///< level 6 ("default")
      small     ///< level 9
    };

    /// Output (subsection "output").
    struct Output
    {
      std::string    directory;
      FieldFormat    field_format;
      VtuCompression vtu_compression;
      double         vtu_interval;        ///< s; 0: first and last step only
      unsigned int   statistics_interval; ///< steps
      double         progress_interval;   ///< wall-clock seconds
      bool           recovered_stress;    ///< write the recovered nodal stress

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
      void
      check() const;
    };

  } // namespace Parameters
} // namespace fdem

#endif
