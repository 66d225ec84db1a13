#ifndef fdem_base_thread_balancer_h
#define fdem_base_thread_balancer_h

#include <fdem/base/wall_clock.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <omp.h>

namespace fdem
{
  /**
   * Chooses, while a run goes on, between one thread and the most it may
   * use, by the measured wall time of its steps. On a machine whose cores
   * other processes share, threads that wait for each other at every
   * barrier of a step can be several times slower than one thread; on an
   * idle machine the threads win. Every few seconds of wall time the
   * balancer times blocks of steps with each count, interleaved, and keeps
   * the faster (mean time per step). The results do not depend on it: every
   * parallel loop of the time loop gives bitwise the same result for any number
   * of threads.
   */
  class ThreadBalancer
  {
  public:
    /// @p max_threads: the most threads a step may use.
    explicit ThreadBalancer(const unsigned int max_threads)
      : max_threads(std::max(1u, max_threads))
      , chosen(this->max_threads)
    {
      omp_set_num_threads(chosen);
      next_trial = wall_seconds() + first_trial_after;
    }

    /// Before a step: the number of threads it runs with.
    void
    before_step()
    {
      if (max_threads == 1)
        return;
      start = wall_seconds();
      if (block < 0 && start >= next_trial)
        {
          block       = 0;
          block_start = start;
          spent[0] = spent[1] = 0;
          steps[0] = steps[1] = 0;
        }
      // a trial: blocks of one thread and of all, alternated
      current = block >= 0 ? (block % 2 == 0 ? 1u : max_threads) : chosen;
      omp_set_num_threads(current);
    }

    /// After a step: its wall time enters a trial under way.
    void
    after_step()
    {
      if (max_threads == 1)
        return;
      const double end = wall_seconds();
      ++steps_with[current == 1 ? 0 : 1];
      if (block < 0)
        return;
      const int k = current == 1 ? 0 : 1;
      spent[k] += end - start;
      ++steps[k];
      // a block lasts some milliseconds, so that the waits for a core that
      // other processes hold enter the mean as they come
      if (end - block_start < block_time)
        return;
      block_start = end;
      if (++block < n_blocks)
        return;
      // the means: a step that waited for a core counts with its full time
      const double one  = spent[0] / std::max(1u, steps[0]),
                   many = spent[1] / std::max(1u, steps[1]);
      // the threads keep the cores unless one thread is clearly faster
      const unsigned int choice = one < 0.9 * many ? 1 : max_threads;
      // a choice that holds is checked less and less often (the trials'
      // own cost stays small), a changed one soon again
      period     = choice == chosen ? std::min(2 * period, longest_period) :
                                      shortest_period;
      chosen     = choice;
      block      = -1;
      next_trial = end + period;
    }

    /// The share of the steps that ran with more than one thread.
    double
    share_with_threads() const
    {
      const double n = steps_with[0] + steps_with[1];
      return n > 0 ? steps_with[1] / n : 1;
    }

    unsigned int
    most_threads() const
    {
      return max_threads;
    }

  private:
    /// a trial: this many blocks of at least block_time each (s)
    static constexpr int    n_blocks          = 4;
    static constexpr double block_time        = 0.02;
    static constexpr double first_trial_after = 0.02; ///< s of wall time
    static constexpr double shortest_period   = 1.0;  ///< s of wall time
    static constexpr double longest_period    = 32.0; ///< s of wall time

    const unsigned int max_threads;
    unsigned int       chosen, current = 1;
    int                block = -1; ///< of the trial under way; -1: none
    double start = 0, block_start = 0, next_trial = 0, period = shortest_period;
    double spent[2]             = {0, 0};
    unsigned int  steps[2]      = {0, 0};
    std::uint64_t steps_with[2] = {0, 0};
  };

  /**
   * How the threads of a step share a loop: thread i of n takes one
   * contiguous stretch of the items, in thread order, of about share[i] of
   * them. The shares follow each thread's measured time: the cores of a
   * virtual or shared machine need not be equally fast (measured on the
   * 2-core development machine: one core 1.45x slower than the other for
   * the mechanical step, alone or with the other busy), and an even split
   * makes every step wait for the slow one. No result depends on the
   * shares: each item is computed alone, the sums are kept per block of
   * items and added in block order, and the threads' stretches follow in
   * thread order (so breaks found by the threads concatenate in item order).
   *
   * Usage, inside a parallel region:
   * @code
   * const ThreadShares::Stretch s = shares.begin_stretch(first, last);
   * for (int i = s.begin; i < s.end; ++i) ...
   * shares.end_stretch(s);
   * @endcode
   * and after_step() once per step, outside. A team of one (the
   * ThreadBalancer's trials) takes every item; a team of another size than
   * the shares' splits evenly; neither is timed.
   */
  class ThreadShares
  {
  public:
    /// Shares for a team of @p n_threads, even at first.
    explicit ThreadShares(const unsigned int n_threads = 1)
      : share(std::max(1u, n_threads), 1. / std::max(1u, n_threads))
      , busy(share.size())
    {
    }

