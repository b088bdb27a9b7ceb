// The process under hostile conditions (issue 11): a signal at every stage, the exit codes,
// single-file outputs that are FIFOs, devices or links, the wording of a diverged run and a batch
// run named like a batch product. Every case runs the real binary through run_bounded (512 MB
// address space, a deadline) and checks the exit code, the message, the time and that nothing
// in the sandbox changed outside the intended output.

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "bounded_run.hpp"
#include "cli_run.hpp"
#include "support/skip.hpp"

namespace fs = std::filesystem;
using Catch::Contains;
using skelarm::test::BoundedResult;
using skelarm::test::Bounds;
using skelarm::test::changed_entries;
using skelarm::test::run_bounded;
using skelarm::test::snapshot;

namespace {

using Clock = std::chrono::steady_clock;

/// reach.toml with each pair of `edits` replacing a text once.
std::string edited_reach(const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = skelarm::test::read_text(skelarm::test::scenario_path("reach.toml"));
  for (const auto& [from, to] : edits) {
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
  }
  return text;
}

/// A fresh folder holding reach.toml and, when `edits` are given, edited.toml.
fs::path sandbox(const std::string& name,
                 const std::vector<std::pair<std::string, std::string>>& edits = {}) {
  const fs::path root = skelarm::test::fresh_dir("hostile_process_" + name);
  std::ofstream(root / "reach.toml") << edited_reach({});
  if (!edits.empty()) std::ofstream(root / "edited.toml") << edited_reach(edits);
  return root;
}

/// A sandbox (as `sandbox`) with reach.toml run into r/ (no pictures).
fs::path sandbox_with_run(const std::string& name,
                          const std::vector<std::pair<std::string, std::string>>& edits = {}) {
  const fs::path root = sandbox(name, edits);
  REQUIRE(
      run_bounded({"run", "reach.toml", "--out", "r", "--no-render", "--quiet"}, root).exit_code ==
      0);
  return root;
}

/// A run of `args` sent `sig` once `delay_s` have passed, with how long it took to exit after
/// the signal.
struct Interrupted {
  BoundedResult result;
  double exit_after_signal_s{0.0};
};

Interrupted interrupt(const std::vector<std::string>& args, const fs::path& cwd, int sig,
                      double delay_s, Bounds bounds = {.seconds = 20.0}) {
  Clock::time_point sent;
  const auto start = Clock::now();
  Interrupted r;
  r.result = run_bounded(args, cwd, bounds, [&](pid_t child) {
    std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
    sent = Clock::now();
    ::kill(child, sig);
  });
  r.exit_after_signal_s = r.result.seconds - std::chrono::duration<double>(sent - start).count();
  return r;
}

/// The interrupted run ended by itself within a second with 128 + the signal, and removed its
/// temporaries: nothing in `root` changed.
void check_interrupted(const Interrupted& r, int sig, const fs::path& root,
                       const skelarm::test::TreeSnapshot& before) {
  INFO("stderr: " << r.result.err);
  CHECK_FALSE(r.result.timed_out);
  CHECK(r.result.signal == 0);
  CHECK(r.result.exit_code == 128 + sig);
  CHECK_THAT(r.result.err, Contains(sig == SIGINT ? "interrupted by SIGINT"
                                                  : "interrupted by "
                                                    "SIGTERM"));
  CHECK(r.exit_after_signal_s < 1.0);
  CHECK(r.result.peak_rss_kib < 512 * 1024);
  CHECK(changed_entries(before, snapshot(root)).empty());
}

/// Whether pictures can be drawn here; false (the test skipped) when no GL context can be made.
bool can_render(const fs::path& root) {
  const BoundedResult probe =
      run_bounded({"render", "r/run.sklog.npz", "--out", "probe", "--no-frames", "--quiet"}, root);
  if (probe.exit_code != 0) {
    SKELARM_SKIP("no GL context here, the render stage cannot be interrupted: " << probe.err);
    return false;
  }
  fs::remove_all(root / "probe");
  return true;
}

const std::pair<int, const char*> kSignals[] = {{SIGINT, "SIGINT"}, {SIGTERM, "SIGTERM"}};

}  // namespace

