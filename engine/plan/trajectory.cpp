#include "engine/plan/trajectory.hpp"

#include "engine/base/text.hpp"
#include "engine/plan/reference.hpp"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace skelarm {
namespace {

constexpr std::array<std::pair<std::string_view, Schedule>, 4> kSchedules{{
    {"linear", Schedule::linear},
    {"cubic", Schedule::cubic},
    {"quintic", Schedule::quintic},
    {"minimum_jerk", Schedule::minimum_jerk},
}};

void check_duration(const char* who, double duration) {
  if (!(std::isfinite(duration) && duration > 0))
    throw std::invalid_argument(std::string(who) + ": duration must be finite and > 0 s, got " +
                                format_number(duration));
}

void check_output(const char* who, const char* name, Eigen::Index got, Eigen::Index expected) {
  if (got != expected)
    throw std::invalid_argument(std::string(who) + ": " + name + " has " + std::to_string(got) +
                                " entries but the trajectory has " + std::to_string(expected) +
                                " components");
}

constexpr int kCoefficients = 6;  // quintic: c_0 … c_5
constexpr int kMaxOrder = 5;

// k!/(k − r)!: the factor d^r/du^r brings to u^k (0 when r > k).
constexpr double falling(int k, int r) {
  double f = 1.0;
  for (int i = 0; i < r; ++i)
    f *= static_cast<double>(k - i);
  return r > k ? 0.0 : f;
}

}  // namespace

Schedule parse_schedule(std::string_view name) {
  for (const auto& [key, value] : kSchedules)
    if (key == name) return value;
  std::string valid;
  for (const auto& [key, value] : kSchedules) {
    if (!valid.empty()) valid += ", ";
    valid += key;
  }
  throw std::invalid_argument("schedule: expected one of " + valid + ", got \"" +
                              std::string(name) + "\"");
}

std::string_view to_string(Schedule schedule) {
  for (const auto& [key, value] : kSchedules)
    if (value == schedule) return key;
  return "unknown";
}

std::string to_string(const ScheduleValue& value) {
  return "(s " + format_number(value.s) + ", ds " + format_number(value.ds) + ", dds " +
         format_number(value.dds) + ")";
}

ScheduleValue evaluate_schedule(Schedule schedule, double t, double duration) {
  check_duration("evaluate_schedule", duration);
  // The boundaries come before the polynomial (so e.g. cubic s̈(0) is 0, not 6/T²).
  if (t <= 0.0) return ScheduleValue{.s = 0.0, .ds = 0.0, .dds = 0.0};
  if (t >= duration) return ScheduleValue{.s = 1.0, .ds = 0.0, .dds = 0.0};
  const double T = duration;
  const double u = t / T;
  // Powers through std::pow, as the reference implementation's u**k, for bit-level agreement.
  switch (schedule) {
    case Schedule::linear:
      return ScheduleValue{.s = u, .ds = 1.0 / T, .dds = 0.0};
    case Schedule::cubic:
      // s = 3u² − 2u³, s' = 6u − 6u², s'' = 6 − 12u
      return ScheduleValue{.s = 3.0 * std::pow(u, 2) - 2.0 * std::pow(u, 3),
                           .ds = (6.0 * u - 6.0 * std::pow(u, 2)) / T,
                           .dds = (6.0 - 12.0 * u) / std::pow(T, 2)};
    case Schedule::quintic:
    case Schedule::minimum_jerk:
      // s = 10u³ − 15u⁴ + 6u⁵, s' = 30u² − 60u³ + 30u⁴, s'' = 60u − 180u² + 120u³
      return ScheduleValue{
          .s = 10.0 * std::pow(u, 3) - 15.0 * std::pow(u, 4) + 6.0 * std::pow(u, 5),
          .ds = (30.0 * std::pow(u, 2) - 60.0 * std::pow(u, 3) + 30.0 * std::pow(u, 4)) / T,
          .dds = (60.0 * u - 180.0 * std::pow(u, 2) + 120.0 * std::pow(u, 3)) / std::pow(T, 2)};
  }
  throw std::invalid_argument("evaluate_schedule: unknown schedule value " +
                              std::to_string(static_cast<int>(schedule)));
}

// ---------------------------------------------------------------------------------------------
// Point to point

