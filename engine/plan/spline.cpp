#include "engine/plan/spline.hpp"

#include "engine/base/text.hpp"
#include "engine/plan/reference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace skelarm {
namespace {

void check_output(const char* who, const char* name, Eigen::Index got, Eigen::Index expected) {
  if (got != expected)
    throw std::invalid_argument(std::string(who) + ": " + name + " has " + std::to_string(got) +
                                " entries but the spline has " + std::to_string(expected) +
                                " components");
}

constexpr int kMaxOrder = 3;

void validate(const std::vector<double>& times, const Eigen::MatrixXd& values) {
  const std::string who = "CubicSpline";
  if (static_cast<Eigen::Index>(times.size()) != values.rows())
    throw std::invalid_argument(who + ": times has " + std::to_string(times.size()) +
                                " entries but values has " + std::to_string(values.rows()) +
                                " rows");
  if (values.rows() < 2)
    throw std::invalid_argument(who + ": at least 2 samples are required, got " +
                                std::to_string(values.rows()));
  if (values.cols() < 1)
    throw std::invalid_argument(who + ": values must have at least one column, got 0");
  check_sample_times("CubicSpline", times);
  for (Eigen::Index c = 0; c < values.cols(); ++c)
    for (Eigen::Index r = 0; r < values.rows(); ++r)
      if (!std::isfinite(values(r, c)))
        throw std::invalid_argument(who + ": values must be finite, got values(" +
                                    std::to_string(r) + ", " + std::to_string(c) +
                                    ") = " + format_number(values(r, c)));
}

// Knot slopes s_i (rows = knots) of the not-a-knot spline, for N >= 4 samples, from the segment
// widths h_j and divided differences m_j = (y_{j+1} − y_j)/h_j (rows = segments).
//
// C² continuity at an interior knot i, written for the Hermite slopes, is
//   h_i s_{i−1} + 2(h_{i−1} + h_i) s_i + h_{i−1} s_{i+1} = 3(h_i m_{i−1} + h_{i−1} m_i).
// Not-a-knot at t_1 (equal third derivatives (s_j + s_{j+1} − 2m_j)/h_j² on segments 0 and 1),
// with s_2 eliminated through the equation at knot 1, becomes (d = h_0 + h_1)
//   h_1 s_0 + d s_1 = (h_1 (h_0 + 2d) m_0 + h_0² m_1)/d,
// and symmetrically at t_{N−2} (h_a = h_{N−2}, h_b = h_{N−3}, e = h_a + h_b)
//   e s_{N−2} + h_b s_{N−1} = (h_b (h_a + 2e) m_{N−2} + h_a² m_{N−3})/e.
// The first equation and the one at knot 1 share the coefficient h_1 of s_0, and the last two
// share h_b on s_{N−1}: subtracting them leaves a system in s_1 … s_{N−2} alone that is strictly
// diagonally dominant by rows, so plain forward elimination (no pivoting) is stable. s_0 and
// s_{N−1} follow from the end equations. O(N) time and memory; all columns share the matrix.
Eigen::MatrixXd not_a_knot_slopes(const Eigen::VectorXd& h, const Eigen::MatrixXd& m) {
  const Eigen::Index segments = h.size();
  const Eigen::Index n = segments + 1;  // knots
  const Eigen::Index last = n - 1;

  // Right-hand sides of the full system, rows 0 … N−1.
  Eigen::MatrixXd r(n, m.cols());
  const double d = h[0] + h[1];
  r.row(0) = (h[1] * (h[0] + 2.0 * d) * m.row(0) + h[0] * h[0] * m.row(1)) / d;
  for (Eigen::Index i = 1; i < last; ++i)
    r.row(i) = 3.0 * (h[i] * m.row(i - 1) + h[i - 1] * m.row(i));
  const double ha = h[segments - 1], hb = h[segments - 2], e = ha + hb;
  r.row(last) = (hb * (ha + 2.0 * e) * m.row(segments - 1) + ha * ha * m.row(segments - 2)) / e;

  // Reduced tridiagonal system on knots 1 … N−2: sub[i] s_{i−1} + diag[i] s_i + super[i] s_{i+1}.
  Eigen::VectorXd sub(n), diag(n), super(n);
  for (Eigen::Index i = 1; i < last; ++i) {
    sub[i] = h[i];
    diag[i] = 2.0 * (h[i - 1] + h[i]);
    super[i] = h[i - 1];
  }
  Eigen::MatrixXd rhs = r;
  // Knot 1 minus the t_1 end equation: d s_1 + h_0 s_2 = r_1 − r_0.
  sub[1] -= h[1];
  diag[1] -= d;
  rhs.row(1) -= r.row(0);
  // Knot N−2 minus the t_{N−2} end equation: h_a s_{N−3} + e s_{N−2} = r_{N−2} − r_{N−1}.
  diag[last - 1] -= e;
  super[last - 1] -= hb;
  rhs.row(last - 1) -= r.row(last);

  // Forward elimination (Thomas), then back substitution.
  for (Eigen::Index i = 2; i < last; ++i) {
    const double w = sub[i] / diag[i - 1];
    diag[i] -= w * super[i - 1];
    rhs.row(i) -= w * rhs.row(i - 1);
  }
  Eigen::MatrixXd s(n, m.cols());
  s.row(last - 1) = rhs.row(last - 1) / diag[last - 1];
  for (Eigen::Index i = last - 2; i >= 1; --i)
    s.row(i) = (rhs.row(i) - super[i] * s.row(i + 1)) / diag[i];
  s.row(0) = (r.row(0) - d * s.row(1)) / h[1];
  s.row(last) = (r.row(last) - e * s.row(last - 1)) / hb;
  return s;
}

}  // namespace

