#ifndef fdem_base_mpi_tools_h
#define fdem_base_mpi_tools_h

#include <deal.II/base/mpi.h>

namespace fdem
{
  /// Whether MPI runs: deal.II's process queries need it, and a program
  /// or test may run without it.
  inline bool
  mpi_initialized()
  {
    int initialized = 0;
    MPI_Initialized(&initialized);
    return initialized != 0;
  }

  /// The number of processes of @p comm (1 without MPI).
  inline unsigned int
  n_processes(const MPI_Comm comm = MPI_COMM_WORLD)
  {
    return mpi_initialized() ? dealii::Utilities::MPI::n_mpi_processes(comm) :
                               1;
  }

  /// This process's number in @p comm (0 without MPI).
  inline unsigned int
  this_process(const MPI_Comm comm = MPI_COMM_WORLD)
  {
    return mpi_initialized() ? dealii::Utilities::MPI::this_mpi_process(comm) :
                               0;
  }
} // namespace fdem

#endif