TEST_CASE("hostile: a signal during the simulation stops it within a second, old output kept",
          "[cli][hostile][signal]") {
  // 10^6 steps take seconds: the signal arrives mid-simulation.
  const fs::path root = sandbox_with_run("sim", {{"duration = 2.0", "duration = 2000.0"}});
  const auto before = snapshot(root);
  for (const auto& [sig, name] : kSignals) {
    INFO(name);
    check_interrupted(
        interrupt({"run", "edited.toml", "--out", "r", "--no-render"}, root, sig, 0.5), sig, root,
        before);
  }
}

TEST_CASE("hostile: a signal during the IK conversion of a long reference stops it too",
          "[cli][hostile][signal]") {
  // 40 000 s at reference_dt 0.02 s: 2·10^6 IK solves before the first simulation step (with
  // dt = 1 s the simulation itself is short). The conversion checks for the signal as it goes.
  const fs::path root = sandbox_with_run(
      "conversion", {{"duration = 2.0", "duration = 40000.0"}, {"dt = 0.002 ", "dt = 1.0 "}});
  const auto before = snapshot(root);
  for (const auto& [sig, name] : kSignals) {
    INFO(name);
    check_interrupted(
        interrupt({"run", "edited.toml", "--out", "r", "--no-render"}, root, sig, 0.3), sig, root,
        before);
  }
}

TEST_CASE("hostile: a signal in the frame loop of run and render stops it, old output kept",
          "[cli][hostile][signal]") {
  const fs::path root = sandbox_with_run("frames");
  if (!can_render(root)) return;
  const auto before = snapshot(root);
  for (const auto& [sig, name] : kSignals)
    for (const double delay : {0.3, 1.2}) {
      INFO(name << " after " << delay << " s");
      // 4000 frames: many seconds of drawing and PNG encoding.
      check_interrupted(
          interrupt({"run", "reach.toml", "--out", "r", "--fps", "2000"}, root, sig, delay), sig,
          root, before);
      check_interrupted(interrupt({"render", "r/run.sklog.npz", "--fps", "2000"}, root, sig, delay),
                        sig, root, before);
    }
}

TEST_CASE("hostile: a signal while ffmpeg encodes stops ffmpeg too and leaves no video",
          "[cli][hostile][signal]") {
  const fs::path root = sandbox_with_run("video");
  if (!can_render(root)) return;
  if (!fs::exists("/usr/bin/ffmpeg")) {
    SKELARM_SKIP("ffmpeg is not installed: the video stage is not tested");
    return;
  }
  const auto before = snapshot(root);
  for (const auto& [sig, name] : kSignals) {
    INFO(name);
    check_interrupted(
        interrupt({"render", "r/run.sklog.npz", "--out", "r", "--fps", "2000", "--video", "r.mp4"},
                  root, sig, 0.8),
        sig, root, before);
  }
}

TEST_CASE("hostile: an interrupted batch stops its workers and keeps index.html, summary.json",
          "[cli][hostile][signal][batch]") {
  const fs::path root = sandbox_with_run("batch");
  if (!can_render(root)) return;
  std::ofstream(root / "pd.toml") << "[controller]\ntype = \"joint_pd\"\n";
  std::ofstream(root / "ct.toml") << "[controller]\ntype = \"computed_torque\"\n";
  const std::vector<std::string> batch{"batch",        "reach.toml", "--controller", "pd.toml",
                                       "--controller", "ct.toml",    "--out",        "b"};
  std::vector<std::string> quick = batch;
  quick.push_back("--no-render");
  // joint_pd misses reach.toml's thresholds: exit 1, the index written all the same.
  REQUIRE(run_bounded(quick, root, Bounds{.seconds = 20.0}).exit_code == 1);
  REQUIRE(fs::exists(root / "b/index.html"));
  const auto before = snapshot(root);
  std::vector<std::string> slow = batch;
  slow.insert(slow.end(), {"--fps", "2000", "--jobs", "2"});
  // Two workers, each with its own GL context and encoder pool, within the 512 MB bound.
  for (const auto& [sig, name] : kSignals) {
    INFO(name);
    check_interrupted(interrupt(slow, root, sig, 0.6), sig, root, before);
  }
}

