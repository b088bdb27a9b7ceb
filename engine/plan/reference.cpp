#include "engine/plan/reference.hpp"
#include "engine/base/text.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace skelarm {
namespace {

// One sampled channel: `rows` samples for the `times`, `cols` components like the first channel.
void check_channel(const char* who, const char* name, const std::vector<double>& times,
                   Eigen::Index rows, Eigen::Index cols, Eigen::Index expected_cols) {
  if (rows != static_cast<Eigen::Index>(times.size()))
    throw std::invalid_argument(std::string(who) + ": " + name + " has " + std::to_string(rows) +
                                " samples but times has " + std::to_string(times.size()));
  if (cols != expected_cols)
    throw std::invalid_argument(std::string(who) + ": " + name + " has " + std::to_string(cols) +
                                " components but the positions have " +
                                std::to_string(expected_cols));
}

using MatRef = Eigen::Ref<const Eigen::MatrixXd>;

void check_signal_set(const char* who, const char* position_name, const std::vector<double>& times,
                      const MatRef& p, const MatRef& dp, const MatRef& ddp,
                      const char* velocity_name, const char* acceleration_name) {
  if (times.empty())
    throw std::invalid_argument(std::string(who) + ": at least one sample is required, got 0");
  check_sample_times(who, times);
  if (p.cols() < 1)
    throw std::invalid_argument(std::string(who) + ": " + position_name +
                                " must have at least one component, got 0");
  check_channel(who, position_name, times, p.rows(), p.cols(), p.cols());
  check_channel(who, velocity_name, times, dp.rows(), dp.cols(), p.cols());
  check_channel(who, acceleration_name, times, ddp.rows(), ddp.cols(), p.cols());
}

}  // namespace

double mean_sample_spacing(const std::vector<double>& times) {
  if (times.size() < 2) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 1; i < times.size(); ++i)
    sum += times[i] - times[i - 1];
  return sum / static_cast<double>(times.size() - 1);
}

void check_sample_times(const char* who, const std::vector<double>& times) {
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i]))
      throw std::invalid_argument(std::string(who) + ": times must be finite, got times[" +
                                  std::to_string(i) + "] = " + format_number(times[i]));
    if (i > 0 && !(times[i] > times[i - 1]))
      throw std::invalid_argument(std::string(who) + ": times must increase strictly, got times[" +
                                  std::to_string(i) + "] = " + format_number(times[i]) +
                                  " after times[" + std::to_string(i - 1) +
                                  "] = " + format_number(times[i - 1]));
  }
}

