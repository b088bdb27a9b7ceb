#include "report/metrics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <stdexcept>

#include "engine/model/kinematics.hpp"
#include "engine/io/metric_paths.hpp"
#include "engine/base/text.hpp"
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

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t secs = std::chrono::system_clock::to_time_t(now);
  const auto micros =
      std::chrono::duration_cast<std::chrono::microseconds>(now.time_since_epoch()).count() %
      1000000;
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  const std::size_t len = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char frac[16];
  std::snprintf(frac, sizeof frac, ".%06lld+00:00", static_cast<long long>(micros));
  return std::string(buf, len) + frac;
}

/// Null a non-finite value and say so (a guard: the blocks above already check their inputs).
void keep_finite(std::optional<double>& v, const char* path, Reasons& r) {
  if (v && !std::isfinite(*v)) {
    v.reset();
    add_reason(r, path, "the value is not finite");
  }
}

}  // namespace

MetricsInput metrics_input(const Scenario& s, const BuiltRun& built, const ControlledRun& run,
                           ReportContext context) {
  MetricsInput in{.log = run.log, .arm = built.plant};
  in.task = built.task.get();
  if (std::optional<TargetSpec> t = active_target(s)) in.target = ReachTarget{t->pos, t->tolerance};
  in.tau_max = torque_bound(s.controller);
  if (!uses_resolved_rate(s.task) && built.ik_health.samples > 0) in.ik = built.ik_health;
  in.status = run.status;
  in.reason = run.reason;
  in.diverged_at = run.diverged_at;
  in.controller = to_string(s.controller.type());
  in.task_name = to_string(s.task.type());
  in.duration = s.task.duration;
  in.dt = s.simulator.dt;
  if (context.scenario.empty()) context.scenario = s.name;
  in.context = std::move(context);
  return in;
}

