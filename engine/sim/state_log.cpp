#include "engine/sim/state_log.hpp"

#include <algorithm>
#include <cassert>
#include <stdexcept>

namespace skelarm {

std::vector<std::string> joint_columns(int n) {
  std::vector<std::string> cols;
  for (int i = 1; i <= n; ++i)
    cols.push_back("j" + std::to_string(i));
  return cols;
}

int StateLog::add_channel(ChannelInfo info) {
  if (!time_.empty())
    throw std::invalid_argument("StateLog: channel '" + info.name +
                                "' added after the first frame; channels are fixed by then");
  if (info.name.empty() || info.name == "time" || info.name == "__meta__")
    throw std::invalid_argument("StateLog: invalid channel name '" + info.name + "'");
  if (info.width < 0)
    throw std::invalid_argument("StateLog: channel '" + info.name + "' width < 0");
  if (find(info.name) >= 0)
    throw std::invalid_argument("StateLog: duplicate channel '" + info.name + "'");
  if (!info.columns.empty() && static_cast<int>(info.columns.size()) != std::max(info.width, 1))
    throw std::invalid_argument("StateLog: channel '" + info.name + "' has " +
                                std::to_string(info.columns.size()) + " column names for width " +
                                std::to_string(info.width));
  channels_.push_back(std::move(info));
  data_.emplace_back();
  return static_cast<int>(channels_.size()) - 1;
}

void StateLog::reserve(std::size_t frames) {
  time_.reserve(frames);
  for (std::size_t c = 0; c < channels_.size(); ++c)
    data_[c].reserve(frames * static_cast<std::size_t>(std::max(channels_[c].width, 1)));
}

void StateLog::begin_frame(double t) {
  time_.push_back(t);
  for (std::size_t c = 0; c < channels_.size(); ++c)
    data_[c].resize(data_[c].size() + static_cast<std::size_t>(std::max(channels_[c].width, 1)));
}

void StateLog::set(int index, const Eigen::Ref<const Eigen::VectorXd>& values) {
  assert(!time_.empty());
  auto& d = data_[static_cast<std::size_t>(index)];
  const auto w = static_cast<std::size_t>(std::max(info(index).width, 1));
  assert(static_cast<std::size_t>(values.size()) == w);
  std::copy(values.data(), values.data() + w, d.end() - static_cast<std::ptrdiff_t>(w));
}

void StateLog::set(int index, double value) {
  assert(!time_.empty());
  data_[static_cast<std::size_t>(index)].back() = value;
}

int StateLog::find(const std::string& name) const {
  for (std::size_t c = 0; c < channels_.size(); ++c)
    if (channels_[c].name == name) return static_cast<int>(c);
  return -1;
}

int StateLog::index(const std::string& name) const {
  const int i = find(name);
  if (i >= 0) return i;
  std::string have;
  for (const auto& c : channels_)
    have += (have.empty() ? "" : ", ") + c.name;
  throw std::out_of_range("StateLog: no channel '" + name +
                          "' (channels: " + (have.empty() ? "none" : have) + ")");
}

Eigen::Map<const Eigen::VectorXd> StateLog::at(int index, std::size_t frame) const {
  const auto w = static_cast<std::size_t>(std::max(info(index).width, 1));
  return Eigen::Map<const Eigen::VectorXd>(raw(index).data() + frame * w,
                                           static_cast<Eigen::Index>(w));
}

Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
StateLog::data(int index) const {
  const auto w = static_cast<Eigen::Index>(std::max(info(index).width, 1));
  return {raw(index).data(), static_cast<Eigen::Index>(frames()), w};
}

void StateLog::set_raw(int index, std::vector<double> values) {
  const auto w = static_cast<std::size_t>(std::max(info(index).width, 1));
  if (values.size() != frames() * w)
    throw std::invalid_argument("StateLog: channel '" + info(index).name + "' needs " +
                                std::to_string(frames() * w) + " values, got " +
                                std::to_string(values.size()));
  data_[static_cast<std::size_t>(index)] = std::move(values);
}

void StateLog::set_time(std::vector<double> time) {
  time_ = std::move(time);
  for (auto& d : data_)
    d.clear();
}

bool StateLog::operator==(const StateLog& o) const {
  return time_ == o.time_ && channels_ == o.channels_ && data_ == o.data_ && arm == o.arm &&
         producer == o.producer && created_at == o.created_at && extra == o.extra &&
         unknown == o.unknown;
}

bool StateLog::equal_except_timing(const StateLog& o) const {
  if (time_ != o.time_ || channels_ != o.channels_ || arm != o.arm || producer != o.producer ||
      created_at != o.created_at || extra != o.extra || unknown != o.unknown)
    return false;
  for (std::size_t c = 0; c < channels_.size(); ++c)
    if (!is_timing_channel(channels_[c].name) && data_[c] != o.data_[c]) return false;
  return true;
}

const std::vector<std::string>& StateLog::timing_channels() {
  // Wall-clock figures of the controllers; every other channel is a function of the run.
  static const std::vector<std::string> names{"mpc_solve_time"};
  return names;
}

bool StateLog::is_timing_channel(std::string_view name) {
  const auto& names = timing_channels();
  return std::find(names.begin(), names.end(), name) != names.end();
}

StateLog decimate(const StateLog& log, int stride, const std::vector<std::string>& channels) {
  if (stride < 1)
    throw std::invalid_argument("decimate: stride must be >= 1, got " + std::to_string(stride));
  std::vector<int> keep;
  if (channels.empty()) {
    for (int c = 0; c < static_cast<int>(log.channels().size()); ++c)
      keep.push_back(c);
  } else {
    for (const std::string& name : channels)
      keep.push_back(log.index(name));
  }
  StateLog out;
  for (int c : keep)
    out.add_channel(log.info(c));
  std::vector<std::size_t> frames;
  for (std::size_t k = 0; k < log.frames(); k += static_cast<std::size_t>(stride))
    frames.push_back(k);
  if (log.frames() > 0 && frames.back() != log.frames() - 1) frames.push_back(log.frames() - 1);
  out.reserve(frames.size());
  for (std::size_t k : frames) {
    out.begin_frame(log.time()[k]);
    for (std::size_t i = 0; i < keep.size(); ++i)
      out.set(static_cast<int>(i), log.at(keep[i], k));
  }
  out.arm = log.arm;
  out.producer = log.producer;
  out.created_at = log.created_at;
  out.extra = log.extra;
  out.unknown = log.unknown;
  return out;
}

}  // namespace skelarm
