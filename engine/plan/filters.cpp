#include "engine/plan/filters.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "engine/base/text.hpp"

namespace skelarm {

namespace {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

[[noreturn]] void invalid(const std::string& kind, const std::string& what) {
  throw std::invalid_argument("filter " + kind + ": " + what);
}

void check_cutoff(const std::string& kind, double cutoff_hz, double dt) {
  const double nyquist = 0.5 / dt;
  if (!std::isfinite(cutoff_hz) || cutoff_hz <= 0 || cutoff_hz >= nyquist)
    invalid(kind, "cutoff_hz must be in (0, " + format_number(nyquist) +
                      ") Hz (below the Nyquist frequency of the " + format_number(dt) +
                      " s sampling), got " + format_number(cutoff_hz));
}

void check_window(const std::string& kind, int window) {
  if (window < 1 || window % 2 == 0)
    invalid(kind, "window must be an odd number of samples >= 1, got " + std::to_string(window));
}

// Transposed direct form II, in place over x[begin, end) with step ±1, from state z (consumed).
void lfilter(const Eigen::VectorXd& b, const Eigen::VectorXd& a, Eigen::VectorXd& z,
             std::vector<double>& x) {
  const Eigen::Index n = z.size();
  for (double& xi : x) {
    const double yi = b[0] * xi + (n > 0 ? z[0] : 0.0);
    for (Eigen::Index k = 0; k + 1 < n; ++k)
      z[k] = b[k + 1] * xi + z[k + 1] - a[k + 1] * yi;
    if (n > 0) z[n - 1] = b[n] * xi - a[n] * yi;
    xi = yi;
  }
}

// b and a padded with zeros to a common length.
IirCoefficients common_length(const IirCoefficients& f) {
  const Eigen::Index n = std::max(f.a.size(), f.b.size());
  IirCoefficients out{.b = Eigen::VectorXd::Zero(n), .a = Eigen::VectorXd::Zero(n)};
  out.b.head(f.b.size()) = f.b;
  out.a.head(f.a.size()) = f.a;
  return out;
}

// Forward-backward IIR on one column, padded by odd extension of `pad` samples at each end.
void filtfilt_column(const IirCoefficients& f, const Eigen::VectorXd& zi, int pad,
                     const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) {
  const Eigen::Index n = x.size();
  std::vector<double> ext(static_cast<std::size_t>(n + 2 * pad));
  for (int k = 0; k < pad; ++k) {
    ext[static_cast<std::size_t>(k)] = 2 * x[0] - x[pad - k];
    ext[static_cast<std::size_t>(n + pad + k)] = 2 * x[n - 1] - x[n - 2 - k];
  }
  for (Eigen::Index i = 0; i < n; ++i)
    ext[static_cast<std::size_t>(pad + i)] = x[i];
  Eigen::VectorXd z = zi * ext.front();
  lfilter(f.b, f.a, z, ext);
  std::reverse(ext.begin(), ext.end());
  z = zi * ext.front();
  lfilter(f.b, f.a, z, ext);
  for (Eigen::Index i = 0; i < n; ++i)
    out[i] = ext[static_cast<std::size_t>(n - 1 + pad - i)];
}

// Centred convolution with a symmetric kernel, mirrored ends (x_{−k} = x_k, x_{n−1+k} = x_{n−1−k}).
void convolve_mirrored(const Eigen::VectorXd& h, const Eigen::Ref<const Eigen::VectorXd>& x,
                       Eigen::Ref<Eigen::VectorXd> out) {
  const Eigen::Index n = x.size();
  const Eigen::Index m = h.size() / 2;
  for (Eigen::Index i = 0; i < n; ++i) {
    double sum = 0.0;
    for (Eigen::Index k = -m; k <= m; ++k) {
      Eigen::Index j = i + k;
      if (j < 0) j = -j;
      if (j > n - 1) j = 2 * (n - 1) - j;
      sum += h[k + m] * x[j];
    }
    out[i] = sum;
  }
}

// Coefficients of Π (z − r_k), highest power first, real part.
Eigen::VectorXd real_polynomial(const std::vector<std::complex<double>>& roots) {
  std::vector<std::complex<double>> c{1.0};
  for (const std::complex<double>& r : roots) {
    c.push_back(0.0);
    for (std::size_t k = c.size() - 1; k > 0; --k)
      c[k] -= r * c[k - 1];
  }
  Eigen::VectorXd out(static_cast<Eigen::Index>(c.size()));
  for (std::size_t k = 0; k < c.size(); ++k)
    out[static_cast<Eigen::Index>(k)] = c[k].real();
  return out;
}

}  // namespace

std::string filter_kind(const FilterSpec& spec) {
  return std::visit(Overloaded{[](const NoFilter&) { return "none"; },
                               [](const LowpassFilter&) { return "lowpass"; },
                               [](const ButterworthFilter&) { return "butterworth"; },
                               [](const MovingAverageFilter&) { return "moving_average"; },
                               [](const SavgolFilter&) { return "savgol"; }},
                    spec);
}

int filter_padding(const FilterSpec& spec) {
  return std::visit(
      Overloaded{[](const NoFilter&) { return 0; }, [](const LowpassFilter&) { return 0; },
                 [](const ButterworthFilter& f) { return 3 * f.order; },
                 [](const MovingAverageFilter& f) { return f.window / 2; },
                 [](const SavgolFilter& f) { return f.window / 2; }},
      spec);
}

void validate(const FilterSpec& spec, double dt, Eigen::Index samples) {
  const std::string kind = filter_kind(spec);
  if (!std::isfinite(dt) || dt <= 0) invalid(kind, "dt must be > 0 s, got " + format_number(dt));
  std::visit(
      Overloaded{[](const NoFilter&) {},
                 [&](const LowpassFilter& f) { check_cutoff(kind, f.cutoff_hz, dt); },
                 [&](const ButterworthFilter& f) {
                   if (f.order < 1)
                     invalid(kind, "order must be >= 1, got " + std::to_string(f.order));
                   check_cutoff(kind, f.cutoff_hz, dt);
                 },
                 [&](const MovingAverageFilter& f) { check_window(kind, f.window); },
                 [&](const SavgolFilter& f) {
                   check_window(kind, f.window);
                   if (f.polyorder < 0 || f.polyorder >= f.window)
                     invalid(kind, "polyorder must be in [0, window = " + std::to_string(f.window) +
                                       "), got " + std::to_string(f.polyorder));
                 }},
      spec);
  const int pad = filter_padding(spec);
  if (samples < 1 || samples <= pad)
    invalid(kind, "the series has " + std::to_string(samples) + " samples but needs more than " +
                      std::to_string(pad) + " (the padding at each end)");
}

IirCoefficients first_order_lowpass(double cutoff_hz, double dt) {
  const double rc = 1.0 / (2.0 * std::numbers::pi * cutoff_hz);
  const double alpha = dt / (rc + dt);
  return {.b = Eigen::VectorXd::Constant(1, alpha), .a = Eigen::Vector2d(1.0, alpha - 1.0)};
}

IirCoefficients butterworth_lowpass(int order, double cutoff_hz, double dt) {
  // Pre-warped analog cutoff; poles on the left half circle; bilinear z = (2/Δt + s)/(2/Δt − s).
  const double fs2 = 2.0 / dt;
  const double wa = fs2 * std::tan(std::numbers::pi * cutoff_hz * dt);
  std::vector<std::complex<double>> poles, zeros(static_cast<std::size_t>(order), -1.0);
  for (int k = 0; k < order; ++k) {
    const double angle = std::numbers::pi * (2 * k + 1) / (2.0 * order) + std::numbers::pi / 2;
    const std::complex<double> s = wa * std::exp(std::complex<double>(0.0, angle));
    poles.push_back((fs2 + s) / (fs2 - s));
  }
  IirCoefficients f{.b = real_polynomial(zeros), .a = real_polynomial(poles)};
  f.b *= f.a.sum() / f.b.sum();  // unit gain at z = 1
  return f;
}

Eigen::VectorXd steady_state_initial(const IirCoefficients& filter) {
  const IirCoefficients f = common_length(filter);
  const Eigen::Index n = f.a.size() - 1;
  if (n == 0) return Eigen::VectorXd();
  // (I − Aᵀ) zi = b[1:] − a[1:] b_0 with A the companion matrix of a.
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  companion.row(0) = -f.a.tail(n).transpose();
  companion.bottomLeftCorner(n - 1, n - 1).setIdentity();
  const Eigen::MatrixXd system = Eigen::MatrixXd::Identity(n, n) - companion.transpose();
  const Eigen::VectorXd rhs = f.b.tail(n) - f.a.tail(n) * f.b[0];
  return system.partialPivLu().solve(rhs);
}

Eigen::VectorXd savgol_kernel(int window, int polyorder) {
  const int m = window / 2;
  Eigen::MatrixXd vander(window, polyorder + 1);
  for (int k = 0; k < window; ++k)
    for (int j = 0; j <= polyorder; ++j)
      vander(k, j) = std::pow(double(k - m), j);
  return vander.completeOrthogonalDecomposition().pseudoInverse().row(0).transpose();
}

Eigen::MatrixXd apply_zero_phase(const FilterSpec& spec, double dt,
                                 const Eigen::Ref<const Eigen::MatrixXd>& samples) {
  validate(spec, dt, samples.rows());
  Eigen::MatrixXd out(samples.rows(), samples.cols());
  auto iir = [&](const IirCoefficients& f, int pad) {
    const IirCoefficients g = common_length(f);
    const Eigen::VectorXd zi = steady_state_initial(g);
    for (Eigen::Index c = 0; c < samples.cols(); ++c)
      filtfilt_column(g, zi, pad, samples.col(c), out.col(c));
  };
  auto fir = [&](const Eigen::VectorXd& h) {
    for (Eigen::Index c = 0; c < samples.cols(); ++c)
      convolve_mirrored(h, samples.col(c), out.col(c));
  };
  std::visit(
      Overloaded{[&](const NoFilter&) { out = samples; },
                 [&](const LowpassFilter& f) { iir(first_order_lowpass(f.cutoff_hz, dt), 0); },
                 [&](const ButterworthFilter& f) {
                   iir(butterworth_lowpass(f.order, f.cutoff_hz, dt), 3 * f.order);
                 },
                 [&](const MovingAverageFilter& f) {
                   fir(Eigen::VectorXd::Constant(f.window, 1.0 / f.window));
                 },
                 [&](const SavgolFilter& f) { fir(savgol_kernel(f.window, f.polyorder)); }},
      spec);
  return out;
}

}  // namespace skelarm