TEST_CASE("hostile: a rendering batch under a 512 MB address space ends with an exit code",
          "[cli][hostile][batch]") {
  // Two GL contexts and their encoder threads may not fit: a thread that cannot start is an
  // error of that run (exit 3 at worst), never an abort of the whole process.
  const fs::path root = sandbox_with_run("batch_memory");
  if (!can_render(root)) return;
  std::ofstream(root / "pd.toml") << "[controller]\ntype = \"joint_pd\"\n";
  const BoundedResult r =
      run_bounded({"batch", "reach.toml", "--controller", "pd.toml", "--controller", "reach.toml",
                   "--out", "b", "--jobs", "2", "--fps", "10", "--quiet"},
                  root, Bounds{.seconds = 30.0});
  INFO("stderr: " << r.err);
  CHECK(r.signal == 0);
  CHECK(r.exit_code >= 0);
  CHECK(r.exit_code <= 3);
  CHECK_THAT(r.err, !Contains("terminate called"));
}

TEST_CASE("hostile: exit codes: 1 finished but failed, 4 internal error, both in --help",
          "[cli][hostile][exit]") {
  const fs::path root = sandbox("exit", {{"duration = 2.0", "duration = 2000.0"}});
  const BoundedResult help = run_bounded({"--help"}, root);
  CHECK(help.exit_code == 0);
  CHECK_THAT(help.out, Contains("1 finished but failed") && Contains("4 internal error") &&
                           Contains("130 / 143 stopped by SIGINT / SIGTERM"));
  if (skelarm::test::under_asan()) {
    // Not a missing fixture but a build that cannot take the limit (ASan reserves terabytes);
    // the Release stage of CI runs this part.
    WARN("the internal-error case needs an address-space limit, which AddressSanitizer excludes");
    return;
  }
  // Out of memory is no input error and no output error: in an address space that just holds
  // the program and its libraries (about 200 MB with Mesa's), the 10^6-step log cannot be
  // allocated, which is an internal error, not "finished but failed".
  const auto before = snapshot(root);
  const BoundedResult r =
      run_bounded({"run", "edited.toml", "--out", "r", "--no-render"}, root,
                  Bounds{.seconds = 20.0, .address_space_bytes = std::size_t{280} << 20});
  INFO("stderr: " << r.err);
  REQUIRE(r.exit_code != 127);  // the libraries did not fit: the limit needs raising
  CHECK(r.exit_code == 4);
  CHECK_THAT(r.err, Contains("skelarm: internal error: "));
  CHECK(changed_entries(before, snapshot(root)).empty());
}

