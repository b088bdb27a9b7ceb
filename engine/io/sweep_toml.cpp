/// @file Sweeps in TOML (sweep_toml.hpp): locating and blanking `[sweep]`, setting key paths.

#include "engine/io/sweep_toml.hpp"

#include <toml++/toml.h>
#include <sstream>

#include "engine/io/scenario_file.hpp"
#include "engine/io/toml_guard.hpp"

namespace skelarm::io {

namespace {

toml::table parse_plain(std::string_view text, const std::string& source_name) {
  return parse_untrusted_toml(text, source_name);  // a sweep file is untrusted input too
}

/// The first and last line (1-based) a node's text covers, recursing into tables and arrays
/// (a table's own region is its header; its entries may follow on later lines).
void extend_lines(const toml::node& n, std::size_t& first, std::size_t& last) {
  const toml::source_region& r = n.source();
  if (r.begin.line > 0) first = std::min<std::size_t>(first, r.begin.line);
  if (r.end.line > 0) last = std::max<std::size_t>(last, r.end.line);
  if (const toml::table* t = n.as_table())
    for (const auto& [k, v] : *t) {
      if (k.source().begin.line > 0) first = std::min<std::size_t>(first, k.source().begin.line);
      extend_lines(v, first, last);
    }
  if (const toml::array* a = n.as_array())
    for (const toml::node& e : *a)
      extend_lines(e, first, last);
}

/// One component of a key path: a key and an optional array index.
struct PathPart {
  std::string key;
  std::optional<std::size_t> index;
};

std::vector<PathPart> split_path(const std::string& path) {
  std::vector<PathPart> parts(1);
  for (std::size_t i = 0; i < path.size(); ++i) {
    const char c = path[i];
    if (c == '"') {
      const std::size_t close = path.find('"', i + 1);
      if (close == std::string::npos) throw std::invalid_argument("an unclosed quote");
      parts.back().key += path.substr(i + 1, close - i - 1);
      i = close;
    } else if (c == '.') {
      parts.emplace_back();
    } else if (c == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1)
        throw std::invalid_argument("a bad [index]");
      const std::string digits = path.substr(i + 1, close - i - 1);
      if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 6)
        throw std::invalid_argument("a bad [index]");
      parts.back().index = std::stoul(digits);
      i = close;
    } else {
      parts.back().key += c;
    }
  }
  for (const PathPart& p : parts)
    if (p.key.empty()) throw std::invalid_argument("an empty component");
  return parts;
}

toml::node* element(toml::node* n, const PathPart& p, const std::string& so_far) {
  toml::array* a = n ? n->as_array() : nullptr;
  if (!a) throw std::invalid_argument(so_far + " is not an array in the scenario");
  if (*p.index >= a->size())
    throw std::invalid_argument(so_far + " has " + std::to_string(a->size()) + " entries");
  return a->get(*p.index);
}

void insert_value(toml::table& t, const std::string& key, const SweepValue& v) {
  std::visit([&](const auto& x) { t.insert_or_assign(key, x); }, v);
}

void replace_element(toml::array& a, std::size_t i, const SweepValue& v) {
  std::visit([&](const auto& x) { a.replace(a.cbegin() + static_cast<std::ptrdiff_t>(i), x); }, v);
}

/// Set `path` to `v` in `root`, creating missing tables on the way.
void set_path(toml::table& root, const std::string& path, const SweepValue& v) {
  const std::vector<PathPart> parts = split_path(path);
  toml::table* cur = &root;
  std::string so_far;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const PathPart& p = parts[i];
    so_far += (so_far.empty() ? "" : ".") + p.key;
    const bool last = i + 1 == parts.size();
    toml::node* n = cur->get(p.key);
    if (p.index) {
      toml::node* e = element(n, p, so_far);
      if (last) {
        if (e->is_table()) throw std::invalid_argument(path + " names a table, not a value");
        replace_element(*n->as_array(), *p.index, v);
        return;
      }
      if (!e->is_table()) throw std::invalid_argument(so_far + " is not a table");
      cur = e->as_table();
      continue;
    }
    if (last) {
      if (n && (n->is_table() || n->is_array_of_tables()))
        throw std::invalid_argument(path + " names a table, not a value");
      insert_value(*cur, p.key, v);
      return;
    }
    if (!n) n = cur->insert(p.key, toml::table{}).first->second.as_table();
    if (!n->is_table()) throw std::invalid_argument(so_far + " is not a table");
    cur = n->as_table();
  }
}

/// The assignment an error is about: the one whose key path the error's path starts with.
const SweepAssignment* culprit(const InputError& e, const std::vector<SweepAssignment>& as) {
  for (const SweepAssignment& a : as) {
    const std::string& k = a.axis->key_path;
    if (e.key_path().rfind(k, 0) == 0) return &a;
  }
  return as.size() == 1 ? &as.front() : nullptr;
}

}  // namespace

std::optional<SourceLocation> sweep_table_location(std::string_view text,
                                                   const std::string& source_name) {
  const toml::table root = parse_plain(text, source_name);
  const toml::node* s = root.get("sweep");
  if (!s) return std::nullopt;
  std::size_t first = SIZE_MAX, last = 0;
  extend_lines(*s, first, last);
  return SourceLocation{.file = source_name,
                        .line = first == SIZE_MAX ? 0 : static_cast<int>(first),
                        .column = 1,
                        .key_path = "sweep"};
}

std::string without_sweep_lines(std::string_view text, const std::string& source_name) {
  const toml::table root = parse_plain(text, source_name);
  const toml::node* s = root.get("sweep");
  if (!s) return std::string(text);
  std::size_t first = SIZE_MAX, last = 0;
  extend_lines(*s, first, last);
  for (const auto& [k, v] : root)
    if (k.str() == "sweep" && k.source().begin.line > 0)
      first = std::min<std::size_t>(first, k.source().begin.line);
  std::string out;
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool blank = line >= first && line <= last;
    if (text[i] == '\n') ++line;
    if (!blank || text[i] == '\n') out += text[i];
  }
  return out;
}

void check_only_sweep(std::string_view text, const std::string& source_name) {
  const toml::table root = parse_plain(text, source_name);
  for (const auto& [k, v] : root)
    if (k.str() != "sweep")
      throw InputError(source_name, static_cast<int>(k.source().begin.line),
                       static_cast<int>(k.source().begin.column), std::string(k.str()),
                       "a sweep file holds only its [sweep] table");
}

Scenario scenario_with(std::string_view text, const std::string& source_name,
                       const std::filesystem::path& base_dir,
                       const std::vector<SweepAssignment>& assignments) {
  toml::table root = parse_plain(text, source_name);
  for (const SweepAssignment& a : assignments) {
    try {
      set_path(root, a.axis->key_path, *a.value);
    } catch (const std::invalid_argument& e) {
      a.axis->where.fail(a.axis->key_path + ": " + e.what());
    }
  }
  std::ostringstream os;
  os << toml::toml_formatter{root};
  try {
    return parse_scenario(os.str(), source_name, base_dir);
  } catch (const InputError& e) {
    if (const SweepAssignment* a = culprit(e, assignments))
      a->axis->where.fail("value " + sweep_value_text(*a->value) + ": " + e.key_path() + ": " +
                          e.message());
    throw InputError(source_name, 0, 0, e.key_path(), e.message() + " (in a sweep run)");
  }
}

}  // namespace skelarm::io