    /// For a team of @p n_threads (> 1) other than the present one: even
    /// shares again (a team of one keeps them, for the next team of all).
    void
    team_of(const int n_threads)
    {
      if (n_threads > 1 && n_threads != int(share.size()))
        *this = ThreadShares(n_threads);
    }

    /// The stretch of the calling thread.
    struct Stretch
    {
      int    begin, end;
      int    thread;
      double start; ///< omp_get_wtime() at its start; < 0: not timed
    };

    /// The calling thread's stretch of the items [first, last) (inside a
    /// parallel region).
    Stretch
    begin_stretch(const int first, const int last) const
    {
      const int n = omp_get_num_threads(), i = omp_get_thread_num();
      if (n == 1)
        return {first, last, 0, -1.};
      const bool mine = n == int(share.size());
      return {cut(first, last, i, n, mine),
              cut(first, last, i + 1, n, mine),
              i,
              mine && timing ? omp_get_wtime() : -1.};
    }

    /// The stretch is done: its time counts for its thread.
    void
    end_stretch(const Stretch &s)
    {
      if (s.start >= 0)
        busy[s.thread].seconds += omp_get_wtime() - s.start;
    }

    /// After a step: every few steps, the shares follow the threads'
    /// speeds (items per second of busy time), half way at a time. A
    /// thread's speed is taken from its quickest step of those few: a
    /// core that is slower at every step moves the shares, one that another
    /// process takes for a while does not (its waits do not shrink with
    /// the thread's share; the ThreadBalancer answers them).
    void
    after_step()
    {
      if (!timing || share.size() == 1)
        return;
      bool timed = true;
      for (const Busy &b : busy)
        timed = timed && b.seconds > 0;
      for (Busy &b : busy)
        {
          if (timed)
            b.quickest = std::min(b.quickest, b.seconds);
          b.seconds = 0;
        }
      if (!timed || ++steps < period)
        return;
      steps = 0;
      // the speeds, items per second (no allocation: this is in the step)
      double total = 0;
      for (std::size_t i = 0; i < share.size(); ++i)
        total += share[i] / busy[i].quickest;
      double sum = 0;
      for (std::size_t i = 0; i < share.size(); ++i)
        {
          const double rate = share[i] / busy[i].quickest;
          share[i] =
            std::max(0.5 * (share[i] + rate / total), smallest / share.size());
          sum += share[i];
          busy[i].quickest = std::numeric_limits<double>::max();
        }
      for (double &x : share)
        x /= sum;
    }

    /// Fixed shares (that no longer follow the times): @p s, one per
    /// thread, positive; they are normalised. For tests.
    void
    fix(const std::vector<double> &s)
    {
      share = s;
      busy.assign(s.size(), {});
      double sum = 0;
      for (const double x : s)
        sum += x;
      for (double &x : share)
        x /= sum;
      timing = false;
    }

    const std::vector<double> &
    shares() const
    {
      return share;
    }

  private:
    /// where thread @p i's stretch of [first, last) starts (i = n: last),
    /// by the shares if @p mine, else evenly
    int
    cut(const int  first,
        const int  last,
        const int  i,
        const int  n,
        const bool mine) const
    {
      if (i >= n)
        return last;
      double before = mine ? 0. : double(i) / n;
      for (int k = 0; mine && k < i; ++k)
        before += share[k];
      return first +
             std::min(last - first,
                      static_cast<int>(std::lround(before * (last - first))));
    }

    /// steps between two updates of the shares
    static constexpr unsigned int period = 8;
    /// no thread's share below this fraction of an even one
    static constexpr double smallest = 0.1;

    std::vector<double> share;
    /// each thread's busy time in this step and its least in a step since
    /// the last update, a cache line each
    struct alignas(64) Busy
    {
      double seconds  = 0; ///< in the step under way
      double quickest = std::numeric_limits<double>::max(); ///< of a step
    };
    std::vector<Busy> busy;
    unsigned int      steps  = 0;
    bool              timing = true;
  };
} // namespace fdem

#endif
