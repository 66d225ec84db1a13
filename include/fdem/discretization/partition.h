#ifndef fdem_discretization_partition_h
#define fdem_discretization_partition_h

#include <deal.II/base/mpi.h>

#include <fdem/base/halo.h>
#include <fdem/discretization/fdem_model.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include <mpi.h>

namespace fdem
{
  struct LocalModel;

  /**
   * The tets of each MPI process: process r owns one contiguous range of
   * the mesh's (Morton, `mesh/spatial order`) numbering, cut at multiples
   * of `block` tets, so that every per-block sum is one process's. The
   * collectives over these ranges (gathers, sums, maxima) are here; the
   * mechanics' Partition and the heat solver share them.
   */
  class TetRanges
  {
  public:
    /// Tets per block: the ranges are cut at multiples of it, and the
    /// sums that accumulate over the steps are kept per block.
    static constexpr unsigned int block = 64;

    /// The ranges of @p n_tets tets over the processes of @p comm
    /// (MPI_COMM_SELF or no MPI: one process owns everything). Refuses
    /// more processes than blocks of tets (InputError).
    TetRanges(unsigned int n_tets, MPI_Comm comm = MPI_COMM_SELF);

    bool
    distributed() const
    {
      return n_ranks > 1;
    }
    /// Whether tet @p t is in this process's range [tet_begin, tet_end).
    bool
    owns_tet(const unsigned int t) const
    {
      return t >= tet_begin && t < tet_end;
    }
    /// The process that owns tet @p t.
    unsigned int
    owner(const unsigned int t) const
    {
      return tet_owner ? (*tet_owner)[t] : global_owner(t);
    }

    /// The process that owns tet @p g of the whole mesh's numbering (its
    /// global id; in the whole model the same as owner()).
    unsigned int
    global_owner(const std::uint64_t g) const
    {
      return static_cast<unsigned int>(
        std::upper_bound(tet_range.begin(), tet_range.end(), g) -
        tet_range.begin() - 1);
    }
    /// This process's own tets in the whole mesh's numbering: [global_begin,
    /// global_end).
    unsigned int
    global_begin() const
    {
      return tet_begin + own_shift;
    }
    unsigned int
    global_end() const
    {
      return tet_end + own_shift;
    }
    /// Whether this process owns tet @p g of the whole mesh's numbering.
    bool
    owns_global(const std::uint64_t g) const
    {
      return g >= global_begin() && g < global_end();
    }
    /// Whether this process owns block @p blk of the whole mesh.
    bool
    owns_block(const unsigned int blk) const
    {
      return blk >= block_begin() && blk < block_end();
    }

    /// The number of blocks of the whole mesh.
    unsigned int
    n_blocks() const
    {
      return block_range.back();
    }
    /// The first tet of this process's block @p blk (a block of the whole
    /// mesh's numbering), in this process's numbering.
    int
    block_first_tet(const unsigned int blk) const
    {
      return int(blk * block) - own_shift;
    }
    /// The block of the whole mesh that this process's tet @p t is in.
    unsigned int
    block_of(const unsigned int t) const
    {
      return (t + own_shift) / block;
    }

    /// This process's blocks of tets [block_begin, block_end) (the last
    /// block of the mesh may be short).
    unsigned int
    block_begin() const
    {
      return block_range[rank];
    }
    unsigned int
    block_end() const
    {
      return block_range[rank + 1];
    }

    /// This process's blocks as the pieces of a checkpoint entry per block
    /// (every process holds every block's entry: read, all of them).
    Checkpoint::Pieces
    own_blocks() const;

