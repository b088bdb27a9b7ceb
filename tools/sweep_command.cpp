/// @file `skelarm sweep` (sweep_command.hpp).

#include "sweep_command.hpp"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "batch_schedule.hpp"
#include "cli_validators.hpp"
#include "cli_values.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/io/input_file.hpp"
#include "engine/io/output_folder.hpp"
#include "engine/io/sweep.hpp"
#include "merge_command.hpp"
#include "render/render_run.hpp"
#include "report/sha256.hpp"
#include "report/sweep_manifest.hpp"
#include "run_command.hpp"
#include "run_pool.hpp"
#include "sweep_shard.hpp"

namespace skelarm::cli {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

struct SweepArgs {
  std::string scenario, sweep_file, out, shard;
  std::size_t shards{0};
  int jobs{0};
  bool list{false}, json{false}, no_render{false}, quiet{false};
};

Json value_json(const io::SweepValue& v) {
  return std::visit([](const auto& x) { return Json(x); }, v);
}

const char* kind_name(io::SweepAxisKind k) {
  switch (k) {
    case io::SweepAxisKind::list:
      return "list";
    case io::SweepAxisKind::range:
      return "range";
    case io::SweepAxisKind::uniform:
      return "uniform";
    case io::SweepAxisKind::normal:
      return "normal";
  }
  return "?";
}

Json run_json(const io::Sweep& w, const io::SweepRun& r) {
  Json values = Json::object();
  for (std::size_t i = 0; i < r.values.size(); ++i)
    values[w.spec().axes[i].key_path] = value_json(r.values[i]);
  return Json{{"index", r.index}, {"name", r.name}, {"values", values}};
}

Json shard_json(const Shard& s) {
  return Json{{"index", s.index},
              {"count", s.count},
              {"from", s.source},
              {"rule", "run index % count == index"}};
}

/// What identifies a sweep across shards: the scenario text and the sweep's own text.
std::string sweep_id(const SweepArgs& a) {
  std::string text = io::read_input_text(a.scenario, io::kMaxTextInputBytes, "scenario");
  if (!a.sweep_file.empty())
    text += '\0' + io::read_input_text(a.sweep_file, io::kMaxTextInputBytes, "sweep");
  return report::sha256_hex(text);
}

Json header_json(const io::Sweep& w, const SweepArgs& a, const Shard& s) {
  Json axes = Json::array();
  for (const io::SweepAxis& x : w.spec().axes)
    axes.push_back({{"key", x.key_path}, {"kind", kind_name(x.kind)}, {"label", x.label}});
  return Json{{"scenario", w.base().name},
              {"sweep_id", sweep_id(a)},
              {"runs_total", w.size()},
              {"mode", w.spec().mode == io::SweepMode::zip ? "zip" : "grid"},
              {"samples", w.spec().samples},
              {"seed", w.spec().seed},
              {"axes", axes},
              {"shard", shard_json(s)}};
}

int list_runs(const io::Sweep& w, const SweepArgs& a, const Shard& s) {
  if (a.json) {
    Json doc = header_json(w, a, s);
    Json runs = Json::array();
    for (std::size_t i = s.index; i < w.size(); i += s.count)
      runs.push_back(run_json(w, w.run(i)));
    doc["runs"] = std::move(runs);
    std::cout << doc.dump(1) << '\n';
    return 0;
  }
  std::string out;
  for (std::size_t i = s.index; i < w.size(); i += s.count) {
    const io::SweepRun r = w.run(i);
    out += std::to_string(r.index) + '\t' + r.name;
    for (std::size_t k = 0; k < r.values.size(); ++k)
      out += '\t' + w.spec().axes[k].key_path + '=' + io::sweep_value_text(r.values[k]);
    out += '\n';
  }
  std::cout << out;
  std::cerr << "sweep: " << w.size() << " runs"
            << (s.count > 1 ? ", shard " + std::to_string(s.index) + "/" + std::to_string(s.count)
                            : "")
            << '\n';
  return 0;
}

/// The outcome of each run of the shard, in the shard's order.
struct ShardResult {
  std::vector<io::SweepRun> runs;
  std::vector<int> codes;
  // One byte per run, not std::vector<bool>: the pool's jobs set their own entries at the same
  // time, and neighbouring bits of a vector<bool> share a word (a data race, lost updates).
  std::vector<char> passed;
  std::vector<std::string> errors;
  bool interrupted{false};
};

void run_one(const io::Sweep& w, const SweepArgs& a, const fs::path& out, const RunOptions& base,
             ShardResult& res, std::size_t k, std::mutex& print) {
  LoadedScenario loaded{.scenario = w.scenario(res.runs[k]),
                        .directory = fs::path(a.scenario).parent_path().empty()
                                         ? fs::path(".")
                                         : fs::path(a.scenario).parent_path(),
                        .source = a.scenario};
  RunOptions o = base;
  o.out = out / res.runs[k].name;
  const RunOutcome r = run_and_write(loaded, o);
  res.codes[k] = r.exit_code;
  res.passed[k] = r.passed;
  std::lock_guard lock(print);
  if (!a.quiet || r.exit_code != 0)
    std::cerr << "[" << res.runs[k].name << "] " << r.summary << '\n';
}

/// The order the shard's runs start in: longest first by the estimated cost of each run's
/// scenario (a swept duration, step or MPC horizon changes it), the given order among equals.
std::vector<std::size_t> shard_order(const io::Sweep& w, const ShardResult& res, bool render) {
  std::vector<double> costs;
  costs.reserve(res.runs.size());
  for (const io::SweepRun& run : res.runs) {
    const Scenario s = w.scenario(run);
    costs.push_back(estimated_job_cost(s, {.render = render,
                                           .frames = s.render.frames,
                                           .fps = s.render.fps,
                                           .width = s.render.width,
                                           .height = s.render.height}));
  }
  return longest_first(costs);
}

ShardResult run_shard(const io::Sweep& w, const SweepArgs& a, const Shard& s, const fs::path& out) {
  ShardResult res;
  for (std::size_t i = s.index; i < w.size(); i += s.count)
    res.runs.push_back(w.run(i));
  res.codes.assign(res.runs.size(), 0);
  res.passed.assign(res.runs.size(), false);
  res.errors.assign(res.runs.size(), "");
  // The pool and the thread budget of batch: llvmpipe's one rasteriser gets the cores, each
  // concurrent run its share of them for PNG encoders.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned workers = pool_workers(a.jobs, res.runs.size(), cores);
  const JobThreads threads = job_threads(cores, workers);
  RunOptions base;
  base.quiet = true;
  base.products.render = !a.no_render;
  base.products.encoder_threads = threads.encoder;
  if (base.products.render) render::limit_gl_threads(threads.raster);
  std::atomic<bool> stop{false};
  std::mutex print;
  const auto job = [&](std::size_t k) {
    try {
      run_one(w, a, out, base, res, k, print);
    } catch (const Interrupted&) {
      stop = true;
    } catch (const OutputError& e) {
      res.codes[k] = 3;
      res.errors[k] = e.what();
    } catch (const std::exception& e) {
      res.codes[k] = 2;
      res.errors[k] = e.what();
    }
  };
  run_pool(shard_order(w, res, base.products.render), workers, job,
           [&] { return stop || interrupt_signal() != 0; });
  res.interrupted = stop || interrupt_signal() != 0;
  return res;
}

/// What re-expands the sweep away from its files (skelarm merge): the input texts and names.
Json expansion_json(const SweepArgs& a) {
  Json e{{"source_name", a.scenario},
         {"scenario_text", io::read_input_text(a.scenario, io::kMaxTextInputBytes, "scenario")},
         {"sweep_source_name", a.sweep_file},
         {"sweep_text", nullptr}};
  if (!a.sweep_file.empty())
    e["sweep_text"] = io::read_input_text(a.sweep_file, io::kMaxTextInputBytes, "sweep");
  return e;
}

void write_manifest(const io::Sweep& w, const SweepArgs& a, const Shard& s, const fs::path& out,
                    const ShardResult& res) {
  Json doc = header_json(w, a, s);
  Json runs = Json::array();
  for (std::size_t k = 0; k < res.runs.size(); ++k) {
    Json r = run_json(w, res.runs[k]);
    r["folder"] = res.runs[k].name;
    r["exit_code"] = res.codes[k];
    r["passed"] = res.passed[k] && res.codes[k] == 0;
    if (!res.errors[k].empty()) r["error"] = res.errors[k];
    runs.push_back(std::move(r));
  }
  doc["runs"] = std::move(runs);
  doc["expansion"] = expansion_json(a);
  const std::string name =
      "shard-" + std::to_string(s.index) + "-of-" + std::to_string(s.count) + ".json";
  io::write_file_atomically(out / name, doc.dump(1) + "\n", name);
}

/// Refuse an --out that holds the shard manifests of another sweep, or of this sweep cut into
/// another shard count: their runs would mix with ours, and a merge would find runs of another
/// sweep or every run twice. A manifest of this sweep and shard count is a shard being rerun.
void refuse_other_sweeps(const fs::path& out, const std::string& id, std::size_t count) {
  for (const fs::path& file : report::find_shard_manifests(out)) {
    const std::string name = file.filename().string();
    Json doc = Json::parse(io::read_input_text(file, io::kMaxTextInputBytes, "shard manifest"),
                           nullptr, false);
    if (!doc.is_object()) doc = Json::object();  // not one of ours: not this sweep's either
    const Json id_of = doc.value("sweep_id", Json(nullptr));
    const std::string other = id_of.is_string() ? id_of.get<std::string>() : "";
    const Json shard = doc.value("shard", Json::object());
    const Json count_of = shard.is_object() ? shard.value("count", Json(nullptr)) : Json(nullptr);
    const std::size_t other_count = count_of.is_number_unsigned() ? count_of.get<std::size_t>() : 0;
    const std::string where = "sweep: " + out.string() + " holds " + name;
    if (other != id)
      throw UsageError(where + " of another sweep (sweep_id " + other.substr(0, 12) +
                       "…, this one " + id.substr(0, 12) +
                       "…): give another --out or remove that sweep's folder");
    if (other_count != count)
      throw UsageError(where + ": this sweep in " + std::to_string(other_count) + " shards, not " +
                       std::to_string(count) +
                       " (merged together, runs would be there twice): give another --out or "
                       "remove the earlier shards");
  }
}

int sweep_command(const SweepArgs& a) {
  const io::Sweep w = io::Sweep::load(
      a.scenario, a.sweep_file.empty() ? std::nullopt : std::optional<fs::path>(a.sweep_file));
  const Shard s = resolve_shard(
      a.shard.empty() ? std::nullopt : std::optional<std::string>(a.shard),
      a.shards > 0 ? std::optional<std::size_t>(a.shards) : std::nullopt, process_environment());
  if (a.list) return list_runs(w, a, s);
  if (a.json) throw UsageError("--json is for --list");
  const fs::path out =
      a.out.empty() ? fs::path("out") / (w.base().name + "-sweep") : fs::path(a.out);
  refuse_other_sweeps(out, sweep_id(a), s.count);
  const fs::path claimed = io::claim_folder(out, io::FolderKind::batch);
  const ShardResult res = run_shard(w, a, s, claimed);
  // A signal keeps the runs that landed and writes no manifest (the shard is to be rerun).
  if (res.interrupted) throw_if_interrupted();
  write_manifest(w, a, s, claimed, res);
  // The whole sweep in one folder: its products too, written as a merge writes them.
  if (s.count == 1) merge_shards({claimed}, claimed, {.allow_missing = true, .quiet = true});
  int code = 0;
  for (std::size_t k = 0; k < res.runs.size(); ++k) {
    if (!res.errors[k].empty())
      std::cerr << "skelarm: " << res.runs[k].name << ": " << res.errors[k] << '\n';
    code = std::max(code, res.codes[k]);
  }
  if (!a.quiet)
    std::cerr << "sweep: " << res.runs.size() << " of " << w.size() << " runs (shard " << s.index
              << "/" << s.count << ") in " << claimed.string() << '\n';
  return code;
}

}  // namespace