PointToPointTrajectory::PointToPointTrajectory(Eigen::VectorXd p0, Eigen::VectorXd p1,
                                               double duration, Schedule schedule)
    : p0_(std::move(p0)), p1_(std::move(p1)), duration_(duration), schedule_(schedule) {
  if (p0_.size() != p1_.size())
    throw std::invalid_argument("PointToPointTrajectory: p1 has " + std::to_string(p1_.size()) +
                                " components but p0 has " + std::to_string(p0_.size()));
  if (p0_.size() == 0)
    throw std::invalid_argument(
        "PointToPointTrajectory: p0 must have at least one component, got 0");
  if (!p0_.allFinite() || !p1_.allFinite())
    throw std::invalid_argument("PointToPointTrajectory: p0 and p1 must be finite");
  check_duration("PointToPointTrajectory", duration_);
  if (to_string(schedule_) == "unknown")
    throw std::invalid_argument("PointToPointTrajectory: unknown schedule value " +
                                std::to_string(static_cast<int>(schedule_)));
  delta_ = p1_ - p0_;
}

void PointToPointTrajectory::sample(double t, Eigen::Ref<Eigen::VectorXd> p,
                                    Eigen::Ref<Eigen::VectorXd> dp,
                                    Eigen::Ref<Eigen::VectorXd> ddp) const {
  check_output("PointToPointTrajectory::sample", "p", p.size(), p0_.size());
  check_output("PointToPointTrajectory::sample", "dp", dp.size(), p0_.size());
  check_output("PointToPointTrajectory::sample", "ddp", ddp.size(), p0_.size());
  const ScheduleValue v = evaluate_schedule(schedule_, t, duration_);
  // p = p0 + s Δ, ṗ = ṡ Δ, p̈ = s̈ Δ with Δ = p1 − p0
  p.noalias() = p0_ + v.s * delta_;
  dp.noalias() = v.ds * delta_;
  ddp.noalias() = v.dds * delta_;
}

PointToPointTaskReference::PointToPointTaskReference(const Eigen::Vector2d& p0,
                                                     const Eigen::Vector2d& p1, double duration,
                                                     Schedule schedule)
    : trajectory_(p0, p1, duration, schedule) {}

TaskSample PointToPointTaskReference::sample(double t) const {
  TaskSample s;
  trajectory_.sample(t, s.p, s.dp, s.ddp);
  return s;
}

PointToPointJointReference::PointToPointJointReference(Eigen::VectorXd q0, Eigen::VectorXd q1,
                                                       double duration, Schedule schedule)
    : trajectory_(std::move(q0), std::move(q1), duration, schedule) {}

void PointToPointJointReference::sample(double t, Eigen::Ref<Eigen::VectorXd> q,
                                        Eigen::Ref<Eigen::VectorXd> dq,
                                        Eigen::Ref<Eigen::VectorXd> ddq) const {
  trajectory_.sample(t, q, dq, ddq);
}

// ---------------------------------------------------------------------------------------------
// Minimum jerk through via-points