TEST_CASE("hostile: single-file outputs write through FIFOs and devices, never rename over them",
          "[cli][hostile][single-file]") {
  const fs::path root = sandbox_with_run("single");
  std::ofstream(root / "notes.txt") << "keep me\n";
  const fs::path fifo = root / "pipe.out";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const std::vector<std::vector<std::string>> commands{
      {"export", "r/run.sklog.npz", "--format", "csv", "-o", "pipe.out"},
      {"export", "r/run.sklog.npz", "--format", "json", "-o", "pipe.out"},
      {"export", "r/run.sklog.npz", "--format", "sklog", "-o", "pipe.out"},
      {"export-config", "r/run.sklog.npz", "-o", "pipe.out"}};
  for (const std::vector<std::string>& args : commands) {
    INFO(args[0] << " " << args[3]);
    std::string got;
    std::thread reader([&] {
      std::ifstream in(fifo, std::ios::binary);  // blocks until skelarm opens its end
      got.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    });
    // skelarm refuses a FIFO nobody reads: retry until the reader has opened it.
    BoundedResult r;
    for (int attempt = 0; attempt < 50; ++attempt) {
      r = run_bounded(args, root);
      if (r.exit_code == 0 || r.err.find("no process has this FIFO") == std::string::npos) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    INFO("stderr: " << r.err);
    CHECK(r.exit_code == 0);
    if (r.exit_code != 0) {  // unblock the reader
      const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
      if (fd >= 0) ::close(fd);
    }
    reader.join();
    CHECK(got.size() > 100);
    CHECK(fs::is_fifo(fs::symlink_status(fifo)));
  }
  const auto before = snapshot(root);
  SECTION("a FIFO nobody reads is refused at once") {
    const BoundedResult r =
        run_bounded({"export", "r/run.sklog.npz", "--format", "csv", "-o", "pipe.out"}, root);
    CHECK(r.exit_code == 3);
    CHECK_THAT(r.err, Contains("pipe.out") && Contains("no process has this FIFO open"));
    CHECK(r.seconds < 5.0);
  }
  SECTION("/dev/null takes every format and stays a device") {
    for (const std::string& format : {"csv", "json", "sklog"}) {
      const BoundedResult r =
          run_bounded({"export", "r/run.sklog.npz", "--format", format, "-o", "/dev/null"}, root);
      INFO(format << ": " << r.err);
      CHECK(r.exit_code == 0);
    }
    CHECK(run_bounded({"export-config", "r/run.sklog.npz", "-o", "/dev/null"}, root).exit_code ==
          0);
    CHECK(fs::is_character_file(fs::symlink_status("/dev/null")));
  }
  CHECK(changed_entries(before, snapshot(root)).empty());
}

TEST_CASE("hostile: a symbolic link output is followed inside its folder, refused out of it",
          "[cli][hostile][single-file]") {
  const fs::path root = sandbox_with_run("links");
  fs::create_directories(root / "exports/data");
  fs::create_directories(root / "home");
  std::ofstream(root / "home/.bashrc") << "alias ls=ls\n";
  std::ofstream(root / "exports/data/q.csv") << "old\n";
  fs::create_symlink("data/q.csv", root / "exports/latest.csv");
  fs::create_symlink("../home/.bashrc", root / "exports/planted.csv");
  fs::create_symlink(root / "home/.bashrc", root / "exports/absolute.toml");

  const auto before = snapshot(root);
  const BoundedResult in = run_bounded(
      {"export", "r/run.sklog.npz", "--format", "csv", "-o", "exports/latest.csv"}, root);
  INFO("stderr: " << in.err);
  CHECK(in.exit_code == 0);
  CHECK(fs::is_symlink(fs::symlink_status(root / "exports/latest.csv")));
  CHECK(skelarm::test::read_text(root / "exports/data/q.csv").rfind("time,", 0) == 0);
  CHECK(changed_entries(before, snapshot(root)) == std::vector<std::string>{"exports/data/q.csv"});

  const auto kept = snapshot(root);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"export", "r/run.sklog.npz", "--format", "csv", "-o",
                                 "exports/planted.csv"},
        std::vector<std::string>{"export-config", "r/run.sklog.npz", "-o",
                                 "exports/absolute.toml"}}) {
    const BoundedResult out = run_bounded(args, root);
    INFO("stderr: " << out.err);
    CHECK(out.exit_code == 3);
    CHECK_THAT(out.err, Contains("is a symbolic link to") && Contains("home/.bashrc") &&
                            Contains("outside the link's own folder"));
  }
  CHECK(changed_entries(kept, snapshot(root)).empty());
}

TEST_CASE("hostile: a second signal ends a write to a FIFO whose reader stopped reading",
          "[cli][hostile][signal][single-file]") {
  const fs::path root = sandbox_with_run("stalled_fifo");
  const fs::path fifo = root / "stalled.csv";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);  // open, never read
  REQUIRE(reader >= 0);
  const BoundedResult r =
      run_bounded({"export", "r/run.sklog.npz", "--format", "csv", "-o", "stalled.csv"}, root,
                  Bounds{.seconds = 10.0}, [](pid_t child) {
                    // The CSV is larger than the pipe's buffer: the write blocks.
                    std::this_thread::sleep_for(std::chrono::milliseconds(500));
                    ::kill(child, SIGINT);  // a clean stop cannot come: the write never returns
                    std::this_thread::sleep_for(std::chrono::milliseconds(300));
                    ::kill(child, SIGINT);
                  });
  ::close(reader);
  CHECK_FALSE(r.timed_out);
  CHECK(r.signal == SIGINT);
  CHECK(r.seconds < 2.0);
  CHECK(fs::is_fifo(fs::symlink_status(fifo)));
}