std::pair<CLI::App*, std::function<int()>> add_sweep(CLI::App& app) {
  auto sa = std::make_shared<SweepArgs>();
  CLI::App* sub = app.add_subcommand(
      "sweep", "Expand a scenario's [sweep] into runs; list them or run one shard of them");
  sub->add_option("SCENARIO", sa->scenario, "scenario TOML with a [sweep] table")
      ->type_name("FILE")
      ->required();
  sub->add_option("--sweep", sa->sweep_file, "the [sweep] table from this file instead")
      ->type_name("FILE");
  sub->add_flag("--list", sa->list, "print the expanded runs (of the shard) without running them");
  sub->add_flag("--json", sa->json, "with --list: the runs as JSON on stdout");
  sub->add_option("--shard", sa->shard,
                  "run shard I of N: the runs whose index % N == I (default: from "
                  "SLURM_ARRAY_TASK_ID, or JOB_COMPLETION_INDEX with --shards, else all)")
      ->type_name("I/N");
  sub->add_option("--shards", sa->shards, "the shard count under JOB_COMPLETION_INDEX (Kubernetes)")
      ->type_name("N")
      ->check(untagged(CLI::PositiveNumber));
  sub->add_option("--out", sa->out,
                  "parent folder: one subfolder per run (default out/<name>-sweep)")
      ->type_name("DIR");
  sub->add_option("--jobs", sa->jobs, "parallel runs (default: one per core)")
      ->type_name("N")
      ->check(untagged(CLI::PositiveNumber));
  sub->add_flag("--no-render", sa->no_render, "skip the pictures of each run");
  sub->add_flag("--quiet", sa->quiet, "only failures on stderr");
  sub->footer(
      "Examples:\n  skelarm sweep scenarios/reach.toml --sweep scenarios/sweeps/gains.toml --list\n"
      "  skelarm sweep scenarios/reach.toml --sweep scenarios/sweeps/gains.toml --shard 0/4 --out "
      "$SCRATCH/gains");
  return {sub, [sa] { return sweep_command(*sa); }};
}

}  // namespace skelarm::cli
