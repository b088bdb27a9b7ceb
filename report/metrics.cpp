#include "report/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "engine/base/text.hpp"
#include "engine/io/statelog_file.hpp"
#include "engine/model/kinematics.hpp"
#include "report/sha256.hpp"

namespace skelarm::report {

namespace {

// Hard stops clamp the angle exactly onto the limit; 1e-9 rad also absorbs a limit that went
// through degrees and back (about 1e-15 rad) without counting a joint merely near its limit.
constexpr double kLimitTolerance = 1e-9;
// A start this close to the target (m) has no meaningful approach direction for the overshoot.
constexpr double kMinApproachDistance = 1e-12;
// A torque counts as saturated within this fraction of its bound (max(1, bound) scaled), so a
// clamp written as exactly the bound always counts despite rounding.
constexpr double kSaturationRelTol = 1e-9;
constexpr double kPercentile = 0.95;

using Reasons = std::vector<std::pair<std::string, std::string>>;

void add_reason(Reasons& r, std::string path, std::string why) {
  for (const auto& [p, w] : r)
    if (p == path) return;
  r.emplace_back(std::move(path), std::move(why));
}

std::string at_frame(const std::vector<double>& t, std::size_t k) {
  return "at frame " + std::to_string(k) + " (t = " + format_number(t[k]) + " s)";
}

/// First row of a row-major frames×w buffer with a non-finite entry, or frames.
std::size_t first_non_finite(const std::vector<double>& data, std::size_t frames, int w) {
  const auto width = static_cast<std::size_t>(w);
  for (std::size_t k = 0; k < frames; ++k)
    for (std::size_t j = 0; j < width; ++j)
      if (!std::isfinite(data[k * width + j])) return k;
  return frames;
}

/// A channel of the log checked against the expected width; -1 when absent.
int channel(const StateLog& log, const std::string& name, int width) {
  const int i = log.find(name);
  if (i >= 0 && std::max(log.info(i).width, 1) != width)
    throw std::invalid_argument("compute_metrics: channel '" + name + "' has width " +
                                std::to_string(std::max(log.info(i).width, 1)) + " but " +
                                std::to_string(width) + " was expected");
  return i;
}

double trapezoid_step(const std::vector<double>& t, std::size_t k, double f0, double f1) {
  return 0.5 * (t[k + 1] - t[k]) * (f0 + f1);
}

/// Statistics of the rows e_k of a frames×w row-major buffer at times t.
ErrorStatistics error_statistics(const std::vector<double>& t, const std::vector<double>& e,
                                 int w) {
  const std::size_t n = t.size();
  const auto width = static_cast<std::size_t>(w);
  ErrorStatistics s;
  s.rms.assign(width, 0.0);
  s.max_abs.assign(width, 0.0);
  double sum_sq = 0, sum_norm = 0, prev_norm = 0, prev_sq = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double* row = &e[k * width];
    double sq = 0;
    for (std::size_t j = 0; j < width; ++j) {
      const double v = row[j];
      sq += v * v;
      s.rms[j] += v * v;
      s.max_abs[j] = std::max(s.max_abs[j], std::abs(v));
    }
    const double norm = std::sqrt(sq);
    sum_sq += sq;
    sum_norm += norm;
    s.max_norm = std::max(s.max_norm, norm);
    if (k > 0) {
      // IAE = ∫|e|dt, ISE = ∫|e|²dt, ITAE = ∫t|e|dt by the trapezoid rule.
      s.iae += trapezoid_step(t, k - 1, prev_norm, norm);
      s.ise += trapezoid_step(t, k - 1, prev_sq, sq);
      s.itae += trapezoid_step(t, k - 1, t[k - 1] * prev_norm, t[k] * norm);
    }
    prev_norm = norm;
    prev_sq = sq;
  }
  const auto frames = static_cast<double>(n);
  for (double& r : s.rms)
    r = std::sqrt(r / frames);
  s.rms_norm = std::sqrt(sum_sq / frames);
  s.mean_norm = sum_norm / frames;
  s.final_norm = prev_norm;
  return s;
}

/// Stats of `e`, or nullopt with a reason for each value of block `block` when it is not finite.
std::optional<ErrorStatistics> checked_statistics(const std::vector<double>& t,
                                                  const std::vector<double>& e, int w,
                                                  const std::string& what, std::string& reason) {
  const std::size_t bad = first_non_finite(e, t.size(), w);
  if (bad < t.size()) {
    reason = what + " is not finite " + at_frame(t, bad);
    return std::nullopt;
  }
  ErrorStatistics s = error_statistics(t, e, w);
  bool finite = std::isfinite(s.rms_norm) && std::isfinite(s.ise) && std::isfinite(s.itae) &&
                std::isfinite(s.iae);
  for (double v : s.rms)
    finite = finite && std::isfinite(v);
  if (!finite) {
    // Finite samples whose squares or sums overflow (a run blowing up before it diverged).
    reason = what + " is too large: its statistics overflow";
    return std::nullopt;
  }
  return s;
}

void error_reasons(Reasons& r, const std::string& block, const std::string& why) {
  for (const char* key : {"rms_norm", "max_norm", "mean_norm", "final_norm", "iae", "ise", "itae"})
    add_reason(r, block + "." + key, why);
}

/// Null a non-finite value and say so (a guard: the blocks above already check their inputs).
void keep_finite(std::optional<double>& v, const char* path, Reasons& r) {
  if (v && !std::isfinite(*v)) {
    v.reset();
    add_reason(r, path, "the value is not finite");
  }
}

}  // namespace

