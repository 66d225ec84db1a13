#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <fdem/base/exceptions.h>
#include <fdem/base/instruction_set.h>
#include <fdem/simulator/parameters.h>
#include <fdem/simulator/simulator.h>

#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include <omp.h>

namespace
{
  void
  usage()
  {
    std::cout
      << "FDEM-TM3D: thermal cracking of rock with the combined "
         "finite-discrete "
         "element method\n\n"
         "usage: fdem-tm3d FILE.prm [--threads N] [--set "
         "\"path/entry=value\"]... [--resume]\n"
         "       fdem-tm3d --print-parameters   all parameters, defaults and "
         "descriptions\n"
         "       mpirun -np N fdem-tm3d FILE.prm ...   the mechanics shared by "
         "N "
         "processes\n\n"
         "  --resume      continue from the newest valid checkpoint in the "
         "output folder\n"
         "  --threads N   threads of the time loop (overrides 'number of "
         "threads')\n"
         "  --set A=V     set entry A (its subsections and name, separated by "
         "'/',\n"
         "                e.g. \"material 0/tensile strength=8e6\") to V "
         "after reading\n"
         "                the file; checked like the file, may be repeated\n";
  }
} // namespace

int
main(int argc, char **argv)
{
  if (const char *missing = fdem::missing_instruction_set())
    {
      std::cerr << "This fdem-tm3d was compiled for the instruction set of "
                   "the machine that built it (cmake option FDEM_NATIVE, on "
                   "by default), which has "
                << missing
                << "; this processor lacks it. Build it on this machine, or "
                   "with 'cmake -DFDEM_NATIVE=OFF' for a binary that runs on "
                   "any x86-64 processor (the same results, slower).\n";
      return 3;
    }
  std::string              prm_file;
  unsigned int             threads = 0;
  std::vector<std::string> overrides;
  bool                     resume = false;
  for (int i = 1; i < argc; ++i)
    {
      const std::string a = argv[i];
      if (a == "--print-parameters")
        {
          dealii::ParameterHandler prm;
          fdem::Parameters::All::declare_parameters(prm);
          prm.print_parameters(std::cout, dealii::ParameterHandler::PRM);
          return 0;
        }
      else if (a == "--help" || a == "-h")
        {
          usage();
          return 0;
        }
      else if (a == "--resume")
        resume = true;
      else if (a == "--set" && i + 1 < argc)
        overrides.emplace_back(argv[++i]);
      else if (a == "--threads" && i + 1 < argc)
        {
          // a positive whole number, nothing else
          const std::string n = argv[++i];
          if (n.empty() || n.size() > 4 ||
              n.find_first_not_of("0123456789") != std::string::npos ||
              std::stoi(n) < 1)
            {
              std::cerr << "Option --threads '" << n
                        << "': give a number of threads from 1 on.\n";
              usage();
              return 1;
            }
          threads = std::stoi(n);
        }
      else if (!a.empty() && a[0] != '-' && prm_file.empty())
        prm_file = a;
      else
        {
          std::cerr << (a == "--set" || a == "--threads" ?
                          "Option '" + a + "' needs a value.\n" :
                          "Unknown argument '" + a + "'.\n");
          usage();
          return 1;
        }
    }
  if (prm_file.empty())
    {
      usage();
      return 1;
    }

  // MPI: one process or many (mpirun -np N); the thread count stays ours
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool                               first =
    dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  // process 0 speaks for all: the others' log goes nowhere
  std::ostream  nowhere(nullptr);
  std::ostream &log = first ? std::cout : nowhere;
  // input errors, instabilities and stops arise on every process alike
  // (each reads the same input and sees the same whole state); they end
  // each process with the same exit code, said once
  const auto said = [first](const char *what, const std::exception &e) {
    if (first)
      std::cerr << what << e.what() << std::endl;
  };
  try
    {
      auto prm = fdem::Parameters::All::from_file(prm_file, overrides);
      if (threads > 0)
        prm.n_threads = threads;
      fdem::Simulator simulator(prm, log);
      simulator.run(resume);
    }
  catch (const fdem::InputError &e)
    {
      said("Input error: ", e);
      return 1;
    }
  catch (const fdem::StoppedBySignal &e)
    {
      said("Stopped: ", e);
      return 4;
    }
  catch (const fdem::InstabilityError &e)
    {
      said("Unstable run: ", e);
      return 2;
    }
  catch (const std::exception &e)
    {
      // may have arisen on this process alone: end them all
      std::cerr << "Error: " << e.what() << std::endl;
      if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
        MPI_Abort(MPI_COMM_WORLD, 3);
      return 3;
    }
  return 0;
}
