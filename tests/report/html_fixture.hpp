#pragma once
// Fixtures of the HTML page tests: metrics documents written by hand after the metrics.json
// schema (the input contract of report/html and report/batch), tiny PNG files, a scratch folder.

#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "report/batch.hpp"

namespace skelarm::test::html {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

/// A metrics.json document (schema_version 1) of a 2-joint reaching run that passed, with every
/// section filled in; tests change single values.
inline Json sample_metrics() {
  return Json::parse(R"json({
  "schema_version": 1,
  "context": {"scenario": "reach", "scenario_sha256":
      "3f0a1c9e0b7d4e2a5c6b8d9e0f1a2b3c4d5e6f708192a3b4c5d6e7f8091a2b3c",
      "program": "skelarm", "version": "0.1.0", "git_revision": "3876c27",
      "build_type": "Release", "renderer": "llvmpipe (LLVM 15.0.6, 256 bits)",
      "log_file": "run.sklog.npz", "producer": "skelarm run", "created_at":
      "2024-06-01T12:00:00Z", "wall_time_s": {"load": 0.0012, "simulate": 0.031,
      "render": 0.84, "report": 0.05}},
  "run": {"status": "ok", "diverged": false, "reason": "", "diverged_at": null,
      "controller": "computed_torque", "task": "reaching", "frames": 1001, "duration": 2.0,
      "dt": 0.002, "final_time": 2.0},
  "joint_error": {"rms_norm": 7.3e-05, "max_norm": 0.000138, "mean_norm": 6.1e-05,
      "final_norm": 1.2e-05, "iae": 0.000122, "ise": 1.07e-08, "itae": 0.000131,
      "per_joint": {"columns": ["j1", "j2"], "rms": [5.1e-05, 5.2e-05],
                    "max_abs": [9.7e-05, 0.000101]}},
  "endpoint_error": {"rms_norm": 4.2e-05, "max_norm": 7.47e-05, "mean_norm": 3.5e-05,
      "final_norm": 1.85e-05, "iae": 7.0e-05, "ise": 3.5e-09, "itae": 8.1e-05,
      "per_axis": {"columns": ["x", "y"], "rms": [3.0e-05, 2.9e-05],
                   "max_abs": [5.5e-05, 5.1e-05]}},
  "endpoint": {"start": [0.8, 1.36], "final": [0.55001, 1.20998], "target": [0.55, 1.21],
      "final_error": 1.85e-05, "tolerance": 0.02, "reached": true,
      "first_time_within_tolerance": 1.58, "settle_time": 1.58, "overshoot": 0.0,
      "min_error": 1.8e-05},
  "torque": {"peak_abs": 0.093, "rms": 0.041, "integral_squared": 0.0034,
      "saturation_fraction": 0.0, "tau_max": null,
      "per_joint": {"columns": ["j1", "j2"], "peak_abs": [0.089, 0.093], "rms": [0.03, 0.028]}},
  "limits": {"contacts": 0, "time_at_limit": 0.0, "per_joint_contacts": [0, 0]},
  "ik": {"samples": 1001, "not_converged": 0, "max_residual": 3.1e-13},
  "mpc": null,
  "unavailable": {},
  "thresholds": [
    {"metric": "endpoint.final_error", "op": "<=", "bound": 0.0001, "value": 1.85e-05,
     "passed": true, "message": "endpoint.final_error = 1.85e-05 <= 0.0001",
     "source": "scenario"},
    {"metric": "endpoint.reached", "op": "==", "bound": true, "value": true, "passed": true,
     "message": "endpoint.reached = true == true", "source": "scenario"}],
  "passed": true
})json");
}

/// The sample turned into an MPC run with solver statistics.
inline Json sample_mpc_metrics() {
  Json m = sample_metrics();
  m["run"]["controller"] = "mpc";
  m["mpc"] = Json::parse(R"json({"solves": 100, "solve_time_mean": 0.0021,
      "solve_time_p95": 0.0034, "solve_time_max": 0.0052, "evaluations_mean": 41.5,
      "status_counts": {"4": 97, "-4": 3}, "fallbacks": 3, "max_violation": null})json");
  m["unavailable"]["mpc.max_violation"] = "the MPC had no constraints";
  return m;
}

inline skelarm::report::BatchRow batch_row(const std::string& name, const std::string& controller,
                                           double final_error, double torque_peak,
                                           bool passed = true) {
  skelarm::report::BatchRow r;
  r.name = name;
  r.scenario = "reach";
  r.controller = controller;
  r.passed = passed;
  r.report = name + "/report.html";
  r.metrics = controller == "mpc" ? sample_mpc_metrics() : sample_metrics();
  r.metrics["run"]["controller"] = controller;
  r.metrics["endpoint"]["final_error"] = final_error;
  r.metrics["torque"]["peak_abs"] = torque_peak;
  r.metrics["passed"] = passed;
  return r;
}

