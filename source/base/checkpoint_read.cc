// Checkpoint: reading a checkpoint file, whole (read()) or on several
// processes, each its entries when asked for (read(name, comm)).

#include <deal.II/base/utilities.h>

#include <fdem/base/checkpoint.h>
#include <fdem/base/exceptions.h>
#include <fdem/base/halo.h>
#include <fdem/base/mpi_tools.h>

#include "checkpoint_internal.h"

#include <algorithm>
#include <filesystem>
#include <memory>
#include <sstream>

#include <hdf5.h>

namespace fdem
{
  using namespace checkpoint_internal;

  namespace
  {
    /// The variable-length text attribute @p name of @p loc (as deal.II's
    /// HDF5 wrappers write them).
    std::string
    string_attribute(const hid_t loc, const std::string &name)
    {
      const hid_t a =
        h5(H5Aopen(loc, name.c_str(), H5P_DEFAULT), "open an attribute");
      const hid_t type = H5Tcopy(H5T_C_S1);
      char       *text = nullptr;
      const bool  ok   = type >= 0 && H5Tset_cset(type, H5T_CSET_UTF8) >= 0 &&
                      H5Tset_size(type, H5T_VARIABLE) >= 0 &&
                      H5Aread(a, type, &text) >= 0 && text;
      std::string s = ok ? std::string(text) : std::string();
      if (text)
        H5free_memory(text);
      if (type >= 0)
        H5Tclose(type);
      H5Aclose(a);
      if (!ok)
        throw std::runtime_error("HDF5 failed to read the attribute '" + name +
                                 "'");
      return s;
    }

    /// Read the runs {first, count} (increasing, apart; @p total values in
    /// all) of the values of dataset @p key of @p file, which holds @p size
    /// values, into @p doubles or (integers) @p integers, resized to them.
    /// InputError naming checkpoint @p file_name and its entry @p name if
    /// HDF5 fails or the dataset has another size.
    void
    read_runs(const hid_t                                file,
              const std::string                         &file_name,
              const std::string                         &name,
              const std::string                         &key,
              const bool                                 doubles,
              const std::uint64_t                        size,
              const std::vector<std::array<hsize_t, 2>> &runs,
              const hsize_t                              total,
              std::vector<double>                       &values,
              std::vector<unsigned int>                 &integers)
    {
      void *out;
      if (doubles)
        {
          values.resize(total);
          out = values.data();
        }
      else
        {
          integers.resize(total);
          out = integers.data();
        }
      const hid_t d = H5Dopen2(file, key.c_str(), H5P_DEFAULT);
      if (d < 0)
        throw InputError("Checkpoint '" + file_name + "': the entry '" + name +
                         "' is missing from the file.");
      const hid_t space = H5Dget_space(d);
      bool        ok    = space >= 0 &&
                H5Sget_simple_extent_npoints(space) == hssize_t(size) &&
                H5Sselect_none(space) >= 0;
      for (const auto &[first, count] : runs)
        ok =
          ok && H5Sselect_hyperslab(
                  space, H5S_SELECT_OR, &first, nullptr, &count, nullptr) >= 0;
      const hid_t memory = H5Screate_simple(1, &total, nullptr);
      ok                 = ok && memory >= 0 &&
           H5Dread(d,
                   doubles ? H5T_NATIVE_DOUBLE : H5T_NATIVE_UINT,
                   memory,
                   space,
                   H5P_DEFAULT,
                   out) >= 0;
      if (memory >= 0)
        H5Sclose(memory);
      if (space >= 0)
        H5Sclose(space);
      H5Dclose(d);
      if (!ok)
        throw InputError("Checkpoint '" + file_name + "': the entry '" + name +
                         "' is cut short or damaged.");
    }
  } // namespace

  /// The file of a checkpoint read on several processes, open while the
  /// entries are read.
  struct Checkpoint::Source
  {
    hid_t file = -1;
    ~Source()
    {
      if (file >= 0)
        H5Fclose(file);
    }
  };

  void
  Checkpoint::load(const std::string &name, Entry &e) const
  {
    if (e.loaded)
      return;
    e.loaded = true;
    if (e.in_file == 0)
      return;
    read_runs(source->file,
              file_name,
              name,
              e.key,
              e.type == Type::doubles,
              e.in_file,
              {{{0, e.in_file}}},
              e.in_file,
              e.doubles,
              e.integers);
  }

