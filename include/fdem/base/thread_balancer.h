#ifndef fdem_base_thread_balancer_h
#define fdem_base_thread_balancer_h

#include <algorithm>
#include <chrono>
#include <cstdint>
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
   * the faster (mean time per step). The results do not depend on it: every parallel loop
   * of the time loop gives bitwise the same result for any number of
   * threads.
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
      next_trial = now() + first_trial_after;
    }

    /// Before a step: the number of threads it runs with.
    void
    before_step()
    {
      if (max_threads == 1)
        return;
      start = now();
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
      const double end = now();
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
      period = choice == chosen ? std::min(2 * period, longest_period) :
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
    static double
    now()
    {
      return std::chrono::duration<double>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
    }

    /// a trial: this many blocks of at least block_time each (s)
    static constexpr int    n_blocks          = 4;
    static constexpr double block_time        = 0.02;
    static constexpr double first_trial_after = 0.2;  ///< s of wall time
    static constexpr double shortest_period   = 1.0;  ///< s of wall time
    static constexpr double longest_period    = 32.0; ///< s of wall time

    const unsigned int max_threads;
    unsigned int       chosen, current = 1;
    int                block = -1; ///< of the trial under way; -1: none
    double             start = 0, block_start = 0, next_trial = 0,
           period = shortest_period;
    double        spent[2] = {0, 0};
    unsigned int  steps[2] = {0, 0};
    std::uint64_t steps_with[2] = {0, 0};
  };
} // namespace fdem

#endif
