#ifndef fdem_base_halo_h
#define fdem_base_halo_h

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <mpi.h>

namespace fdem
{
  /// Throws std::runtime_error naming @p what unless @p error is MPI_SUCCESS.
  inline void
  check_mpi(const int error, const char *what)
  {
    if (error != MPI_SUCCESS)
      throw std::runtime_error(std::string("MPI error in ") + what);
  }

  /// @p n as the int count of an MPI call, or std::runtime_error naming
  /// @p what where it is more than an int holds (2^31 - 1): MPI would
  /// move garbage or fail. Call it with counts that every process of the
  /// call knows alike, so that all of them stop together.
  inline int
  mpi_count(const std::size_t n, const char *what)
  {
    if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::runtime_error(
        std::string("MPI exchange too large in ") + what + ": " +
        std::to_string(n) +
        " values in one call, more than the 2147483647 an MPI count can "
        "hold. The model is too large for this exchange on several "
        "processes (each holds the whole model, and a few steps gather it "
        "whole: a resume, the last good state, the end of a run); run it "
        "on a coarser mesh.");
    return static_cast<int>(n);
  }

  /**
   * Items (tets, thermal nodes) whose values travel point to point between
   * the processes that hold them: to each neighbour this process sends the
   * values of its items in send_items and receives those of the items in
   * receive_items, per_item doubles each, in the lists' order. Both sides
   * must build the lists of one link in the same order (increasing item
   * numbers), so that each receive meets its send.
   */
  struct Halo
  {
    struct Neighbour
    {
      unsigned int               rank;
      std::vector<std::uint32_t> send_items, receive_items;
      std::vector<double>        send_buffer, receive_buffer;
    };
    std::vector<Neighbour>   neighbours;
    std::vector<MPI_Request> requests;
    unsigned int             per_item = 0;
    int                      tag      = 0;
    MPI_Comm                 comm     = MPI_COMM_SELF;

    /// Add the link to process @p rank (buffers sized from the lists).
    void
    add(const unsigned int           rank,
        std::vector<std::uint32_t> &&send,
        std::vector<std::uint32_t> &&receive)
    {
      Neighbour n;
      n.rank = rank;
      n.send_items.swap(send);
      n.receive_items.swap(receive);
      n.send_buffer.resize(per_item * n.send_items.size());
      n.receive_buffer.resize(per_item * n.receive_items.size());
      // each message's count is an int (both sides of a link know it)
      mpi_count(n.send_buffer.size(), "a ghost exchange's send");
      mpi_count(n.receive_buffer.size(), "a ghost exchange's receive");
      neighbours.push_back(std::move(n));
    }

    /// Bytes this process sends per exchange.
    std::size_t
    bytes() const
    {
      std::size_t b = 0;
      for (const auto &n : neighbours)
        b += sizeof(double) * n.send_buffer.size();
      return b;
    }

    /// Post the receives and send pack(item, values) of the items sent.
    template <typename Pack>
    void
    start(const Pack &pack, const char *what)
    {
      const unsigned int m = per_item;
      requests.assign(2 * neighbours.size(), MPI_REQUEST_NULL);
      for (unsigned int i = 0; i < neighbours.size(); ++i)
        {
          auto &n = neighbours[i];
          check_mpi(MPI_Irecv(n.receive_buffer.data(),
                              n.receive_buffer.size(),
                              MPI_DOUBLE,
                              n.rank,
                              tag,
                              comm,
                              &requests[2 * i]),
                    what);
          for (std::size_t k = 0; k < n.send_items.size(); ++k)
            pack(n.send_items[k], &n.send_buffer[m * k]);
          check_mpi(MPI_Isend(n.send_buffer.data(),
                              n.send_buffer.size(),
                              MPI_DOUBLE,
                              n.rank,
                              tag,
                              comm,
                              &requests[2 * i + 1]),
                    what);
        }
    }

    /// Wait for the messages and unpack(item, values) what came.
    template <typename Unpack>
    void
    finish(const Unpack &unpack, const char *what)
    {
      if (neighbours.empty())
        return;
      check_mpi(MPI_Waitall(requests.size(),
                            requests.data(),
                            MPI_STATUSES_IGNORE),
                what);
      for (const auto &n : neighbours)
        for (std::size_t k = 0; k < n.receive_items.size(); ++k)
          unpack(n.receive_items[k], &n.receive_buffer[per_item * k]);
    }
  };
} // namespace fdem

#endif
