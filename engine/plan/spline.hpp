#pragma once
/// @file Interpolating cubic splines with the not-a-knot end condition (the default of
/// scipy.interpolate.CubicSpline), and the task- and joint-space references built on them for
/// tracking recorded demonstrations.

#include <Eigen/Core>
#include <vector>

#include "engine/plan/reference.hpp"

namespace skelarm {

/// The C² piecewise-cubic interpolant through samples (t_i, y_i), i = 0 … N−1, with the
/// not-a-knot end condition: the first two segments are one cubic, and so are the last two (the
/// third derivative is continuous at t_1 and t_{N−2}). As scipy's CubicSpline with its default
/// bc_type, 2 samples give the straight line through them and 3 samples the single parabola
/// through them. Each column of the values is an independent component; the spline shares the
/// times. Values in any unit u; derivatives in u/s, u/s², u/s³.
///
/// Outside [t_0, t_{N−1}] the spline HOLDS: the first (before) or last (after) sample, with every
/// derivative zero. A recorded demonstration being tracked thus ends with the arm asked to stay
/// at the last recorded point; the velocity and acceleration references jump to zero there.
/// Immutable after construction, so sampling from several threads is safe.
class CubicSpline {
 public:
  /// `times` (s) finite and strictly increasing, one per row of `values` (at least 2 rows, at
  /// least 1 column, all finite). Solves the tridiagonal system for the knot slopes once, here,
  /// in O(N) time and memory. Throws std::invalid_argument naming the offending input otherwise
  /// (including samples so close together that the spline overflows).
  CubicSpline(std::vector<double> times, Eigen::MatrixXd values);

  /// Number of components (columns of the values).
  int dim() const { return static_cast<int>(values_.cols()); }
  /// Number of samples N.
  Eigen::Index samples() const { return values_.rows(); }
  /// Number of cubic segments (N − 1).
  Eigen::Index segments() const { return values_.rows() - 1; }
  /// Sample times (s).
  const std::vector<double>& times() const { return times_; }
  /// Sample values, one row per time.
  const Eigen::MatrixXd& values() const { return values_; }
  /// First and last sample times (s).
  double start_time() const { return times_.front(); }
  double end_time() const { return times_.back(); }

  /// Write y, ẏ, ÿ at time t (s) into vectors of size dim(). On [t_0, t_{N−1}] the segment
  /// containing t is used (at an interior knot, the one starting there; at t_{N−1} the last one,
  /// with y exactly the last sample); outside, the end sample is held with zero derivatives. A
  /// NaN t gives NaN. Never allocates (binary search for the segment); throws
  /// std::invalid_argument on a wrong output size.
  void sample(double t, Eigen::Ref<Eigen::VectorXd> y, Eigen::Ref<Eigen::VectorXd> dy,
              Eigen::Ref<Eigen::VectorXd> ddy) const;
  /// Write the `order`-th time derivative (0 … 3; units per sᵒʳᵈᵉʳ) at t (s) into `out`, with
  /// the same segment choice and hold as sample(). Never allocates; throws
  /// std::invalid_argument on a bad order or output size.
  void derivative(double t, int order, Eigen::Ref<Eigen::VectorXd> out) const;

 private:
  // Index of the segment used at t, for t inside [t_0, t_{N−1}].
  Eigen::Index segment_at(double t) const;

  std::vector<double> times_;
  Eigen::MatrixXd values_;
  /// Row j holds segment j's coefficients, y(t) = Σ_k c_k (t − t_j)^k for k = 0 … 3, as
  /// [c_0 (dim() entries), c_1, c_2, c_3]: one contiguous row read per evaluation.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> coefficients_;
};

/// Endpoint reference through recorded (x, y) samples by a not-a-knot cubic spline (m, m/s,
/// m/s²); holds the first/last point with zero velocity and acceleration outside the samples.
class SplineTaskReference final : public TaskReference {
 public:
  /// `times` (s) and `xy` (m, one row per time, columns x and y). Throws std::invalid_argument
  /// unless `xy` has exactly 2 columns, and as CubicSpline.
  SplineTaskReference(std::vector<double> times, const Eigen::MatrixXd& xy);
  TaskSample sample(double t) const override;
  const CubicSpline& spline() const { return spline_; }

 private:
  CubicSpline spline_;
};

/// Joint reference through recorded joint angles by a not-a-knot cubic spline per joint (rad,
/// rad/s, rad/s²); holds the first/last posture at rest outside the samples.
class SplineJointReference final : public JointReference {
 public:
  /// `times` (s) and `q` (rad, one row per time, one column per joint). Throws
  /// std::invalid_argument as CubicSpline.
  SplineJointReference(std::vector<double> times, const Eigen::MatrixXd& q);
  int dof() const override { return spline_.dim(); }
  /// Never allocates.
  void sample(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> dq,
              Eigen::Ref<Eigen::VectorXd> ddq) const override;
  const CubicSpline& spline() const { return spline_; }

 private:
  CubicSpline spline_;
};

}  // namespace skelarm
