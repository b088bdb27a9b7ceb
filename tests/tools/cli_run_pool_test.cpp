// The run pool batch and sweep share (tools/run_pool.hpp): every job once, started in the given
// order, the worker count within --jobs, the jobs and the cores, and no job started after stop.
#include <atomic>
#include <catch2/catch.hpp>
#include <mutex>
#include <vector>

#include "../../tools/run_pool.hpp"

using namespace skelarm;

TEST_CASE("pool_workers: --jobs, else one per core, never more than the jobs", "[cli][pool]") {
  CHECK(cli::pool_workers(0, 10, 2) == 2);
  CHECK(cli::pool_workers(3, 10, 2) == 3);  // --jobs is taken as given
  CHECK(cli::pool_workers(0, 1, 8) == 1);
  CHECK(cli::pool_workers(4, 0, 2) == 1);
  CHECK(cli::pool_workers(0, 5, 0) == 1);  // an unknown core count counts as one
}

TEST_CASE("run_pool runs every job once, in the start order on one worker", "[cli][pool]") {
  const std::vector<std::size_t> order{3, 0, 2, 1};
  std::vector<std::size_t> started;
  cli::run_pool(
      order, 1, [&](std::size_t i) { started.push_back(i); }, [] { return false; });
  CHECK(started == order);
  std::vector<std::atomic<int>> runs(100);
  std::vector<std::size_t> all(100);
  for (std::size_t i = 0; i < all.size(); ++i)
    all[i] = all.size() - 1 - i;
  cli::run_pool(
      all, 4, [&](std::size_t i) { ++runs[i]; }, [] { return false; });
  for (std::size_t i = 0; i < runs.size(); ++i) {
    INFO(i);
    CHECK(runs[i] == 1);
  }
}

TEST_CASE("run_pool starts no job once stop() is true", "[cli][pool]") {
  const std::vector<std::size_t> order{0, 1, 2, 3, 4, 5};
  std::atomic<int> started{0};
  std::atomic<bool> stop{false};
  cli::run_pool(
      order, 1,
      [&](std::size_t i) {
        ++started;
        if (i == 2) stop = true;  // an interrupted run
      },
      [&] { return stop.load(); });
  CHECK(started == 3);
}