TEST_CASE("hostile: --video never renames over a link, FIFO or device",
          "[cli][hostile][single-file]") {
  const fs::path root = sandbox_with_run("video_target");
  std::ofstream(root / "notes.txt") << "keep me\n";
  fs::create_symlink("notes.txt", root / "link.mp4");
  REQUIRE(::mkfifo((root / "pipe.mp4").c_str(), 0600) == 0);
  fs::create_directory(root / "folder.mp4");
  const auto before = snapshot(root);
  // Absolute paths: a relative --video path would be inside the run folder.
  for (const std::string& video : {(root / "link.mp4").string(), (root / "pipe.mp4").string(),
                                   (root / "folder.mp4").string()}) {
    INFO(video);
    const BoundedResult r =
        run_bounded({"render", "r/run.sklog.npz", "--out", "v", "--video", video, "--quiet"}, root);
    INFO("stderr: " << r.err);
    CHECK(r.exit_code == 3);
    CHECK_THAT(r.err, Contains("is not a regular file"));
  }
  // A device has no video extension: refused as usage before anything is opened.
  const BoundedResult device = run_bounded(
      {"render", "r/run.sklog.npz", "--out", "v", "--video", "/dev/null", "--quiet"}, root);
  CHECK(device.exit_code == 2);
  CHECK_THAT(device.err, Contains("--video: the video must end in"));
  CHECK(fs::is_symlink(fs::symlink_status(root / "link.mp4")));
  CHECK(fs::is_fifo(fs::symlink_status(root / "pipe.mp4")));
  CHECK(fs::is_character_file(fs::symlink_status("/dev/null")));
  CHECK(changed_entries(before, snapshot(root)).empty());
}

TEST_CASE("hostile: a diverged run says diverged, not \"0 thresholds FAILED\"",
          "[cli][hostile][diverged]") {
  // An absurd gain, a coarse step and no joint stops: the torque overflows. No thresholds: the
  // run fails by diverging alone.
  const fs::path root = sandbox("diverged", {{"kp = 200.0", "kp = 1e200"},
                                             {"dt = 0.002", "dt = 0.05"},
                                             {"enforce_limits = true", "enforce_limits = false"},
                                             {"\"endpoint.final_error\" = 1e-4", ""},
                                             {"\"endpoint.reached\" = true", ""},
                                             {"\"joint_error.rms_norm\" = 2e-4", ""},
                                             {"\"joint_error.max_norm\" = 4e-4", ""},
                                             {"\"endpoint_error.max_norm\" = 2e-4", ""}});
  const BoundedResult run =
      run_bounded({"run", "edited.toml", "--out", "d", "--no-render"}, root, Bounds{.seconds = 20});
  INFO("stderr: " << run.err);
  CHECK(run.exit_code == 1);
  CHECK_THAT(run.err, Contains("DIVERGED: non-finite torque") && !Contains("thresholds FAILED"));
  const BoundedResult report = run_bounded({"report", "d/run.sklog.npz", "--out", "d2"}, root);
  INFO("stderr: " << report.err);
  CHECK(report.exit_code == 1);
  CHECK_THAT(report.err, Contains("(the run DIVERGED)") && !Contains("thresholds FAILED"));
  for (const fs::path& dir : {root / "d", root / "d2"}) {
    const std::string junit = skelarm::test::read_text(dir / "junit.xml");
    CHECK_THAT(junit, Contains("type=\"diverged\"") && Contains("the run diverged at t = "));
    const std::string html = skelarm::test::read_text(dir / "report.html");
    CHECK_THAT(html, Contains("<span id=\"overall\" class=\"badge big fail\">DIVERGED</span>") &&
                         !Contains("thresholds FAILED"));
  }
}

TEST_CASE("hostile: a batch run named like a batch product is refused before running",
          "[cli][hostile][batch]") {
  const fs::path root = sandbox("batch_names");
  for (const std::string& name : {"index.html.toml", "summary.json.toml", "INDEX.HTML.toml",
                                  "junit.xml.toml", "Summary.md.toml"}) {
    INFO(name);
    fs::copy_file(root / "reach.toml", root / name, fs::copy_options::overwrite_existing);
    const auto before = snapshot(root);
    const BoundedResult r =
        run_bounded({"batch", "reach.toml", name, "--out", "b", "--no-render"}, root);
    INFO("stderr: " << r.err);
    CHECK(r.exit_code == 2);
    const std::string run = name.substr(0, name.size() - 5);
    CHECK_THAT(r.err, Contains("batch: the run " + run + " (from " + name +
                               ") would have the name of the batch's own " + run));
    CHECK(changed_entries(before, snapshot(root)).empty());
    fs::remove(root / name);
  }
}