namespace {

constexpr const char* kViaPoints = "MinimumJerkViaPoints";

// Throws std::invalid_argument unless there are >= 2 finite points with one strictly
// increasing finite time each.
void validate_via_points(const Eigen::MatrixXd& points, const std::vector<double>& times) {
  const std::string who = kViaPoints;
  if (points.rows() < 2)
    throw std::invalid_argument(who + ": at least 2 points are required, got " +
                                std::to_string(points.rows()));
  if (points.cols() < 1)
    throw std::invalid_argument(who + ": points must have at least one component, got 0");
  if (static_cast<Eigen::Index>(times.size()) != points.rows())
    throw std::invalid_argument(who + ": times has " + std::to_string(times.size()) +
                                " entries but there are " + std::to_string(points.rows()) +
                                " points");
  if (!points.allFinite()) throw std::invalid_argument(who + ": points must be finite");
  check_sample_times(kViaPoints, times);
}

// The linear system A c = rhs of the via-point spline: A sparse, one rhs column per component.
struct ViaPointSystem {
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::MatrixXd rhs;
};

// Unknowns: c_k of segment j at index 6j + k, u = (t − t_j)/h_j on each segment. Equations
// (6 per segment): rest at both ends (p, ṗ, p̈ given), and at each interior point the position
// on both sides plus continuity of derivatives 1 … 4 — the optimality conditions of
// min ∫‖p⃛‖² dt with the interior positions fixed. Every component shares the matrix.
ViaPointSystem assemble_via_point_system(const Eigen::MatrixXd& points,
                                         const std::vector<double>& times) {
  const auto m = static_cast<Eigen::Index>(times.size()) - 1;
  const Eigen::Index n = kCoefficients * m;
  const auto h = [&](Eigen::Index j) {
    return times[static_cast<std::size_t>(j) + 1] - times[static_cast<std::size_t>(j)];
  };
  ViaPointSystem sys{.entries = {}, .rhs = Eigen::MatrixXd::Zero(n, points.cols())};
  auto& entries = sys.entries;
  entries.reserve(static_cast<std::size_t>(n) * static_cast<std::size_t>(kCoefficients));
  Eigen::Index row = 0;
  const auto col = [](Eigen::Index segment, int k) { return kCoefficients * segment + k; };

  // Start: p(0) = p_0, ṗ(0) = 0, p̈(0) = 0 (d^r/du^r at u = 0 is r! c_r).
  for (int r = 0; r < 3; ++r)
    entries.emplace_back(row + r, col(0, r), falling(r, r));
  sys.rhs.row(row) = points.row(0);
  row += 3;
  for (Eigen::Index i = 1; i < m; ++i) {
    const Eigen::Index left = i - 1, right = i;
    // Left segment ends at p_i: Σ c_k = p_i.
    for (int k = 0; k < kCoefficients; ++k)
      entries.emplace_back(row, col(left, k), 1.0);
    sys.rhs.row(row++) = points.row(i);
    // Right segment starts at p_i: c_0 = p_i.
    entries.emplace_back(row, col(right, 0), 1.0);
    sys.rhs.row(row++) = points.row(i);
    // d^r p/dt^r continuous, scaled by h_left^r:
    // Σ k!/(k−r)! c_k^left − (h_l/h_r)^r r! c_r^right = 0
    const double ratio = h(left) / h(right);
    for (int r = 1; r <= 4; ++r) {
      for (int k = r; k < kCoefficients; ++k)
        entries.emplace_back(row, col(left, k), falling(k, r));
      entries.emplace_back(row, col(right, r), -std::pow(ratio, r) * falling(r, r));
      ++row;
    }
  }
  // End: p(1) = p_m, ṗ(1) = 0, p̈(1) = 0 on the last segment.
  for (int r = 0; r < 3; ++r)
    for (int k = r; k < kCoefficients; ++k)
      entries.emplace_back(row + r, col(m - 1, k), falling(k, r));
  sys.rhs.row(row) = points.row(m);
  return sys;
}

// The coefficients solving the system by sparse LU; throws when it is singular.
Eigen::MatrixXd solve_via_point_system(const ViaPointSystem& sys) {
  const Eigen::Index n = sys.rhs.rows();
  Eigen::SparseMatrix<double> a(n, n);
  a.setFromTriplets(sys.entries.begin(), sys.entries.end());
  a.makeCompressed();
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(a);
  if (lu.info() != Eigen::Success)
    throw std::invalid_argument(std::string(kViaPoints) +
                                ": the spline system is singular (times too close together?)");
  Eigen::MatrixXd coefficients = lu.solve(sys.rhs);
  if (lu.info() != Eigen::Success || !coefficients.allFinite())
    throw std::invalid_argument(std::string(kViaPoints) +
                                ": the spline system could not be solved (times too close "
                                "together?)");
  return coefficients;
}

}  // namespace

MinimumJerkViaPoints::MinimumJerkViaPoints(Eigen::MatrixXd points, std::vector<double> times)
    : points_(std::move(points)), times_(std::move(times)) {
  validate_via_points(points_, times_);
  coefficients_ = solve_via_point_system(assemble_via_point_system(points_, times_));
}

Eigen::Index MinimumJerkViaPoints::segment_at(double t) const {
  const auto upper = std::upper_bound(times_.begin(), times_.end(), t);
  const Eigen::Index j = static_cast<Eigen::Index>(upper - times_.begin()) - 1;
  return std::clamp<Eigen::Index>(j, 0, segments() - 1);
}

