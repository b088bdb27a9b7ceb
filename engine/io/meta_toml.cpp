#include "engine/io/meta_toml.hpp"

#include <toml++/toml.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "engine/io/input_error.hpp"
#include "engine/io/npy.hpp"
#include "engine/io/toml_depth.hpp"
#include "engine/io/toml_guard.hpp"

namespace skelarm::io {
namespace {

using Table = MetaValue::Table;
using Array = MetaValue::Array;

// ---------------------------------------------------------------------------------------------
// Writing

void check_utf8(std::string_view s, const std::string& where) {
  try {
    (void)utf8_to_utf32(s);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("meta_to_toml: " + where + ": " + e.what());
  }
}

}  // namespace

std::string toml_string(std::string_view s) {
  (void)utf8_to_utf32(s);  // throws std::invalid_argument when s is not UTF-8
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (u < 0x20 || u == 0x7f) {
          static constexpr char kHex[] = "0123456789ABCDEF";
          out += "\\u00";
          out += kHex[u >> 4];
          out += kHex[u & 0xf];
        } else {
          out += c;
        }
    }
  }
  return out + '"';
}

namespace {

std::string quoted(std::string_view s, const std::string& where) {
  check_utf8(s, where);
  return toml_string(s);
}

bool is_bare_key(std::string_view key) {
  return !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

std::string key_text(const std::string& key, const std::string& where) {
  return is_bare_key(key) ? key : quoted(key, where);
}

/// True when no bool, number, string or array is found anywhere inside (such tables are
/// omitted).
bool is_empty_table(const MetaValue& v) {
  if (!v.is_table()) return false;
  return std::all_of(v.table().begin(), v.table().end(),
                     [](const auto& kv) { return is_empty_table(kv.second); });
}

/// True when containers nest more than `levels` deep below `v` (a table or array is one level;
/// the walk stops there, so it recurses at most levels + 1 times).
bool nested_deeper_than(const MetaValue& v, int levels) {
  const auto deeper = [&](const MetaValue& child) {
    if (!child.is_table() && !child.is_array()) return false;
    return levels == 0 || nested_deeper_than(child, levels - 1);
  };
  if (v.is_table())
    return std::any_of(v.table().begin(), v.table().end(),
                       [&](const auto& kv) { return deeper(kv.second); });
  if (v.is_array()) return std::any_of(v.array().begin(), v.array().end(), deeper);
  return false;
}

bool is_array_of_tables(const MetaValue& v) {
  return v.is_array() && !v.array().empty() &&
         std::all_of(v.array().begin(), v.array().end(),
                     [](const MetaValue& e) { return e.is_table(); });
}

class TomlWriter {
 public:
  std::string finish() { return std::move(out_); }

  /// The body of table `t` at `path` (empty = root); `element` = an entry of an array of tables.
  void table(const Table& t, const std::vector<std::string>& path, bool element) {
    const std::string where = path_text(path);
    // A sub-table or array of tables becomes a section only after the table's last plain key;
    // one written before a plain key stays inline so the key order round-trips.
    std::size_t sections_from = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const MetaValue& v = t[i].second;
      if (!is_empty_table(v) && !v.is_table() && !is_array_of_tables(v)) sections_from = i + 1;
    }
    // Every table but the root gets its header, even one holding only sub-tables, as the
    // reference implementation writes them ([channels] before [channels.q]).
    if (!path.empty()) {
      if (!out_.empty()) out_ += '\n';
      out_ += element ? "[[" + where + "]]\n" : "[" + where + "]\n";
    }
    for (std::size_t i = 0; i < sections_from; ++i) {
      const auto& [k, v] = t[i];
      if (is_empty_table(v)) continue;
      const std::string sub = join(where, k);
      out_ += key_text(k, sub) + " = " + inline_value(v, sub) + '\n';
    }
    for (std::size_t i = sections_from; i < t.size(); ++i) {
      const auto& [k, v] = t[i];
      if (is_empty_table(v)) continue;
      std::vector<std::string> sub = path;
      sub.push_back(k);
      if (v.is_table()) {
        table(v.table(), sub, false);
      } else {
        for (const MetaValue& e : v.array())
          table(e.table(), sub, true);
      }
    }
  }

 private:
  static std::string join(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }
  static std::string path_text(const std::vector<std::string>& path) {
    std::string s, where;
    for (const std::string& k : path) {
      where = join(where, k);
      if (!s.empty()) s += '.';
      s += key_text(k, where);
    }
    return s;
  }

  std::string inline_value(const MetaValue& v, const std::string& where) {
    return std::visit(
        [&](const auto& x) -> std::string {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, bool>) {
            return x ? "true" : "false";
          } else if constexpr (std::is_same_v<T, std::int64_t>) {
            return std::to_string(x);
          } else if constexpr (std::is_same_v<T, double>) {
            return toml_double(x);
          } else if constexpr (std::is_same_v<T, std::string>) {
            return quoted(x, where);
          } else if constexpr (std::is_same_v<T, Array>) {
            std::string s = "[";
            for (std::size_t i = 0; i < x.size(); ++i) {
              const std::string sub = where + "[" + std::to_string(i) + "]";
              s += (i ? ", " : "") + inline_value(x[i], sub);
            }
            return s + "]";
          } else {
            std::string s;
            for (const auto& [k, e] : x) {
              if (is_empty_table(e)) continue;
              const std::string sub = join(where, k);
              s += (s.empty() ? "{ " : ", ") + key_text(k, sub) + " = " + inline_value(e, sub);
            }
            return s.empty() ? "{}" : s + " }";
          }
        },
        v.value);
  }

  std::string out_;
};

// ---------------------------------------------------------------------------------------------
// Reading

