#include <deal.II/base/hdf5.h>
#include <deal.II/base/utilities.h>

#include <fdem/base/checkpoint.h>
#include <fdem/base/exceptions.h>

#include <cstring>
#include <filesystem>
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
    try
      {
        dealii::HDF5::File file(tmp,
                                dealii::HDF5::File::FileAccessMode::create);
        std::string        index;
        unsigned int       k = 0;
        for (const auto &[entry_name, e] : entries)
          {
            // dataset k holds the entry; the index maps names to them
            const std::string key = "e" + std::to_string(k++);
            const std::size_t n   = e.type == Type::doubles ? e.doubles.size() :
                                    e.type == Type::text    ? e.text.size() :
                                                              e.integers.size();
            index += entry_name + '\t' +
                     std::to_string(static_cast<unsigned int>(e.type)) + '\t' +
                     std::to_string(n) + '\n';
            if (n == 0)
              continue;
            if (e.type == Type::doubles)
              file.write_dataset(key, e.doubles);
            else if (e.type == Type::text)
              file.set_attribute(key, e.text);
            else
              file.write_dataset(key, e.integers);
          }
        file.set_attribute("format", std::string(format_name));
        file.set_attribute("index", index);
        file.set_attribute("checksum", checksum());
      }
    catch (const std::exception &e)
      {
        std::filesystem::remove(tmp);
        throw InputError("Cannot write the checkpoint '" + name +
                         "': " + deal_ii_message(e));
      }
    std::filesystem::rename(tmp, name);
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
    try
      {
        dealii::HDF5::File file(name, dealii::HDF5::File::FileAccessMode::open);
        if (file.get_attribute<std::string>("format") != format_name)
          throw InputError("not a checkpoint of this program");
        std::istringstream index(file.get_attribute<std::string>("index"));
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
            if (e.type == Type::doubles)
              e.doubles = file.open_dataset(key).read<std::vector<double>>();
            else if (e.type == Type::text)
              e.text = file.get_attribute<std::string>(key);
            else
              e.integers =
                file.open_dataset(key).read<std::vector<unsigned int>>();
            const std::size_t got = e.type == Type::doubles ? e.doubles.size() :
                                    e.type == Type::text    ? e.text.size() :
                                                              e.integers.size();
            if (got != n)
              throw InputError("the entry '" + parts[0] + "' is cut short");
          }
        stored_checksum = file.get_attribute<std::string>("checksum");
      }
    catch (const InputError &e)
      {
        throw InputError("Checkpoint '" + name + "': " + e.what() + ".");
      }
    catch (const std::exception &e)
      {
        throw InputError(
          "Checkpoint '" + name +
          "' cannot be read (a torn or damaged file?): " + deal_ii_message(e));
      }
    if (stored_checksum != c.checksum())
      throw InputError("Checkpoint '" + name +
                       "' fails its checksum: the file was changed or torn.");
    return c;
  }
} // namespace fdem