void MinimumJerkViaPoints::derivative(double t, int order, Eigen::Ref<Eigen::VectorXd> out) const {
  if (order < 0 || order > kMaxOrder)
    throw std::invalid_argument("MinimumJerkViaPoints::derivative: order must be in 0 … 5, got " +
                                std::to_string(order));
  check_output("MinimumJerkViaPoints::derivative", "out", out.size(), points_.cols());
  if (std::isnan(t)) {
    out.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  if (t < times_.front() || t > times_.back()) {
    if (order == 0)
      out = points_.row(t < times_.front() ? 0 : points_.rows() - 1).transpose();
    else
      out.setZero();
    return;
  }
  const Eigen::Index j = segment_at(t);
  const double t0 = times_[static_cast<std::size_t>(j)];
  const double h = times_[static_cast<std::size_t>(j) + 1] - t0;
  const double u = (t - t0) / h;
  const double scale = std::pow(1.0 / h, order);
  // d^r p/dt^r = h^−r Σ_{k≥r} k!/(k−r)! c_k u^(k−r), by Horner
  for (Eigen::Index c = 0; c < out.size(); ++c) {
    double acc = 0.0;
    for (int k = kMaxOrder; k >= order; --k)
      acc = acc * u + falling(k, order) * coefficients_(kCoefficients * j + k, c);
    out[c] = acc * scale;
  }
}

void MinimumJerkViaPoints::sample(double t, Eigen::Ref<Eigen::VectorXd> p,
                                  Eigen::Ref<Eigen::VectorXd> dp,
                                  Eigen::Ref<Eigen::VectorXd> ddp) const {
  check_output("MinimumJerkViaPoints::sample", "p", p.size(), points_.cols());
  check_output("MinimumJerkViaPoints::sample", "dp", dp.size(), points_.cols());
  check_output("MinimumJerkViaPoints::sample", "ddp", ddp.size(), points_.cols());
  // At rest at (and beyond) both ends, exactly.
  if (t <= times_.front() || t >= times_.back()) {
    p = points_.row(t >= times_.back() ? points_.rows() - 1 : 0).transpose();
    dp.setZero();
    ddp.setZero();
    return;
  }
  derivative(t, 0, p);
  derivative(t, 1, dp);
  derivative(t, 2, ddp);
}

double MinimumJerkViaPoints::squared_jerk_integral() const {
  // On a segment p⃛ = h^−3 (α + βu + γu²) with α = 6c_3, β = 24c_4, γ = 60c_5, so
  // ∫ p⃛² dt = h^−5 (α² + β²/3 + γ²/5 + αβ + 2αγ/3 + βγ/2).
  double total = 0.0;
  for (Eigen::Index j = 0; j < segments(); ++j) {
    const double h = times_[static_cast<std::size_t>(j) + 1] - times_[static_cast<std::size_t>(j)];
    double segment = 0.0;
    for (Eigen::Index c = 0; c < points_.cols(); ++c) {
      const double alpha = 6.0 * coefficients_(kCoefficients * j + 3, c);
      const double beta = 24.0 * coefficients_(kCoefficients * j + 4, c);
      const double gamma = 60.0 * coefficients_(kCoefficients * j + 5, c);
      segment += alpha * alpha + beta * beta / 3.0 + gamma * gamma / 5.0 + alpha * beta +
                 2.0 * alpha * gamma / 3.0 + beta * gamma / 2.0;
    }
    total += segment / std::pow(h, 5);
  }
  return total;
}

MinimumJerkViaPointsTaskReference::MinimumJerkViaPointsTaskReference(
    MinimumJerkViaPoints trajectory)
    : trajectory_(std::move(trajectory)) {
  if (trajectory_.dim() != 2)
    throw std::invalid_argument(
        "MinimumJerkViaPointsTaskReference: the points must be 2-D (x, y), got " +
        std::to_string(trajectory_.dim()) + " components");
}

TaskSample MinimumJerkViaPointsTaskReference::sample(double t) const {
  TaskSample s;
  trajectory_.sample(t, s.p, s.dp, s.ddp);
  return s;
}

}  // namespace skelarm
