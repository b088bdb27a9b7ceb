// compute_metrics on synthetic logs whose figures are known in closed form: constant and
// ramp errors, reaching paths with overshoot, torque bounds, limit contacts, MPC statistics,
// missing and non-finite channels.
#include "report/metrics.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/base/text.hpp"
#include "engine/plan/trajectory.hpp"
#include "report/metric_catalogue.hpp"
#include "report/metrics_json.hpp"
#include "test_support.hpp"

using namespace skelarm;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// Sums of a few hundred equal terms: a handful of ulps of relative rounding.
constexpr double kRoundoff = 1e-13;
// Endpoint positions through forward kinematics of analytic IK: cos/sin/acos round-off.
constexpr double kFkRoundoff = 1e-12;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A log with q (and optionally error / q_ref / tau) for `frames` frames at times k·h.
struct LogBuilder {
  StateLog log;
  int q, error{-1}, q_ref{-1}, tau{-1};
  explicit LogBuilder(int n, bool with_error = true, bool with_qref = false, bool with_tau = true) {
    q = log.add_channel({"q", n, "rad", "", joint_columns(n)});
    if (with_tau) tau = log.add_channel({"tau", n, "N*m", "", joint_columns(n)});
    if (with_qref) q_ref = log.add_channel({"q_ref", n, "rad", "", joint_columns(n)});
    if (with_error) error = log.add_channel({"error", n, "rad", "", joint_columns(n)});
  }
};

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double d : v)
    x[i++] = d;
  return x;
}

/// Elbow-down analytic IK of a two-link arm with base 0 (independent of engine/ik).
Eigen::VectorXd two_link_ik(const ArmModel& arm, const Eigen::Vector2d& p) {
  const double l1 = arm.link(0).length, l2 = arm.link(1).length;
  const double c2 = (p.squaredNorm() - l1 * l1 - l2 * l2) / (2 * l1 * l2);
  const double q2 = std::acos(c2);
  const double q1 =
      std::atan2(p.y(), p.x()) - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
  return vec({q1, q2});
}

report::Metrics metrics_of(const StateLog& log, const ArmModel& arm,
                           const TaskReference* task = nullptr,
                           std::optional<report::ReachTarget> target = std::nullopt,
                           std::vector<double> tau_max = {}) {
  report::MetricsInput in{.log = log, .arm = arm};
  in.task = task;
  in.target = target;
  in.tau_max = std::move(tau_max);
  in.context.created_at = "2026-01-01T00:00:00+00:00";
  return report::compute_metrics(in);
}

}  // namespace

TEST_CASE("a constant joint error has rms = max = mean = final", "[metrics]") {
  const ArmModel arm = default_two_link_arm();
  LogBuilder b(2);
  const Eigen::VectorXd e = vec({3e-3, -4e-3});  // |e| = 5e-3
  constexpr int kFrames = 301;
  constexpr double kH = 0.01;
  for (int k = 0; k < kFrames; ++k) {
    b.log.begin_frame(k * kH);
    b.log.set(b.q, vec({0.3, 0.9}));
    b.log.set(b.error, e);
  }
  const report::Metrics m = metrics_of(b.log, arm);
  REQUIRE(m.joint_error.stats.has_value());
  const report::ErrorStatistics& s = *m.joint_error.stats;
  for (double v : {s.rms_norm, s.max_norm, s.mean_norm, s.final_norm})
    CHECK_THAT(v, WithinRel(5e-3, kRoundoff));
  CHECK_THAT(s.rms[0], WithinRel(3e-3, kRoundoff));
  CHECK_THAT(s.rms[1], WithinRel(4e-3, kRoundoff));
  CHECK(s.max_abs == std::vector<double>{3e-3, 4e-3});
  const double T = (kFrames - 1) * kH;
  CHECK_THAT(s.iae, WithinRel(5e-3 * T, kRoundoff));
  CHECK_THAT(s.ise, WithinRel(25e-6 * T, kRoundoff));
  CHECK_THAT(s.itae, WithinRel(5e-3 * T * T / 2, kRoundoff));  // t|e| is linear: exact
  CHECK(m.joint_error.columns == std::vector<std::string>{"j1", "j2"});
}

