// Test helper (check_mpi.py, test 'checkpoint'):
//
//     cut_checkpoint FILE ENTRY FRACTION
//
// rewrites the checkpoint FILE with its entry ENTRY (doubles) cut to the
// first FRACTION of its values and the checksum made anew: a file that
// passes the checksum but is too short for the last part of the mesh, whose
// read fails on that process alone.
#include <deal.II/base/mpi.h>

#include <fdem/base/checkpoint.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  if (argc != 4)
    {
      std::cerr << "usage: cut_checkpoint FILE ENTRY FRACTION\n";
      return 2;
    }
  const std::string file = argv[1], entry = argv[2];
  const double      fraction = std::atof(argv[3]);
  try
    {
      fdem::Checkpoint    c = fdem::Checkpoint::read(file);
      std::vector<double> values;
      c.item(entry, values);
      const std::size_t n = values.size() * fraction;
      std::cout << entry << ": " << values.size() << " values cut to " << n
                << std::endl;
      values.resize(n);
      c.rewrite();
      c.item(entry, values);
      c.write(file);
    }
  catch (const std::exception &e)
    {
      std::cerr << e.what() << std::endl;
      return 1;
    }
  return 0;
}
