#pragma once
/// @file The natural cubic spline (zero second derivative at both ends) through samples, read at
/// its own knots: the value, slope and curvature there. This is how the reference implementation
/// resamples a smoothed recording — derivatives at the recording times, read linearly between.

#include <Eigen/Core>
#include <vector>

namespace skelarm {

/// First and second time derivatives of a spline at its knots, one row per knot.
struct KnotDerivatives {
  Eigen::MatrixXd first;   ///< ẏ(t_i) (u/s)
  Eigen::MatrixXd second;  ///< ÿ(t_i) (u/s²); rows 0 and N are zero for the natural spline
};

/// The natural cubic spline through (t_i, y_i), i = 0 … N, per column of `values`: the
/// tridiagonal system h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1} =
/// 6((y_{i+1} − y_i)/h_i − (y_i − y_{i−1})/h_{i−1}) with M_0 = M_N = 0, solved by the Thomas
/// algorithm; slopes ẏ_i = (y_{i+1} − y_i)/h_i − h_i (2M_i + M_{i+1})/6 and, at the last knot,
/// (y_N − y_{N−1})/h + h (M_{N−1} + 2M_N)/6. Two samples give the chord. Throws
/// std::invalid_argument for fewer than 2 samples, a size mismatch or times that are not finite
/// and strictly increasing.
KnotDerivatives natural_spline_knot_derivatives(const std::vector<double>& times,
                                                const Eigen::MatrixXd& values);

}  // namespace skelarm