TEST_CASE("a linear error ramp gives the analytic IAE, ISE and ITAE", "[metrics]") {
  // |e(t)| = a·t on [0, T] sampled every h. The trapezoid rule is exact for the linear IAE;
  // for the quadratics a²t² (ISE) and a·t² (ITAE) its error is exactly (T·h²/12)·f'' with
  // f'' constant, so the sums equal the integrals plus that term.
  const ArmModel arm = default_two_link_arm();
  constexpr double a = 0.25, h = 0.004;
  constexpr int kFrames = 501;
  const double T = (kFrames - 1) * h;
  const Eigen::VectorXd dir = vec({0.6, 0.8});  // unit: |e| = a·t

  auto check = [&](const report::ErrorStatistics& s) {
    CHECK_THAT(s.iae, WithinRel(a * T * T / 2, kRoundoff));
    CHECK_THAT(s.ise, WithinRel(a * a * (T * T * T / 3 + T * h * h / 6), kRoundoff));
    CHECK_THAT(s.itae, WithinRel(a * (T * T * T / 3 + T * h * h / 6), kRoundoff));
    // And within the trapezoid's error bound of the exact integrals.
    CHECK_THAT(s.ise, WithinAbs(a * a * T * T * T / 3, a * a * T * h * h / 6 * (1 + 1e-9)));
    CHECK_THAT(s.final_norm, WithinRel(a * T, kRoundoff));
    CHECK_THAT(s.max_norm, WithinRel(a * T, kRoundoff));
    CHECK_THAT(s.mean_norm, WithinRel(a * T / 2, kRoundoff));
    // sqrt(mean (a t_k)²) = a h sqrt((N−1)(2N−1)/6).
    const double n = kFrames;
    CHECK_THAT(s.rms_norm, WithinRel(a * h * std::sqrt((n - 1) * (2 * n - 1) / 6), kRoundoff));
  };

  SECTION("from the error channel") {
    LogBuilder b(2);
    for (int k = 0; k < kFrames; ++k) {
      b.log.begin_frame(k * h);
      b.log.set(b.q, vec({0.3, 0.9}));
      b.log.set(b.error, Eigen::VectorXd(a * (k * h) * dir));
    }
    const report::Metrics m = metrics_of(b.log, arm);
    REQUIRE(m.joint_error.stats.has_value());
    check(*m.joint_error.stats);
  }
  SECTION("as q_ref - q when the log has no error channel") {
    LogBuilder b(2, false, true);
    for (int k = 0; k < kFrames; ++k) {
      b.log.begin_frame(k * h);
      const Eigen::VectorXd q = vec({0.3, 0.9});
      b.log.set(b.q, q);
      b.log.set(b.q_ref, Eigen::VectorXd(q + a * (k * h) * dir));
    }
    const report::Metrics m = metrics_of(b.log, arm);
    REQUIRE(m.joint_error.stats.has_value());
    // q_ref − q loses the low bits of 0.3 and 0.9: a few 1e-16 rad absolute on each sample.
    const report::ErrorStatistics& s = *m.joint_error.stats;
    CHECK_THAT(s.iae, WithinRel(a * T * T / 2, 1e-12));
    CHECK_THAT(s.final_norm, WithinRel(a * T, 1e-12));
  }
}

