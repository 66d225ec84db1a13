#include <deal.II/base/hdf5.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <fdem/base/checkpoint.h>
#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>

#include "checkpoint_internal.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>

#include <hdf5.h>

namespace fdem
{
  using namespace checkpoint_internal;

  namespace
  {
    inline std::uint64_t
    bits_of(const double x)
    {
      std::uint64_t b;
      std::memcpy(&b, &x, sizeof(b));
      return b;
    }
    inline std::uint64_t
    bits_of(const unsigned int x)
    {
      return x;
    }
  } // namespace

  Checkpoint::Checkpoint() = default;

  Checkpoint::Entry &
  Checkpoint::entry(const std::string &name, const Type type)
  {
    if (writing())
      {
        auto &e = entries[name];
        e.type  = type;
        return e;
      }
    const auto it = entries.find(name);
    if (it == entries.end())
      refuse(name, "is missing");
    if (it->second.type != type)
      refuse(name, "has another type");
    load(name, it->second);
    return it->second;
  }

  void
  Checkpoint::refuse(const std::string &name, const std::string &what) const
  {
    throw InputError("Checkpoint '" + file_name + "': the entry '" + name +
                     "' " + what +
                     " (written by another version of the program?).");
  }

  void
  Checkpoint::item(const std::string &name, std::vector<double> &v)
  {
    auto &e = entry(name, Type::doubles);
    if (writing())
      e.doubles = v;
    else
      v = e.doubles;
  }

  template <typename Integer>
  void
  Checkpoint::integers(const std::string &name, std::vector<Integer> &v)
  {
    // 32 bits or fewer; a signed value is kept as its bit pattern
    static_assert(sizeof(Integer) <= sizeof(std::uint32_t));
    auto &e = entry(name, Type::integers);
    if (writing())
      {
        e.integers.resize(v.size());
        for (std::size_t i = 0; i < v.size(); ++i)
          e.integers[i] = static_cast<std::uint32_t>(v[i]);
      }
    else
      {
        v.resize(e.integers.size());
        for (std::size_t i = 0; i < v.size(); ++i)
          v[i] = static_cast<Integer>(e.integers[i]);
      }
  }

  void
  Checkpoint::item(const std::string &name, std::vector<std::uint32_t> &v)
  {
    integers(name, v);
  }

  void
  Checkpoint::item(const std::string &name, std::vector<std::int32_t> &v)
  {
    integers(name, v);
  }

  void
  Checkpoint::item(const std::string &name, std::vector<std::uint8_t> &v)
  {
    integers(name, v);
  }

  void
  Checkpoint::item(const std::string &name, std::vector<std::uint64_t> &v)
  {
    auto &e = entry(name, Type::integers64);
    if (writing())
      {
        e.integers.resize(2 * v.size());
        for (std::size_t i = 0; i < v.size(); ++i)
          {
            e.integers[2 * i]     = static_cast<std::uint32_t>(v[i]);
            e.integers[2 * i + 1] = static_cast<std::uint32_t>(v[i] >> 32);
          }
      }
    else
      {
        v.resize(e.integers.size() / 2);
        for (std::size_t i = 0; i < v.size(); ++i)
          v[i] = std::uint64_t(e.integers[2 * i]) |
                 (std::uint64_t(e.integers[2 * i + 1]) << 32);
      }
  }

  template <typename Number>
  void
  Checkpoint::scalar(const std::string &name, Number &x)
  {
    std::vector<Number> v(1, x);
    item(name, v);
    if (reading())
      {
        if (v.size() != 1)
          refuse(name, "is not one number");
        x = v[0];
      }
  }

  void
  Checkpoint::item(const std::string &name, double &x)
  {
    scalar(name, x);
  }

  void
  Checkpoint::item(const std::string &name, std::uint64_t &x)
  {
    scalar(name, x);
  }

  void
  Checkpoint::item(const std::string &name, unsigned int &x)
  {
    scalar(name, x);
  }

  void
  Checkpoint::item(const std::string &name, std::string &s)
  {
    auto &e = entry(name, Type::text);
    if (writing())
      e.text = s;
    else
      s = e.text;
  }