    /// Make @p a, @p per_block values per block of tets, whole (each
    /// block's from its process): what per-block partial sums need before
    /// they are added in block order, the same bits for any process count.
    void
    synchronize_blocks(std::vector<double> &a, unsigned int per_block) const
    {
      synchronize_stretches(a, per_block, block_range);
    }
    /// Make @p a, @p per_item values per item, whole, where process r
    /// holds the items first[r] <= i < first[r + 1] (first: n_ranks + 1
    /// entries).
    void
    synchronize_stretches(std::vector<double>             &a,
                          unsigned int                     per_item,
                          const std::vector<unsigned int> &first) const;
    /// Sum @p v over the processes, element by element (each element has
    /// its one owner's value, the others 0: the sum is that value).
    void
    sum(std::vector<double> &v) const;
    /// Running sums carried from process to process: @p add adds this
    /// process's terms, in order, to the @p n sums of the processes before
    /// it; every process gets the last one's (collective: n_ranks - 1
    /// messages in a chain, then a broadcast). The bits of one process
    /// adding every term in order, where each process's terms follow
    /// those of the processes before it (its own tets, nodes ...).
    template <typename Add>
    std::vector<double>
    sum_in_process_order(unsigned int n, const Add &add) const
    {
      std::vector<double> s(n, 0.);
      if (distributed() && rank > 0)
        check_mpi(
          MPI_Recv(
            s.data(), n, MPI_DOUBLE, rank - 1, 17, comm, MPI_STATUS_IGNORE),
          "a sum in process order");
      add(s.data());
      if (!distributed())
        return s;
      if (rank + 1 < n_ranks)
        check_mpi(MPI_Send(s.data(), n, MPI_DOUBLE, rank + 1, 17, comm),
                  "a sum in process order");
      check_mpi(MPI_Bcast(s.data(), n, MPI_DOUBLE, n_ranks - 1, comm),
                "a sum in process order");
      return s;
    }
    /// This process's @p count items after those of the processes before
    /// it: the number of those before, and of all (collective).
    std::array<std::uint64_t, 2>
    offset_and_total(std::uint64_t count) const;
    /// All processes' items of @p mine, concatenated in process order.
    std::vector<double>
    all_gather(const std::vector<double> &mine) const;
    /// Items computed by their owners: item i (@p per_item values) is
    /// process @p owner[i]'s, which puts the values of its items in item
    /// order into @p mine; returns every item's values in item order, on
    /// every process (collective).
    std::vector<double>
    gather_in_order(const std::vector<unsigned int> &owner,
                    unsigned int                     per_item,
                    const std::vector<double>       &mine) const;
    /// The largest of @p value over the processes.
    template <typename T>
    T
    max(const T value) const
    {
      return distributed() ? dealii::Utilities::MPI::max(value, comm) : value;
    }
    /// The smallest of @p value over the processes.
    template <typename T>
    T
    min(const T value) const
    {
      return distributed() ? dealii::Utilities::MPI::min(value, comm) : value;
    }
    /// The sum of @p value over the processes (an integer: exact).
    template <typename T>
    T
    sum(const T value) const
    {
      return distributed() ? dealii::Utilities::MPI::sum(value, comm) : value;
    }
    /// Send @p out[r] to each process r (nothing to this one) and return
    /// what each process sent to this one (collective: an all-to-all of
    /// the sizes, then point to point, tagged @p tag). T: double or
    /// std::uint32_t.
    template <typename T>
    std::vector<std::vector<T>>
    all_to_all(const std::vector<std::vector<T>> &out,
               int                                tag,
               const char                        *what) const;

    MPI_Comm     comm;
    unsigned int n_ranks = 1, rank = 0;
    unsigned int tet_begin = 0, tet_end = 0;
    /// first tet of each process, and n_tets at the end
    std::vector<unsigned int> tet_range;
    /// first block of each process, and the number of blocks at the end
    std::vector<unsigned int> block_range;
    /// In a part of the mesh (LocalModel): the owner of each of its tets
    /// (LocalModel::tet_owner), and the global number less the local one
    /// of its own tets (the whole model: nullptr and 0).
    const std::vector<unsigned int> *tet_owner = nullptr;
    int                              own_shift = 0;

