#pragma once
/// @file The order a batch starts its jobs in and the threads each job may use: longest first by
/// an estimate made from the loaded scenarios before anything runs (so one long job does not
/// start last and bound the batch's end), and one thread budget for the whole process (one
/// llvmpipe rasteriser of `cores` threads, jobs × PNG encoder threads ≤ cores). Neither changes any
/// output: the index and summary keep the user's order, and the pictures do not depend on thread
/// counts. Header-only so that the CLI tests check it without linking the tool.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <variant>
#include <vector>

#include "engine/io/scenario.hpp"

namespace skelarm::cli {

/// What a job draws, once the command line's overrides of [render] are applied.
struct JobPictures {
  bool render{true};  ///< path.png and plots/ at all (false: --no-render)
  bool frames{true};  ///< the animation frames
  double fps{30.0};   ///< frames per simulated second
  int width{640};     ///< pixels
  int height{480};    ///< pixels
};

namespace schedule_detail {
// Rough costs of one core on the 2-core machine (December 2026, release build): a plain
// simulation step with its log row per link, and one drawn, read-back and encoded pixel. They
// only rank jobs, so their ratio is what matters.
inline constexpr double kSecondsPerLinkStep = 2.5e-6;
inline constexpr double kSecondsPerPixel = 6.5e-8;
// path.png and the plots (about ten pictures of the frame size) of every rendered run.
inline constexpr double kStillPictures = 10.0;

// Work of one control step relative to a plain one: an MPC step runs its optimiser over the
// horizon for up to max_iter iterations (measured: about horizon × max_iter / 3 plain steps,
// eight times that with the hard-limit solver); the other controllers are one evaluation.
inline double controller_factor(const ControllerSpec& c) {
  const auto* mpc = std::get_if<MpcSettings>(&c.settings);
  if (mpc == nullptr) return 1.0;
  const double solve = mpc->horizon * static_cast<double>(mpc->max_iter) / 3.0;
  return std::max(1.0, mpc->hard_limits ? 8.0 * solve : solve);
}
}  // namespace schedule_detail

/// Estimated cost of one job in core-seconds: simulation steps × links × a controller factor
/// (MPC horizon × iterations dominates), plus the pictures drawn × their pixels.
inline double estimated_job_cost(const Scenario& s, const JobPictures& p) {
  using namespace schedule_detail;
  const double duration = std::max(0.0, s.task.duration);
  const double steps = s.simulator.dt > 0 ? std::ceil(duration / s.simulator.dt) : 0.0;
  const double links = static_cast<double>(std::max<std::size_t>(1, s.skeleton.links.size()));
  double cost = steps * links * controller_factor(s.controller) * kSecondsPerLinkStep;
  if (!p.render) return cost;
  const double frames = p.frames ? std::floor(duration * std::max(0.0, p.fps)) + 1.0 : 0.0;
  const double pixels = static_cast<double>(p.width) * static_cast<double>(p.height);
  cost += (frames + kStillPictures) * pixels * kSecondsPerPixel;
  return cost;
}

/// Job indices by decreasing cost; jobs of equal cost keep their given order.
inline std::vector<std::size_t> longest_first(const std::vector<double>& costs) {
  std::vector<std::size_t> order(costs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
  return order;
}

/// The threads of a batch: llvmpipe's rasteriser and each job's PNG encoder pool.
struct JobThreads {
  int raster{1};   ///< llvmpipe's threads (LP_NUM_THREADS), one pool for the whole process
  int encoder{1};  ///< PNG encoder threads of each job
};

/// Share `cores` among `workers` concurrent jobs. llvmpipe has one rasteriser per process (all
/// GL contexts share its screen, and it rasterises one scene at a time under a mutex), so its
/// threads are not per job: it gets the cores, and each job an encoder share of
/// cores / workers (at least one), so that workers × encoder ≤ cores.
inline JobThreads job_threads(unsigned cores, unsigned workers) {
  const unsigned n = std::max(1u, cores);
  return {.raster = static_cast<int>(n),
          .encoder = static_cast<int>(std::max(1u, n / std::max(1u, workers)))};
}

}  // namespace skelarm::cli
