#ifndef fdem_source_base_checkpoint_internal_h
#define fdem_source_base_checkpoint_internal_h

// What writing and reading a checkpoint share: the format's name, the
// hashes of the checksum, and HDF5's errors. Internal to Checkpoint
// (checkpoint.cc, checkpoint_read.cc).

#include <fdem/base/checkpoint.h>

#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include <hdf5.h>

namespace fdem
{
  namespace checkpoint_internal
  {
    /// The format attribute of the files this version writes and reads.
    inline constexpr const char *format_name = "fdem-tm3d checkpoint 2";

    /// SplitMix64's finaliser: the checksum's hash of one value.
    inline std::uint64_t
    mix(std::uint64_t z)
    {
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
      return z ^ (z >> 31);
    }

    /// The hash of an entry's name and type, to which its values' places
    /// and bits are added.
    inline std::uint64_t
    name_hash(const std::string &name, const unsigned int type)
    {
      Fingerprint f;
      f.add(name.data(), name.size());
      f.add(type);
      return f.value();
    }

    /// One value's share of the checksum: of its entry, place and bits.
    inline std::uint64_t
    value_hash(const std::uint64_t entry,
               const std::uint64_t place,
               const std::uint64_t bits)
    {
      return mix(mix(entry ^ place) ^ bits);
    }

    inline std::string
    hex_of(const std::uint64_t x)
    {
      std::ostringstream s;
      s << std::hex << x;
      return s.str();
    }

    /// An HDF5 call's result checked (negative: failed).
    template <typename Id>
    Id
    h5(const Id id, const char *what)
    {
      if (id < 0)
        throw std::runtime_error(std::string("HDF5 failed to ") + what);
      return id;
    }

    /// HDF5 reports its errors to us as exceptions; its own printing of
    /// the error stack is switched off.
    inline void
    quiet_hdf5()
    {
      H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
  } // namespace checkpoint_internal
} // namespace fdem

#endif
