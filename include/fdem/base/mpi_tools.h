#ifndef fdem_base_mpi_tools_h
#define fdem_base_mpi_tools_h

#include <deal.II/base/mpi.h>

#include <fdem/base/exceptions.h>

#include <string>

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

  /// Run @p work, which acts on this process's own part and may find an
  /// instability (or, with Error = InputError, bad input) there alone, so
  /// that the Error ends every process of @p comm alike: if it is thrown
  /// on any, it is thrown on every one, with the message of the lowest
  /// such process (one reduction; a broadcast only then). Without it a
  /// process would stop and the others wait for it.
  template <typename Error = InstabilityError, typename Work>
  void
  collectively(const MPI_Comm comm, const Work &work)
  {
    const unsigned int n = n_processes(comm);
    if (n == 1)
      return work();
    std::string message;
    bool        failed = false;
    try
      {
        work();
      }
    catch (const Error &e)
      {
        message = e.what();
        failed  = true;
      }
    const unsigned int first =
      dealii::Utilities::MPI::min(failed ? this_process(comm) : n, comm);
    if (first == n)
      return;
    throw Error(dealii::Utilities::MPI::broadcast(comm, message, first));
  }

  /// Run @p work on process 0 of MPI_COMM_WORLD only (what writes or
  /// makes a file), and throw its InputError on every process, so that
  /// none is left waiting.
  template <typename Work>
  void
  on_first_process(const Work &work)
  {
    std::string error;
    if (this_process() == 0)
      try
        {
          work();
        }
      catch (const InputError &e)
        {
          error = e.what();
        }
    if (n_processes() > 1)
      error = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, error, 0);
    if (!error.empty())
      throw InputError(error);
  }
} // namespace fdem

#endif
