#include "engine/plan/lagrange.hpp"

#include <cmath>
#include <stdexcept>

#include "engine/base/text.hpp"

namespace skelarm {

namespace {

void check_samples(const std::vector<double>& times, const Eigen::MatrixXd& values) {
  if (times.empty() || values.cols() < 1)
    throw std::invalid_argument("lagrange: expected at least 1 sample of at least 1 component");
  if (static_cast<Eigen::Index>(times.size()) != values.rows())
    throw std::invalid_argument("lagrange: " + std::to_string(times.size()) + " times but " +
                                std::to_string(values.rows()) + " rows of values");
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i]) || (i > 0 && !(times[i] > times[i - 1])))
      throw std::invalid_argument("lagrange: times must be finite and strictly increasing; time " +
                                  std::to_string(i) + " is " + format_number(times[i]));
  }
  if (!values.allFinite()) throw std::invalid_argument("lagrange: the values are not all finite");
}

// w_j = 1/Π_{k≠j} (t_j − t_k)/C with C = (t_N − t_0)/4, which keeps the products in range.
Eigen::VectorXd barycentric_weights(const std::vector<double>& t) {
  const Eigen::Index n = static_cast<Eigen::Index>(t.size());
  const double scale = n > 1 ? (t.back() - t.front()) / 4.0 : 1.0;
  Eigen::VectorXd w(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    double product = 1.0;
    for (Eigen::Index k = 0; k < n; ++k)
      if (k != j) product *= (t[std::size_t(j)] - t[std::size_t(k)]) / scale;
    w[j] = 1.0 / product;
  }
  return w;
}

void check_output(const char* what, Eigen::Index got, int expected) {
  if (got != expected)
    throw std::invalid_argument(std::string("lagrange: ") + what + " has " + std::to_string(got) +
                                " entries but the interpolant has " + std::to_string(expected) +
                                " components");
}

}  // namespace

LagrangeInterpolant::LagrangeInterpolant(std::vector<double> times, Eigen::MatrixXd values)
    : times_(std::move(times)), values_(std::move(values)) {
  check_samples(times_, values_);
  weights_ = barycentric_weights(times_);
}

void LagrangeInterpolant::sample_at_node(Eigen::Index i, Eigen::Ref<Eigen::VectorXd> y,
                                         Eigen::Ref<Eigen::VectorXd> dy,
                                         Eigen::Ref<Eigen::VectorXd> ddy) const {
  // Differentiation-matrix rows (Berrut & Trefethen 2004, eqs. 9.4–9.5):
  // D_ij = (w_j/w_i)/(t_i − t_j), D_ii = −Σ D_ij;  D2_ij = 2 D_ij (D_ii − 1/(t_i − t_j)).
  const Eigen::Index n = values_.rows();
  const double ti = times_[std::size_t(i)];
  double d_ii = 0.0;
  for (Eigen::Index j = 0; j < n; ++j)
    if (j != i) d_ii -= (weights_[j] / weights_[i]) / (ti - times_[std::size_t(j)]);
  y = values_.row(i).transpose();
  dy.setZero();
  ddy.setZero();
  for (Eigen::Index j = 0; j < n; ++j) {
    if (j == i) continue;
    const double inv = 1.0 / (ti - times_[std::size_t(j)]);
    const double d_ij = (weights_[j] / weights_[i]) * inv;
    const double d2_ij = 2.0 * d_ij * (d_ii - inv);
    // Σ_j D_ij y_j = Σ_{j≠i} D_ij (y_j − y_i) since the rows sum to zero.
    dy += d_ij * (values_.row(j) - values_.row(i)).transpose();
    ddy += d2_ij * (values_.row(j) - values_.row(i)).transpose();
  }
}

void LagrangeInterpolant::sample(double t, Eigen::Ref<Eigen::VectorXd> y,
                                 Eigen::Ref<Eigen::VectorXd> dy,
                                 Eigen::Ref<Eigen::VectorXd> ddy) const {
  check_output("y", y.size(), dim());
  check_output("dy", dy.size(), dim());
  check_output("ddy", ddy.size(), dim());
  const Eigen::Index n = values_.rows();
  if (std::isnan(t)) {
    y.setConstant(t);
    dy.setConstant(t);
    ddy.setConstant(t);
    return;
  }
  if (t <= times_.front() || t >= times_.back()) {
    const Eigen::Index end = t <= times_.front() ? 0 : n - 1;
    if (t == times_[std::size_t(end)]) return sample_at_node(end, y, dy, ddy);
    y = values_.row(end).transpose();  // hold outside the samples
    dy.setZero();
    ddy.setZero();
    return;
  }
  for (Eigen::Index j = 0; j < n; ++j)
    if (t == times_[std::size_t(j)]) return sample_at_node(j, y, dy, ddy);
  // y = Σ c_j y_j / Σ c_j with c_j = w_j/(t − t_j); ẏ = Σ c_j r_j / Σ c_j with the divided
  // difference r_j = (y − y_j)/(t − t_j); ÿ = 2 Σ c_j (ẏ − r_j)/(t − t_j) / Σ c_j
  // (Schneider & Werner 1986).
  double denominator = 0.0;
  y.setZero();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double c = weights_[j] / (t - times_[std::size_t(j)]);
    denominator += c;
    y += c * values_.row(j).transpose();
  }
  y /= denominator;
  dy.setZero();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double inv = 1.0 / (t - times_[std::size_t(j)]);
    dy += (weights_[j] * inv * inv) * (y - values_.row(j).transpose());
  }
  dy /= denominator;
  ddy.setZero();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double inv = 1.0 / (t - times_[std::size_t(j)]);
    ddy += (weights_[j] * inv * inv) * (dy - (y - values_.row(j).transpose()) * inv);
  }
  ddy *= 2.0 / denominator;
}

}  // namespace skelarm