TEST_CASE("reaching: first time, settle time, overshoot and minimum error", "[metrics]") {
  const ArmModel arm = default_two_link_arm();
  const Eigen::Vector2d start(1.2, 0.6), target(0.9, 0.9);
  const double dist = (target - start).norm();
  constexpr double kTol = 0.05;  // within when |s − 1|·dist <= 0.05, i.e. |s − 1| <= 0.118
  // Progress s along start→target per frame: in at 0.95, out at 1.3, back in from 1.05.
  const std::vector<double> s_path = {0.0, 0.5, 0.95, 1.1, 1.3, 1.05, 1.0, 1.0};
  constexpr double h = 0.1;

  auto make = [&](const std::vector<double>& path) {
    LogBuilder b(2);
    for (std::size_t k = 0; k < path.size(); ++k) {
      b.log.begin_frame(static_cast<double>(k) * h);
      b.log.set(b.q, two_link_ik(arm, start + path[k] * (target - start)));
      b.log.set(b.error, vec({0, 0}));
    }
    return b;
  };

  SECTION("reached after leaving the tolerance once") {
    const LogBuilder b = make(s_path);
    const report::Metrics m = metrics_of(b.log, arm, nullptr, report::ReachTarget{target, kTol});
    const report::EndpointMetrics& e = m.endpoint;
    REQUIRE(e.start.has_value());
    CHECK_THAT((*e.start - start).norm(), WithinAbs(0, kFkRoundoff));
    CHECK_THAT((*e.final - target).norm(), WithinAbs(0, kFkRoundoff));
    CHECK(e.reached == true);
    CHECK_THAT(*e.final_error, WithinAbs(0, kFkRoundoff));
    CHECK_THAT(*e.min_error, WithinAbs(0, kFkRoundoff));
    CHECK_THAT(*e.first_time_within_tolerance, WithinAbs(2 * h, 1e-15));
    CHECK_THAT(*e.settle_time, WithinAbs(5 * h, 1e-15));
    CHECK_THAT(*e.overshoot, WithinAbs(0.3 * dist, kFkRoundoff));
    CHECK(*e.tolerance == kTol);
    // No task reference and no q_ref: the endpoint error cannot be formed.
    CHECK_FALSE(m.endpoint_error.stats.has_value());
    CHECK(report::unavailable_reason(m, "endpoint_error.rms_norm") ==
          "the task has no task-space reference and the log no 'q_ref' channel");
  }
  SECTION("ending outside the tolerance: no settle time") {
    std::vector<double> path = s_path;
    path.back() = 1.25;  // 0.106 m past the target
    const LogBuilder b = make(path);
    const report::Metrics m = metrics_of(b.log, arm, nullptr, report::ReachTarget{target, kTol});
    CHECK(m.endpoint.reached == false);
    CHECK_FALSE(m.endpoint.settle_time.has_value());
    CHECK_THAT(*m.endpoint.final_error, WithinRel(0.25 * dist, kFkRoundoff));
    CHECK(report::unavailable_reason(m, "endpoint.settle_time") ==
          "the final endpoint is outside the tolerance 0.05 m (final error " +
              format_number(*m.endpoint.final_error) + " m)");
    CHECK_THAT(*m.endpoint.first_time_within_tolerance, WithinAbs(2 * h, 1e-15));
  }
  SECTION("never within the tolerance, default tolerance 0.02 m") {
    const LogBuilder b = make({0.0, 0.3, 0.6, 0.9});  // ends 0.042 m short
    const report::Metrics m = metrics_of(b.log, arm, nullptr, report::ReachTarget{target, {}});
    CHECK(m.endpoint.tolerance == report::kDefaultTolerance);
    CHECK_FALSE(m.endpoint.first_time_within_tolerance.has_value());
    CHECK(report::unavailable_reason(m, "endpoint.first_time_within_tolerance") ==
          "the endpoint never came within the tolerance 0.02 m of the target");
    CHECK_THAT(*m.endpoint.overshoot, WithinAbs(0, 1e-15));  // never past the target
  }
  SECTION("no target: every reaching figure null with the reason") {
    const LogBuilder b = make(s_path);
    report::MetricsInput in{.log = b.log, .arm = arm};
    in.task_name = "periodic_curve";
    const report::Metrics m = report::compute_metrics(in);
    CHECK(m.endpoint.start.has_value());
    CHECK_FALSE(m.endpoint.reached.has_value());
    CHECK(report::unavailable_reason(m, "endpoint.reached") ==
          "the task has no target (task periodic_curve)");
  }
}