  void
  Checkpoint::load_all()
  {
    for (auto &[name, e] : entries)
      load(name, e);
  }

  bool
  Checkpoint::read_selected(const std::string                &name,
                            const Type                        type,
                            const std::vector<std::uint64_t> &items,
                            const unsigned int                per_item,
                            std::vector<double>              &doubles,
                            std::vector<unsigned int>        &integers)
  {
    const auto it = entries.find(name);
    if (it == entries.end())
      refuse(name, "is missing");
    Entry &e = it->second;
    if (e.type != type)
      refuse(name, "has another type");
    if (e.loaded)
      return false;
    doubles.clear();
    integers.clear();
    if (e.in_file == 0 || items.empty()) // (an array not yet in use)
      return true;
    // the distinct items in order, read in runs of consecutive ones
    std::vector<std::uint64_t> sorted(items);
    std::sort(sorted.begin(), sorted.end());
    sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
    if ((sorted.back() + 1) * per_item > e.in_file)
      refuse(name,
             "has " + std::to_string(e.in_file) +
               " values, too few for this mesh");
    // runs of consecutive items, and across a short gap (read and left:
    // fewer pieces in the selection, which HDF5 builds slowly), reading
    // at most three times the items' values
    const hsize_t                       need = sorted.size() * per_item;
    constexpr hsize_t                   gap  = 2048; // values
    std::vector<std::array<hsize_t, 2>> runs;
    std::vector<hsize_t>                at(sorted.size()); // in the buffer
    hsize_t                             total = 0;
    for (std::size_t k = 0; k < sorted.size(); ++k)
      {
        const hsize_t first = sorted[k] * per_item;
        if (!runs.empty())
          {
            auto         &r   = runs.back();
            const hsize_t end = r[0] + r[1];
            if (first <= end + gap && total + (first - end) <= 2 * need)
              {
                r[1] += first - end + per_item;
                total += first - end;
                at[k] = total;
                total += per_item;
                continue;
              }
          }
        runs.push_back({{first, per_item}});
        at[k] = total;
        total += per_item;
      }
    const bool                d = type == Type::doubles;
    std::vector<double>       in_d;
    std::vector<unsigned int> in_u;
    read_runs(source->file,
              file_name,
              name,
              e.key,
              d,
              e.in_file,
              runs,
              total,
              in_d,
              in_u);
    // in the order asked for
    if (d)
      doubles.resize(items.size() * per_item);
    else
      integers.resize(items.size() * per_item);
    for (std::size_t k = 0; k < items.size(); ++k)
      {
        const hsize_t from =
          at[std::lower_bound(sorted.begin(), sorted.end(), items[k]) -
             sorted.begin()];
        if (d)
          std::copy_n(&in_d[from], per_item, &doubles[k * per_item]);
        else
          std::copy_n(&in_u[from], per_item, &integers[k * per_item]);
      }
    return true;
  }

  Checkpoint
  Checkpoint::read(const std::string &name, const MPI_Comm comm)
  {
    if (n_processes(comm) == 1)
      return read(name);
    return open_shared(name, comm);
  }