  protected:
    /// MPI_Allgatherv of doubles: this process's @p mine (nullptr: already
    /// in place in @p all) to every process's @p all.
    /// The counts and offsets (in doubles) are checked to fit MPI's int.
    void
    gather(const double                   *mine,
           double                         *all,
           const std::vector<std::size_t> &count,
           const std::vector<std::size_t> &offset,
           const char                     *what) const;
  };

  namespace internal
  {
    inline MPI_Datatype
    mpi_type(const double *)
    {
      return MPI_DOUBLE;
    }
    inline MPI_Datatype
    mpi_type(const std::uint32_t *)
    {
      return MPI_UINT32_T;
    }
  } // namespace internal

  template <typename T>
  std::vector<std::vector<T>>
  TetRanges::all_to_all(const std::vector<std::vector<T>> &out,
                        const int                          tag,
                        const char                        *what) const
  {
    std::vector<int> n_send(n_ranks, 0), n_receive(n_ranks, 0);
    // a message too large for MPI's count stops every process alike
    std::size_t largest = 0;
    for (unsigned int r = 0; r < n_ranks; ++r)
      if (r != rank)
        largest = std::max(largest, out[r].size());
    mpi_count(dealii::Utilities::MPI::max(largest, comm), what);
    for (unsigned int r = 0; r < n_ranks; ++r)
      if (r != rank)
        n_send[r] = out[r].size();
    check_mpi(MPI_Alltoall(
                n_send.data(), 1, MPI_INT, n_receive.data(), 1, MPI_INT, comm),
              what);
    const MPI_Datatype          type = internal::mpi_type(static_cast<T *>(0));
    std::vector<std::vector<T>> in(n_ranks);
    std::vector<MPI_Request>    requests;
    for (unsigned int r = 0; r < n_ranks; ++r)
      {
        if (n_receive[r] > 0)
          {
            in[r].resize(n_receive[r]);
            requests.emplace_back();
            check_mpi(MPI_Irecv(in[r].data(),
                                n_receive[r],
                                type,
                                r,
                                tag,
                                comm,
                                &requests.back()),
                      what);
          }
        if (n_send[r] > 0)
          {
            requests.emplace_back();
            check_mpi(
              MPI_Isend(
                out[r].data(), n_send[r], type, r, tag, comm, &requests.back()),
              what);
          }
      }
    check_mpi(
      MPI_Waitall(requests.size(), requests.data(), MPI_STATUSES_IGNORE), what);
    return in;
  }

  /**
   * What this MPI process computes of the model, and the exchanges that keep
   * the processes' copies of it consistent.
   *
   * Every process holds the whole model (the mesh is read on each); the
   * work is split: process r owns the tets of its range (TetRanges) and
   * their nodes 4 t + v. It computes its tets' forces,
   * every joint with a tet of its own (a joint between two processes is
   * computed by both, from the same positions, so both get the same bits)
   * and moves its own nodes. Before the joints of a step it receives the
   * positions of the ghost tets, the other side of its joints
   * (start_ghost_exchange); an all-gather (synchronize_*) makes every
   * copy whole where a global quantity is needed (output, energies,
   * contact). A joint is owned by the owner of its side a: only the owner
   * reports its break.
   *
   * Sums that accumulate over the steps are kept per item (a block of
   * tets or nodes, a constraint) and added in the items' order when they
   * are read, so every total is the same for any number of processes.
   */
  class Partition : public TetRanges
  {
  public:
    /// The partition of this process's part of the mesh @p local over
    /// the processes of @p comm (local.model is the model; one process:
    /// one part, every tet its own).
    Partition(const LocalModel &local, MPI_Comm comm);
    /// The global id of tet @p t of the model.
    std::uint32_t
    global_tet(unsigned int t) const;
    /// The model's tet of global id @p g, or -1 if it has none.
    int
    local_tet(std::uint32_t g) const;
    /// The global number of joint @p j of the model.
    unsigned int
    global_joint(unsigned int j) const;
    /// The model's joint of global number @p g, or -1 if it has none.
    int
    local_joint(const unsigned int g) const;

