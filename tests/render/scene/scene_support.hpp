#pragma once
// Helpers shared by the scene tests: picking items out of a scene, and small synthetic logs of
// a 2-link arm with the RenderInput the scene builders take.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <variant>
#include <vector>

#include "engine/model/kinematics.hpp"
#include "engine/sim/state_log.hpp"
#include "render/scene/render_input.hpp"
#include "render/scene/scene.hpp"

namespace skelarm::render::test {

/// The items of type T in `s`, in drawing order.
template <class T>
std::vector<const T*> items_of(const Scene& s) {
  std::vector<const T*> out;
  for (const Item& i : s.items)
    if (const T* p = std::get_if<T>(&i)) out.push_back(p);
  return out;
}

/// Pixel positions: sums and products of a few doubles of magnitude ≤ 1e3 (metres times a
/// scale of a few hundred).
inline constexpr double kPixelTol = 1e-9;
/// FK of a 2-link arm: a few products and sums of O(1) terms.
inline constexpr double kFkTol = 1e-12;
/// Seed of the randomised scene tests.
inline constexpr std::uint64_t kSeed = 20240605;
/// Text measurement without a font file.
inline const ApproxTextMetrics kMetrics;

/// Step of the synthetic logs (s).
inline constexpr double kDt = 0.002;

using QOfT = std::function<Eigen::VectorXd(double)>;
using FOfT = std::function<Eigen::Vector2d(double)>;

// A log of q(t) (and f_ext(t), tau = q, error = 0.01·q when asked) from 0 to `duration`,
// time accumulated as t += dt like the simulator.
inline StateLog make_log(const ArmModel& arm, double duration, const QOfT& q_of_t,
                         const FOfT& f_of_t = nullptr, bool mpc = false) {
  StateLog log;
  const int n = arm.dof();
  const int qi = log.add_channel({"q", n, "rad", "joint angles", joint_columns(n)});
  const int ti = log.add_channel({"tau", n, "N·m", "torque", joint_columns(n)});
  const int ei = log.add_channel({"error", n, "rad", "q_ref - q", joint_columns(n)});
  const int fi = f_of_t ? log.add_channel({"f_ext", 2, "N", "force", {"x", "y"}}) : -1;
  const int mi = mpc ? log.add_channel({"mpc_solve_time", 0, "s", "solve time", {}}) : -1;
  const long steps = std::lround(duration / kDt);
  double t = 0.0;
  for (long k = 0; k <= steps; ++k) {
    log.begin_frame(t);
    const Eigen::VectorXd q = q_of_t(t);
    log.set(qi, q);
    log.set(ti, q);
    log.set(ei, Eigen::VectorXd(0.01 * q));
    if (fi >= 0) log.set(fi, Eigen::VectorXd(f_of_t(t)));
    if (mi >= 0) log.set(mi, 1e-3 * (1.0 + t));
    t += kDt;
  }
  log.arm = arm;
  return log;
}

inline Eigen::VectorXd q2(double a, double b) {
  return Eigen::Vector2d(a, b);
}

inline RenderInput input_for(const StateLog& log) {
  // RenderInput holds an ArmModel, which has no default constructor: aggregate initialisation
  // with every member named (-Wmissing-field-initializers).
  RenderInput in{.log = &log,
                 .arm = *log.arm,
                 .reference = {},
                 .targets = {},
                 .scenario_name = {},
                 .controller = {},
                 .tau_max = {},
                 .disturbances = {},
                 .thresholds = {}};
  in.scenario_name = "reach";
  in.controller = "computed_torque";
  return in;
}

// The straight reference from the start endpoint to (0.55, 1.21), linear in time.
inline std::vector<Eigen::Vector2d> line_reference(const StateLog& log, const ArmModel& arm) {
  const Eigen::Vector2d p0 = endpoint_position(arm, log.at(log.index("q"), 0));
  const Eigen::Vector2d p1(0.55, 1.21);
  std::vector<Eigen::Vector2d> ref;
  for (double t : log.time())
    ref.push_back(p0 + (t / log.time().back()) * (p1 - p0));
  return ref;
}

}  // namespace skelarm::render::test