CubicSpline::CubicSpline(std::vector<double> times, Eigen::MatrixXd values)
    : times_(std::move(times)), values_(std::move(values)) {
  validate(times_, values_);
  const Eigen::Index n = values_.rows();
  const Eigen::Index segs = n - 1;
  const Eigen::Index dim = values_.cols();

  Eigen::VectorXd h(segs);
  for (Eigen::Index j = 0; j < segs; ++j)
    h[j] = times_[static_cast<std::size_t>(j) + 1] - times_[static_cast<std::size_t>(j)];
  Eigen::MatrixXd m(segs, dim);
  for (Eigen::Index j = 0; j < segs; ++j)
    m.row(j) = (values_.row(j + 1) - values_.row(j)) / h[j];

  coefficients_.setZero(segs, 4 * dim);
  const auto c = [&](Eigen::Index j, int k) { return coefficients_.row(j).segment(k * dim, dim); };
  for (Eigen::Index j = 0; j < segs; ++j)
    c(j, 0) = values_.row(j);

  if (n == 2) {
    // scipy: both ends take the slope of the chord — the straight line.
    c(0, 1) = m.row(0);
  } else if (n == 3) {
    // scipy: not-a-knot at the single interior knot means one parabola through the three
    // samples, y = y_0 + m_0 (t − t_0) + q (t − t_0)(t − t_1), q the second divided difference.
    const Eigen::RowVectorXd q = (m.row(1) - m.row(0)) / (h[0] + h[1]);
    c(0, 1) = m.row(0) - h[0] * q;
    c(0, 2) = q;
    c(1, 1) = m.row(0) + h[0] * q;
    c(1, 2) = q;
  } else {
    const Eigen::MatrixXd s = not_a_knot_slopes(h, m);
    // Hermite cubic on segment j from y_j, y_{j+1} and the end slopes s_j, s_{j+1}.
    for (Eigen::Index j = 0; j < segs; ++j) {
      c(j, 1) = s.row(j);
      c(j, 2) = (3.0 * m.row(j) - 2.0 * s.row(j) - s.row(j + 1)) / h[j];
      c(j, 3) = (s.row(j) + s.row(j + 1) - 2.0 * m.row(j)) / (h[j] * h[j]);
    }
  }
  if (!coefficients_.allFinite())
    throw std::invalid_argument(
        "CubicSpline: the spline coefficients overflow (samples too close together?)");
}