namespace {

// interpolate() without its checks, for signals validated at construction (and outputs of the
// signal's width).
void interpolate_unchecked(const SampledSignal& samples, double t,
                           Eigen::Ref<Eigen::VectorXd> out) {
  const Eigen::MatrixXd& f = samples.values;
  const std::vector<double>& x = samples.times;
  assert(out.size() == f.cols() && !x.empty() && static_cast<Eigen::Index>(x.size()) == f.rows());
  const Eigen::Index last = f.rows() - 1;
  if (std::isnan(t)) {
    out.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  // Held at the ends (numpy.interp's left/right defaults).
  if (t <= x.front()) {
    out = f.row(0).transpose();
    return;
  }
  if (t >= x.back()) {
    out = f.row(last).transpose();
    return;
  }
  // j: the last sample with x[j] <= t; here 0 <= j < last.
  const auto upper = std::upper_bound(x.begin(), x.end(), t);
  const Eigen::Index j = static_cast<Eigen::Index>(upper - x.begin()) - 1;
  const double xj = x[static_cast<std::size_t>(j)];
  if (xj == t) {
    out = f.row(j).transpose();
    return;
  }
  const double h = x[static_cast<std::size_t>(j) + 1] - xj;
  const double dt = t - xj;
  // f(t) = slope·(t − x_j) + f_j, slope = (f_{j+1} − f_j)/(x_{j+1} − x_j), as numpy.interp.
  for (Eigen::Index c = 0; c < f.cols(); ++c) {
    const double slope = (f(j + 1, c) - f(j, c)) / h;
    out[c] = slope * dt + f(j, c);
  }
}

}  // namespace

void interpolate(const SampledSignal& samples, double t, Eigen::Ref<Eigen::VectorXd> out) {
  const Eigen::MatrixXd& f = samples.values;
  const std::vector<double>& x = samples.times;
  if (out.size() != f.cols())
    throw std::invalid_argument("interpolate: out has " + std::to_string(out.size()) +
                                " entries but the signal has " + std::to_string(f.cols()) +
                                " components");
  if (x.empty() || static_cast<Eigen::Index>(x.size()) != f.rows())
    throw std::invalid_argument("interpolate: the signal has " + std::to_string(x.size()) +
                                " times and " + std::to_string(f.rows()) +
                                " samples; expected the same number, at least one");
  interpolate_unchecked(samples, t, out);
}

Eigen::MatrixXd numpy_gradient(const Eigen::MatrixXd& values, const std::vector<double>& times) {
  const Eigen::Index n = values.rows();
  if (static_cast<Eigen::Index>(times.size()) != n)
    throw std::invalid_argument("numpy_gradient: values has " + std::to_string(n) +
                                " samples but times has " + std::to_string(times.size()));
  if (n < 2)
    throw std::invalid_argument(
        "numpy_gradient: at least 2 samples are required for first-order edges, got " +
        std::to_string(n));
  check_sample_times("numpy_gradient", times);

  std::vector<double> dx(static_cast<std::size_t>(n - 1));
  for (std::size_t i = 0; i + 1 < times.size(); ++i)
    dx[i] = times[i + 1] - times[i];
  // numpy reduces the coordinates to one scalar spacing when every difference is equal.
  const bool uniform = std::all_of(dx.begin(), dx.end(), [&](double d) { return d == dx.front(); });

  Eigen::MatrixXd out(n, values.cols());
  if (uniform) {
    // f'_i = (f_{i+1} − f_{i−1}) / (2 h)
    const double two_h = 2.0 * dx.front();
    for (Eigen::Index i = 1; i + 1 < n; ++i)
      out.row(i) = (values.row(i + 1) - values.row(i - 1)) / two_h;
  } else {
    // f'_i = a f_{i−1} + b f_i + c f_{i+1}, the second-order non-uniform formula with
    // h1 = t_i − t_{i−1}, h2 = t_{i+1} − t_i, evaluated in numpy's order.
    for (Eigen::Index i = 1; i + 1 < n; ++i) {
      const double dx1 = dx[static_cast<std::size_t>(i - 1)];
      const double dx2 = dx[static_cast<std::size_t>(i)];
      const double a = -(dx2) / (dx1 * (dx1 + dx2));
      const double b = (dx2 - dx1) / (dx1 * dx2);
      const double c = dx1 / (dx2 * (dx1 + dx2));
      out.row(i) = a * values.row(i - 1) + b * values.row(i) + c * values.row(i + 1);
    }
  }
  // First-order one-sided differences at both ends.
  out.row(0) = (values.row(1) - values.row(0)) / dx.front();
  out.row(n - 1) = (values.row(n - 1) - values.row(n - 2)) / dx.back();
  return out;
}

SampledJointReference::SampledJointReference(std::vector<double> times, Eigen::MatrixXd q,
                                             Eigen::MatrixXd dq, Eigen::MatrixXd ddq) {
  check_signal_set("SampledJointReference", "q", times, q, dq, ddq, "dq", "ddq");
  q_ = SampledSignal{.times = times, .values = std::move(q)};
  dq_ = SampledSignal{.times = times, .values = std::move(dq)};
  ddq_ = SampledSignal{.times = std::move(times), .values = std::move(ddq)};
}

SampledJointReference SampledJointReference::from_positions(std::vector<double> times,
                                                            Eigen::MatrixXd q) {
  Eigen::MatrixXd dq = numpy_gradient(q, times);
  Eigen::MatrixXd ddq = numpy_gradient(dq, times);
  return SampledJointReference(std::move(times), std::move(q), std::move(dq), std::move(ddq));
}

void SampledJointReference::sample(double t, Eigen::Ref<Eigen::VectorXd> q,
                                   Eigen::Ref<Eigen::VectorXd> dq,
                                   Eigen::Ref<Eigen::VectorXd> ddq) const {
  // The signals were checked at construction; the outputs have dof() entries by contract.
  interpolate_unchecked(q_, t, q);
  interpolate_unchecked(dq_, t, dq);
  interpolate_unchecked(ddq_, t, ddq);
}

SampledTaskReference::SampledTaskReference(std::vector<double> times, Eigen::MatrixX2d p,
                                           Eigen::MatrixX2d dp, Eigen::MatrixX2d ddp) {
  check_signal_set("SampledTaskReference", "p", times, p, dp, ddp, "dp", "ddp");
  p_ = SampledSignal{.times = times, .values = std::move(p)};
  dp_ = SampledSignal{.times = times, .values = std::move(dp)};
  ddp_ = SampledSignal{.times = std::move(times), .values = std::move(ddp)};
}

SampledTaskReference SampledTaskReference::from_positions(std::vector<double> times,
                                                          Eigen::MatrixX2d p) {
  Eigen::MatrixX2d dp = numpy_gradient(p, times);
  Eigen::MatrixX2d ddp = numpy_gradient(dp, times);
  return SampledTaskReference(std::move(times), std::move(p), std::move(dp), std::move(ddp));
}

TaskSample SampledTaskReference::sample(double t) const {
  TaskSample s;
  // The signals were checked at construction (two columns each, like s.p).
  interpolate_unchecked(p_, t, s.p);
  interpolate_unchecked(dp_, t, s.dp);
  interpolate_unchecked(ddp_, t, s.ddp);
  return s;
}

}  // namespace skelarm
