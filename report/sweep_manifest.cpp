#include "report/sweep_manifest.hpp"

#include <algorithm>

#include "engine/io/input_error.hpp"
#include "engine/io/input_file.hpp"

namespace skelarm::report {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

[[noreturn]] void bad(const fs::path& file, const std::string& key, const std::string& reason) {
  throw io::InputError(file.string(), 0, 0, key, reason);
}

const Json& member(const Json& doc, const fs::path& file, const char* key,
                   bool (Json::*is)() const) {
  if (!doc.is_object() || !doc.contains(key) || !(doc[key].*is)())
    bad(file, key, "missing or of the wrong type (not a shard manifest of skelarm sweep?)");
  return doc[key];
}

std::optional<io::Sweep::Texts> texts_of(const Json& doc, const fs::path& file) {
  if (!doc.contains("expansion")) return std::nullopt;
  const Json& e = member(doc, file, "expansion", &Json::is_object);
  io::Sweep::Texts t{
      .scenario = member(e, file, "scenario_text", &Json::is_string).get<std::string>(),
      .source_name = member(e, file, "source_name", &Json::is_string).get<std::string>(),
      .sweep = std::nullopt,
      .sweep_source_name = {},
      .base_dir = file.parent_path()};
  if (e.contains("sweep_text") && e["sweep_text"].is_string()) {
    t.sweep = e["sweep_text"].get<std::string>();
    t.sweep_source_name = member(e, file, "sweep_source_name", &Json::is_string).get<std::string>();
  }
  return t;
}

ShardRunEntry entry_of(const Json& r, const fs::path& file) {
  const std::string folder = member(r, file, "folder", &Json::is_string).get<std::string>();
  if (folder.empty() || folder.find('/') != std::string::npos || folder == "." || folder == "..")
    bad(file, "folder", "'" + folder + "' is not a run folder name");
  return ShardRunEntry{
      .index = member(r, file, "index", &Json::is_number_unsigned).get<std::size_t>(),
      .name = member(r, file, "name", &Json::is_string).get<std::string>(),
      .folder = file.parent_path() / folder,
      .exit_code = member(r, file, "exit_code", &Json::is_number_integer).get<int>(),
      .passed = member(r, file, "passed", &Json::is_boolean).get<bool>(),
      .manifest = file};
}

}  // namespace

std::vector<fs::path> find_shard_manifests(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("shard-") && name.ends_with(".json") &&
        name.find("-of-") != std::string::npos && e.is_regular_file())
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

ShardManifest read_shard_manifest(const fs::path& file) {
  const std::string text = io::read_input_text(file, io::kMaxTextInputBytes, "shard manifest");
  const Json doc = Json::parse(text, nullptr, false);
  if (doc.is_discarded()) bad(file, "manifest", "not valid JSON");
  ShardManifest m{
      .file = file,
      .sweep_id = member(doc, file, "sweep_id", &Json::is_string).get<std::string>(),
      .runs_total = member(doc, file, "runs_total", &Json::is_number_unsigned).get<std::size_t>(),
      .scenario = member(doc, file, "scenario", &Json::is_string).get<std::string>(),
      .header = Json::object(),
      .texts = texts_of(doc, file),
      .runs = {}};
  for (const char* key : {"mode", "samples", "seed", "axes"})
    m.header[key] = doc.contains(key) ? doc[key] : Json(nullptr);
  for (const Json& r : member(doc, file, "runs", &Json::is_array))
    m.runs.push_back(entry_of(r, file));
  return m;
}

void check_same_sweep(const std::vector<ShardManifest>& ms) {
  for (const ShardManifest& m : ms) {
    if (m.sweep_id != ms.front().sweep_id)
      bad(m.file, "sweep_id",
          "belongs to another sweep than " + ms.front().file.string() + " (" +
              m.sweep_id.substr(0, 12) + "… vs " + ms.front().sweep_id.substr(0, 12) + "…)");
    if (m.runs_total != ms.front().runs_total)
      bad(m.file, "runs_total",
          std::to_string(m.runs_total) + " runs, but " + ms.front().file.string() + " has " +
              std::to_string(ms.front().runs_total));
  }
}

RunCoverage run_coverage(const io::Sweep& sweep, const std::vector<ShardManifest>& ms) {
  RunCoverage c;
  c.runs.resize(sweep.size());
  std::vector<bool> duplicated(sweep.size(), false);
  for (const ShardManifest& m : ms)
    for (const ShardRunEntry& e : m.runs) {
      if (e.index >= sweep.size())
        bad(m.file, "index",
            std::to_string(e.index) + " is beyond the sweep's " + std::to_string(sweep.size()) +
                " runs");
      if (const std::string name = sweep.run(e.index).name; name != e.name)
        bad(m.file, "name",
            "run " + std::to_string(e.index) + " is '" + name + "', not '" + e.name + "'");
      if (c.runs[e.index]) {
        c.duplicates.push_back(e.name + " (index " + std::to_string(e.index) + ") in " +
                               c.runs[e.index]->manifest.string() + " and " + m.file.string());
        duplicated[e.index] = true;
        continue;
      }
      c.runs[e.index] = e;
    }
  for (std::size_t i = 0; i < sweep.size(); ++i) {
    if (duplicated[i]) {
      c.runs[i].reset();
      continue;
    }
    if (!c.runs[i])
      c.missing.push_back(sweep.run(i).name + " (index " + std::to_string(i) + ")");
    else if (!fs::exists(c.runs[i]->folder / "metrics.json")) {
      c.missing.push_back(c.runs[i]->name + " (index " + std::to_string(i) +
                          ", no metrics.json in " + c.runs[i]->folder.string() + ")");
      c.runs[i].reset();
    }
  }
  return c;
}

}  // namespace skelarm::report