  Checkpoint
  Checkpoint::open_shared(const std::string &name, const MPI_Comm comm)
  {
    // each process opens the file itself (read only) and keeps it open;
    // an error on any is thrown on all
    Checkpoint         c;
    const unsigned int P = n_processes(comm), rank = this_process(comm);
    std::uint64_t      sum = 0;
    std::string        stored_checksum;
    collectively<InputError>(comm, [&]() {
      // the index and the text entries, the file kept open
      c = read_from(name, false, &stored_checksum);
      // the checksum: this process's share of every entry's values
      // (process 0 the sizes and the texts)
      for (auto &[entry_name, e] : c.entries)
        {
          const std::uint64_t h =
            name_hash(entry_name, static_cast<unsigned>(e.type));
          if (e.type == Type::text)
            {
              if (rank == 0)
                sum += entry_checksum(entry_name, e);
              continue;
            }
          if (rank == 0)
            sum += mix(h ^ e.in_file);
          const std::uint64_t first = e.in_file * rank / P,
                              last  = e.in_file * (rank + 1) / P;
          if (last == first)
            continue;
          Entry share;
          share.type = e.type;
          read_runs(c.source->file,
                    name,
                    entry_name,
                    e.key,
                    e.type == Type::doubles,
                    e.in_file,
                    {{{first, last - first}}},
                    last - first,
                    share.doubles,
                    share.integers);
          sum += values_checksum(h, share, 0, first, last - first);
        }
    });
    check_mpi(MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPI_UINT64_T, MPI_SUM, comm),
              "the checkpoint's checksum");
    if (hex_of(sum) != stored_checksum) // (the same on every process)
      throw InputError("Checkpoint '" + name +
                       "' fails its checksum: the file was changed or torn.");
    return c;
  }

  Checkpoint
  Checkpoint::read(const std::string &name)
  {
    return read_from(name, true, nullptr);
  }

  Checkpoint
  Checkpoint::read_from(const std::string &name,
                        const bool         values,
                        std::string       *checksum_in_file)
  {
    quiet_hdf5();
    Checkpoint c;
    c.reading_mode = true;
    c.file_name    = name;
    std::string stored_checksum;
    // the HDF5 library itself first: a torn file (shorter than its own
    // end-of-file address) or one that is no HDF5 file is refused here
    {
      if (!std::filesystem::exists(name))
        throw InputError("Checkpoint '" + name + "' does not exist.");
      const hid_t f = H5Fis_hdf5(name.c_str()) > 0 ?
                        H5Fopen(name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT) :
                        -1;
      if (f < 0)
        throw InputError("Checkpoint '" + name +
                         "' cannot be read (a torn or damaged file).");
      H5Fclose(f);
    }
    std::string error;
    try
      {
        // read only (several processes may read it at once)
        c.source       = std::make_shared<Source>();
        c.source->file = h5(H5Fopen(name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT),
                            "open the file");
        const hid_t       f      = c.source->file;
        const std::string format = string_attribute(f, "format");
        if (format.rfind("fdem-tm3d checkpoint ", 0) == 0 &&
            format != format_name)
          throw InputError(
            "written by an earlier version of the program ('" + format +
            "', this one reads '" + format_name +
            "'): resume it with that version, or start the run anew");
        if (format != format_name)
          throw InputError("not a checkpoint of this program");
        std::istringstream index(string_attribute(f, "index"));
        std::string        line;
        unsigned int       k = 0;
        while (std::getline(index, line))
          {
            const auto parts = dealii::Utilities::split_string_list(line, '\t');
            if (parts.size() != 3)
              throw InputError("its index is damaged");
            Entry &e              = c.entries[parts[0]];
            e.type                = static_cast<Type>(std::stoul(parts[1]));
            const std::size_t n   = std::stoul(parts[2]);
            const std::string key = "e" + std::to_string(k++);
            if (n == 0)
              continue;
            if (e.type == Type::text)
              {
                e.text = string_attribute(f, key);
                if (e.text.size() != n)
                  throw InputError("the entry '" + parts[0] + "' is cut short");
                continue;
              }
            // (read when asked for, unless all values are read now)
            e.loaded  = false;
            e.key     = key;
            e.in_file = n;
            if (values)
              c.load(parts[0], e);
          }
        stored_checksum = string_attribute(f, "checksum");
      }
    catch (const InputError &e)
      {
        // (an entry's own message names the file already)
        if (std::string(e.what()).rfind("Checkpoint '", 0) == 0)
          throw;
        error = std::string(": ") + e.what() + ".";
      }
    catch (const std::exception &e)
      {
        error =
          "' cannot be read (a torn or damaged file?): " + deal_ii_message(e);
      }
    if (values)
      c.source.reset();
    if (!error.empty())
      throw InputError("Checkpoint '" + name +
                       (error[0] == ':' ? "'" + error : error));
    if (checksum_in_file)
      *checksum_in_file = stored_checksum;
    if (values && stored_checksum != c.checksum())
      throw InputError("Checkpoint '" + name +
                       "' fails its checksum: the file was changed or torn.");
    return c;
  }
} // namespace fdem