TEST_CASE("the endpoint error follows the task reference, or FK of q_ref", "[metrics]") {
  const ArmModel arm = default_two_link_arm();
  const Eigen::Vector2d start(1.2, 0.6), target(0.9, 0.9);
  const PointToPointTaskReference task(start, target, 1.0, Schedule::minimum_jerk);
  const Eigen::Vector2d offset(3e-3, -4e-3);  // the tip runs 5 mm off the reference
  LogBuilder b(2, true, true);
  for (int k = 0; k <= 50; ++k) {
    const double t = k * 0.02;
    b.log.begin_frame(t);
    const Eigen::Vector2d pr = task.sample(t).p;
    b.log.set(b.q, two_link_ik(arm, pr + offset));
    b.log.set(b.q_ref, two_link_ik(arm, pr));
    b.log.set(b.error, vec({0, 0}));
  }
  for (const TaskReference* ref :
       {static_cast<const TaskReference*>(&task), static_cast<const TaskReference*>(nullptr)}) {
    INFO((ref ? "task reference" : "FK of q_ref"));
    const report::Metrics m = metrics_of(b.log, arm, ref);
    REQUIRE(m.endpoint_error.stats.has_value());
    const report::ErrorStatistics& s = *m.endpoint_error.stats;
    CHECK_THAT(s.rms_norm, WithinRel(5e-3, 1e-9));
    CHECK_THAT(s.max_norm, WithinRel(5e-3, 1e-9));
    CHECK_THAT(s.rms[0], WithinRel(3e-3, 1e-9));
    CHECK_THAT(s.max_abs[1], WithinRel(4e-3, 1e-9));
    CHECK(m.endpoint_error.columns == std::vector<std::string>{"x", "y"});
  }
}

TEST_CASE("torque peak, RMS, integral and saturation", "[metrics]") {
  const ArmModel arm = default_two_link_arm();
  LogBuilder b(2);
  const std::vector<double> times = {0.0, 0.1, 0.3};
  const std::vector<Eigen::VectorXd> tau = {vec({1, 0}), vec({-3, 4}), vec({2, 0})};
  for (std::size_t k = 0; k < times.size(); ++k) {
    b.log.begin_frame(times[k]);
    b.log.set(b.q, vec({0.1, 0.2}));
    b.log.set(b.tau, tau[k]);
    b.log.set(b.error, vec({0, 0}));
  }
  const report::Metrics m = metrics_of(b.log, arm);
  const report::TorqueMetrics& t = m.torque;
  CHECK(t.peak_abs == 4.0);
  CHECK(t.peak_abs_per_joint == std::vector<double>{3, 4});
  CHECK_THAT(t.rms_per_joint[0], WithinRel(std::sqrt(14.0 / 3), kRoundoff));
  CHECK_THAT(t.rms_per_joint[1], WithinRel(std::sqrt(16.0 / 3), kRoundoff));
  CHECK_THAT(*t.rms, WithinRel(std::sqrt(10.0), kRoundoff));  // |τ|² = 1, 25, 4
  // Trapezoid: 0.1·(1 + 25)/2 + 0.2·(25 + 4)/2.
  CHECK_THAT(*t.integral_squared, WithinRel(4.2, kRoundoff));
  CHECK(t.saturation_fraction == 0.0);  // unbounded
  CHECK(t.tau_max.empty());

  CHECK(metrics_of(b.log, arm, nullptr, {}, {3, 5}).torque.saturation_fraction == 1.0 / 3);
  CHECK(metrics_of(b.log, arm, nullptr, {}, {4}).torque.saturation_fraction == 1.0 / 3);
  CHECK(metrics_of(b.log, arm, nullptr, {}, {0.5}).torque.saturation_fraction == 1.0);
  CHECK(metrics_of(b.log, arm, nullptr, {}, {4}).torque.tau_max == std::vector<double>{4, 4});
  CHECK_THROWS_WITH(metrics_of(b.log, arm, nullptr, {}, {1, 2, 3}),
                    "compute_metrics: tau_max has 3 values but the arm has 2 joints");
  CHECK_THROWS_WITH(metrics_of(b.log, arm, nullptr, {}, {-1}),
                    "compute_metrics: tau_max must be > 0, got -1");
}

