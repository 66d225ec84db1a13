#ifndef fdem_base_mpi_tools_h
#define fdem_base_mpi_tools_h

#include <mpi.h>

namespace fdem
{
  /// The number of processes of @p comm: 1 where MPI is not initialized
  /// (a program or test that runs without it).
  inline unsigned int
  n_processes(const MPI_Comm comm = MPI_COMM_WORLD)
  {
    int initialized = 0, size = 1;
    MPI_Initialized(&initialized);
    if (initialized)
      MPI_Comm_size(comm, &size);
    return size;
  }

  /// This process's number in @p comm: 0 where MPI is not initialized.
  inline unsigned int
  this_process(const MPI_Comm comm = MPI_COMM_WORLD)
  {
    int initialized = 0, rank = 0;
    MPI_Initialized(&initialized);
    if (initialized)
      MPI_Comm_rank(comm, &rank);
    return rank;
  }
} // namespace fdem

#endif
