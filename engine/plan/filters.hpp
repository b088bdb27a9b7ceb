#pragma once
/// @file Zero-phase smoothing of uniformly sampled series, as the reference implementation applies
/// it to a recorded reference before resampling: first-order and Butterworth low-pass filters run
/// forward and backward, moving-average and Savitzky–Golay kernels applied once (they are
/// symmetric, hence phase-free).

#include <Eigen/Core>
#include <string>
#include <variant>

namespace skelarm {

/// No smoothing: the samples pass unchanged.
struct NoFilter {
  bool operator==(const NoFilter&) const = default;
};

/// First-order RC low-pass, y_i = y_{i−1} + α (x_i − y_{i−1}), α = Δt / (RC + Δt), RC = 1/(2π f_c).
struct LowpassFilter {
  double cutoff_hz{0.0};  ///< f_c (Hz), 0 < f_c < Nyquist
  bool operator==(const LowpassFilter&) const = default;
};

/// Butterworth low-pass of order n by the bilinear transform with a pre-warped cutoff, unit DC
/// gain.
struct ButterworthFilter {
  double cutoff_hz{0.0};  ///< f_c (Hz), 0 < f_c < Nyquist
  int order{2};           ///< n >= 1
  bool operator==(const ButterworthFilter&) const = default;
};

/// Centred moving average over an odd window of samples.
struct MovingAverageFilter {
  int window{0};  ///< W (samples), odd, >= 1
  bool operator==(const MovingAverageFilter&) const = default;
};

/// Savitzky–Golay: value at the window centre of the least-squares polynomial fit.
struct SavgolFilter {
  int window{0};     ///< W (samples), odd, >= 1
  int polyorder{2};  ///< p, 0 <= p < W
  bool operator==(const SavgolFilter&) const = default;
};

/// One smoothing filter, by kind.
using FilterSpec =
    std::variant<NoFilter, LowpassFilter, ButterworthFilter, MovingAverageFilter, SavgolFilter>;

/// The kind's name as in a scenario file ("none", "lowpass", "butterworth", "moving_average",
/// "savgol").
std::string filter_kind(const FilterSpec& spec);

/// Samples added at each end before filtering: 3·order (odd extension) for Butterworth, W/2
/// (mirror) for the window kinds, 0 for the first-order low-pass and none.
int filter_padding(const FilterSpec& spec);

/// Throws std::invalid_argument, naming the filter and the value, when the spec cannot be applied
/// to `samples` samples taken every `dt` seconds: a cutoff not in (0, Nyquist = 1/(2 dt)), an order
/// < 1, an even or non-positive window, a polyorder outside [0, window), a non-positive dt, or a
/// series not longer than the padding (at least one sample for the low-pass).
void validate(const FilterSpec& spec, double dt, Eigen::Index samples);

/// Coefficients of a causal IIR filter, b(z)/a(z), with a[0] = 1.
struct IirCoefficients {
  Eigen::VectorXd b;  ///< numerator, highest power of z first
  Eigen::VectorXd a;  ///< denominator, a[0] = 1
};

/// First-order low-pass: b = [α], a = [1, α − 1].
IirCoefficients first_order_lowpass(double cutoff_hz, double dt);
/// Butterworth low-pass of order n (bilinear, pre-warped, unit gain at DC).
IirCoefficients butterworth_lowpass(int order, double cutoff_hz, double dt);
/// Steady-state initial state zi of the transposed direct form II for a unit step input (so that
/// lfilter(b, a, x, zi·x_0) starts at rest at x_0), length max(|a|, |b|) − 1.
Eigen::VectorXd steady_state_initial(const IirCoefficients& filter);
/// The Savitzky–Golay smoothing kernel: centre row of pinv(A), A_kj = z_k^j, z = −W/2 … W/2.
Eigen::VectorXd savgol_kernel(int window, int polyorder);

/// Smooth each column of `samples` (one row per sample, spacing `dt` s) with zero phase: IIR
/// kinds forward then backward with steady-state initial conditions (Butterworth on the series
/// padded by odd extension of filter_padding() samples at each end), window kinds as one
/// centred convolution with mirrored ends (x_{−k} = x_k). Validates first (see validate()).
Eigen::MatrixXd apply_zero_phase(const FilterSpec& spec, double dt,
                                 const Eigen::Ref<const Eigen::MatrixXd>& samples);

}  // namespace skelarm