namespace {

/// The log's channels compute_metrics reads, checked against the arm's width (-1 when absent).
struct Channels {
  int q{-1}, error{-1}, q_ref{-1}, tau{-1};
};

/// Throw unless the log has frames, finite non-decreasing times and a q channel of width n.
Channels checked_channels(const StateLog& log, int n) {
  const std::vector<double>& t = log.time();
  const std::size_t frames = log.frames();
  if (frames == 0) throw std::invalid_argument("compute_metrics: the log has no frames");
  for (std::size_t k = 0; k < frames; ++k)
    if (!std::isfinite(t[k]) || (k > 0 && !(t[k] >= t[k - 1])))
      throw std::invalid_argument(
          "compute_metrics: the log's time is not finite and "
          "non-decreasing at frame " +
          std::to_string(k) + " (" + format_number(t[k]) + ")");
  Channels c{.q = channel(log, "q", n)};
  if (c.q < 0) throw std::invalid_argument("compute_metrics: the log has no 'q' channel");
  c.error = channel(log, "error", n);
  c.q_ref = channel(log, "q_ref", n);
  c.tau = channel(log, "tau", n);
  return c;
}

RunMetrics run_metrics(const MetricsInput& in, const std::vector<double>& t, Reasons& why) {
  RunMetrics run;
  run.status = in.status;
  run.reason = in.reason;
  if (run.diverged())
    run.diverged_at = in.diverged_at;
  else
    add_reason(why, "run.diverged_at", "the run did not diverge");
  run.controller = in.controller;
  run.task = in.task_name;
  run.frames = t.size();
  run.final_time = t.back();
  run.duration = in.duration.value_or(t.back() - t.front());
  run.dt = in.dt.value_or(t.size() > 1 ? t[1] - t[0] : 0.0);
  return run;
}

/// An endpoint (reaching) controller's log: it has the spring equilibrium and no joint
/// reference.
bool endpoint_controlled(const StateLog& log) {
  const int e = log.find("equilibrium");
  return e >= 0 && log.info(e).width == 2;
}

constexpr const char* kNoJointReference =
    "the run has no joint reference: an endpoint (reaching) controller drives the tip to the "
    "target (the log has an 'equilibrium' channel and no 'q_ref')";

/// The joint error: the `error` channel, else q_ref − q.
TrackingError joint_error(const StateLog& log, const Channels& c, int n, Reasons& why) {
  const std::vector<double>& t = log.time();
  TrackingError e{.columns = joint_columns(n)};
  std::string reason;
  if (c.error >= 0) {
    e.stats = checked_statistics(t, log.raw(c.error), n, "channel 'error'", reason);
  } else if (c.q_ref >= 0) {
    const std::vector<double>& qr = log.raw(c.q_ref);
    const std::vector<double>& q = log.raw(c.q);
    std::vector<double> diff(qr.size());
    for (std::size_t i = 0; i < diff.size(); ++i)
      diff[i] = qr[i] - q[i];
    e.stats = checked_statistics(t, diff, n, "q_ref - q", reason);
  } else {
    reason = endpoint_controlled(log) ? kNoJointReference
                                      : "the log has neither an 'error' nor a 'q_ref' channel";
  }
  if (!e.stats) error_reasons(why, "joint_error", reason);
  return e;
}

/// The endpoint p_k = FK(q_k) of every frame, row-major frames×2, and the first frame where it
/// is not finite (frames when it always is).
struct EndpointPath {
  std::vector<double> p;
  std::size_t bad{0};
  Eigen::Vector2d at(std::size_t k) const { return {p[2 * k], p[2 * k + 1]}; }
};

EndpointPath endpoint_path(const ArmModel& arm, const StateLog& log, int ch_q) {
  const std::size_t frames = log.frames();
  EndpointPath path{.p = std::vector<double>(frames * 2)};
  for (std::size_t k = 0; k < frames; ++k) {
    const Eigen::Vector2d pk = endpoint_position(arm, log.at(ch_q, k));
    path.p[2 * k] = pk.x();
    path.p[2 * k + 1] = pk.y();
  }
  path.bad = first_non_finite(path.p, frames, 2);
  return path;
}

/// The endpoint error p(q_k) − p_r(t_k) against the task reference, else FK of q_ref.
TrackingError endpoint_error(const MetricsInput& in, const Channels& c, const EndpointPath& path,
                             Reasons& why) {
  const std::vector<double>& t = in.log.time();
  const std::size_t frames = t.size();
  const auto un = static_cast<std::size_t>(in.arm.dof());
  TrackingError e{.columns = {"x", "y"}};
  std::string reason;
  if (path.bad < frames) {
    reason = "the endpoint p(q) is not finite " + at_frame(t, path.bad);
  } else if (in.task != nullptr || c.q_ref >= 0) {
    std::vector<double> diff(frames * 2);
    const std::vector<double>* qr = c.q_ref >= 0 ? &in.log.raw(c.q_ref) : nullptr;
    for (std::size_t k = 0; k < frames; ++k) {
      const Eigen::Vector2d pr = in.task != nullptr
                                     ? in.task->sample(t[k]).p
                                     : endpoint_position(in.arm, Eigen::Map<const Eigen::VectorXd>(
                                                                     &(*qr)[k * un], in.arm.dof()));
      diff[2 * k] = path.p[2 * k] - pr.x();
      diff[2 * k + 1] = path.p[2 * k + 1] - pr.y();
    }
    e.stats = checked_statistics(t, diff, 2, in.task != nullptr ? "the task reference" : "p(q_ref)",
                                 reason);
    if (!e.stats) reason = "the endpoint error against " + reason;
  } else if (endpoint_controlled(in.log)) {
    reason = std::string(kNoJointReference) +
             "; no planned endpoint path either: the endpoint block measures against the target";
  } else {
    reason = "the task has no task-space reference and the log no 'q_ref' channel";
  }
  if (!e.stats) error_reasons(why, "endpoint_error", reason);
  return e;
}

/// Reaching figures against `target` with tolerance `tol` over a finite endpoint path.
void reaching(EndpointMetrics& ep, const std::vector<double>& t, const EndpointPath& path,
              const Eigen::Vector2d& target, double tol, Reasons& why) {
  const std::size_t frames = t.size();
  ep.target = target;
  ep.tolerance = tol;
  double min_error = std::numeric_limits<double>::infinity();
  std::optional<std::size_t> first;
  for (std::size_t k = 0; k < frames; ++k) {
    const double d = (path.at(k) - target).norm();
    min_error = std::min(min_error, d);
    if (!first && d <= tol) first = k;
  }
  ep.final_error = (path.at(frames - 1) - target).norm();
  ep.reached = *ep.final_error <= tol;
  ep.min_error = min_error;
  if (first)
    ep.first_time_within_tolerance = t[*first];
  else
    add_reason(
        why, "endpoint.first_time_within_tolerance",
        "the endpoint never came within the tolerance " + format_number(tol) + " m of the target");
  if (*ep.reached) {
    std::size_t k = frames - 1;
    while (k > 0 && (path.at(k - 1) - target).norm() <= tol)
      --k;
    ep.settle_time = t[k];
  } else {
    add_reason(why, "endpoint.settle_time",
               "the final endpoint is outside the tolerance " + format_number(tol) +
                   " m (final error " + format_number(*ep.final_error) + " m)");
  }
  const Eigen::Vector2d approach = target - path.at(0);
  if (approach.norm() > kMinApproachDistance) {
    // Overshoot: how far past the target along the start→target direction.
    const Eigen::Vector2d u = approach.normalized();
    double over = 0;
    for (std::size_t k = 0; k < frames; ++k)
      over = std::max(over, (path.at(k) - target).dot(u));
    ep.overshoot = over;
  } else {
    add_reason(why, "endpoint.overshoot", "the start is at the target: no approach direction");
  }
}

EndpointMetrics endpoint_metrics(const MetricsInput& in, const EndpointPath& path, Reasons& why) {
  const std::vector<double>& t = in.log.time();
  const std::size_t frames = t.size();
  EndpointMetrics ep;
  const std::string not_finite =
      path.bad < frames ? "the endpoint p(q) is not finite " + at_frame(t, path.bad) : "";
  if (path.bad == frames) {
    ep.start = path.at(0);
    ep.final = path.at(frames - 1);
  } else {
    add_reason(why, "endpoint.start", not_finite);
    add_reason(why, "endpoint.final", not_finite);
  }
  if (in.target && path.bad == frames) {
    reaching(ep, t, path, in.target->pos, in.target->tolerance.value_or(kDefaultTolerance), why);
    return ep;
  }
  const std::string r = path.bad < frames
                            ? not_finite
                            : "the task has no target (task " +
                                  (in.task_name.empty() ? std::string("?") : in.task_name) + ")";
  for (const char* key : {"target", "final_error", "tolerance", "reached",
                          "first_time_within_tolerance", "settle_time", "overshoot", "min_error"})
    add_reason(why, std::string("endpoint.") + key, r);
  return ep;
}

/// tau_max per joint (one value for all expanded); throws for a wrong count or a bound <= 0.
std::vector<double> per_joint_tau_max(const std::vector<double>& tau_max, int n) {
  const auto un = static_cast<std::size_t>(n);
  if (tau_max.empty()) return {};
  if (tau_max.size() != 1 && tau_max.size() != un)
    throw std::invalid_argument("compute_metrics: tau_max has " + std::to_string(tau_max.size()) +
                                " values but the arm has " + std::to_string(n) + " joints");
  for (double b : tau_max)
    if (!(b > 0) || !std::isfinite(b))
      throw std::invalid_argument("compute_metrics: tau_max must be > 0, got " + format_number(b));
  return tau_max.size() == 1 ? std::vector<double>(un, tau_max[0]) : tau_max;
}

/// Peak, RMS, ∫|τ|² dt and saturation of a finite tau channel; the reason when they overflow.
std::string torque_statistics(TorqueMetrics& tq, const std::vector<double>& t,
                              const std::vector<double>& tau, std::size_t un) {
  const std::size_t frames = t.size();
  std::vector<double> sat_at(tq.tau_max.size());
  for (std::size_t j = 0; j < sat_at.size(); ++j)
    sat_at[j] = tq.tau_max[j] - kSaturationRelTol * std::max(1.0, tq.tau_max[j]);
  tq.peak_abs_per_joint.assign(un, 0.0);
  tq.rms_per_joint.assign(un, 0.0);
  double sum_sq = 0, integral = 0, prev_sq = 0;
  std::size_t saturated = 0;
  for (std::size_t k = 0; k < frames; ++k) {
    double sq = 0;
    bool sat = false;
    for (std::size_t j = 0; j < un; ++j) {
      const double v = tau[k * un + j];
      sq += v * v;
      tq.rms_per_joint[j] += v * v;
      tq.peak_abs_per_joint[j] = std::max(tq.peak_abs_per_joint[j], std::abs(v));
      if (!sat_at.empty() && std::abs(v) >= sat_at[j]) sat = true;
    }
    sum_sq += sq;
    if (k > 0) integral += trapezoid_step(t, k - 1, prev_sq, sq);  // ∫|τ|² dt
    prev_sq = sq;
    if (sat) ++saturated;
  }
  const auto nf = static_cast<double>(frames);
  for (double& r : tq.rms_per_joint)
    r = std::sqrt(r / nf);
  tq.peak_abs = *std::max_element(tq.peak_abs_per_joint.begin(), tq.peak_abs_per_joint.end());
  tq.rms = std::sqrt(sum_sq / nf);
  tq.integral_squared = integral;
  tq.saturation_fraction = static_cast<double>(saturated) / nf;
  bool finite = std::isfinite(*tq.rms) && std::isfinite(integral);
  for (double v : tq.rms_per_joint)
    finite = finite && std::isfinite(v);
  if (finite) return {};
  tq.peak_abs.reset();
  tq.rms.reset();
  tq.integral_squared.reset();
  tq.saturation_fraction.reset();
  tq.peak_abs_per_joint.clear();
  tq.rms_per_joint.clear();
  return "channel 'tau' is too large: its statistics overflow";
}

TorqueMetrics torque_metrics(const MetricsInput& in, const Channels& c, Reasons& why) {
  const int n = in.arm.dof();
  const std::vector<double>& t = in.log.time();
  TorqueMetrics tq{.columns = joint_columns(n), .tau_max = per_joint_tau_max(in.tau_max, n)};
  std::string reason;
  if (c.tau < 0) {
    reason = "the log has no 'tau' channel";
  } else if (const std::size_t bad = first_non_finite(in.log.raw(c.tau), t.size(), n);
             bad < t.size()) {
    reason = "channel 'tau' is not finite " + at_frame(t, bad);
  } else {
    reason = torque_statistics(tq, t, in.log.raw(c.tau), static_cast<std::size_t>(n));
  }
  if (!reason.empty())
    for (const char* key : {"peak_abs", "rms", "integral_squared", "saturation_fraction"})
      add_reason(why, std::string("torque.") + key, reason);
  return tq;
}

/// Joint-limit contacts and time at a limit from the logged q (sample and hold).
LimitMetrics limit_metrics(const ArmModel& arm, const StateLog& log, int ch_q, Reasons& why) {
  const std::vector<double>& t = log.time();
  const std::vector<double>& q = log.raw(ch_q);
  const std::size_t frames = t.size();
  const auto un = static_cast<std::size_t>(arm.dof());
  LimitMetrics lim;
  if (const std::size_t bad = first_non_finite(q, frames, arm.dof()); bad < frames) {
    const std::string r = "channel 'q' is not finite " + at_frame(t, bad);
    add_reason(why, "limits.contacts", r);
    add_reason(why, "limits.time_at_limit", r);
    return lim;
  }
  lim.per_joint_contacts.assign(un, 0);
  std::vector<char> was(un, 0);
  double time_at = 0;
  int contacts = 0;
  for (std::size_t k = 0; k < frames; ++k) {
    bool any = false;
    for (std::size_t j = 0; j < un; ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      const double v = q[k * un + j];
      const bool at =
          v <= arm.q_min()[jj] + kLimitTolerance || v >= arm.q_max()[jj] - kLimitTolerance;
      if (at && !was[j]) {
        ++lim.per_joint_contacts[j];
        ++contacts;
      }
      was[j] = at;
      any = any || at;
    }
    if (any && k + 1 < frames) time_at += t[k + 1] - t[k];
  }
  lim.contacts = contacts;
  lim.time_at_limit = time_at;
  return lim;
}

IkMetrics ik_metrics(const std::optional<IkReferenceHealth>& ik, Reasons& why) {
  if (ik)
    return {.samples = ik->samples,
            .not_converged = ik->not_converged,
            .max_residual = ik->max_residual,
            .retried = ik->retried};
  add_reason(why, "ik.samples", "the joint reference was not converted by IK");
  add_reason(why, "ik.max_residual", "the joint reference was not converted by IK");
  return {};
}

/// Mean, nearest-rank p95 and max of the solve times (sorted in place).
void solve_time_statistics(MpcMetrics& mpc, std::vector<double>& times) {
  double sum = 0;
  for (double s : times)
    sum += s;
  mpc.solve_time_mean = sum / static_cast<double>(times.size());
  std::sort(times.begin(), times.end());
  // Nearest rank: the ⌈0.95·n⌉-th smallest value.
  const auto rank =
      static_cast<std::size_t>(std::ceil(kPercentile * static_cast<double>(times.size())));
  mpc.solve_time_p95 = times[std::max<std::size_t>(rank, 1) - 1];
  mpc.solve_time_max = times.back();
}

/// Reasons for the MPC figures that could not be computed, then non-finite ones nulled.
void mpc_reasons(MpcMetrics& mpc, bool have_times, bool have_violation, Reasons& why) {
  const std::string none = "no MPC solve was recorded";
  if (!have_times)
    for (const char* key : {"solve_time_mean", "solve_time_p95", "solve_time_max"})
      add_reason(why, std::string("mpc.") + key,
                 mpc.solves == 0 ? none : "the log has no 'mpc_solve_time' channel");
  if (!mpc.evaluations_mean)
    add_reason(why, "mpc.evaluations_mean",
               mpc.solves == 0 ? none : "the log has no 'mpc_evaluations' channel");
  if (!mpc.max_violation)
    add_reason(why, "mpc.max_violation",
               !have_violation   ? "hard limits are off: no limit violation was recorded"
               : mpc.solves == 0 ? none
                                 : "channel 'mpc_max_violation' is not finite");
  keep_finite(mpc.solve_time_mean, "mpc.solve_time_mean", why);
  keep_finite(mpc.solve_time_p95, "mpc.solve_time_p95", why);
  keep_finite(mpc.solve_time_max, "mpc.solve_time_max", why);
  keep_finite(mpc.evaluations_mean, "mpc.evaluations_mean", why);
}

/// MPC solver statistics over the frames with a solve; nullopt without an mpc_status channel.
std::optional<MpcMetrics> mpc_metrics(const StateLog& log, Reasons& why) {
  const int ch_status = channel(log, "mpc_status", 1);
  if (ch_status < 0) {
    add_reason(why, "mpc", "the run has no MPC solver (no 'mpc_status' channel)");
    return std::nullopt;
  }
  MpcMetrics mpc;
  const int ch_time = channel(log, "mpc_solve_time", 1);
  const int ch_eval = channel(log, "mpc_evaluations", 1);
  const int ch_fb = channel(log, "mpc_fallback", 1);
  const int ch_viol = channel(log, "mpc_max_violation", 1);
  const std::vector<double>& status = log.raw(ch_status);
  std::vector<double> times;
  times.reserve(log.frames());
  double evals = 0, violation = 0;
  bool violation_finite = true;
  for (std::size_t k = 0; k < log.frames(); ++k) {
    if (!std::isfinite(status[k]) || status[k] == 0) continue;  // no solve at this frame
    ++mpc.solves;
    ++mpc.status_counts[static_cast<int>(std::lround(status[k]))];
    if (ch_time >= 0) times.push_back(log.raw(ch_time)[k]);
    if (ch_eval >= 0) evals += log.raw(ch_eval)[k];
    if (ch_fb >= 0 && log.raw(ch_fb)[k] > 0.5) ++mpc.fallbacks;
    if (ch_viol >= 0) {
      const double v = log.raw(ch_viol)[k];
      if (!std::isfinite(v)) violation_finite = false;
      violation = std::max(violation, v);
    }
  }
  const bool have_times = !times.empty();
  if (have_times) solve_time_statistics(mpc, times);
  if (mpc.solves > 0 && ch_eval >= 0) mpc.evaluations_mean = evals / mpc.solves;
  if (ch_viol >= 0 && mpc.solves > 0 && violation_finite) mpc.max_violation = violation;
  mpc_reasons(mpc, have_times, ch_viol >= 0, why);
  return mpc;
}

/// Whether joint j of the frames k0.. of q (width n) sits within kPinnedLimitDistance of one limit
/// throughout; that limit's name and value.
std::optional<std::pair<const char*, double>> held_limit(const Link& link, const double* q,
                                                         std::size_t k0, std::size_t frames,
                                                         std::size_t n, std::size_t j) {
  bool at_min = true, at_max = true;
  for (std::size_t k = k0; k < frames; ++k) {
    const double v = q[k * n + j];
    at_min = at_min && std::abs(v - link.q_min) <= kPinnedLimitDistance;
    at_max = at_max && std::abs(v - link.q_max) <= kPinnedLimitDistance;
  }
  if (at_min) return std::pair{"lower", link.q_min};
  if (at_max) return std::pair{"upper", link.q_max};
  return std::nullopt;
}

/// The pinned rule (metrics.hpp): the reason naming the first pinned joint, or nullopt.
std::optional<std::string> pinned_reason(const MetricsInput& in, const Channels& c) {
  if (in.status == RunStatus::diverged || c.tau < 0) return std::nullopt;
  const std::size_t frames = in.log.frames(), n = static_cast<std::size_t>(in.arm.dof());
  const std::size_t window = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(kPinnedWindowFraction * static_cast<double>(frames))));
  const std::size_t k0 = frames - std::min(window, frames);
  const double* q = in.log.raw(c.q).data();
  const double* tau = in.log.raw(c.tau).data();
  const double bound = kPinnedTorqueFactor * gravity_torque_scale(in.arm);
  if (!(bound > 0)) return std::nullopt;  // a massless arm has no scale: never pinned
  for (std::size_t j = 0; j < n; ++j) {
    const auto limit = held_limit(in.arm.link(static_cast<int>(j)), q, k0, frames, n, j);
    if (!limit) continue;
    double least = std::numeric_limits<double>::infinity();
    for (std::size_t k = k0; k < frames; ++k)
      least = std::min(least, std::abs(tau[k * n + j]));
    if (!(least > bound)) continue;
    char text[256];
    std::snprintf(text, sizeof text,
                  "joint %zu is pinned at its %s limit (%.4g rad) over the last %.4g s with "
                  "|tau| >= %.4g N·m, above %g x the gravity torque scale sum(m g l) = %.4g N·m",
                  j + 1, limit->first, limit->second, in.log.time()[frames - 1] - in.log.time()[k0],
                  least, kPinnedTorqueFactor, gravity_torque_scale(in.arm));
    return std::string(text);
  }
  return std::nullopt;
}

}  // namespace