  std::string
  Checkpoint::text(const std::string &name) const
  {
    const auto it = entries.find(name);
    return it == entries.end() ? std::string() : it->second.text;
  }

  std::string
  Fingerprint::hex() const
  {
    std::ostringstream s;
    s << std::hex << h;
    return s.str();
  }

  std::uint64_t
  Checkpoint::entry_checksum(const std::string &name, const Entry &e)
  {
    const std::uint64_t h = name_hash(name, static_cast<unsigned>(e.type));
    if (e.type == Type::text)
      {
        Fingerprint f;
        f.add(e.text.data(), e.text.size());
        return mix(h ^ e.text.size()) + value_hash(h, 0, f.value());
      }
    const std::size_t n =
      e.type == Type::doubles ? e.doubles.size() : e.integers.size();
    return mix(h ^ n) + values_checksum(h, e, 0, 0, n);
  }

  std::uint64_t
  Checkpoint::values_checksum(const std::uint64_t h,
                              const Entry        &e,
                              const std::uint64_t first,
                              const std::uint64_t place,
                              const std::uint64_t count)
  {
    std::uint64_t sum = 0;
    for (std::uint64_t i = 0; i < count; ++i)
      sum +=
        value_hash(h,
                   place + i,
                   e.type == Type::doubles ? bits_of(e.doubles[first + i]) :
                                             bits_of(e.integers[first + i]));
    return sum;
  }

  std::string
  Checkpoint::checksum() const
  {
    std::uint64_t sum = 0;
    for (const auto &[name, e] : entries)
      sum += entry_checksum(name, e);
    return hex_of(sum);
  }

  std::uint64_t
  Checkpoint::checksum_part(const bool                           first,
                            const std::map<std::string, Placed> &placed) const
  {
    // process 0 adds the entries it writes whole and every entry's size
    // term; each process the values of its runs
    std::uint64_t sum = 0;
    for (const auto &[name, e] : entries)
      {
        if (!e.pieces)
          {
            if (first)
              sum += entry_checksum(name, e);
            continue;
          }
        const std::uint64_t h  = name_hash(name, static_cast<unsigned>(e.type));
        const Pieces       &p  = *e.pieces;
        const std::uint64_t w  = e.width;
        const Placed       &at = placed.at(name);
        if (first)
          sum += mix(h ^ (at.n_items * w));
        for (const auto &[local, whole, count] : p.runs)
          sum +=
            values_checksum(h, e, local * w, (whole + at.shift) * w, count * w);
      }
    return sum;
  }

  void
  Checkpoint::own_part(const std::string &name,
                       const Pieces      &pieces,
                       const unsigned int width)
  {
    if (!writing() || !of_pieces)
      return;
    auto &e  = entries.at(name);
    e.pieces = std::make_shared<const Pieces>(pieces);
    e.width  = width;
  }

  Checkpoint::Pieces
  Checkpoint::Pieces::concatenated(const std::uint64_t first,
                                   const std::uint64_t count)
  {
    Pieces p;
    p.concatenation = true;
    p.runs.push_back({{first, 0, count}});
    return p;
  }

  Checkpoint::Pieces
  Checkpoint::Pieces::part(const std::uint64_t               n_items,
                           std::vector<std::uint64_t>        whole_item,
                           const std::vector<std::uint32_t> &own)
  {
    Pieces p;
    p.n_items = n_items;
    for (const std::uint64_t i : own)
      {
        auto *r = p.runs.empty() ? nullptr : &p.runs.back();
        if (r && (*r)[0] + (*r)[2] == i && (*r)[1] + (*r)[2] == whole_item[i])
          ++(*r)[2];
        else
          p.runs.push_back({{i, whole_item[i], 1}});
      }
    p.whole_item =
      std::make_shared<const std::vector<std::uint64_t>>(std::move(whole_item));
    return p;
  }

