#ifndef fdem_simulator_simulator_h
#define fdem_simulator_simulator_h

#include <fdem/discretization/fdem_model.h>
#include <fdem/io/parameters.h>
#include <fdem/mechanics/explicit_solver.h>
#include <fdem/thermal/heat_solver.h>

#include <iosfwd>
#include <memory>

namespace dealii
{
  template <int dim, int spacedim>
  class FESystem;
  template <int dim, int spacedim>
  class FiniteElement;
} // namespace dealii

namespace fdem
{
  class OutputWriter;

  /**
   * The top-level program: builds the mesh and the FDEM discretisation,
   * then runs the explicit time loop and writes the output.
   * run() reads like the algorithm; tests call setup() and the solver.
   */
  class Simulator
  {
  public:
    explicit Simulator(const Parameters::All &prm, std::ostream &log);
    ~Simulator();

    /// Mesh, DoFs, FDEM topology, solver, output; prints the summary.
    void
    setup();

    /// setup() and the time loop to the end time.
    void
    run();

    FDEMModel &
    model()
    {
      return fdem_model;
    }
    ExplicitSolver &
    solver()
    {
      return *explicit_solver;
    }
    HeatSolver &
    heat()
    {
      return *heat_solver;
    }

  private:
    void
    print_summary() const;
    void
    print_thermal_summary() const;
    void
    run_thermal();
    void
    run_coupled();

  public:
    /// Mean over each tet of a nodal temperature field.
    std::vector<double>
    tet_temperatures(const std::vector<double> &nodal) const;
    /// Set the thermal load of the mechanics from the temperatures now.
    void
    update_thermal_load();
    /// The mechanical steps of one coupled step; returns how many ran.
    unsigned int
    relax_mechanics();
    /// Reference temperature of each tet: the mean of the initial field.
    std::vector<double> reference_temperature;

  private:
    double last_kinetic_ratio = 0;
    void
    report_progress(bool force);

    Parameters::All                              parameters;
    std::ostream                                &log;
    std::unique_ptr<dealii::Triangulation<3>>    triangulation;
    std::unique_ptr<dealii::FESystem<3, 3>>      fe;
    std::unique_ptr<dealii::DoFHandler<3>>       dof_handler;
    FDEMModel                                    fdem_model;
    std::unique_ptr<ExplicitSolver>              explicit_solver;
    std::unique_ptr<OutputWriter>                output;
    std::unique_ptr<dealii::FiniteElement<3, 3>> thermal_fe;
    std::unique_ptr<dealii::DoFHandler<3>>       thermal_dof_handler;
    std::unique_ptr<HeatSolver>                  heat_solver;
    double wall_start = 0, last_progress = 0;
  };
} // namespace fdem

#endif