/// Four controllers on the reach task: computed torque is most accurate, PD and MPC tie on the
/// lowest peak torque, PD failed and never settled, only MPC has a solve time.
inline std::vector<skelarm::report::BatchRow> controllers() {
  std::vector<skelarm::report::BatchRow> rows = {
      batch_row("reach_ct", "computed_torque", 1.85e-5, 0.093),
      batch_row("reach_ff", "feedforward_pd", 4.1e-4, 0.091),
      batch_row("reach_pd", "pd", 0.031, 0.07, false), batch_row("reach_mpc", "mpc", 2.2e-4, 0.07)};
  rows[2].metrics["endpoint"]["settle_time"] = nullptr;
  rows[2].metrics["unavailable"]["endpoint.settle_time"] = "never within the tolerance";
  rows[2].metrics["thresholds"][0]["passed"] = false;
  rows[0].metrics["endpoint"]["settle_time"] = 1.7;
  rows[1].metrics["endpoint"]["settle_time"] = 1.62;
  rows[3].metrics["endpoint"]["settle_time"] = 1.62;
  return rows;
}

// ---------------------------------------------------------------------------------------------
// PNG files without a PNG library: one stored (uncompressed) deflate block per row keeps the
// encoder a few lines long; the images are tiny, so size does not matter.

inline std::uint32_t crc32(const std::uint8_t* p, std::size_t n, std::uint32_t crc = 0) {
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k)
      crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

inline void put_be32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8)
    out.push_back(static_cast<std::uint8_t>(v >> s));
}

inline void put_chunk(std::vector<std::uint8_t>& out, const char* type,
                      const std::vector<std::uint8_t>& data) {
  put_be32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  put_be32(out, crc32(out.data() + start, out.size() - start));
}

/// An 8-bit RGB PNG of `w`×`h` pixels filled with one colour, with a black 1-pixel border.
inline std::vector<std::uint8_t> solid_png(int w, int h, std::array<std::uint8_t, 3> rgb) {
  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> ihdr;
  put_be32(ihdr, static_cast<std::uint32_t>(w));
  put_be32(ihdr, static_cast<std::uint32_t>(h));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // depth 8, RGB, deflate, no filter, no interlace
  put_chunk(out, "IHDR", ihdr);
  // zlib stream: header, one stored block per scan line, Adler-32 of the raw data.
  std::vector<std::uint8_t> z = {0x78, 0x01};
  std::uint32_t a = 1, b = 0;
  const std::size_t line = 1 + static_cast<std::size_t>(w) * 3;
  for (int y = 0; y < h; ++y) {
    std::vector<std::uint8_t> raw = {0};  // filter type "none"
    for (int x = 0; x < w; ++x) {
      const bool border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
      for (int c = 0; c < 3; ++c)
        raw.push_back(border ? 0 : rgb[c]);
    }
    for (const std::uint8_t v : raw) {
      a = (a + v) % 65521;
      b = (b + a) % 65521;
    }
    z.push_back(y == h - 1 ? 1 : 0);  // BFINAL on the last block, BTYPE 00 (stored)
    const auto len = static_cast<std::uint16_t>(line);
    z.insert(z.end(), {static_cast<std::uint8_t>(len & 0xFF), static_cast<std::uint8_t>(len >> 8),
                       static_cast<std::uint8_t>(~len & 0xFF),
                       static_cast<std::uint8_t>((~len >> 8) & 0xFF)});
    z.insert(z.end(), raw.begin(), raw.end());
  }
  put_be32(z, (b << 16) | a);
  put_chunk(out, "IDAT", z);
  put_chunk(out, "IEND", {});
  return out;
}

inline void write_bytes(const fs::path& file, const std::vector<std::uint8_t>& bytes) {
  fs::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

inline std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// A new empty folder under this process's scratch folder (removed when the process exits).
inline fs::path scratch_folder(const std::string& name) {
  struct Root {
    fs::path path;
    ~Root() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Root root{fs::temp_directory_path() /
                         ("skelarm_html_test_" + std::to_string(static_cast<long>(::getpid())))};
  static std::atomic<int> counter{0};
  const fs::path dir = root.path / (name + "_" + std::to_string(counter++));
  fs::create_directories(dir);
  return dir;
}

// Colours of the fixture images, distinct from anything the page draws itself, so a screenshot
// shows whether an image was painted.
constexpr std::array<std::uint8_t, 3> kFrameColour{230, 20, 200};
constexpr std::array<std::uint8_t, 3> kPathColour{20, 200, 230};
constexpr std::array<std::uint8_t, 3> kPlotColour{240, 180, 20};

/// A run folder like the pipeline writes: path.png, plots/{joint_error,torque}.png and
/// `frames` frames/frame_NNNNN.png (the green of the frame colour steps by 10 per frame, so frames
/// differ on screen).
inline fs::path make_run_folder(const std::string& name, int frames, int w = 64, int h = 48) {
  const fs::path dir = scratch_folder(name);
  write_bytes(dir / "path.png", solid_png(2 * w, 2 * h, kPathColour));
  write_bytes(dir / "plots" / "joint_error.png", solid_png(2 * w, h, kPlotColour));
  write_bytes(dir / "plots" / "torque.png", solid_png(2 * w, h, kPlotColour));
  for (int k = 0; k < frames; ++k) {
    char file[32];
    std::snprintf(file, sizeof file, "frame_%05d.png", k);
    auto colour = kFrameColour;
    colour[1] = static_cast<std::uint8_t>(20 + 10 * (k % 8));
    write_bytes(dir / "frames" / file, solid_png(w, h, colour));
  }
  return dir;
}

/// How often `needle` occurs in `text`.
inline std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1))
    ++n;
  return n;
}

}  // namespace skelarm::test::html