  std::uint64_t
  Checkpoint::size_in_file(const std::string                   &name,
                           const Entry                         &e,
                           const std::map<std::string, Placed> &placed)
  {
    const auto p = placed.find(name);
    return p != placed.end()       ? p->second.n_items * e.width :
           e.type == Type::doubles ? e.doubles.size() :
           e.type == Type::text    ? e.text.size() :
                                     e.integers.size();
  }

  std::string
  Checkpoint::index(const std::map<std::string, Placed> &placed) const
  {
    // a line per entry: its name, type and number of values
    std::string s;
    for (const auto &[name, e] : entries)
      s += name + '\t' + std::to_string(static_cast<unsigned int>(e.type)) +
           '\t' + std::to_string(size_in_file(name, e, placed)) + '\n';
    return s;
  }

  void
  Checkpoint::write_file(const std::string                   &file,
                         const std::map<std::string, Placed> &placed,
                         const std::string                   &sum) const
  {
    // the datasets, allocated in the file (the other processes write their
    // parts into them), and those written whole
    {
      const hid_t f =
        h5(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
           "create the file");
      std::string  error;
      unsigned int k = 0;
      try
        {
          for (const auto &[name, e] : entries)
            {
              const std::string key = "e" + std::to_string(k++);
              const hsize_t     n   = size_in_file(name, e, placed);
              if (e.type == Type::text || n == 0)
                continue;
              const hid_t type =
                e.type == Type::doubles ? H5T_NATIVE_DOUBLE : H5T_NATIVE_UINT;
              const hid_t space =
                h5(H5Screate_simple(1, &n, nullptr), "make a dataspace");
              const hid_t dcpl = h5(H5Pcreate(H5P_DATASET_CREATE), "create");
              // allocated now (the other processes write into it), unfilled
              const bool set =
                H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY) >= 0 &&
                H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER) >= 0;
              const hid_t d = set ? H5Dcreate2(f,
                                               key.c_str(),
                                               type,
                                               space,
                                               H5P_DEFAULT,
                                               dcpl,
                                               H5P_DEFAULT) :
                                    -1;
              H5Pclose(dcpl);
              H5Sclose(space);
              h5(d, "create a dataset");
              herr_t ok = 0;
              if (placed.count(name) == 0)
                ok = H5Dwrite(d,
                              type,
                              H5S_ALL,
                              H5S_ALL,
                              H5P_DEFAULT,
                              e.type == Type::doubles ?
                                static_cast<const void *>(e.doubles.data()) :
                                static_cast<const void *>(e.integers.data()));
              H5Dclose(d);
              h5(ok, "write a dataset");
            }
        }
      catch (const std::exception &x)
        {
          error = x.what();
        }
      if (H5Fclose(f) < 0 && error.empty())
        error = "HDF5 failed to close the file";
      if (!error.empty())
        throw std::runtime_error(error);
    }
    // the texts and the index as attributes (deal.II's strings)
    dealii::HDF5::File df(file, dealii::HDF5::File::FileAccessMode::open);
    unsigned int       k = 0;
    for (const auto &[name, e] : entries)
      {
        const std::string key = "e" + std::to_string(k++);
        if (e.type == Type::text && !e.text.empty())
          df.set_attribute(key, e.text);
      }
    df.set_attribute("format", std::string(format_name));
    df.set_attribute("index", index(placed));
    df.set_attribute("checksum", sum);
  }

  void
  Checkpoint::write(const std::string &name) const
  {
    quiet_hdf5();
    const std::string tmp = name + ".tmp";
    // the file is closed with no exception in flight (deal.II's HDF5
    // objects end an MPI job if they are destroyed during one)
    std::string error;
    try
      {
        write_file(tmp, {}, checksum());
      }
    catch (const std::exception &e)
      {
        error = deal_ii_message(e);
      }
    if (!error.empty())
      {
        std::filesystem::remove(tmp);
        throw InputError("Cannot write the checkpoint '" + name +
                         "': " + error);
      }
    std::filesystem::rename(tmp, name);
  }

  void
  Checkpoint::write(const std::string &name, const MPI_Comm comm) const
  {
    const unsigned int n_ranks = n_processes(comm), rank = this_process(comm);
    if (!of_pieces || n_ranks == 1)
      {
        if (rank == 0)
          write(name);
        return;
      }
    quiet_hdf5();
    const std::vector<std::uint64_t>    counts = check_pieces(name, comm);
    const std::map<std::string, Placed> placed = place_pieces(counts, comm);
    std::uint64_t                       sum = checksum_part(rank == 0, placed);
    MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPI_UINT64_T, MPI_SUM, comm);
    const std::string tmp = name + ".tmp";
    // process 0: the file, the entries it writes whole, the attributes
    std::string error;
    if (rank == 0)
      try
        {
          write_file(tmp, placed, hex_of(sum));
        }
      catch (const std::exception &e)
        {
          error = deal_ii_message(e);
        }
    // each process its parts, into the datasets process 0 made
    std::vector<unsigned int> keys;
    if (rank == 0)
      {
        unsigned int k = 0;
        for (const auto &[entry_name, e] : entries)
          {
            if (e.pieces && size_in_file(entry_name, e, placed) > 0)
              keys.push_back(k);
            ++k;
          }
      }
    keys  = dealii::Utilities::MPI::broadcast(comm, keys, 0);
    error = dealii::Utilities::MPI::broadcast(comm, error, 0);
    if (error.empty() && !write_parts(tmp, placed, keys, comm))
      error = "a process could not write its part (parallel HDF5)";
    if (!error.empty())
      {
        if (rank == 0)
          std::filesystem::remove(tmp);
        throw InputError("Cannot write the checkpoint '" + name +
                         "': " + error);
      }
    if (rank == 0)
      std::filesystem::rename(tmp, name);
    MPI_Barrier(comm);
  }

  std::vector<std::uint64_t>
  Checkpoint::check_pieces(const std::string &name, const MPI_Comm comm) const
  {
    // the entries in pieces: the same names, widths and sizes everywhere
    Fingerprint                mine;
    std::vector<std::uint64_t> counts; // of the concatenations
    bool                       fits = true;
    for (const auto &[entry_name, e] : entries)
      if (e.pieces)
        {
          const Pieces &p = *e.pieces;
          mine.add(entry_name.data(), entry_name.size());
          mine.add(static_cast<unsigned int>(e.type));
          mine.add(e.width);
          mine.add(p.concatenation);
          mine.add(p.concatenation ? 0 : p.n_items);
          if (p.concatenation)
            counts.push_back(p.runs[0][2]);
          const std::size_t n =
            e.type == Type::doubles ? e.doubles.size() : e.integers.size();
          for (const auto &run : p.runs)
            fits = fits && (run[0] + run[2]) * e.width <= n &&
                   (p.concatenation || run[1] + run[2] <= p.n_items);
        }
    std::uint64_t h[3] = {mine.value(), ~mine.value(), fits ? 0u : 1u};
    MPI_Allreduce(MPI_IN_PLACE, h, 3, MPI_UINT64_T, MPI_MAX, comm);
    if (h[0] != ~h[1] || h[2] != 0)
      throw std::logic_error("Checkpoint::write: the processes' pieces of '" +
                             name + "' do not fit together");
    return counts;
  }

  std::map<std::string, Checkpoint::Placed>
  Checkpoint::place_pieces(const std::vector<std::uint64_t> &counts,
                           const MPI_Comm                    comm) const
  {
    const unsigned int n_ranks = n_processes(comm), rank = this_process(comm);
    // where each concatenation's part goes, and its size
    std::vector<std::uint64_t> all(counts.size() * n_ranks);
    MPI_Allgather(counts.data(),
                  counts.size(),
                  MPI_UINT64_T,
                  all.data(),
                  counts.size(),
                  MPI_UINT64_T,
                  comm);
    std::map<std::string, Placed> placed;
    {
      std::size_t c = 0;
      for (const auto &[entry_name, e] : entries)
        if (e.pieces)
          {
            std::uint64_t n = e.pieces->n_items;
            if (e.pieces->concatenation)
              {
                std::uint64_t before = 0;
                n                    = 0;
                for (unsigned int r = 0; r < n_ranks; ++r)
                  {
                    before += r < rank ? all[r * counts.size() + c] : 0;
                    n += all[r * counts.size() + c];
                  }
                placed[entry_name].shift = before;
                ++c;
              }
            placed[entry_name].n_items = n;
          }
    }
    return placed;
  }

  bool
  Checkpoint::write_parts(const std::string                   &file,
                          const std::map<std::string, Placed> &placed,
                          const std::vector<unsigned int>     &keys,
                          const MPI_Comm                       comm) const
  {
    int failed = 0;
    // the file opened by all processes or by none (a collective call)
    const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    int ready = fapl >= 0 && H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL) >= 0;
    MPI_Allreduce(MPI_IN_PLACE, &ready, 1, MPI_INT, MPI_MIN, comm);
    const hid_t f =
      ready ? H5Fopen(file.c_str(), H5F_ACC_RDWR, fapl) : hid_t(-1);
    if (fapl >= 0)
      H5Pclose(fapl);
    if (f < 0)
      failed = 1;
    else
      {
        // independent writes (measured on one node: a checkpoint of
        // 98,415 tets on 2 processes in 28-29 ms against 56-58 ms with
        // collective ones; doc/benchmark.md); opening and closing the
        // datasets stays collective, in the same order everywhere
        const hid_t dxpl = H5Pcreate(H5P_DATASET_XFER);
        failed |= dxpl < 0 || H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_INDEPENDENT) < 0;
        std::size_t           next = 0;
        std::vector<double>   doubles;
        std::vector<unsigned> integers;
        for (const auto &[entry_name, e] : entries)
          {
            if (!e.pieces || size_in_file(entry_name, e, placed) == 0)
              continue;
            const std::string key   = "e" + std::to_string(keys.at(next++));
            const hsize_t     w     = e.width;
            const hsize_t     shift = placed.at(entry_name).shift;
            const hid_t       d     = H5Dopen2(f, key.c_str(), H5P_DEFAULT);
            const hid_t       space = H5Dget_space(d);
            // a failed selection would put values in the wrong places:
            // the file is then refused (failed) and removed
            failed |= H5Sselect_none(space) < 0;
            hsize_t m = 0;
            doubles.clear();
            integers.clear();
            for (const auto &[local, whole, count] : e.pieces->runs)
              {
                if (count == 0)
                  continue;
                const hsize_t start = (whole + shift) * w, n = count * w;
                failed |=
                  H5Sselect_hyperslab(
                    space, H5S_SELECT_OR, &start, nullptr, &n, nullptr) < 0;
                if (e.type == Type::doubles)
                  doubles.insert(doubles.end(),
                                 e.doubles.begin() + local * w,
                                 e.doubles.begin() + local * w + n);
                else
                  integers.insert(integers.end(),
                                  e.integers.begin() + local * w,
                                  e.integers.begin() + local * w + n);
                m += n;
              }
            const hsize_t one    = std::max<hsize_t>(m, 1);
            const hid_t   memory = H5Screate_simple(1, &one, nullptr);
            if (m == 0)
              failed |= H5Sselect_none(memory) < 0;
            const double   dummy  = 0;
            const unsigned idummy = 0;
            const herr_t   ok     = e.type == Type::doubles ?
                                      H5Dwrite(d,
                                         H5T_NATIVE_DOUBLE,
                                         memory,
                                         space,
                                         dxpl,
                                         m > 0 ? doubles.data() : &dummy) :
                                      H5Dwrite(d,
                                         H5T_NATIVE_UINT,
                                         memory,
                                         space,
                                         dxpl,
                                         m > 0 ? integers.data() : &idummy);
            failed |= d < 0 || space < 0 || ok < 0;
            H5Sclose(memory);
            H5Sclose(space);
            H5Dclose(d);
          }
        if (dxpl >= 0)
          H5Pclose(dxpl);
        failed |= H5Fclose(f) < 0;
      }
    MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MAX, comm);
    return failed == 0;
  }

} // namespace fdem
