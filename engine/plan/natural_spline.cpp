#include "engine/plan/natural_spline.hpp"

#include <stdexcept>
#include <string>

#include "engine/plan/reference.hpp"

namespace skelarm {
namespace {

/// The second derivatives M_0 … M_N of the natural spline (M_0 = M_N = 0), one row per knot.
Eigen::MatrixXd knot_curvatures(const Eigen::VectorXd& h, const Eigen::MatrixXd& y) {
  const Eigen::Index last = y.rows() - 1;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(y.rows(), y.cols());
  if (last < 2) return m;
  // Interior rows i = 1 … N−1: sub h_{i−1}, diagonal 2(h_{i−1} + h_i), super h_i.
  Eigen::VectorXd diag(last + 1);
  Eigen::MatrixXd rhs(last + 1, y.cols());
  for (Eigen::Index i = 1; i < last; ++i) {
    diag[i] = 2.0 * (h[i - 1] + h[i]);
    rhs.row(i) = 6.0 * ((y.row(i + 1) - y.row(i)) / h[i] - (y.row(i) - y.row(i - 1)) / h[i - 1]);
  }
  // Forward elimination (Thomas), then back substitution.
  for (Eigen::Index i = 2; i < last; ++i) {
    const double w = h[i - 1] / diag[i - 1];
    diag[i] -= w * h[i - 1];
    rhs.row(i) -= w * rhs.row(i - 1);
  }
  m.row(last - 1) = rhs.row(last - 1) / diag[last - 1];
  for (Eigen::Index i = last - 2; i >= 1; --i)
    m.row(i) = (rhs.row(i) - h[i] * m.row(i + 1)) / diag[i];
  return m;
}

}  // namespace

KnotDerivatives natural_spline_knot_derivatives(const std::vector<double>& times,
                                                const Eigen::MatrixXd& values) {
  const auto n = static_cast<Eigen::Index>(times.size());
  if (n < 2)
    throw std::invalid_argument("natural spline: needs at least 2 samples, got " +
                                std::to_string(n));
  if (values.rows() != n)
    throw std::invalid_argument("natural spline: " + std::to_string(values.rows()) +
                                " rows of values for " + std::to_string(n) + " times");
  check_sample_times("natural spline", times);
  const Eigen::Index last = n - 1;
  Eigen::VectorXd h(last);
  for (Eigen::Index i = 0; i < last; ++i)
    h[i] = times[static_cast<std::size_t>(i) + 1] - times[static_cast<std::size_t>(i)];
  KnotDerivatives d{.first = Eigen::MatrixXd(n, values.cols()),
                    .second = knot_curvatures(h, values)};
  const Eigen::MatrixXd& m = d.second;
  for (Eigen::Index i = 0; i < last; ++i)
    d.first.row(i) =
        (values.row(i + 1) - values.row(i)) / h[i] - h[i] * (2.0 * m.row(i) + m.row(i + 1)) / 6.0;
  d.first.row(last) = (values.row(last) - values.row(last - 1)) / h[last - 1] +
                      h[last - 1] * (m.row(last - 1) + 2.0 * m.row(last)) / 6.0;
  return d;
}

}  // namespace skelarm
