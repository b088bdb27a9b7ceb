// Tests of engine/plan/filters.cpp: validation messages, DC and polynomial preservation, zero
// phase, the Butterworth magnitude at the cutoff, the Savitzky–Golay kernel, and conformance with
// the algorithm that reproduces the reference implementation's smoothed logs.

#include "engine/plan/filters.hpp"

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace skelarm {
namespace {

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;

// Sums of O(1) values over at most a few hundred samples round at ~1e-14.
constexpr double kRoundTol = 1e-12;

std::vector<FilterSpec> every_kind() {
  return {NoFilter{},
          LowpassFilter{.cutoff_hz = 5.0},
          ButterworthFilter{.cutoff_hz = 8.0, .order = 4},
          ButterworthFilter{.cutoff_hz = 2.0, .order = 1},
          MovingAverageFilter{.window = 5},
          SavgolFilter{.window = 7, .polyorder = 2}};
}

// |b(z)/a(z)| at z = exp(jωΔt), ω = 2π f.
double magnitude(const IirCoefficients& f, double frequency_hz, double dt) {
  const std::complex<double> zinv =
      std::exp(std::complex<double>(0, -2 * std::numbers::pi * frequency_hz * dt));
  std::complex<double> num = 0, den = 0, power = 1;
  for (Eigen::Index k = 0; k < std::max(f.a.size(), f.b.size()); ++k, power *= zinv) {
    if (k < f.b.size()) num += f.b[k] * power;
    if (k < f.a.size()) den += f.a[k] * power;
  }
  return std::abs(num / den);
}

void require_invalid(const FilterSpec& spec, double dt, Eigen::Index n, const std::string& text) {
  REQUIRE_THROWS_WITH(validate(spec, dt, n), Contains(text));
  REQUIRE_THROWS_AS(
      apply_zero_phase(spec, dt, Eigen::MatrixXd::Zero(std::max<Eigen::Index>(n, 0), 1)),
      std::invalid_argument);
}

}  // namespace

TEST_CASE("filters: invalid combinations are refused with a message naming the value",
          "[filters]") {
  require_invalid(MovingAverageFilter{.window = 4}, 0.02, 100, "window must be an odd number");
  require_invalid(SavgolFilter{.window = 6, .polyorder = 2}, 0.02, 100, "got 6");
  require_invalid(SavgolFilter{.window = 5, .polyorder = 5}, 0.02, 100,
                  "polyorder must be in [0, window = 5), got 5");
  require_invalid(LowpassFilter{.cutoff_hz = 25.0}, 0.02, 100, "below the Nyquist frequency");
  require_invalid(ButterworthFilter{.cutoff_hz = 30.0, .order = 2}, 0.02, 100, "got 30");
  require_invalid(LowpassFilter{.cutoff_hz = 0.0}, 0.02, 100, "cutoff_hz must be in (0, 25)");
  require_invalid(ButterworthFilter{.cutoff_hz = 5.0, .order = 0}, 0.02, 100,
                  "order must be >= 1, got 0");
  require_invalid(ButterworthFilter{.cutoff_hz = 5.0, .order = 4}, 0.02, 12,
                  "the series has 12 samples but needs more than 12");
  require_invalid(SavgolFilter{.window = 7, .polyorder = 2}, 0.02, 3, "needs more than 3");
  require_invalid(LowpassFilter{.cutoff_hz = 5.0}, 0.02, 0, "the series has 0 samples");
  require_invalid(LowpassFilter{.cutoff_hz = 5.0}, 0.0, 10, "dt must be > 0");
  REQUIRE_NOTHROW(validate(ButterworthFilter{.cutoff_hz = 5.0, .order = 4}, 0.02, 13));
  REQUIRE(filter_kind(SavgolFilter{}) == "savgol");
}

TEST_CASE("filters: a constant (DC) series passes every kind unchanged", "[filters]") {
  const Eigen::MatrixXd dc = Eigen::MatrixXd::Constant(50, 3, 0.7);
  for (const FilterSpec& spec : every_kind()) {
    INFO(filter_kind(spec));
    const Eigen::MatrixXd out = apply_zero_phase(spec, 0.02, dc);
    REQUIRE((out - dc).cwiseAbs().maxCoeff() < kRoundTol);
  }
}

TEST_CASE("filters: window kinds reproduce polynomials exactly in the interior", "[filters]") {
  const int n = 40;
  Eigen::MatrixXd series(n, 2);
  for (int i = 0; i < n; ++i) {
    const double t = 0.02 * i;
    series(i, 0) = 0.3 + 2.0 * t;                // linear trend
    series(i, 1) = 0.3 - 1.0 * t + 4.0 * t * t;  // quadratic
  }
  const Eigen::MatrixXd ma = apply_zero_phase(MovingAverageFilter{.window = 7}, 0.02, series);
  const Eigen::MatrixXd sg =
      apply_zero_phase(SavgolFilter{.window = 7, .polyorder = 2}, 0.02, series);
  for (int i = 3; i < n - 3; ++i) {
    REQUIRE_THAT(ma(i, 0), WithinAbs(series(i, 0), kRoundTol));
    REQUIRE_THAT(sg(i, 0), WithinAbs(series(i, 0), kRoundTol));
    REQUIRE_THAT(sg(i, 1), WithinAbs(series(i, 1), kRoundTol));
  }
  // The mirrored ends bend a trend, so the interior restriction is not vacuous.
  REQUIRE(std::abs(ma(0, 0) - series(0, 0)) > 1e-3);
}

TEST_CASE("filters: zero phase — a symmetric pulse stays symmetric and does not move",
          "[filters]") {
  const int n = 401, centre = 200;
  Eigen::MatrixXd pulse(n, 1);
  for (int i = 0; i < n; ++i)
    pulse(i, 0) = std::exp(-0.5 * std::pow((i - centre) / 6.0, 2));
  for (const FilterSpec& spec : every_kind()) {
    INFO(filter_kind(spec));
    const Eigen::MatrixXd out = apply_zero_phase(spec, 0.02, pulse);
    Eigen::Index peak = 0;
    out.col(0).maxCoeff(&peak);
    REQUIRE(peak == centre);
    // The responses decay to ~1e-30 before the ends, so only rounding breaks the symmetry.
    for (int k = 1; k <= centre; ++k)
      REQUIRE_THAT(out(centre - k, 0), WithinAbs(out(centre + k, 0), 1e-12));
  }
  // A causal one-pass filter would delay the peak: the test can fail.
  const IirCoefficients f = first_order_lowpass(2.0, 0.02);
  double y = 0, best = 0;
  int best_at = 0;
  for (int i = 0; i < n; ++i) {
    y = f.b[0] * pulse(i, 0) - f.a[1] * y;
    if (y > best) best = y, best_at = i;
  }
  REQUIRE(best_at > centre);
}

TEST_CASE("filters: Butterworth is −3 dB at the cutoff (−6 dB forward-backward), 1 at DC",
          "[filters]") {
  for (int order = 1; order <= 6; ++order) {
    for (double fc : {1.0, 5.0, 12.0}) {
      INFO("order " << order << ", cutoff " << fc);
      const IirCoefficients f = butterworth_lowpass(order, fc, 0.02);
      // Σa ~ (2π f_c Δt)^n is small for low cutoffs: the DC sums round at ε/Σa ≲ 1e-10.
      REQUIRE_THAT(magnitude(f, 0.0, 0.02), WithinAbs(1.0, 1e-9));
      REQUIRE_THAT(magnitude(f, fc, 0.02), WithinAbs(1.0 / std::sqrt(2.0), 1e-9));
      REQUIRE(magnitude(f, 2 * fc, 0.02) < 1.0 / std::sqrt(2.0));
    }
  }
  // Applied zero-phase to a long sinusoid at the cutoff: amplitude |H|² = 1/2 in the interior.
  const int n = 4000;
  const double dt = 0.002, fc = 10.0;
  Eigen::MatrixXd sine(n, 1);
  for (int i = 0; i < n; ++i)
    sine(i, 0) = std::sin(2 * std::numbers::pi * fc * dt * i);
  const Eigen::MatrixXd out =
      apply_zero_phase(ButterworthFilter{.cutoff_hz = fc, .order = 3}, dt, sine);
  const double amplitude = out.col(0).segment(1000, 2000).cwiseAbs().maxCoeff();
  REQUIRE_THAT(amplitude, WithinAbs(0.5, 2e-3));
}

TEST_CASE("filters: coefficients and kernels by hand", "[filters]") {
  // α = Δt / (RC + Δt), RC = 1/(2π·5) s.
  const double rc = 1.0 / (2 * std::numbers::pi * 5.0);
  const IirCoefficients lp = first_order_lowpass(5.0, 0.02);
  REQUIRE_THAT(lp.b[0], WithinAbs(0.02 / (rc + 0.02), 1e-15));
  REQUIRE_THAT(lp.a[1], WithinAbs(0.02 / (rc + 0.02) - 1.0, 1e-15));
  // The steady state of the one-pole filter is 1 − α.
  REQUIRE_THAT(steady_state_initial(lp)[0], WithinAbs(1.0 - lp.b[0], 1e-15));
  // Savitzky–Golay W = 5, p = 2: (−3, 12, 17, 12, −3)/35.
  const Eigen::VectorXd h = savgol_kernel(5, 2);
  const double expected[] = {-3, 12, 17, 12, -3};
  for (int k = 0; k < 5; ++k)
    REQUIRE_THAT(h[k], WithinAbs(expected[k] / 35.0, 1e-14));
  // p = 0 and p = 1 are the moving average.
  REQUIRE((savgol_kernel(7, 1) - Eigen::VectorXd::Constant(7, 1.0 / 7)).cwiseAbs().maxCoeff() <
          1e-14);
}

TEST_CASE("filters: conformance with the reference implementation's algorithm", "[filters]") {
  // /work/tools-local/issue13/conformance_values.py applies the numpy model that reproduces the
  // reference logs joint_track__* to 2e-15 (issue13-findings.md) to this synthetic series.
  // The io-level conformance against the logs themselves comes with the loader wiring.
  const int n = 60;
  const double dt = 0.02;
  Eigen::MatrixXd x(n, 1);
  for (int i = 0; i < n; ++i)
    x(i, 0) = std::sin(1.7 * i * dt) + 0.3 * i * dt + 0.05 * std::cos(7.3 * i);
  struct Case {
    FilterSpec spec;
    double values[6];  // at samples 0, 1, 5, 30, 58, 59
  };
  const Case cases[] = {
      {LowpassFilter{.cutoff_hz = 5.0},
       {0.069367125805072025, 0.081535849835144739, 0.20724851068267286, 1.0343035442212403,
        1.2580992291826312, 1.2493072699224432}},
      {ButterworthFilter{.cutoff_hz = 8.0, .order = 4},
       {0.049934774020424642, 0.04311413694606727, 0.21360391881598745, 1.0465930490612736,
        1.2589523288116762, 1.2129044377456024}},
      {ButterworthFilter{.cutoff_hz = 3.0, .order = 1},
       {0.072922901179084523, 0.088478783225942562, 0.20956478597253869, 1.0286055572320802,
        1.2396405335353529, 1.2225327906561261}},
      {MovingAverageFilter{.window = 5},
       {0.059568275116735743, 0.062049759033100525, 0.2031968300108509, 1.0382241527110907,
        1.257051691729913, 1.248284298617228}},
      {SavgolFilter{.window = 7, .polyorder = 2},
       {0.057675473955545231, 0.054501286124903667, 0.21182232908730531, 1.0534271076473856,
        1.240442955408438, 1.2215576423530567}},
  };
  const int at[] = {0, 1, 5, 30, 58, 59};
  for (const Case& c : cases) {
    INFO(filter_kind(c.spec));
    const Eigen::MatrixXd y = apply_zero_phase(c.spec, dt, x);
    // Recursions over 84 padded samples, in another operation order than numpy: ~1e-15.
    for (int k = 0; k < 6; ++k)
      REQUIRE_THAT(y(at[k], 0), WithinAbs(c.values[k], 1e-13));
  }
}

}  // namespace skelarm
