/// @file `skelarm merge` (merge_command.hpp).

#include "merge_command.hpp"

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/io/input_error.hpp"
#include "engine/io/input_file.hpp"
#include "engine/io/output_folder.hpp"
#include "engine/io/sweep.hpp"
#include "report/sweep_manifest.hpp"
#include "report/sweep_summary.hpp"

namespace skelarm::cli {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

std::vector<report::ShardManifest> gather(const std::vector<fs::path>& dirs) {
  std::vector<report::ShardManifest> ms;
  for (const fs::path& dir : dirs) {
    const std::vector<fs::path> files = report::find_shard_manifests(dir);
    if (files.empty())
      throw io::InputError(dir.string(), 0, 0, "merge",
                           "no shard manifest (shard-I-of-N.json) in this folder");
    for (const fs::path& f : files)
      ms.push_back(report::read_shard_manifest(f));
  }
  report::check_same_sweep(ms);
  return ms;
}

io::Sweep expansion(const report::ShardManifest& m) {
  if (!m.texts)
    throw io::InputError(m.file.string(), 0, 0, "expansion",
                         "missing: the manifest was written by an older skelarm; rerun the shard");
  io::Sweep::Texts t = *m.texts;
  t.base_dir.clear();  // re-expanding needs no task files
  io::Sweep w = io::Sweep::from_texts(t);
  if (w.size() != m.runs_total)
    throw io::InputError(m.file.string(), 0, 0, "runs_total",
                         std::to_string(m.runs_total) + " runs, but the sweep expands to " +
                             std::to_string(w.size()));
  return w;
}

Json values_json(const io::Sweep& w, const io::SweepRun& r) {
  Json values = Json::object();
  for (std::size_t i = 0; i < r.values.size(); ++i)
    values[w.spec().axes[i].key_path] =
        std::visit([](const auto& x) { return Json(x); }, r.values[i]);
  return values;
}

Json header_of(const report::ShardManifest& m) {
  Json h = Json{{"scenario", m.scenario}, {"sweep_id", m.sweep_id}};
  for (const auto& [key, v] : m.header.items())
    h[key] = v;
  return h;
}

void summarise(const io::Sweep& w, const report::ShardManifest& first, const report::RunCoverage& c,
               const fs::path& out) {
  report::SweepSummary summary(header_of(first), w.size());
  const fs::path out_abs = fs::absolute(out).lexically_normal();
  for (std::size_t i = 0; i < c.runs.size(); ++i) {
    const io::SweepRun run = w.run(i);
    if (!c.runs[i]) {
      summary.add_missing(run.name + " (index " + std::to_string(i) + ")");
      continue;
    }
    const report::ShardRunEntry& e = *c.runs[i];
    const Json metrics = Json::parse(
        io::read_input_text(e.folder / "metrics.json", io::kMaxTextInputBytes, "metrics"), nullptr,
        false);
    const fs::path folder = fs::absolute(e.folder).lexically_normal().lexically_relative(out_abs);
    summary.add({.index = i,
                 .name = run.name,
                 .values = values_json(w, run),
                 .folder = folder.empty() ? e.folder : folder,
                 .exit_code = e.exit_code,
                 .passed = e.passed && e.exit_code == 0},
                metrics);
  }
  summary.write(out);
}

}  // namespace

int merge_shards(const std::vector<fs::path>& dirs, const fs::path& out, const MergeOptions& o) {
  const std::vector<report::ShardManifest> ms = gather(dirs);
  const io::Sweep w = expansion(ms.front());
  const report::RunCoverage c = report::run_coverage(w, ms);
  for (const std::string& m : c.missing)
    std::cerr << "merge: missing run " << m << '\n';
  for (const std::string& d : c.duplicates)
    std::cerr << "merge: duplicate run " << d << '\n';
  const bool gaps = !c.missing.empty() || !c.duplicates.empty();
  if (!c.duplicates.empty() || (gaps && !o.allow_missing)) {
    std::cerr << "merge: " << c.missing.size() << " missing and " << c.duplicates.size()
              << " duplicate runs of " << w.size() << "; nothing written"
              << (c.duplicates.empty() ? " (--allow-missing merges what is there)" : "") << '\n';
    return 1;
  }
  const fs::path claimed = io::claim_folder(out, io::FolderKind::batch);
  summarise(w, ms.front(), c, claimed);
  std::size_t merged = 0, passed = 0;
  for (const auto& r : c.runs)
    if (r) {
      ++merged;
      passed += r->passed && r->exit_code == 0 ? 1 : 0;
    }
  if (!o.quiet)
    std::cerr << "merge: " << merged << " of " << w.size() << " runs from " << ms.size()
              << " shard manifests, " << passed << " passed, into " << claimed.string() << '\n';
  return passed != merged ? 1 : 0;
}

std::pair<CLI::App*, std::function<int()>> add_merge(CLI::App& app) {
  struct Args {
    std::vector<std::string> dirs;
    std::string out;
    MergeOptions options;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sub = app.add_subcommand(
      "merge", "Merge the shards of a sweep into one report (exit 1 on a missing or failed run)");
  sub->add_option("DIR", a->dirs, "folders holding shard manifests and their run folders")
      ->type_name("DIR")
      ->required();
  sub->add_option("--out", a->out, "the merged batch folder (may be a shards' folder)")
      ->type_name("DIR")
      ->required();
  sub->add_flag("--allow-missing", a->options.allow_missing,
                "merge the runs that are there when some are missing (still reported)");
  sub->add_flag("--quiet", a->options.quiet, "only problems on stderr");
  sub->footer("Example:\n  skelarm merge $SCRATCH/gains --out $SCRATCH/gains");
  return {sub, [a] {
            std::vector<fs::path> dirs(a->dirs.begin(), a->dirs.end());
            return merge_shards(dirs, a->out, a->options);
          }};
}

}  // namespace skelarm::cli
