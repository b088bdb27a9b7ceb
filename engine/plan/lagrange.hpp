#pragma once
/// @file Barycentric Lagrange interpolation: the degree-N polynomial through N+1 samples, with its
/// first and second time derivatives.

#include <Eigen/Core>
#include <vector>

namespace skelarm {

/// The interpolating polynomial through samples (t_j, y_j), j = 0 … N, evaluated in the
/// second (true) barycentric form y(t) = Σ w_j y_j/(t − t_j) / Σ w_j/(t − t_j) with
/// w_j = 1/Π_{k≠j}(t_j − t_k) (scaled by a common factor against overflow). Each column of the
/// values is an independent component. Exact for polynomial data of degree ≤ N; oscillates near
/// the ends for many equispaced samples (Runge), so meant for short series.
///
/// Outside [t_0, t_N] it HOLDS the first/last sample with zero derivatives, like CubicSpline.
/// Immutable after construction; sampling never allocates.
class LagrangeInterpolant {
 public:
  /// `times` (s) finite and strictly increasing, one per row of `values` (at least 1 row and 1
  /// column, all finite). Throws std::invalid_argument naming the offending input otherwise.
  LagrangeInterpolant(std::vector<double> times, Eigen::MatrixXd values);

  /// Number of components (columns of the values).
  int dim() const { return static_cast<int>(values_.cols()); }
  /// Number of samples N + 1.
  int samples() const { return static_cast<int>(times_.size()); }
  /// Sample times (s).
  const std::vector<double>& times() const { return times_; }
  /// Barycentric weights (common scale factor arbitrary).
  const Eigen::VectorXd& weights() const { return weights_; }

  /// Write y, ẏ, ÿ at time t (s) into vectors of size dim() (units u, u/s, u/s²). At a node the
  /// derivatives use the differentiation-matrix rows of that node. Throws std::invalid_argument
  /// on a wrong output size.
  void sample(double t, Eigen::Ref<Eigen::VectorXd> y, Eigen::Ref<Eigen::VectorXd> dy,
              Eigen::Ref<Eigen::VectorXd> ddy) const;

 private:
  void sample_at_node(Eigen::Index i, Eigen::Ref<Eigen::VectorXd> y, Eigen::Ref<Eigen::VectorXd> dy,
                      Eigen::Ref<Eigen::VectorXd> ddy) const;

  std::vector<double> times_;
  Eigen::MatrixXd values_;  ///< rows = samples
  Eigen::VectorXd weights_;
};

}  // namespace skelarm
