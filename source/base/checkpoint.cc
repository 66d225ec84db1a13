#include <deal.II/base/hdf5.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <fdem/base/checkpoint.h>
#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>

#include <hdf5.h>

namespace fdem
{
  namespace
  {
    constexpr const char *format_name = "fdem-tm3d checkpoint 1";

    /// HDF5 reports its errors to us as exceptions; its own printing of
    /// the error stack is switched off.
    void
    quiet_hdf5()
    {
      H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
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

  std::string
  Checkpoint::checksum() const
  {
    Fingerprint f;
    for (const auto &[name, e] : entries)
      {
        f.add(name.data(), name.size());
        f.add(static_cast<unsigned int>(e.type));
        f.add(e.doubles.data(), e.doubles.size() * sizeof(double));
        f.add(e.integers.data(), e.integers.size() * sizeof(unsigned int));
        f.add(e.text.data(), e.text.size());
      }
    return f.hex();
  }

  void
  Checkpoint::write(const std::string &name) const
  {
    quiet_hdf5();
    const std::string tmp = name + ".tmp";
    // the file is closed with no exception in flight (deal.II's HDF5
    // objects end an MPI job if they are destroyed during one)
    std::string error;
    {
      std::unique_ptr<dealii::HDF5::File> file;
      try
        {
          file = std::make_unique<dealii::HDF5::File>(
            tmp, dealii::HDF5::File::FileAccessMode::create);
          std::string  index;
          unsigned int k = 0;
          for (const auto &[entry_name, e] : entries)
            {
              // dataset k holds the entry; the index maps names to them
              const std::string key = "e" + std::to_string(k++);
              const std::size_t n = e.type == Type::doubles ? e.doubles.size() :
                                    e.type == Type::text    ? e.text.size() :
                                                              e.integers.size();
              index += entry_name + '\t' +
                       std::to_string(static_cast<unsigned int>(e.type)) +
                       '\t' + std::to_string(n) + '\n';
              if (n == 0)
                continue;
              if (e.type == Type::doubles)
                file->write_dataset(key, e.doubles);
              else if (e.type == Type::text)
                file->set_attribute(key, e.text);
              else
                file->write_dataset(key, e.integers);
            }
          file->set_attribute("format", std::string(format_name));
          file->set_attribute("index", index);
          file->set_attribute("checksum", checksum());
        }
      catch (const std::exception &e)
        {
          error = deal_ii_message(e);
        }
    }
    if (!error.empty())
      {
        std::filesystem::remove(tmp);
        throw InputError("Cannot write the checkpoint '" + name +
                         "': " + error);
      }
    std::filesystem::rename(tmp, name);
  }

  Checkpoint
  Checkpoint::read(const std::string &name, const MPI_Comm comm)
  {
    const unsigned int rank = this_process(comm);
    if (n_processes(comm) == 1)
      return read(name);
    // process 0 reads; the entries (or its error) go to every process
    std::string bytes, error;
    Checkpoint  c;
    if (rank == 0)
      try
        {
          c = read(name);
          for (const auto &[entry_name, e] : c.entries)
            {
              const std::uint64_t head[5] = {entry_name.size(),
                                             static_cast<std::uint64_t>(e.type),
                                             e.doubles.size(),
                                             e.integers.size(),
                                             e.text.size()};
              bytes.append(reinterpret_cast<const char *>(head), sizeof(head));
              bytes += entry_name;
              bytes.append(reinterpret_cast<const char *>(e.doubles.data()),
                           e.doubles.size() * sizeof(double));
              bytes.append(reinterpret_cast<const char *>(e.integers.data()),
                           e.integers.size() * sizeof(unsigned int));
              bytes += e.text;
            }
        }
      catch (const InputError &e)
        {
          error = e.what();
        }
    error = dealii::Utilities::MPI::broadcast(comm, error, 0);
    if (!error.empty())
      throw InputError(error);
    std::uint64_t n = bytes.size();
    MPI_Bcast(&n, 1, MPI_UINT64_T, 0, comm);
    bytes.resize(n);
    // in pieces of at most 1 GiB: an MPI count is an int
    constexpr std::uint64_t piece = std::uint64_t(1) << 30;
    for (std::uint64_t at = 0; at < n; at += piece)
      MPI_Bcast(bytes.data() + at,
                static_cast<int>(std::min(piece, n - at)),
                MPI_CHAR,
                0,
                comm);
    if (rank != 0)
      {
        c.reading_mode = true;
        c.file_name    = name;
        std::size_t at = 0;
        while (at < bytes.size())
          {
            std::uint64_t head[5];
            std::memcpy(head, bytes.data() + at, sizeof(head));
            at += sizeof(head);
            Entry &e = c.entries[bytes.substr(at, head[0])];
            at += head[0];
            e.type = static_cast<Type>(head[1]);
            e.doubles.resize(head[2]);
            std::memcpy(e.doubles.data(), bytes.data() + at, head[2] * 8);
            at += head[2] * sizeof(double);
            e.integers.resize(head[3]);
            std::memcpy(e.integers.data(),
                        bytes.data() + at,
                        head[3] * sizeof(unsigned int));
            at += head[3] * sizeof(unsigned int);
            e.text = bytes.substr(at, head[4]);
            at += head[4];
          }
      }
    return c;
  }

  Checkpoint
  Checkpoint::read(const std::string &name)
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
    {
      std::unique_ptr<dealii::HDF5::File> file;
      try
        {
          file = std::make_unique<dealii::HDF5::File>(
            name, dealii::HDF5::File::FileAccessMode::open);
          if (file->get_attribute<std::string>("format") != format_name)
            throw InputError("not a checkpoint of this program");
          std::istringstream index(file->get_attribute<std::string>("index"));
          std::string        line;
          unsigned int       k = 0;
          while (std::getline(index, line))
            {
              const auto parts =
                dealii::Utilities::split_string_list(line, '\t');
              if (parts.size() != 3)
                throw InputError("its index is damaged");
              Entry &e              = c.entries[parts[0]];
              e.type                = static_cast<Type>(std::stoul(parts[1]));
              const std::size_t n   = std::stoul(parts[2]);
              const std::string key = "e" + std::to_string(k++);
              if (n == 0)
                continue;
              if (e.type == Type::doubles)
                e.doubles = file->open_dataset(key).read<std::vector<double>>();
              else if (e.type == Type::text)
                e.text = file->get_attribute<std::string>(key);
              else
                e.integers =
                  file->open_dataset(key).read<std::vector<unsigned int>>();
              const std::size_t got = e.type == Type::doubles ?
                                        e.doubles.size() :
                                      e.type == Type::text ? e.text.size() :
                                                             e.integers.size();
              if (got != n)
                throw InputError("the entry '" + parts[0] + "' is cut short");
            }
          stored_checksum = file->get_attribute<std::string>("checksum");
        }
      catch (const InputError &e)
        {
          error = std::string(": ") + e.what() + ".";
        }
      catch (const std::exception &e)
        {
          error =
            "' cannot be read (a torn or damaged file?): " + deal_ii_message(e);
        }
    }
    if (!error.empty())
      throw InputError("Checkpoint '" + name +
                       (error[0] == ':' ? "'" + error : error));
    if (stored_checksum != c.checksum())
      throw InputError("Checkpoint '" + name +
                       "' fails its checksum: the file was changed or torn.");
    return c;
  }
} // namespace fdem
