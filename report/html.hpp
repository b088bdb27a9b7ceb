#pragma once
/// @file report.html: one self-contained page per run (summary, thresholds, tables, embedded
/// plots and animation frames, the resolved scenario, provenance). Loads nothing from a network.

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace skelarm::report {

/// Everything the report page shows.
struct ReportPage {
  nlohmann::ordered_json metrics{};  ///< the metrics.json document (schema_version 1)
  std::string scenario_toml{};       ///< the resolved scenario, shown verbatim; empty = not shown
  std::filesystem::path run_dir{};   ///< folder with path.svg/png, plots/*.svg/png, frames/*.png
  int max_frames{120};  ///< most animation frames embedded, evenly spaced; ≤ 0 = none
  /// s, the simulated time of each frame file in frame order; when empty or of another length
  /// the times are spread evenly over [0, run.final_time] and the page says they are approximate.
  std::vector<double> frame_times{};
  std::string title{};  ///< page title; empty = "skelarm report — <scenario>"
  /// Why the joint error ripples (RunFacts::reference_note), added to its plot's caption and
  /// the figures' note; empty = nothing to say.
  std::string reference_note{};
  /// Figures the caller has in memory, by path relative to run_dir ("path.svg",
  /// "plots/torque.svg") with their markup: used instead of reading those files back (the same
  /// checks apply). A figure not listed is read from run_dir.
  std::vector<std::pair<std::string, std::string>> svg_markup{};
};

/// What went into a page, by size (bytes of base64 text in the page).
struct ReportStats {
  std::size_t total_bytes{0};        ///< the whole page
  std::size_t frame_bytes{0};        ///< embedded animation frames
  std::size_t plot_bytes{0};         ///< embedded plots/*.png
  std::size_t path_bytes{0};         ///< embedded path.png
  std::size_t svg_bytes{0};          ///< inlined path.svg and plots/*.svg (their markup)
  std::size_t frames_found{0};       ///< frame files in frames/
  std::size_t frames_shown{0};       ///< frames embedded
  std::vector<std::string> skipped;  ///< images left out and why ("plots/x.png: not a PNG file")
};

/// The frame files of a run folder (frames/frame_NNNNN.png, other names ignored), ordered by
/// frame number. Empty when there is no frames/ folder.
std::vector<std::filesystem::path> list_frames(const std::filesystem::path& run_dir);

/// Indices of at most `max_shown` of `total` frames, evenly spaced, first and last included,
/// strictly increasing. Empty when total == 0 or max_shown ≤ 0.
std::vector<std::size_t> pick_frames(std::size_t total, int max_shown);

/// The self-contained report page. Figures are read from `page.run_dir`: path.svg and
/// plots/*.svg inlined as markup (only the element subset render::scene_svg writes), a PNG
/// embedded as a base64 data: URI where no usable SVG exists, animation frames as PNG data:
/// URIs; missing or unreadable ones are left out and the page says so. Throws
/// std::invalid_argument when `page.metrics` is not a schema_version 1 metrics document.
std::string report_html(const ReportPage& page, ReportStats* stats = nullptr);

}  // namespace skelarm::report
