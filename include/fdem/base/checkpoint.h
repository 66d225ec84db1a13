#ifndef fdem_base_checkpoint_h
#define fdem_base_checkpoint_h

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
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
    std::uint64_t
    value() const
    {
      return h;
    }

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
   *
   * With MPI processes a checkpoint is taken in pieces: each class gives,
   * with an entry, the items of it that are this process's own (Pieces),
   * and write(name, comm) has every process write those into the whole
   * entry of the one file (parallel HDF5), process 0 the entries without
   * pieces; nothing is gathered. The file is the one a single process
   * would write of the same state, and read() reads it whole.
   *
   * Read on several processes (read(name, comm)), each process opens the
   * file and reads an entry when a class asks for it: whole, or into a
   * part of the mesh (Pieces::part) only the items the part holds, so
   * that no process holds the whole file. The checksum is then checked
   * by the processes together, each over its share of every entry.
   */
  class Checkpoint
  {
  public:
    /**
     * Where one process's part of an entry lies in the whole entry (a
     * checkpoint in pieces, written by every process at once): runs of
     * items (an item: `width` values), each a first item in this
     * process's array, a first item in the whole entry and a count. Two
     * kinds: the items of a process's part of the mesh at their places in
     * the whole entry (part(): nodes, joints, tets, blocks of tets), and
     * lists whose whole entry is the processes' lists in process order
     * (concatenated(): the contact's pairs).
     */
    struct Pieces
    {
      /// items of the whole entry (the same on every process); of a
      /// concatenation, found when the checkpoint is written
      std::uint64_t n_items = 0;
      /// the whole entry is every process's one run, in process order
      bool                                      concatenation = false;
      std::vector<std::array<std::uint64_t, 3>> runs;

      /// This process's items [@p first, @p first + @p count) of its array
      /// follow those of the processes before it in the whole entry.
      static Pieces
      concatenated(std::uint64_t first, std::uint64_t count);

      /// This process's part of the mesh (LocalModel): item i of its array
      /// is item whole_item[i] of the whole entry; those in @p own
      /// (increasing) are what it writes. Read, every item of the array
      /// (own or a ghost's copy) comes from its place in the whole entry.
      static Pieces
      part(std::uint64_t                     n_items,
           std::vector<std::uint64_t>        whole_item,
           const std::vector<std::uint32_t> &own);
      /// Read into a part: item i of this process's array is this item of
      /// the whole entry (none: the array is whole, as written).
      std::shared_ptr<const std::vector<std::uint64_t>> whole_item;
    };

    /// An empty checkpoint to fill with item() calls and write().
    Checkpoint();

    /// Read and verify the checkpoint file @p file_name (InputError naming
    /// the file if it cannot be read, is torn or fails its checksum).
    static Checkpoint
    read(const std::string &file_name);

    /// read() on every process of @p comm at once: each opens the file
    /// and reads the entries as they are asked for (a part of the mesh
    /// only its items); the checksum is checked by all together, each
    /// over its share of the values. An InputError on any process is
    /// thrown on all (collective).
    static Checkpoint
    read(const std::string &file_name, MPI_Comm comm);

    /// Write the collected entries to @p file_name (through a temporary
    /// file and a rename).
    void
    write(const std::string &file_name) const;

    /// A checkpoint in pieces (in_pieces()) written by every process of
    /// @p comm at once (collective; parallel HDF5): process 0 writes the
    /// entries without pieces, its own, and each process its part of the
    /// others. The file is the one a whole checkpoint of the same state
    /// would be, read back by read() on any number of processes. An error
    /// on any process is thrown on all (InputError). Not in pieces, or on
    /// one process: process 0 write()s.
    void
    write(const std::string &file_name, MPI_Comm comm) const;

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
      load_all();
      reading_mode = false;
    }

    /// A checkpoint of each process's own part of the state (with MPI):
    /// the classes save their state without gathering it first (the parts
    /// other processes own are stale), naming their own items (Pieces).
    /// Written to a file, by write(name, comm), the file is whole; kept in
    /// memory and read back, the classes gather it (synchronize()) before
    /// it is used whole.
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

    /// Save or restore one entry, of which this process writes @p pieces
    /// (@p width values per item) when the checkpoint is in pieces; read,
    /// or not in pieces, the entry is the whole array.
    template <typename T>
    void
    item(const std::string &name,
         std::vector<T>    &v,
         const Pieces      &pieces,
         const unsigned int width)
    {
      if (reading() && pieces.whole_item)
        {
          // a part of the mesh: its items from the whole entry (from the
          // file, only those)
          if (read_items(name, v, *pieces.whole_item, width))
            return;
          std::vector<T> whole;
          item(name, whole);
          if (whole.empty()) // (an array not yet in use)
            {
              v.clear();
              return;
            }
          const auto &w = *pieces.whole_item;
          v.resize(w.size() * width);
          for (std::size_t i = 0; i < w.size(); ++i)
            {
              if ((w[i] + 1) * width > whole.size())
                refuse(name,
                       "has " + std::to_string(whole.size()) +
                         " values, too few for this mesh");
              std::copy_n(&whole[w[i] * width], width, &v[i * width]);
            }
          return;
        }
      item(name, v);
      own_part(name, pieces, width);
    }
    /// (each group of N a value of the item's width)
    template <typename T, std::size_t N>
    void
    item(const std::string             &name,
         std::vector<std::array<T, N>> &v,
         const Pieces                  &pieces,
         const unsigned int             width)
    {
      item(name, v);
      own_part(name, pieces, width * N);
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
      /// this process's part, in a checkpoint in pieces (null: process
      /// 0's whole array is written)
      std::shared_ptr<const Pieces> pieces;
      unsigned int                  width = 1;
      /// read from a file on several processes: its values are read when
      /// asked for (not loaded yet: false), its dataset and their number
      bool          loaded = true;
      std::string   key;
      std::uint64_t in_file = 0;
    };
    /// The file an entry not loaded yet is read from (read(name, comm)).
    struct Source;

    /// Read the values of entry @p e (named @p name) from the file, if it
    /// is not loaded.
    void
    load(const std::string &name, Entry &e) const;
    /// Every entry loaded.
    void
    load_all();
    /// The values of items @p items (@p per_item values each) of entry
    /// @p name of type @p type, not loaded, from the file (in the order
    /// of @p items); false if the entry is loaded. Refuses (InputError)
    /// an entry of another type, missing or too short.
    bool
    read_selected(const std::string                &name,
                  Type                              type,
                  const std::vector<std::uint64_t> &items,
                  unsigned int                      per_item,
                  std::vector<double>              &doubles,
                  std::vector<unsigned int>        &integers);
    /// item() of a part of the mesh from the file: into @p v the items
    /// @p items of @p width values each; false if the entry is loaded.
    template <typename T>
    bool
    read_items(const std::string                &name,
               std::vector<T>                   &v,
               const std::vector<std::uint64_t> &items,
               const unsigned int                width)
    {
      std::vector<double>       d;
      std::vector<unsigned int> u;
      if constexpr (std::is_same_v<T, double>)
        {
          if (!read_selected(name, Type::doubles, items, width, v, u))
            return false;
        }
      else if constexpr (std::is_same_v<T, std::uint64_t>)
        {
          if (!read_selected(name, Type::integers64, items, 2 * width, d, u))
            return false;
          v.resize(u.size() / 2);
          for (std::size_t i = 0; i < v.size(); ++i)
            v[i] =
              std::uint64_t(u[2 * i]) | (std::uint64_t(u[2 * i + 1]) << 32);
        }
      else
        {
          static_assert(sizeof(T) <= sizeof(std::uint32_t));
          if (!read_selected(name, Type::integers, items, width, d, u))
            return false;
          v.resize(u.size());
          for (std::size_t i = 0; i < v.size(); ++i)
            v[i] = static_cast<T>(u[i]);
        }
      return true;
    }
    /// read(name, comm) on several processes: the index, the text
    /// entries, and the checksum checked together (collective).
    static Checkpoint
    open_shared(const std::string &file_name, MPI_Comm comm);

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
    /// The checksum of the entries (a sum of one hash per value, of the
    /// entry's name, the value's place in it and its bits: the parts of
    /// the processes add up to the whole's).
    std::string
    checksum() const;
    /// Written in pieces: the entry @p name just saved is this process's
    /// @p pieces, @p width values per item.
    void
    own_part(const std::string &name, const Pieces &pieces, unsigned int width);
    /// read(), the file's index and values (@p values false: the index
    /// and the texts only, the other entries not loaded; the checksum not
    /// checked, but put into @p checksum_in_file if given).
    static Checkpoint
    read_from(const std::string &file_name,
              bool               values,
              std::string       *checksum_in_file);
    /// An entry's share of checksum().
    static std::uint64_t
    entry_checksum(const std::string &name, const Entry &e);
    /// The hashes (entry hash @p h) of @p count values of @p e from value
    /// @p first, at the places from @p place in the whole entry.
    static std::uint64_t
    values_checksum(std::uint64_t h,
                    const Entry  &e,
                    std::uint64_t first,
                    std::uint64_t place,
                    std::uint64_t count);
    /// Where an entry written in pieces lies: its items in the whole
    /// entry, and the first of this process's (of a concatenation; the
    /// runs' own places otherwise: 0).
    struct Placed
    {
      std::uint64_t n_items = 0, shift = 0;
    };
    /// This process's share of the checksum of a checkpoint in pieces,
    /// its entries in pieces @p placed.
    std::uint64_t
    checksum_part(bool                                 first,
                  const std::map<std::string, Placed> &placed) const;
    /// Write the entries that process 0 writes whole, allocate those
    /// written in pieces (@p placed), and the attributes (the index, the
    /// checksum @p sum).
    void
    write_file(const std::string                   &file,
               const std::map<std::string, Placed> &placed,
               const std::string                   &sum) const;
    /// The values of entry @p name in the file (@p placed: the entries
    /// written in pieces).
    static std::uint64_t
    size_in_file(const std::string                   &name,
                 const Entry                         &e,
                 const std::map<std::string, Placed> &placed);
    /// The file's index: a line per entry, its name, type and values.
    std::string
    index(const std::map<std::string, Placed> &placed) const;
    /// write(name, comm), first step: the entries in pieces are the same
    /// on every process of @p comm (names, types, widths, sizes) and their
    /// runs fit the arrays (std::logic_error naming @p file_name if not,
    /// on every process); the item counts of this process's
    /// concatenations, in the order of the entries (collective).
    std::vector<std::uint64_t>
    check_pieces(const std::string &file_name, MPI_Comm comm) const;
    /// write(name, comm): where each entry in pieces lies, from the
    /// concatenations' item counts @p counts of this process (check_pieces())
    /// and of the others (collective).
    std::map<std::string, Placed>
    place_pieces(const std::vector<std::uint64_t> &counts, MPI_Comm comm) const;
    /// write(name, comm): every process writes its parts of the entries in
    /// pieces (@p placed) into the datasets that process 0 made in @p file,
    /// the datasets' numbers @p keys; false on every process if one failed
    /// (collective; parallel HDF5).
    bool
    write_parts(const std::string                   &file,
                const std::map<std::string, Placed> &placed,
                const std::vector<unsigned int>     &keys,
                MPI_Comm                             comm) const;

    bool                         reading_mode = false;
    bool                         of_pieces    = false;
    std::string                  file_name;
    std::map<std::string, Entry> entries;
    std::shared_ptr<Source>      source;
  };
} // namespace fdem

#endif