using Position = std::pair<std::uint32_t, std::uint32_t>;
constexpr Position kNowhere{std::numeric_limits<std::uint32_t>::max(),
                            std::numeric_limits<std::uint32_t>::max()};

/// Where a node first appears in the text: its own start or, for a table or array defined
/// implicitly (by [a.b] or a dotted key), the earliest of its contents (looked for at most
/// `levels` levels down; the tree is no deeper than that once convert() accepted it).
Position first_position(const toml::node& n, int levels) {
  Position p = kNowhere;
  if (n.source().begin.line > 0) p = {n.source().begin.line, n.source().begin.column};
  if (levels <= 0) return p;
  if (const toml::table* t = n.as_table()) {
    for (auto&& [k, v] : *t)
      p = std::min(p, first_position(v, levels - 1));
  } else if (const toml::array* a = n.as_array()) {
    for (const toml::node& e : *a)
      p = std::min(p, first_position(e, levels - 1));
  }
  return p;
}

MetaValue convert(const toml::node& n, const std::string& source_name, int depth);

/// A table at nesting level `depth` (the root is 0).
MetaValue convert_table(const toml::table& t, const std::string& source_name, int depth) {
  std::vector<std::pair<Position, std::pair<std::string, MetaValue>>> entries;
  for (auto&& [k, v] : t) {
    MetaValue value = convert(v, source_name, depth + 1);
    entries.push_back(
        {first_position(v, kMaxTomlDepth - depth), {std::string(k.str()), std::move(value)}});
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  Table out;
  out.reserve(entries.size());
  for (auto& e : entries)
    out.push_back(std::move(e.second));
  return out;
}

template <typename T>
std::string printed(const toml::node& n) {
  std::ostringstream os;
  os << *n.as<T>();
  return os.str();
}

/// The value of node `n` at nesting level `depth`. check_toml_depth has bounded the text, and
/// this bound keeps the recursion short whatever the tree.
MetaValue convert(const toml::node& n, const std::string& source_name, int depth) {
  if (depth > kMaxTomlDepth && (n.is_table() || n.is_array())) {
    const std::string limit = std::to_string(kMaxTomlDepth);
    throw InputError(source_name, static_cast<int>(n.source().begin.line),
                     static_cast<int>(n.source().begin.column), "",
                     "tables and arrays nested more than " + limit +
                         " levels deep; skelarm reads at most " + limit + " levels");
  }
  switch (n.type()) {
    case toml::node_type::table:
      return convert_table(*n.as_table(), source_name, depth);
    case toml::node_type::array: {
      Array out;
      for (const toml::node& e : *n.as_array())
        out.push_back(convert(e, source_name, depth + 1));
      return out;
    }
    case toml::node_type::string:
      return n.as_string()->get();
    case toml::node_type::integer:
      return n.as_integer()->get();
    case toml::node_type::floating_point:
      return n.as_floating_point()->get();
    case toml::node_type::boolean:
      return n.as_boolean()->get();
    case toml::node_type::date:
      return printed<toml::date>(n);
    case toml::node_type::time:
      return printed<toml::time>(n);
    case toml::node_type::date_time:
      return printed<toml::date_time>(n);
    case toml::node_type::none:
      break;
  }
  return MetaValue{};
}

}  // namespace

std::string toml_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // Shortest round-trip digits d.ddd × 10^e, then laid out as Python's repr does: positional
  // for -4 <= e < 16, scientific otherwise.
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  const std::string_view sci(buf, static_cast<std::size_t>(res.ptr - buf));
  const std::size_t e_pos = sci.find('e');
  const bool negative = sci.front() == '-';
  std::string digits;
  for (const char c : sci.substr(0, e_pos))
    if (c >= '0' && c <= '9') digits += c;
  int exp = 0;
  std::from_chars(sci.data() + e_pos + 1 + (sci[e_pos + 1] == '+'), sci.data() + sci.size(), exp);
  std::string out = negative ? "-" : "";
  if (exp >= -4 && exp < 16) {
    if (exp < 0) {
      out.append("0.");
      out.append(static_cast<std::size_t>(-exp - 1), '0');
      out.append(digits);
    } else {
      const auto int_digits = static_cast<std::size_t>(exp) + 1;
      if (digits.size() <= int_digits) {
        out.append(digits);
        out.append(int_digits - digits.size(), '0');
        out.append(".0");
      } else {
        out.append(digits, 0, int_digits);
        out.push_back('.');
        out.append(digits, int_digits);
      }
    }
  } else {
    out.push_back(digits.front());
    if (digits.size() > 1) {
      out.push_back('.');
      out.append(digits, 1);
    }
    out.append(exp < 0 ? "e-" : "e+");
    if (std::abs(exp) < 10) out.push_back('0');
    out.append(std::to_string(std::abs(exp)));
  }
  return out;
}

std::string meta_to_toml(const MetaValue& root) {
  if (!root.is_table()) throw std::invalid_argument("meta_to_toml: the root must be a table");
  // What meta_from_toml would refuse to read back, and what the writer's recursion must not see.
  if (nested_deeper_than(root, kMaxTomlDepth))
    throw std::invalid_argument("meta_to_toml: tables and arrays nested more than " +
                                std::to_string(kMaxTomlDepth) + " levels deep");
  TomlWriter w;
  w.table(root.table(), {}, false);
  return w.finish();
}

MetaValue meta_from_toml(std::string_view text, const std::string& source_name) {
  // Depth checked before toml++ and convert() recurse once per level; the characters toml++
  // 3.3 mishandles refused (a log's metadata is as untrusted as a scenario).
  const toml::table doc = parse_untrusted_toml(text, source_name);
  return convert_table(doc, source_name, 0);
}

}  // namespace skelarm::io