    /// The part's checkpoint entries per node, joint and tet: the own
    /// items written at their places in the whole entry, every item (own
    /// or a ghost's copy) read from its place there
    /// (Checkpoint::Pieces::part).
    Checkpoint::Pieces
    part_nodes() const;
    Checkpoint::Pieces
    part_joints() const;
    Checkpoint::Pieces
    part_tets() const;

    /// This process's nodes (those of its tets).
    unsigned int
    node_begin() const
    {
      return 4 * tet_begin;
    }
    unsigned int
    node_end() const
    {
      return 4 * tet_end;
    }
    bool
    owns_node(const unsigned int n) const
    {
      return n >= node_begin() && n < node_end();
    }
    /// Whether this process reports joint @p j (owns its side a).
    bool
    owns_joint(const unsigned int j) const
    {
      return owns_tet(model.joint_tets[2 * j]);
    }

    /// Send this process's positions of the tets that others hold as
    /// ghosts and post the receives of its own ghosts; finish_ghost_exchange
    /// waits for them (the tets' forces run in between).
    void
    start_ghost_exchange(const double *x);
    void
    finish_ghost_exchange(double *x);

    /// the joints this process computes (a tet of its own on a side), in
    /// increasing order; empty when it computes all
    std::vector<std::uint32_t> joints;
    /// How many joints this process computes.
    std::size_t
    n_computed_joints() const
    {
      return distributed() ? joints.size() : model.n_joints;
    }
    /// the joints each process owns, process after process
    std::vector<std::uint32_t> owned_joints;
    std::vector<int>           owned_joint_count, owned_joint_offset;

    /// The joints this process owns (side a its own), in increasing order:
    /// those whose values it gives to the sums.
    struct JointRange
    {
      const std::uint32_t *first, *last;
      const std::uint32_t *
      begin() const
      {
        return first;
      }
      const std::uint32_t *
      end() const
      {
        return last;
      }
    };
    JointRange
    own_joints() const
    {
      const std::uint32_t *p = owned_joints.data() + owned_joint_offset[rank];
      return {p, p + owned_joint_count[rank]};
    }

    /// Tets whose values travel point to point (base/halo.h): for each
    /// link between a tet here and a tet elsewhere, each side receives the
    /// other's tet.
    using Halo = ::fdem::Halo;
    /// The halo of @p links (pairs of tets; those with both tets here or
    /// both elsewhere are skipped), @p per_tet doubles per tet, messages
    /// tagged @p tag. Every process must build it from the same list, so
    /// that each receive meets its send.
    Halo
    halo(const std::vector<std::array<std::uint32_t, 2>> &links,
         unsigned int                                     per_tet = 24,
         int                                              tag     = 12) const;
    /// The halo of the tets at a mesh vertex that tets of several processes
    /// share (each process receives the others' tets at the vertices of
    /// its own), @p per_tet doubles per tet, tagged @p tag: what a value
    /// averaged over the tets around a vertex (the recovered stress) needs
    /// from the other processes.
    Halo
    vertex_halo(unsigned int per_tet, int tag) const;
    /// The ghost tets: the other side of the joints between two processes,
    /// whose 12 positions travel every step (start_ghost_exchange).
    Halo ghosts;

    /// What the ghost exchange moves per step (bytes sent by this process).
    std::size_t
    ghost_bytes_per_step() const
    {
      return ghosts.bytes();
    }

  private:
    /// The halo of the tets @p send[r] to and @p receive[r] from each
    /// process r (each list sorted and without repeats here).
    Halo
    halo_of(std::vector<std::vector<std::uint32_t>> send,
            std::vector<std::vector<std::uint32_t>> receive,
            unsigned int                            per_tet,
            int                                     tag) const;

    const FDEMModel  &model;
    const LocalModel &part;
  };
} // namespace fdem

#endif
