#pragma once
/// @file Planned references: rest-to-rest point-to-point paths p0 + s(t)(p1 − p0) under a time
/// schedule, and the minimum-jerk trajectory through via-points (a C⁴ quintic spline).

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "engine/plan/reference.hpp"

namespace skelarm {

/// Time law s(u), u = t/T, of a point-to-point motion.
enum class Schedule {
  linear,       ///< s = u (velocity jumps at both ends)
  cubic,        ///< s = 3u² − 2u³ (zero end velocity)
  quintic,      ///< s = 10u³ − 15u⁴ + 6u⁵ (zero end velocity and acceleration)
  minimum_jerk  ///< rest-to-rest minimum jerk: the same polynomial as quintic
};

/// The schedule named `name` ("linear", "cubic", "quintic", "minimum_jerk"); throws
/// std::invalid_argument listing the valid names otherwise.
Schedule parse_schedule(std::string_view name);
/// The scenario-file name of a schedule.
std::string_view to_string(Schedule schedule);

/// s(t) and its time derivatives ṡ (1/s) and s̈ (1/s²).
struct ScheduleValue {
  double s{0.0};
  double ds{0.0};
  double dds{0.0};

  bool operator==(const ScheduleValue&) const = default;
};

/// Full-precision "(s, ds, dds)", for test failure messages.
std::string to_string(const ScheduleValue& value);

/// The schedule at time t (s) of a motion lasting `duration` (s, > 0): t <= 0 gives (0, 0, 0) and
/// t >= duration gives (1, 0, 0), both checked before the polynomial; in between u = t/T and
/// (s(u), s'(u)/T, s''(u)/T²). Throws std::invalid_argument when duration is not finite and > 0.
ScheduleValue evaluate_schedule(Schedule schedule, double t, double duration);

/// Rest-to-rest straight-line motion p(t) = p0 + s(t)(p1 − p0) in any dimension (task or joint
/// space; units of p0, p1 per second and per second² for the derivatives).
class PointToPointTrajectory {
 public:
  /// Throws std::invalid_argument when p0 and p1 differ in size, are empty or not finite, or when
  /// duration (s) is not finite and > 0.
  PointToPointTrajectory(Eigen::VectorXd p0, Eigen::VectorXd p1, double duration,
                         Schedule schedule);

  /// Number of components of p.
  int dim() const { return static_cast<int>(p0_.size()); }
  const Eigen::VectorXd& start() const { return p0_; }
  const Eigen::VectorXd& goal() const { return p1_; }
  /// Duration T (s).
  double duration() const { return duration_; }
  Schedule schedule() const { return schedule_; }

  /// Write p, ṗ, p̈ at time t (s) into vectors of size dim(); held at p0 before 0 and at p1 after
  /// the duration. Never allocates; throws std::invalid_argument on a wrong output size.
  void sample(double t, Eigen::Ref<Eigen::VectorXd> p, Eigen::Ref<Eigen::VectorXd> dp,
              Eigen::Ref<Eigen::VectorXd> ddp) const;

 private:
  Eigen::VectorXd p0_, p1_, delta_;
  double duration_;
  Schedule schedule_;
};

/// Endpoint reference p_r(t) of a 2-D point-to-point motion (m, m/s, m/s²).
class PointToPointTaskReference final : public TaskReference {
 public:
  /// p0, p1 in m, duration in s; throws std::invalid_argument as PointToPointTrajectory.
  PointToPointTaskReference(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, double duration,
                            Schedule schedule);
  TaskSample sample(double t) const override;
  const PointToPointTrajectory& trajectory() const { return trajectory_; }

 private:
  PointToPointTrajectory trajectory_;
};

/// Joint reference q_r(t) of a joint-space point-to-point motion (rad, rad/s, rad/s²).
class PointToPointJointReference final : public JointReference {
 public:
  /// q0, q1 in rad, duration in s; throws std::invalid_argument as PointToPointTrajectory.
  PointToPointJointReference(Eigen::VectorXd q0, Eigen::VectorXd q1, double duration,
                             Schedule schedule);
  int dof() const override { return trajectory_.dim(); }
  /// Never allocates.
  void sample(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> dq,
              Eigen::Ref<Eigen::VectorXd> ddq) const override;
  const PointToPointTrajectory& trajectory() const { return trajectory_; }

 private:
  PointToPointTrajectory trajectory_;
};

/// The trajectory through points p_0 … p_m at times t_0 < … < t_m, at rest (zero velocity and
/// acceleration) at both ends, that minimises ∫‖d³p/dt³‖² dt: a quintic per segment, C⁴ at the
/// interior points. Any dimension; p in the points' unit, derivatives per s, s², ….
class MinimumJerkViaPoints {
 public:
  /// `points` has one row per point (at least 2) and one column per component (at least 1);
  /// `times` (s) one finite entry per point, strictly increasing. Throws std::invalid_argument
  /// otherwise. Solves the banded linear system for the coefficients once, here.
  MinimumJerkViaPoints(Eigen::MatrixXd points, std::vector<double> times);

  int dim() const { return static_cast<int>(points_.cols()); }
  /// Number of quintic segments (points − 1).
  int segments() const { return static_cast<int>(points_.rows()) - 1; }
  const Eigen::MatrixXd& points() const { return points_; }
  const std::vector<double>& times() const { return times_; }

  /// Write p, ṗ, p̈ at time t (s) into vectors of size dim(); held at the first point before t_0
  /// and at the last after t_m. Never allocates; throws std::invalid_argument on a wrong size.
  void sample(double t, Eigen::Ref<Eigen::VectorXd> p, Eigen::Ref<Eigen::VectorXd> dp,
              Eigen::Ref<Eigen::VectorXd> ddp) const;
  /// Write the `order`-th time derivative (0 … 5; units per sᵒʳᵈᵉʳ) at t into `out`. Inside
  /// [t_0, t_m] the segment containing t is used (at an interior point, the one starting there);
  /// outside, position holds and every derivative is zero. Throws on a bad order or size.
  void derivative(double t, int order, Eigen::Ref<Eigen::VectorXd> out) const;
  /// ∫_{t_0}^{t_m} ‖d³p/dt³‖² dt, exact (units² per s⁵).
  double squared_jerk_integral() const;

 private:
  // Index of the segment used at t (t inside [t_0, t_m]).
  Eigen::Index segment_at(double t) const;

  Eigen::MatrixXd points_;
  std::vector<double> times_;
  /// Row 6j + k holds c_k of segment j, p(u) = Σ c_k u^k with u = (t − t_j)/(t_{j+1} − t_j).
  Eigen::MatrixXd coefficients_;
};

/// Endpoint reference through via-points by minimum jerk (m, m/s, m/s²).
class MinimumJerkViaPointsTaskReference final : public TaskReference {
 public:
  /// Throws std::invalid_argument unless the trajectory is 2-D.
  explicit MinimumJerkViaPointsTaskReference(MinimumJerkViaPoints trajectory);
  TaskSample sample(double t) const override;
  const MinimumJerkViaPoints& trajectory() const { return trajectory_; }

 private:
  MinimumJerkViaPoints trajectory_;
};

}  // namespace skelarm
