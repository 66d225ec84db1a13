#include <fdem/base/exceptions.h>
#include <fdem/base/mpi_tools.h>
#include <fdem/discretization/local_model.h>
#include <fdem/discretization/partition.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace fdem
{
  TetRanges::TetRanges(const unsigned int nt, const MPI_Comm c)
    : comm(c)
  {
    n_ranks                     = n_processes(comm);
    rank                        = this_process(comm);
    const unsigned int n_blocks = (nt + block - 1) / block;
    if (n_ranks > 1 && n_ranks > n_blocks)
      throw InputError(
        "This mesh has " + std::to_string(nt) + " tets, " +
        std::to_string(n_blocks) + " block(s) of " + std::to_string(block) +
        ": it can be shared by at most " + std::to_string(n_blocks) +
        " processes, not " + std::to_string(n_ranks) +
        "; run it with fewer processes (mpirun -np) or a finer mesh.");
    tet_range.resize(n_ranks + 1);
    for (unsigned int r = 0; r <= n_ranks; ++r)
      tet_range[r] = std::min<unsigned long>(
        nt, block * ((static_cast<unsigned long>(n_blocks) * r) / n_ranks));
    tet_begin = tet_range[rank];
    tet_end   = tet_range[rank + 1];
    for (const unsigned int t : tet_range)
      block_range.push_back((t + block - 1) / block);
  }

  namespace
  {
    /// The place of @p g in the increasing @p ids, or -1.
    int
    place_of(const std::vector<std::uint32_t> &ids, const std::uint32_t g)
    {
      const auto it = std::lower_bound(ids.begin(), ids.end(), g);
      return it != ids.end() && *it == g ? int(it - ids.begin()) : -1;
    }
  } // namespace

  std::uint32_t
  Partition::global_tet(const unsigned int t) const
  {
    return part.global_tet[t];
  }

  int
  Partition::local_tet(const std::uint32_t g) const
  {
    // (the part's tets are in the order of their global ids)
    return place_of(part.global_tet, g);
  }

  unsigned int
  Partition::global_joint(const unsigned int j) const
  {
    return part.global_joint[j];
  }

  Checkpoint::Pieces
  Partition::part_nodes() const
  {
    std::vector<std::uint64_t> whole(model.n_nodes);
    for (unsigned int n = 0; n < model.n_nodes; ++n)
      whole[n] = part.global_node(n);
    std::vector<std::uint32_t> own(node_end() - node_begin());
    std::iota(own.begin(), own.end(), node_begin());
    return Checkpoint::Pieces::part(4 * std::uint64_t(part.n_global_tets),
                                    std::move(whole),
                                    own);
  }

  Checkpoint::Pieces
  Partition::part_joints() const
  {
    const auto                 r = own_joints();
    std::vector<std::uint64_t> whole(part.global_joint.begin(),
                                     part.global_joint.end());
    return Checkpoint::Pieces::part(part.n_global_joints,
                                    std::move(whole),
                                    std::vector<std::uint32_t>(r.begin(),
                                                               r.end()));
  }

  Checkpoint::Pieces
  Partition::part_tets() const
  {
    std::vector<std::uint64_t> whole(part.global_tet.begin(),
                                     part.global_tet.end());
    std::vector<std::uint32_t> own(tet_end - tet_begin);
    std::iota(own.begin(), own.end(), tet_begin);
    return Checkpoint::Pieces::part(part.n_global_tets, std::move(whole), own);
  }

  int
  Partition::local_joint(const unsigned int g) const
  {
    return place_of(part.global_joint, g);
  }

  Checkpoint::Pieces
  TetRanges::own_blocks() const
  {
    std::vector<std::uint64_t> whole(block_range.back());
    std::iota(whole.begin(), whole.end(), 0);
    std::vector<std::uint32_t> own(block_end() - block_begin());
    std::iota(own.begin(), own.end(), block_begin());
    return Checkpoint::Pieces::part(block_range.back(), std::move(whole), own);
  }

  Partition::Partition(const LocalModel &p, const MPI_Comm c)
    : TetRanges(p.tet_ranges(c))
    , model(p.model)
    , part(p)
  {
    owned_joint_count.assign(n_ranks, 0);
    std::vector<std::vector<std::uint32_t>> owned(n_ranks);
    for (unsigned int j = 0; j < model.n_joints; ++j)
      owned[owner(model.joint_tets[2 * j])].push_back(j);
    for (unsigned int r = 0; r < n_ranks; ++r)
      {
        owned_joint_offset.push_back(owned_joints.size());
        owned_joint_count[r] = owned[r].size();
        owned_joints.insert(owned_joints.end(),
                            owned[r].begin(),
                            owned[r].end());
      }
    if (!distributed())
      return;

    // the joints with a side here; the tets across those that lie
    // elsewhere are the ghosts
    std::vector<std::array<std::uint32_t, 2>> links;
    for (unsigned int j = 0; j < model.n_joints; ++j)
      {
        const unsigned int a = model.joint_tets[2 * j],
                           b = model.joint_tets[2 * j + 1];
        if (!owns_tet(a) && !owns_tet(b))
          continue;
        joints.push_back(j);
        links.push_back({{a, b}});
      }
    ghosts = halo(links, 12, 11);
  }

  void
  Partition::start_ghost_exchange(const double *x)
  {
    ghosts.start([x](const unsigned int t,
                     double            *p) { std::copy_n(x + 12 * t, 12, p); },
                 "the ghost exchange");
  }

  void
  Partition::finish_ghost_exchange(double *x)
  {
    ghosts.finish([x](const unsigned int t,
                      const double      *p) { std::copy_n(p, 12, x + 12 * t); },
                  "the ghost exchange");
  }

  void
  TetRanges::gather(const double                   *mine,
                    double                         *all,
                    const std::vector<std::size_t> &count,
                    const std::vector<std::size_t> &offset,
                    const char                     *what) const
  {
    // every process has the same counts: all stop alike if one is too large
    std::vector<int> n(n_ranks), at(n_ranks);
    for (unsigned int r = 0; r < n_ranks; ++r)
      {
        n[r]  = mpi_count(count[r], what);
        at[r] = mpi_count(offset[r], what);
      }
    // mine == nullptr: this process's part is in place in all
    check_mpi(MPI_Allgatherv(mine ? mine : MPI_IN_PLACE,
                             mine ? n[rank] : 0,
                             mine ? MPI_DOUBLE : MPI_DATATYPE_NULL,
                             all,
                             n.data(),
                             at.data(),
                             MPI_DOUBLE,
                             comm),
              what);
  }

  void
  TetRanges::synchronize_stretches(std::vector<double>             &a,
                                   const unsigned int               per_item,
                                   const std::vector<unsigned int> &first) const
  {
    if (!distributed())
      return;
    std::vector<std::size_t> count(n_ranks), offset(n_ranks);
    for (unsigned int r = 0; r < n_ranks; ++r)
      {
        offset[r] = std::size_t(per_item) * first[r];
        count[r]  = std::size_t(per_item) * (first[r + 1] - first[r]);
      }
    gather(nullptr, a.data(), count, offset, "the exchange of owned items");
  }

  Partition::Halo
  Partition::halo(const std::vector<std::array<std::uint32_t, 2>> &links,
                  const unsigned int                               per_tet,
                  const int                                        tag) const
  {
    if (!distributed())
      return halo_of({}, {}, per_tet, tag);
    // per other process: (own tet, its tet) of every link between the two
    std::vector<std::vector<std::uint32_t>> send(n_ranks), receive(n_ranks);
    for (const auto &l : links)
      {
        const bool mine_a = owns_tet(l[0]), mine_b = owns_tet(l[1]);
        if (mine_a == mine_b)
          continue;
        const unsigned int mine  = mine_a ? l[0] : l[1],
                           other = mine_a ? l[1] : l[0];
        const unsigned int r     = owner(other);
        send[r].push_back(mine);
        receive[r].push_back(other);
      }
    return halo_of(std::move(send), std::move(receive), per_tet, tag);
  }

  Partition::Halo
  Partition::halo_of(std::vector<std::vector<std::uint32_t>> send,
                     std::vector<std::vector<std::uint32_t>> receive,
                     const unsigned int                      per_tet,
                     const int                               tag) const
  {
    Halo h;
    h.per_item = per_tet;
    h.tag      = tag;
    h.comm     = comm;
    for (unsigned int r = 0; r < send.size(); ++r)
      {
        if (send[r].empty())
          continue;
        for (auto *list : {&send[r], &receive[r]})
          {
            std::sort(list->begin(), list->end());
            list->erase(std::unique(list->begin(), list->end()), list->end());
          }
        h.add(r, std::move(send[r]), std::move(receive[r]));
      }
    return h;
  }

  Partition::Halo
  Partition::vertex_halo(const unsigned int per_tet, const int tag) const
  {
    if (!distributed())
      return halo_of({}, {}, per_tet, tag);
    const FDEMModel::VertexNodes            vn = model.vertex_nodes();
    std::vector<std::vector<std::uint32_t>> send(n_ranks), receive(n_ranks);
    std::vector<unsigned int>               owners;
    for (std::size_t w = 0; w + 1 < vn.offset.size(); ++w)
      {
        const auto first = vn.nodes.begin() + vn.offset[w],
                   last  = vn.nodes.begin() + vn.offset[w + 1];
        // the owners of the vertex's tets, in increasing order (the tets
        // are, and the ranges follow each other)
        owners.clear();
        for (auto n = first; n != last; ++n)
          if (const unsigned int r = owner(*n / 4);
              owners.empty() || owners.back() != r)
            owners.push_back(r);
        if (owners.size() < 2 ||
            !std::binary_search(owners.begin(), owners.end(), rank))
          continue;
        for (auto n = first; n != last; ++n)
          if (const unsigned int t = *n / 4, r = owner(t); r != rank)
            receive[r].push_back(t);
          else
            for (const unsigned int q : owners)
              if (q != rank)
                send[q].push_back(t);
      }
    return halo_of(std::move(send), std::move(receive), per_tet, tag);
  }

  void
  TetRanges::sum(std::vector<double> &v) const
  {
    if (!distributed())
      return;
    check_mpi(MPI_Allreduce(
                MPI_IN_PLACE, v.data(), v.size(), MPI_DOUBLE, MPI_SUM, comm),
              "a sum over the processes");
  }

  std::array<std::uint64_t, 2>
  TetRanges::offset_and_total(const std::uint64_t count) const
  {
    std::uint64_t first = 0, total = 0;
    check_mpi(MPI_Exscan(&count, &first, 1, MPI_UINT64_T, MPI_SUM, comm),
              "a count over the processes");
    check_mpi(MPI_Allreduce(&count, &total, 1, MPI_UINT64_T, MPI_SUM, comm),
              "a count over the processes");
    return {{rank == 0 ? 0 : first, total}};
  }

  std::vector<double>
  TetRanges::all_gather(const std::vector<double> &mine) const
  {
    if (!distributed())
      return mine;
    const std::uint64_t        n = mine.size();
    std::vector<std::uint64_t> sizes(n_ranks);
    check_mpi(
      MPI_Allgather(&n, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, comm),
      "an all-gather");
    std::vector<std::size_t> count(sizes.begin(), sizes.end()), offset(n_ranks);
    std::size_t              total = 0;
    for (unsigned int r = 0; r < n_ranks; ++r)
      {
        offset[r] = total;
        total += count[r];
      }
    if (total == 0) // the common case (no break anywhere): one collective
      return {};
    std::vector<double> all(total);
    gather(mine.data(), all.data(), count, offset, "an all-gather");
    return all;
  }

  std::vector<double>
  TetRanges::gather_in_order(const std::vector<unsigned int> &owner,
                             const unsigned int               per_item,
                             const std::vector<double>       &mine) const
  {
    if (!distributed())
      return mine;
    const std::vector<double> all = all_gather(mine);
    // where each process's values begin
    std::vector<std::size_t> next(n_ranks + 1, 0);
    for (const unsigned int r : owner)
      next[r + 1] += per_item;
    for (unsigned int r = 0; r < n_ranks; ++r)
      next[r + 1] += next[r];
    std::vector<double> ordered;
    ordered.reserve(per_item * owner.size());
    for (const unsigned int r : owner)
      {
        ordered.insert(ordered.end(),
                       all.begin() + next[r],
                       all.begin() + next[r] + per_item);
        next[r] += per_item;
      }
    return ordered;
  }

} // namespace fdem