Metrics compute_metrics(const MetricsInput& in) {
  const int n = in.arm.dof();
  const Channels c = checked_channels(in.log, n);
  Metrics m;
  Reasons& why = m.unavailable;
  m.context = in.context;
  if (m.context.created_at.empty()) m.context.created_at = io::utc_timestamp_now();
  m.scenario_sha256 = sha256_hex(m.context.scenario_toml);
  m.run = run_metrics(in, in.log.time(), why);
  if (std::optional<std::string> pinned = pinned_reason(in, c)) {
    m.run.pinned = true;
    m.run.reason = std::move(*pinned);
  }
  m.joint_error = joint_error(in.log, c, n, why);
  const EndpointPath path = endpoint_path(in.arm, in.log, c.q);
  m.endpoint_error = endpoint_error(in, c, path, why);
  m.endpoint = endpoint_metrics(in, path, why);
  m.torque = torque_metrics(in, c, why);
  m.limits = limit_metrics(in.arm, in.log, c.q, why);
  m.ik = ik_metrics(in.ik, why);
  m.mpc = mpc_metrics(in.log, why);
  keep_finite(m.endpoint.min_error, "endpoint.min_error", why);
  keep_finite(m.ik.max_residual, "ik.max_residual", why);
  return m;
}

double gravity_torque_scale(const ArmModel& arm) {
  const double g = arm.gravity().norm() > 0 ? arm.gravity().norm() : 9.81;
  double scale = 0;
  for (const Link& link : arm.links())
    scale += link.mass * g * link.length;
  return scale;
}

std::string unavailable_reason(const Metrics& m, std::string_view path) {
  std::string_view p = path;
  while (!p.empty()) {
    for (const auto& [name, why] : m.unavailable)
      if (name == p) return why;
    const std::size_t dot = p.rfind('.');
    if (dot == std::string_view::npos) break;
    p = p.substr(0, dot);
  }
  return {};
}

}  // namespace skelarm::report