Eigen::Index CubicSpline::segment_at(double t) const {
  const auto upper = std::upper_bound(times_.begin(), times_.end(), t);
  const Eigen::Index j = static_cast<Eigen::Index>(upper - times_.begin()) - 1;
  return std::clamp<Eigen::Index>(j, 0, segments() - 1);
}

void CubicSpline::derivative(double t, int order, Eigen::Ref<Eigen::VectorXd> out) const {
  if (order < 0 || order > kMaxOrder)
    throw std::invalid_argument("CubicSpline::derivative: order must be in 0 … 3, got " +
                                std::to_string(order));
  check_output("CubicSpline::derivative", "out", out.size(), values_.cols());
  if (std::isnan(t)) {
    out.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  // Hold outside; at t_{N−1} the position is the last sample exactly (the polynomial would round
  // it) and the derivatives are the last segment's, from the left.
  if (t < times_.front() || t > times_.back()) {
    if (order == 0)
      out = values_.row(t < times_.front() ? 0 : values_.rows() - 1).transpose();
    else
      out.setZero();
    return;
  }
  if (order == 0 && t == times_.back()) {
    out = values_.row(values_.rows() - 1).transpose();
    return;
  }
  const Eigen::Index j = segment_at(t);
  const Eigen::Index dim = values_.cols();
  const double u = t - times_[static_cast<std::size_t>(j)];
  const auto row = coefficients_.row(j);
  for (Eigen::Index k = 0; k < dim; ++k) {
    const double c0 = row[k], c1 = row[dim + k], c2 = row[2 * dim + k], c3 = row[3 * dim + k];
    switch (order) {
      case 0:
        out[k] = ((c3 * u + c2) * u + c1) * u + c0;
        break;
      case 1:
        out[k] = (3.0 * c3 * u + 2.0 * c2) * u + c1;
        break;
      case 2:
        out[k] = 6.0 * c3 * u + 2.0 * c2;
        break;
      default:
        out[k] = 6.0 * c3;
        break;
    }
  }
}

void CubicSpline::sample(double t, Eigen::Ref<Eigen::VectorXd> y, Eigen::Ref<Eigen::VectorXd> dy,
                         Eigen::Ref<Eigen::VectorXd> ddy) const {
  check_output("CubicSpline::sample", "y", y.size(), values_.cols());
  check_output("CubicSpline::sample", "dy", dy.size(), values_.cols());
  check_output("CubicSpline::sample", "ddy", ddy.size(), values_.cols());
  derivative(t, 0, y);
  derivative(t, 1, dy);
  derivative(t, 2, ddy);
}

// ---------------------------------------------------------------------------------------------
// Reference adapters

namespace {

CubicSpline task_spline(std::vector<double> times, const Eigen::MatrixXd& xy) {
  if (xy.cols() != 2)
    throw std::invalid_argument("SplineTaskReference: xy must have 2 columns (x, y), got " +
                                std::to_string(xy.cols()));
  return CubicSpline(std::move(times), xy);
}

}  // namespace

SplineTaskReference::SplineTaskReference(std::vector<double> times, const Eigen::MatrixXd& xy)
    : spline_(task_spline(std::move(times), xy)) {}

TaskSample SplineTaskReference::sample(double t) const {
  TaskSample s;
  spline_.sample(t, s.p, s.dp, s.ddp);
  return s;
}

SplineJointReference::SplineJointReference(std::vector<double> times, const Eigen::MatrixXd& q)
    : spline_(std::move(times), q) {}

void SplineJointReference::sample(double t, Eigen::Ref<Eigen::VectorXd> q,
                                  Eigen::Ref<Eigen::VectorXd> dq,
                                  Eigen::Ref<Eigen::VectorXd> ddq) const {
  spline_.sample(t, q, dq, ddq);
}

}  // namespace skelarm