TEST_CASE("joint-limit contacts count transitions into a limit", "[metrics]") {
  std::vector<Link> links(2);
  for (Link& l : links) {
    l.q_min = -1.0;
    l.q_max = 1.0;
  }
  const ArmModel arm(0.0, links);
  LogBuilder b(2);
  // j1 reaches +1 at frames 1–2 and again at 4; j2 starts on −1 and leaves.
  const std::vector<Eigen::VectorXd> q = {vec({0, -1}), vec({1, 0}), vec({1, 0}), vec({0.5, 0}),
                                          vec({1, 0.2})};
  for (std::size_t k = 0; k < q.size(); ++k) {
    b.log.begin_frame(0.1 * static_cast<double>(k));
    b.log.set(b.q, q[k]);
    b.log.set(b.error, vec({0, 0}));
  }
  const report::Metrics m = metrics_of(b.log, arm);
  CHECK(m.limits.contacts == 3);
  CHECK(m.limits.per_joint_contacts == std::vector<int>{2, 1});
  // Frames 0, 1, 2 hold a contact for the following 0.1 s step; frame 4 is the last.
  CHECK_THAT(*m.limits.time_at_limit, WithinRel(0.3, kRoundoff));
}

TEST_CASE("MPC solver statistics from the mpc_* channels", "[metrics]") {
  const ArmModel arm = default_two_link_arm();
  LogBuilder b(2);
  const int st = b.log.add_channel({"mpc_solve_time", 0, "s", "", {}});
  const int ev = b.log.add_channel({"mpc_evaluations", 0, "1", "", {}});
  const int code = b.log.add_channel({"mpc_status", 0, "1", "", {}});
  const int fb = b.log.add_channel({"mpc_fallback", 0, "1", "", {}});
  // Frame 0 records no solve (status 0); frames 1..20 solve in 1..20 ms.
  for (int k = 0; k <= 20; ++k) {
    b.log.begin_frame(0.05 * k);
    b.log.set(b.q, vec({0.1, 0.2}));
    b.log.set(b.error, vec({0, 0}));
    b.log.set(st, k * 1e-3);
    b.log.set(ev, k == 0 ? 0.0 : 10.0 + (k % 2));
    b.log.set(code, k == 0 ? 0.0 : k == 7 ? -4.0 : k == 9 ? 5.0 : 4.0);
    b.log.set(fb, k == 7 ? 1.0 : 0.0);
  }
  const report::Metrics m = metrics_of(b.log, arm);
  REQUIRE(m.mpc.has_value());
  const report::MpcMetrics& p = *m.mpc;
  CHECK(p.solves == 20);
  CHECK_THAT(*p.solve_time_mean, WithinRel(10.5e-3, kRoundoff));
  CHECK(*p.solve_time_p95 == 19 * 1e-3);  // nearest rank ⌈0.95·20⌉ = 19
  CHECK(*p.solve_time_max == 20 * 1e-3);
  CHECK_THAT(*p.evaluations_mean, WithinRel(10.5, kRoundoff));
  CHECK(p.status_counts == std::map<int, int>{{-4, 1}, {4, 18}, {5, 1}});
  CHECK(p.fallbacks == 1);
  CHECK_FALSE(p.max_violation.has_value());
  CHECK(report::unavailable_reason(m, "mpc.max_violation") ==
        "hard limits are off: no limit violation was recorded");
  const auto j = report::to_json(m, {});
  CHECK(j["mpc"]["status_counts"] == nlohmann::ordered_json{{"-4", 1}, {"4", 18}, {"5", 1}});
  CHECK(*report::metric_value(m, "mpc.solve_time_p95") == report::MetricValue{19 * 1e-3});
}

