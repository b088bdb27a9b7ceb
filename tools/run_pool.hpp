#pragma once
/// @file The one pool that batch and sweep run their jobs on: `workers` threads take the jobs in
/// a given start order (longest first, batch_schedule.hpp) until every job has started or the
/// caller says stop (a signal, an interrupted run). Results go by job index, so the order never
/// shows in any output. Header-only so that the CLI tests check it without linking the tool.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace skelarm::cli {

/// Concurrent jobs: the --jobs option (0: one per core of `cores`), at most one per job, at
/// least one.
inline unsigned pool_workers(int jobs_option, std::size_t jobs, unsigned cores) {
  const std::size_t wanted =
      jobs_option > 0 ? static_cast<std::size_t>(jobs_option) : std::max(1u, cores);
  return static_cast<unsigned>(std::max<std::size_t>(1, std::min(wanted, jobs)));
}

/// Run job(order[0]), job(order[1]), … on `workers` threads (the calling thread waits). A job
/// starts only while stop() is false; `job` is called with a job index and must not throw.
template <class Job, class Stop>
void run_pool(const std::vector<std::size_t>& order, unsigned workers, Job&& job, Stop&& stop) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t k; !stop() && (k = next.fetch_add(1)) < order.size();)
      job(order[k]);
  };
  std::vector<std::thread> pool;
  const unsigned n = std::max(1u, workers);
  pool.reserve(n);
  for (unsigned w = 0; w < n; ++w)
    pool.emplace_back(worker);
  for (std::thread& t : pool)
    t.join();
}

}  // namespace skelarm::cli
