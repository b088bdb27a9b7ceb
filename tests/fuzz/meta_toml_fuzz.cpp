// libFuzzer target for the metadata TOML path: skelarm::io::meta_from_toml and meta_to_toml, as
// a log's __meta__ member (and export-config's [extra.source_config]) goes through them.
//
// Contract checked: every input either reads as a table tree or throws InputError with a
// position inside the text (the one documented exception; text nested deeper than
// kMaxTomlDepth is one). Anything else escaping, a sanitizer report, a stack overflow or a hang
// is a finding.
//
// Oracles for inputs that read:
//  - the tree is at most kMaxTomlDepth levels deep;
//  - meta_to_toml writes it without throwing (its strings and keys came from toml++, so they
//    are UTF-8, and it is no deeper than the reader allows);
//  - that text reads back into the same tree (without the valueless tables the writer
//    documents it omits), and writing it again gives the same text (a fixed point).

#include <cstdint>
#include <string>
#include <string_view>

#include "engine/io/input_error.hpp"
#include "engine/io/meta_toml.hpp"
#include "engine/io/toml_depth.hpp"
#include "fuzz_oracles.hpp"

namespace {

using namespace skelarm_fuzz;  // NOLINT: the shared oracles

constexpr char kSource[] = "meta.toml";

/// The nesting depth of `v`'s containers (the root table is level 0).
int depth_of(const MetaValue& v) {
  int deepest = 0;
  const auto child = [&](const MetaValue& c) {
    if (c.is_table() || c.is_array()) deepest = std::max(deepest, 1 + depth_of(c));
  };
  if (v.is_table())
    for (const auto& kv : v.table())
      child(kv.second);
  if (v.is_array())
    for (const MetaValue& e : v.array())
      child(e);
  return deepest;
}

/// Lines in `text`, as a parser numbers them (1 for text without a newline).
int line_count(std::string_view text) {
  int lines = 1;
  for (const char c : text)
    lines += c == '\n' ? 1 : 0;
  return lines;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  MetaValue tree;
  try {
    tree = skelarm::io::meta_from_toml(text, kSource);
  } catch (const skelarm::io::InputError& e) {
    if (e.file() != kSource) finding("an InputError that names another file");
    if (e.line() < 1 || e.line() > line_count(text)) finding("an InputError outside the text");
    return 0;
  }
  if (!tree.is_table()) finding("meta_from_toml gave something else than a table");
  if (depth_of(tree) > skelarm::io::kMaxTomlDepth) finding("a tree deeper than the limit");
  const std::string written = skelarm::io::meta_to_toml(tree);
  MetaValue again;
  try {
    again = skelarm::io::meta_from_toml(written, "written.toml");
  } catch (const skelarm::io::InputError& e) {
    std::fprintf(stderr, "meta_toml_fuzz: %s\n", e.what());
    finding("meta_to_toml wrote text that does not read back");
  }
  if (!same_meta(pruned(tree), pruned(again))) finding("the tree differs after write/read");
  if (skelarm::io::meta_to_toml(again) != written) finding("write(read(write(tree))) differs");
  return 0;
}
