#pragma once
// Oracles shared by the fuzz targets that read logs (npz_fuzz, export_fuzz) and metadata
// (meta_toml_fuzz): a finding aborts, so libFuzzer reports it with the input; logs and
// metadata trees compare as an exact file format keeps them; the CSV and JSON exports are
// checked for form.

#include <errno.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "engine/io/log_export.hpp"
#include "engine/model/arm_model.hpp"
#include "engine/sim/meta.hpp"
#include "engine/sim/state_log.hpp"

namespace skelarm_fuzz {

using skelarm::MetaValue;
using skelarm::StateLog;
using Table = MetaValue::Table;
using Array = MetaValue::Array;

/// Reports an oracle failure (a bug, not bad input) and aborts.
[[noreturn]] inline void finding(const char* what) {
  std::fprintf(stderr, "%s: ORACLE FAILURE: %s\n", program_invocation_short_name, what);
  std::fflush(stderr);
  std::abort();
}

/// Doubles as an exact file format keeps them: the same bits (any NaN equals any NaN, since the
/// TOML text of the metadata only says "nan").
inline bool same_double(double a, double b) {
  if (std::isnan(a) && std::isnan(b)) return true;
  std::uint64_t x, y;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;
}

inline bool same_doubles(const std::vector<double>& a, const std::vector<double>& b) {
  // Arrays are stored in binary: bit-exact, NaN payloads included.
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

/// True when `v` holds no value anywhere inside (a table of empty tables): meta_to_toml omits
/// such tables, except as array elements.
inline bool valueless(const MetaValue& v) {
  if (!v.is_table()) return false;
  return std::all_of(v.table().begin(), v.table().end(),
                     [](const auto& kv) { return valueless(kv.second); });
}

/// `v` without the tables meta_to_toml leaves out.
inline MetaValue pruned(const MetaValue& v) {
  if (v.is_array()) {
    Array out;
    // Array elements stay, even empty tables; their own sub-tables follow the table rule.
    for (const MetaValue& e : v.array())
      out.push_back(pruned(e));
    return out;
  }
  if (!v.is_table()) return v;
  Table out;
  for (const auto& [k, sub] : v.table())
    if (!valueless(sub)) out.emplace_back(k, pruned(sub));
  return out;
}

inline bool same_meta(const MetaValue& a, const MetaValue& b) {
  if (a.value.index() != b.value.index()) return false;
  if (const auto* d = std::get_if<double>(&a.value))
    return same_double(*d, std::get<double>(b.value));
  if (a.is_array()) {
    const Array &x = a.array(), &y = b.array();
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (!same_meta(x[i], y[i])) return false;
    return true;
  }
  if (a.is_table()) {
    // TOML tables are unordered, and the writer documents that it moves the plain keys of
    // `unknown` before the tables they join: compare by key.
    const Table &x = a.table(), &y = b.table();
    if (x.size() != y.size()) return false;
    for (const auto& [key, value] : x) {
      const MetaValue* other = b.find(key);
      if (!other || !same_meta(value, *other)) return false;
    }
    return true;
  }
  return a == b;
}

inline bool same_arm(const std::optional<skelarm::ArmModel>& a,
                     const std::optional<skelarm::ArmModel>& b) {
  if (a.has_value() != b.has_value()) return false;
  if (!a) return true;
  if (a->dof() != b->dof() || !same_double(a->base_length(), b->base_length()) ||
      !same_double(a->gravity().x(), b->gravity().x()) ||
      !same_double(a->gravity().y(), b->gravity().y()))
    return false;
  for (int i = 0; i < a->dof(); ++i) {
    const skelarm::Link &x = a->link(i), &y = b->link(i);
    if (!same_double(x.length, y.length) || !same_double(x.mass, y.mass) ||
        !same_double(x.inertia, y.inertia) || !same_double(x.com.x(), y.com.x()) ||
        !same_double(x.com.y(), y.com.y()) || !same_double(x.q_min, y.q_min) ||
        !same_double(x.q_max, y.q_max))
      return false;
  }
  return true;
}

/// `again` is `log` written and read back: the same log (created_at: the writer stamps an
/// empty one).
inline void check_same_log(const StateLog& log, const StateLog& again) {
  if (!same_doubles(log.time(), again.time())) finding("time differs after write/read");
  if (log.channels() != again.channels()) finding("channel descriptions differ after write/read");
  for (std::size_t c = 0; c < log.channels().size(); ++c)
    if (!same_doubles(log.raw(static_cast<int>(c)), again.raw(static_cast<int>(c))))
      finding("channel data differs after write/read");
  if (!same_arm(log.arm, again.arm)) finding("arm differs after write/read");
  if (log.producer != again.producer) finding("producer differs after write/read");
  if (!log.created_at.empty() && log.created_at != again.created_at)
    finding("created_at differs after write/read");
  if (!same_meta(pruned(log.extra), pruned(again.extra))) finding("extra differs after write/read");
  if (!same_meta(pruned(log.unknown), pruned(again.unknown)))
    finding("unknown metadata differs after write/read");
}

/// Field counts of the records of RFC 4180 CSV text (quoted fields may hold , " and newlines).
inline std::vector<std::size_t> csv_record_widths(const std::string& csv) {
  std::vector<std::size_t> widths;
  std::size_t fields = 1;
  bool quoted = false;
  for (std::size_t i = 0; i < csv.size(); ++i) {
    const char c = csv[i];
    if (quoted) {
      if (c == '"' && i + 1 < csv.size() && csv[i + 1] == '"')
        ++i;
      else if (c == '"')
        quoted = false;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      ++fields;
    } else if (c == '\n') {
      widths.push_back(fields);
      fields = 1;
    }
  }
  if (quoted) finding("export_csv left a quoted field open");
  return widths;
}

/// The CSV and JSON exports of a log that was read: well-formed, one row per frame.
inline void check_exports(const StateLog& log) {
  std::ostringstream csv;
  skelarm::io::export_csv(log, csv);
  const std::vector<std::size_t> widths = csv_record_widths(csv.str());
  std::size_t columns = 1;
  for (const skelarm::ChannelInfo& c : log.channels())
    columns += static_cast<std::size_t>(std::max(c.width, 1));
  if (widths.size() != log.frames() + 1) finding("export_csv: not one record per frame + header");
  for (std::size_t w : widths)
    if (w != columns) finding("export_csv: a record with the wrong number of fields");

  std::ostringstream json;
  skelarm::io::export_json(log, json);
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(json.str());
  } catch (const nlohmann::json::exception& e) {
    std::fprintf(stderr, "%s: %s\n", program_invocation_short_name, e.what());
    finding("export_json wrote text that is not JSON");
  }
  if (doc.at("frames").get<std::size_t>() != log.frames() ||
      doc.at("time").size() != log.frames() || doc.at("channels").size() != log.channels().size())
    finding("export_json: frames or channels miscounted");
}

}  // namespace skelarm_fuzz