Metrics compute_metrics(const MetricsInput& in) {
  const StateLog& log = in.log;
  const ArmModel& arm = in.arm;
  const int n = arm.dof();
  const std::vector<double>& t = log.time();
  const std::size_t frames = log.frames();
  if (frames == 0) throw std::invalid_argument("compute_metrics: the log has no frames");
  for (std::size_t k = 0; k < frames; ++k)
    if (!std::isfinite(t[k]) || (k > 0 && !(t[k] >= t[k - 1])))
      throw std::invalid_argument(
          "compute_metrics: the log's time is not finite and "
          "non-decreasing at frame " +
          std::to_string(k) + " (" + format_number(t[k]) + ")");
  const int ch_q = channel(log, "q", n);
  if (ch_q < 0) throw std::invalid_argument("compute_metrics: the log has no 'q' channel");
  const int ch_error = channel(log, "error", n);
  const int ch_qref = channel(log, "q_ref", n);
  const int ch_tau = channel(log, "tau", n);
  const std::vector<double>& q = log.raw(ch_q);
  const auto un = static_cast<std::size_t>(n);

  Metrics m;
  Reasons& why = m.unavailable;
  m.context = in.context;
  if (m.context.created_at.empty()) m.context.created_at = utc_now();
  m.scenario_sha256 = sha256_hex(m.context.scenario_toml);

  // --- run
  RunMetrics& run = m.run;
  run.status = in.status;
  run.reason = in.reason;
  if (run.diverged())
    run.diverged_at = in.diverged_at;
  else
    add_reason(why, "run.diverged_at", "the run did not diverge");
  run.controller = in.controller;
  run.task = in.task_name;
  run.frames = frames;
  run.final_time = t.back();
  run.duration = in.duration.value_or(t.back() - t.front());
  run.dt = in.dt.value_or(frames > 1 ? t[1] - t[0] : 0.0);

  // --- joint error: the `error` channel, else q_ref − q
  m.joint_error.columns = joint_columns(n);
  std::vector<double> buffer;
  std::string reason;
  if (ch_error >= 0) {
    m.joint_error.stats = checked_statistics(t, log.raw(ch_error), n, "channel 'error'", reason);
  } else if (ch_qref >= 0) {
    const std::vector<double>& qr = log.raw(ch_qref);
    buffer.resize(frames * un);
    for (std::size_t i = 0; i < buffer.size(); ++i)
      buffer[i] = qr[i] - q[i];
    m.joint_error.stats = checked_statistics(t, buffer, n, "q_ref - q", reason);
  } else {
    reason = "the log has neither an 'error' nor a 'q_ref' channel";
  }
  if (!m.joint_error.stats) error_reasons(why, "joint_error", reason);

  // --- endpoint positions p_k = FK(q_k)
  std::vector<double> p(frames * 2);
  for (std::size_t k = 0; k < frames; ++k) {
    const Eigen::Vector2d pk = endpoint_position(arm, log.at(ch_q, k));
    p[2 * k] = pk.x();
    p[2 * k + 1] = pk.y();
  }
  const std::size_t bad_p = first_non_finite(p, frames, 2);
  const auto pos = [&](std::size_t k) { return Eigen::Vector2d(p[2 * k], p[2 * k + 1]); };

  // --- endpoint error p(q_k) − p_r(t_k)
  m.endpoint_error.columns = {"x", "y"};
  reason.clear();
  if (bad_p < frames) {
    reason = "the endpoint p(q) is not finite " + at_frame(t, bad_p);
  } else if (in.task != nullptr || ch_qref >= 0) {
    buffer.resize(frames * 2);
    const std::vector<double>* qr = ch_qref >= 0 ? &log.raw(ch_qref) : nullptr;
    for (std::size_t k = 0; k < frames; ++k) {
      const Eigen::Vector2d pr =
          in.task != nullptr
              ? in.task->sample(t[k]).p
              : endpoint_position(arm, Eigen::Map<const Eigen::VectorXd>(&(*qr)[k * un], n));
      buffer[2 * k] = p[2 * k] - pr.x();
      buffer[2 * k + 1] = p[2 * k + 1] - pr.y();
    }
    m.endpoint_error.stats = checked_statistics(
        t, buffer, 2, in.task != nullptr ? "the task reference" : "p(q_ref)", reason);
    if (!m.endpoint_error.stats) reason = "the endpoint error against " + reason;
  } else {
    reason = "the task has no task-space reference and the log no 'q_ref' channel";
  }
  if (!m.endpoint_error.stats) error_reasons(why, "endpoint_error", reason);

  // --- reaching
  EndpointMetrics& ep = m.endpoint;
  if (bad_p == frames) {
    ep.start = pos(0);
    ep.final = pos(frames - 1);
  } else {
    const std::string r = "the endpoint p(q) is not finite " + at_frame(t, bad_p);
    add_reason(why, "endpoint.start", r);
    add_reason(why, "endpoint.final", r);
  }
  if (in.target && bad_p == frames) {
    const Eigen::Vector2d target = in.target->pos;
    const double tol = in.target->tolerance.value_or(kDefaultTolerance);
    ep.target = target;
    ep.tolerance = tol;
    double min_error = std::numeric_limits<double>::infinity();
    std::optional<std::size_t> first;
    for (std::size_t k = 0; k < frames; ++k) {
      const double d = (pos(k) - target).norm();
      min_error = std::min(min_error, d);
      if (!first && d <= tol) first = k;
    }
    ep.final_error = (pos(frames - 1) - target).norm();
    ep.reached = *ep.final_error <= tol;
    ep.min_error = min_error;
    if (first)
      ep.first_time_within_tolerance = t[*first];
    else
      add_reason(why, "endpoint.first_time_within_tolerance",
                 "the endpoint never came within the tolerance " + format_number(tol) +
                     " m of the target");
    if (*ep.reached) {
      std::size_t k = frames - 1;
      while (k > 0 && (pos(k - 1) - target).norm() <= tol)
        --k;
      ep.settle_time = t[k];
    } else {
      add_reason(why, "endpoint.settle_time",
                 "the final endpoint is outside the tolerance " + format_number(tol) +
                     " m (final error " + format_number(*ep.final_error) + " m)");
    }
    const Eigen::Vector2d approach = target - pos(0);
    if (approach.norm() > kMinApproachDistance) {
      // Overshoot: how far past the target along the start→target direction.
      const Eigen::Vector2d u = approach.normalized();
      double over = 0;
      for (std::size_t k = 0; k < frames; ++k)
        over = std::max(over, (pos(k) - target).dot(u));
      ep.overshoot = over;
    } else {
      add_reason(why, "endpoint.overshoot", "the start is at the target: no approach direction");
    }
  } else {
    const std::string r = bad_p < frames
                              ? "the endpoint p(q) is not finite " + at_frame(t, bad_p)
                              : "the task has no target (task " +
                                    (in.task_name.empty() ? std::string("?") : in.task_name) + ")";
    for (const char* key : {"target", "final_error", "tolerance", "reached",
                            "first_time_within_tolerance", "settle_time", "overshoot", "min_error"})
      add_reason(why, std::string("endpoint.") + key, r);
  }

  // --- torque
  TorqueMetrics& tq = m.torque;
  tq.columns = joint_columns(n);
  if (!in.tau_max.empty()) {
    if (in.tau_max.size() != 1 && in.tau_max.size() != un)
      throw std::invalid_argument("compute_metrics: tau_max has " +
                                  std::to_string(in.tau_max.size()) + " values but the arm has " +
                                  std::to_string(n) + " joints");
    for (double b : in.tau_max)
      if (!(b > 0) || !std::isfinite(b))
        throw std::invalid_argument("compute_metrics: tau_max must be > 0, got " +
                                    format_number(b));
    tq.tau_max = in.tau_max.size() == 1 ? std::vector<double>(un, in.tau_max[0]) : in.tau_max;
  }
  reason.clear();
  if (ch_tau < 0) {
    reason = "the log has no 'tau' channel";
  } else {
    const std::vector<double>& tau = log.raw(ch_tau);
    const std::size_t bad = first_non_finite(tau, frames, n);
    if (bad < frames) {
      reason = "channel 'tau' is not finite " + at_frame(t, bad);
    } else {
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
      if (!finite) {
        reason = "channel 'tau' is too large: its statistics overflow";
        tq.peak_abs.reset();
        tq.rms.reset();
        tq.integral_squared.reset();
        tq.saturation_fraction.reset();
        tq.peak_abs_per_joint.clear();
        tq.rms_per_joint.clear();
      }
    }
  }
  if (!reason.empty())
    for (const char* key : {"peak_abs", "rms", "integral_squared", "saturation_fraction"})
      add_reason(why, std::string("torque.") + key, reason);

  // --- joint limits
  LimitMetrics& lim = m.limits;
  {
    const std::size_t bad = first_non_finite(q, frames, n);
    if (bad < frames) {
      const std::string r = "channel 'q' is not finite " + at_frame(t, bad);
      add_reason(why, "limits.contacts", r);
      add_reason(why, "limits.time_at_limit", r);
    } else {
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
    }
  }

  // --- IK health
  if (in.ik) {
    m.ik.samples = in.ik->samples;
    m.ik.not_converged = in.ik->not_converged;
    m.ik.max_residual = in.ik->max_residual;
  } else {
    add_reason(why, "ik.samples", "the joint reference was not converted by IK");
    add_reason(why, "ik.max_residual", "the joint reference was not converted by IK");
  }

  // --- MPC solver statistics
  const int ch_status = channel(log, "mpc_status", 1);
  if (ch_status >= 0) {
    MpcMetrics mpc;
    const int ch_time = channel(log, "mpc_solve_time", 1);
    const int ch_eval = channel(log, "mpc_evaluations", 1);
    const int ch_fb = channel(log, "mpc_fallback", 1);
    const int ch_viol = channel(log, "mpc_max_violation", 1);
    const std::vector<double>& status = log.raw(ch_status);
    std::vector<double> times;
    times.reserve(frames);
    double evals = 0, violation = 0;
    bool violation_finite = true;
    for (std::size_t k = 0; k < frames; ++k) {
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
    if (!times.empty()) {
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
    } else {
      const std::string r =
          mpc.solves == 0 ? "no MPC solve was recorded" : "the log has no 'mpc_solve_time' channel";
      for (const char* key : {"solve_time_mean", "solve_time_p95", "solve_time_max"})
        add_reason(why, std::string("mpc.") + key, r);
    }
    if (mpc.solves > 0 && ch_eval >= 0)
      mpc.evaluations_mean = evals / mpc.solves;
    else
      add_reason(why, "mpc.evaluations_mean",
                 mpc.solves == 0 ? "no MPC solve was recorded"
                                 : "the log has no 'mpc_evaluations' channel");
    if (ch_viol >= 0 && mpc.solves > 0 && violation_finite)
      mpc.max_violation = violation;
    else
      add_reason(why, "mpc.max_violation",
                 ch_viol < 0       ? "hard limits are off: no limit violation was recorded"
                 : mpc.solves == 0 ? "no MPC solve was recorded"
                                   : "channel 'mpc_max_violation' is not finite");
    keep_finite(mpc.solve_time_mean, "mpc.solve_time_mean", why);
    keep_finite(mpc.solve_time_p95, "mpc.solve_time_p95", why);
    keep_finite(mpc.solve_time_max, "mpc.solve_time_max", why);
    keep_finite(mpc.evaluations_mean, "mpc.evaluations_mean", why);
    m.mpc = std::move(mpc);
  } else {
    add_reason(why, "mpc", "the run has no MPC solver (no 'mpc_status' channel)");
  }

  keep_finite(m.endpoint.min_error, "endpoint.min_error", why);
  keep_finite(m.ik.max_residual, "ik.max_residual", why);
  return m;
}

namespace {

std::optional<MetricValue> num(const std::optional<double>& v) {
  if (!v) return std::nullopt;
  return MetricValue{*v};
}
std::optional<MetricValue> num(const std::optional<int>& v) {
  if (!v) return std::nullopt;
  return MetricValue{static_cast<double>(*v)};
}

std::optional<MetricValue> error_value(const TrackingError& e, std::string_view key) {
  if (!e.stats) return std::nullopt;
  const ErrorStatistics& s = *e.stats;
  if (key == "rms_norm") return MetricValue{s.rms_norm};
  if (key == "max_norm") return MetricValue{s.max_norm};
  if (key == "mean_norm") return MetricValue{s.mean_norm};
  if (key == "final_norm") return MetricValue{s.final_norm};
  return std::nullopt;
}

}  // namespace

std::optional<MetricValue> metric_value(const Metrics& m, std::string_view path) {
  if (find_metric(path) == nullptr) {
    std::string known;
    for (const MetricPath& k : known_metrics())
      known += (known.empty() ? "" : ", ") + std::string(k.name);
    throw std::invalid_argument("unknown metric '" + std::string(path) + "' (known: " + known +
                                ")");
  }
  const std::size_t dot = path.find('.');
  const std::string_view group = path.substr(0, dot), key = path.substr(dot + 1);
  if (group == "joint_error") return error_value(m.joint_error, key);
  if (group == "endpoint_error") return error_value(m.endpoint_error, key);
  if (group == "endpoint") {
    const EndpointMetrics& e = m.endpoint;
    if (key == "final_error") return num(e.final_error);
    if (key == "reached") return e.reached ? std::optional<MetricValue>(*e.reached) : std::nullopt;
    if (key == "first_time_within_tolerance") return num(e.first_time_within_tolerance);
    if (key == "settle_time") return num(e.settle_time);
    if (key == "overshoot") return num(e.overshoot);
  }
  if (group == "torque") {
    if (key == "peak_abs") return num(m.torque.peak_abs);
    if (key == "rms") return num(m.torque.rms);
    if (key == "integral_squared") return num(m.torque.integral_squared);
    if (key == "saturation_fraction") return num(m.torque.saturation_fraction);
  }
  if (group == "limits") {
    if (key == "contacts") return num(m.limits.contacts);
    if (key == "time_at_limit") return num(m.limits.time_at_limit);
  }
  if (group == "ik") {
    if (key == "not_converged") return MetricValue{static_cast<double>(m.ik.not_converged)};
    if (key == "max_residual") return num(m.ik.max_residual);
  }
  if (group == "mpc") {
    if (!m.mpc) return std::nullopt;
    if (key == "solve_time_mean") return num(m.mpc->solve_time_mean);
    if (key == "solve_time_p95") return num(m.mpc->solve_time_p95);
    if (key == "solve_time_max") return num(m.mpc->solve_time_max);
    if (key == "fallbacks") return MetricValue{static_cast<double>(m.mpc->fallbacks)};
  }
  if (group == "run" && key == "diverged") return MetricValue{m.run.diverged()};
  // known_metrics() and this lookup must list the same paths (a test checks every one).
  throw std::logic_error("metric_value: no lookup for known metric '" + std::string(path) + "'");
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