TEST_CASE("a non-finite channel makes its metrics null with a reason, never NaN", "[metrics]") {
  const ArmModel arm = default_two_link_arm();
  LogBuilder b(2);
  for (int k = 0; k < 10; ++k) {
    b.log.begin_frame(0.01 * k);
    b.log.set(b.q, vec({0.1, 0.2}));
    b.log.set(b.error, vec({1e-3, k == 5 ? kNaN : 0.0}));
    // A run that diverged on a non-finite torque records that torque in its last frame.
    b.log.set(b.tau, vec({1, k == 9 ? std::numeric_limits<double>::infinity() : 0.0}));
  }
  const report::Metrics m = metrics_of(b.log, arm);
  CHECK_FALSE(m.joint_error.stats.has_value());
  CHECK(report::unavailable_reason(m, "joint_error.rms_norm") ==
        "channel 'error' is not finite at frame 5 (t = 0.05 s)");
  CHECK_FALSE(m.torque.peak_abs.has_value());
  CHECK(report::unavailable_reason(m, "torque.integral_squared") ==
        "channel 'tau' is not finite at frame 9 (t = 0.09 s)");
  CHECK_FALSE(report::metric_value(m, "joint_error.max_norm").has_value());

  const auto j = report::to_json(m, {});
  const std::string text = j.dump(2);
  for (const char* bad : {"nan", "NaN", "inf", "Infinity"})
    CHECK(text.find(bad) == std::string::npos);
  CHECK(j["joint_error"]["rms_norm"].is_null());
  CHECK(j["joint_error"]["per_joint"]["rms"].is_null());
  CHECK(j["torque"]["peak_abs"].is_null());
  CHECK(j["unavailable"]["joint_error.final_norm"] ==
        "channel 'error' is not finite at frame 5 (t = 0.05 s)");
  CHECK(j["unavailable"]["torque.rms"] == "channel 'tau' is not finite at frame 9 (t = 0.09 s)");
  // Every null leaf under the metric blocks has a reason under its own path or its block's.
  for (const char* block : {"joint_error", "endpoint_error", "endpoint", "torque", "limits", "ik"})
    for (const auto& [key, value] : j[block].items())
      if (value.is_null() && key != "tau_max") {  // tau_max null = unbounded, not a gap
        INFO(block << "." << key);
        CHECK(j["unavailable"].contains(std::string(block) + "." + key));
      }
}

TEST_CASE("missing channels and malformed logs", "[metrics]") {
  const ArmModel arm = default_two_link_arm();
  LogBuilder b(2, false, false, false);
  b.log.begin_frame(0.0);
  b.log.set(b.q, vec({0.1, 0.2}));
  const report::Metrics m = metrics_of(b.log, arm);
  CHECK(report::unavailable_reason(m, "joint_error.rms_norm") ==
        "the log has neither an 'error' nor a 'q_ref' channel");
  CHECK(report::unavailable_reason(m, "torque.peak_abs") == "the log has no 'tau' channel");
  CHECK(report::unavailable_reason(m, "mpc.fallbacks") ==
        "the run has no MPC solver (no 'mpc_status' channel)");
  CHECK(report::unavailable_reason(m, "limits.contacts").empty());
  // One frame: the integrals are empty sums.
  CHECK(m.limits.time_at_limit == 0.0);

  StateLog empty;
  empty.add_channel({"q", 2, "rad", "", joint_columns(2)});
  CHECK_THROWS_WITH(metrics_of(empty, arm), "compute_metrics: the log has no frames");
  StateLog wrong;
  const int q3 = wrong.add_channel({"q", 3, "rad", "", joint_columns(3)});
  wrong.begin_frame(0);
  wrong.set(q3, vec({0, 0, 0}));
  CHECK_THROWS_WITH(metrics_of(wrong, arm),
                    "compute_metrics: channel 'q' has width 3 but 2 was expected");
  StateLog no_q;
  no_q.add_channel({"tau", 2, "N*m", "", joint_columns(2)});
  no_q.begin_frame(0);
  CHECK_THROWS_WITH(metrics_of(no_q, arm), "compute_metrics: the log has no 'q' channel");
}

TEST_CASE("metric_value rejects paths outside the metric catalogue", "[metrics]") {
  const ArmModel arm = default_two_link_arm();
  LogBuilder b(2);
  b.log.begin_frame(0.0);
  const report::Metrics m = metrics_of(b.log, arm);
  CHECK_THROWS_WITH(report::metric_value(m, "endpoint.start"),
                    Catch::StartsWith("unknown metric 'endpoint.start' (known: "
                                      "joint_error.rms_norm, joint_error.max_norm,"));
}
