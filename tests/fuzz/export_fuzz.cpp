// libFuzzer target for the exporters of a parsed log: `skelarm export` (CSV, JSON, and a
// decimated .sklog.npz) and `skelarm export-config` (the scenario in [extra.source_config] as
// TOML), after skelarm::io::read_state_log_bytes.
//
// An input is a log described in plain bytes so that mutations reach the exporters instead of
// breaking a zip archive: the metadata TOML text, optionally followed by a NUL byte and raw
// little-endian doubles. The channels are those [channels.<name>] describes (the width is the
// number of `columns`, 0 without them); the doubles, taken in turn, fill time and the channels
// (all bit patterns: NaN, infinities, subnormals), or a fixed pattern fills 3 frames when there
// are none. The members are zipped with write_npz and read back as a log.
//
// Contract checked: the reader accepts the log or throws LogFormatError; for a log it accepts,
// nothing below may throw:
//  - the CSV and JSON exports are well-formed (fuzz_oracles.hpp: check_exports);
//  - the log written again, and decimated with stride 2, reads back (the same log);
//  - export-config: [extra.source_config] writes as TOML (meta_to_toml); when that text parses
//    as a scenario (or throws InputError), save_scenario of it parses again into the same
//    scenario and saves to the same text.

#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/io/input_error.hpp"
#include "engine/io/meta_toml.hpp"
#include "engine/io/npy.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "fuzz_oracles.hpp"

namespace {

using namespace skelarm_fuzz;  // NOLINT: the shared oracles
using skelarm::io::NpzMember;
using Bytes = std::vector<std::uint8_t>;

constexpr std::size_t kMaxChannels = 8;
constexpr std::size_t kMaxWidth = 8;
constexpr std::size_t kMaxFrames = 64;

/// The channels the metadata describes: name and width (columns, 0 for none).
std::vector<std::pair<std::string, std::size_t>> described_channels(const MetaValue& meta) {
  std::vector<std::pair<std::string, std::size_t>> out;
  const MetaValue* channels = meta.find("channels");
  if (!channels || !channels->is_table()) return out;
  for (const auto& [name, d] : channels->table()) {
    if (out.size() == kMaxChannels) break;
    if (name == "time" || name == "__meta__") continue;
    const MetaValue* columns = d.is_table() ? d.find("columns") : nullptr;
    const std::size_t width = columns && columns->is_array() ? columns->array().size() : 0;
    out.emplace_back(name, std::min(width, kMaxWidth));
  }
  return out;
}

/// Doubles from `raw` in turn (8 bytes each, little-endian), or from a fixed pattern.
class Values {
 public:
  explicit Values(std::string_view raw) : raw_(raw) {}
  double next() {
    static constexpr double kPattern[] = {0.0, -0.0, 0.1, 1e308, -1e-310, 42.0, -7.5};
    if (raw_.size() < 8) return kPattern[at_++ % std::size(kPattern)];
    std::uint64_t bits = 0;
    std::memcpy(&bits, raw_.data() + 8 * (at_++ % (raw_.size() / 8)), 8);
    return std::bit_cast<double>(bits);
  }

 private:
  std::string_view raw_;
  std::size_t at_{0};
};

/// The log's members: time, the described channels, and the metadata text.
std::vector<NpzMember> log_members(std::string_view meta_text, std::string_view raw,
                                   const MetaValue& meta) {
  const auto channels = described_channels(meta);
  std::size_t row = 1;
  for (const auto& c : channels)
    row += std::max<std::size_t>(c.second, 1);
  const std::size_t frames = raw.size() < 8 ? 3 : std::min(kMaxFrames, raw.size() / 8 / row);
  Values values(raw);
  std::vector<double> time(frames);
  for (double& t : time)
    t = values.next();
  std::vector<NpzMember> members{{"time.npy", skelarm::io::encode_npy(time, std::vector{frames})}};
  for (const auto& [name, width] : channels) {
    std::vector<double> data(frames * std::max<std::size_t>(width, 1));
    for (double& v : data)
      v = values.next();
    const std::vector<std::size_t> shape =
        width == 0 ? std::vector{frames} : std::vector{frames, width};
    members.push_back({name + ".npy", skelarm::io::encode_npy(data, shape)});
  }
  members.push_back({"__meta__.npy", skelarm::io::encode_npy_string(meta_text)});
  return members;
}

/// export-config: the embedded scenario as TOML, and that scenario saved and read again.
void check_config_export(const StateLog& log) {
  const MetaValue* config = log.extra.find("source_config");
  if (!config || !config->is_table()) return;
  const std::string text = skelarm::io::meta_to_toml(*config);
  skelarm::Scenario s;
  try {
    s = skelarm::io::parse_scenario(text, "config.toml");
  } catch (const skelarm::io::InputError&) {
    return;  // the documented rejection: export-config reports it
  }
  const std::string saved = skelarm::io::save_scenario(s);
  skelarm::Scenario again;
  try {
    again = skelarm::io::parse_scenario(saved, "config.toml");  // the name comes from it
  } catch (const skelarm::io::InputError& e) {
    std::fprintf(stderr, "export_fuzz: %s\n", e.what());
    finding("export-config wrote a scenario that does not read back");
  }
  if (!(again == s)) finding("export-config: the scenario differs after save/parse");
  if (skelarm::io::save_scenario(again) != saved) finding("export-config: save is no fixed point");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  const std::string_view meta_text = input.substr(0, nul);
  const std::string_view raw = nul == std::string_view::npos ? "" : input.substr(nul + 1);
  MetaValue meta;
  try {
    meta = skelarm::io::meta_from_toml(meta_text, "__meta__.npy");
  } catch (const skelarm::io::InputError&) {
    return 0;  // not a log's metadata (meta_toml_fuzz covers this path)
  }
  Bytes zip;
  try {
    zip = skelarm::io::write_npz(log_members(meta_text, raw, meta));
  } catch (const std::invalid_argument&) {
    return 0;  // text or a member name an npz cannot store (not UTF-8, a control character)
  }
  StateLog log;
  try {
    log = skelarm::io::read_state_log_bytes(zip, "fuzz.sklog.npz");
  } catch (const skelarm::io::LogFormatError&) {
    return 0;  // the documented rejection
  }
  check_exports(log);
  const StateLog again = skelarm::io::read_state_log_bytes(skelarm::io::write_state_log_bytes(log),
                                                           "written.sklog.npz");
  check_same_log(log, again);
  const StateLog half = skelarm::decimate(log, 2);
  const StateLog half_again =
      skelarm::io::read_state_log_bytes(skelarm::io::write_state_log_bytes(half), "half.sklog.npz");
  check_same_log(half, half_again);
  check_config_export(log);
  return 0;
}
