#pragma once
/// @file The in-memory StateLog: a time series of frames with named float64 channels.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/model/arm_model.hpp"
#include "engine/sim/meta.hpp"

namespace skelarm {

/// Description of one channel. width 0 = scalar channel (shape (N,)), k >= 1 = vector (N, k).
struct ChannelInfo {
  std::string name{};                  ///< unique within a log; not "time" or "__meta__"
  int width{0};                        ///< 0 = scalar, k = k values per frame
  std::string unit{};                  ///< SI unit ("rad", "N*m", "1")
  std::string label{};                 ///< what the channel shows, for plots
  std::vector<std::string> columns{};  ///< one name per value (empty = none)
  bool operator==(const ChannelInfo&) const = default;
};

/// Columns "j1".."jn".
std::vector<std::string> joint_columns(int n);

/// A StateLog: time plus channels fixed before the first frame, frames appended in order.
class StateLog {
 public:
  StateLog() = default;

  /// Add a channel; only before the first frame. Throws std::invalid_argument on a duplicate
  /// name, an empty name, a name "time", or when frames exist. Returns the channel index.
  int add_channel(ChannelInfo info);
  /// Reserve memory for `frames` frames so recording them does not allocate.
  void reserve(std::size_t frames);

  /// Start a new frame at time t; its channel values are zero until set.
  void begin_frame(double t);
  /// Set channel `index` of the last frame. `values` has max(width, 1) entries.
  void set(int index, const Eigen::Ref<const Eigen::VectorXd>& values);
  void set(int index, double value);

  std::size_t frames() const { return time_.size(); }
  const std::vector<double>& time() const { return time_; }
  const std::vector<ChannelInfo>& channels() const { return channels_; }
  /// Channel index by name, or -1.
  int find(const std::string& name) const;
  /// Channel index by name; throws std::out_of_range naming the channel and the ones present.
  int index(const std::string& name) const;
  const ChannelInfo& info(int index) const { return channels_[static_cast<std::size_t>(index)]; }
  /// Values of channel `index` at `frame` (a row of max(width, 1) doubles).
  Eigen::Map<const Eigen::VectorXd> at(int index, std::size_t frame) const;
  /// Whole channel as a frames × max(width, 1) row-major matrix view.
  Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> data(
      int index) const;
  /// Raw row-major data of a channel (for writers and readers).
  const std::vector<double>& raw(int index) const { return data_[static_cast<std::size_t>(index)]; }
  /// Replace a whole channel's data (readers): `values` has frames()·max(width,1) doubles.
  void set_raw(int index, std::vector<double> values);
  /// Replace the time vector (readers); channels must be filled with set_raw afterwards.
  void set_time(std::vector<double> time);

  /// The arm the log was recorded with (absent for logs without a [skeleton] table).
  std::optional<ArmModel> arm;
  /// What produced the log (controller name or program).
  std::string producer;
  /// ISO-8601 UTC creation time; empty until a writer stamps it.
  std::string created_at;
  /// Free-form tables: source_config, run, provenance and anything else (preserved on load/save).
  MetaValue extra;
  /// Top-level metadata tables/keys this program does not interpret (preserved on load/save).
  MetaValue unknown;

  /// Everything equal (time, channels, values, metadata), wall-clock channels included.
  bool operator==(const StateLog& other) const;
  /// As ==, but the values of timing channels are not compared: what a determinism check
  /// (the same run twice) expects to be bit-identical.
  bool equal_except_timing(const StateLog& other) const;

  /// True for a channel that records wall-clock time (mpc_solve_time): its values differ from
  /// run to run, so determinism comparisons leave them out.
  static bool is_timing_channel(std::string_view name);
  /// The names of the timing channels.
  static const std::vector<std::string>& timing_channels();

 private:
  std::vector<double> time_;
  std::vector<ChannelInfo> channels_;
  std::vector<std::vector<double>> data_;
};

/// Every `stride`-th frame of `log` (the first always; the last too), keeping only the named
/// channels (all when `channels` is empty) and the metadata. Throws std::invalid_argument for
/// stride < 1 or an unknown channel name.
StateLog decimate(const StateLog& log, int stride, const std::vector<std::string>& channels = {});

}  // namespace skelarm
