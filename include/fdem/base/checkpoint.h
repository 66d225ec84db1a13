#ifndef fdem_base_checkpoint_h
#define fdem_base_checkpoint_h

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <mpi.h>

namespace fdem
{
  /// FNV-1a, 64 bit: a fingerprint of a run of bytes (checkpoint checksums,
  /// the mesh a checkpoint belongs to).
  class Fingerprint
  {
  public:
    void
    add(const void *data, const std::size_t n)
    {
      const auto *b = static_cast<const unsigned char *>(data);
      for (std::size_t i = 0; i < n; ++i)
        {
          h ^= b[i];
          h *= 1099511628211ull;
        }
    }
    template <typename T>
    void
    add(const T &value)
    {
      add(&value, sizeof(T));
    }
    /// The fingerprint as hexadecimal digits.
    std::string
    hex() const;

  private:
    std::uint64_t h = 14695981039346656037ull;
  };

  /**
   * The state of a run as named arrays, written to and read from one HDF5
   * file (deal.II's HDF5 wrappers): every class with state lists its
   * members once, in a function `state(Checkpoint &)` that calls item() for
   * each; the same list saves (writing()) and restores (reading()) them, so
   * nothing can be saved and then forgotten on the way back.
   *
   * Doubles are stored as double datasets, every integer type as unsigned
   * int datasets (64-bit values as two), strings as attributes. A checksum
   * over all entries is stored with them and checked on reading, the file is
   * written under a temporary name and renamed, so that a torn or changed
   * file is refused rather than half read.
   */
  class Checkpoint
  {
  public:
    /// An empty checkpoint to fill with item() calls and write().
    Checkpoint();

    /// Read and verify the checkpoint file @p file_name (InputError naming
    /// the file if it cannot be read, is torn or fails its checksum).
    static Checkpoint
    read(const std::string &file_name);

    /// read() on process 0 of @p comm, the entries (or the InputError)
    /// handed to every process: one process opens the file.
    static Checkpoint
    read(const std::string &file_name, MPI_Comm comm);

    /// Write the collected entries to @p file_name (through a temporary
    /// file and a rename).
    void
    write(const std::string &file_name) const;

    /// Turn a filled checkpoint into one that restores what it holds (an
    /// in-memory copy of a state).
    void
    rewind()
    {
      reading_mode = true;
    }
    /// Write anew (an item written again replaces the old one).
    void
    rewrite()
    {
      reading_mode = false;
    }

    /// A checkpoint of each process's own part of the state, kept in
    /// memory and never written to a file: the classes save their state
    /// without gathering it first (with MPI, the parts other processes
    /// own are stale) and, read back from it, gather it (synchronize())
    /// before it is used whole.
    void
    set_in_pieces(const bool p)
    {
      of_pieces = p;
    }
    bool
    in_pieces() const
    {
      return of_pieces;
    }

    bool
    writing() const
    {
      return !reading_mode;
    }
    bool
    reading() const
    {
      return reading_mode;
    }

    /// Save or restore one entry.
    void
    item(const std::string &name, std::vector<double> &v);
    void
    item(const std::string &name, std::vector<std::uint32_t> &v);
    void
    item(const std::string &name, std::vector<std::int32_t> &v);
    void
    item(const std::string &name, std::vector<std::uint8_t> &v);
    void
    item(const std::string &name, std::vector<std::uint64_t> &v);
    void
    item(const std::string &name, double &x);
    void
    item(const std::string &name, std::uint64_t &x);
    void
    item(const std::string &name, unsigned int &x);
    void
    item(const std::string &name, std::string &s);
    /// Arrays of fixed-size groups (3 doubles, 2 indices ...), flattened.
    template <typename T, std::size_t N>
    void
    item(const std::string &name, std::vector<std::array<T, N>> &v)
    {
      std::vector<T> flat;
      if (writing())
        for (const auto &a : v)
          flat.insert(flat.end(), a.begin(), a.end());
      item(name, flat);
      if (reading())
        {
          v.resize(flat.size() / N);
          for (std::size_t i = 0; i < v.size(); ++i)
            for (std::size_t k = 0; k < N; ++k)
              v[i][k] = flat[N * i + k];
        }
    }
    template <typename T, std::size_t N>
    void
    item(const std::string &name, std::array<T, N> &a)
    {
      std::vector<T> flat(a.begin(), a.end());
      item(name, flat);
      if (reading())
        {
          if (flat.size() != N)
            refuse(name,
                   "has " + std::to_string(flat.size()) +
                     " values instead of " + std::to_string(N));
          std::copy(flat.begin(), flat.end(), a.begin());
        }
    }

    /// A text entry that item() does not read back (for example the
    /// parameters of the run, for the user and the resume check).
    std::string
    text(const std::string &name) const;

    /// The file this checkpoint was read from ("" if it was not read).
    const std::string &
    file() const
    {
      return file_name;
    }

  private:
    enum class Type : unsigned int
    {
      doubles = 0,
      integers, ///< uint32, int32 (as its bit pattern), uint8
      integers64,
      text
    };
    struct Entry
    {
      Type                      type;
      std::vector<double>       doubles;
      std::vector<unsigned int> integers;
      std::string               text;
    };

    Entry &
    entry(const std::string &name, Type type);
    template <typename Integer>
    void
    integers(const std::string &name, std::vector<Integer> &v);
    template <typename Number>
    void
    scalar(const std::string &name, Number &x);
    [[noreturn]] void
    refuse(const std::string &name, const std::string &what) const;
    std::string
    checksum() const;

    bool                         reading_mode = false;
    bool                         of_pieces    = false;
    std::string                  file_name;
    std::map<std::string, Entry> entries;
  };
} // namespace fdem

#endif
