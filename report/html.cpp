#include "report/html.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "report/base64.hpp"
#include "report/escape.hpp"
#include "report/html_text.hpp"
#include "report/metric_catalogue.hpp"

namespace skelarm::report {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

// ---------------------------------------------------------------------------------------------
// Values of the metrics document as table cells.

std::string esc(std::string_view s) {
  return escape(s, Markup::html);
}

/// The reason metrics.json gives for a null metric, or "".
std::string reason_for(const Json& doc, std::string_view path) {
  const Json* u = find_path(doc, "unavailable");
  if (!u || !u->is_object()) return {};
  const auto it = u->find(std::string(path));
  return it != u->end() && it->is_string() ? it->get<std::string>() : std::string{};
}

std::string json_text(const Json& v) {
  return v.dump(-1, ' ', false, Json::error_handler_t::replace);
}

/// Readable text of a scalar (or a short list of numbers) with its unit; "" for null.
std::string readable(const Json& v, std::string_view unit) {
  const std::string suffix = unit.empty() ? std::string{} : " " + std::string(unit);
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>()) + suffix;
  if (v.is_number()) return format_readable(v.get<double>()) + suffix;
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array()) {
    std::string s = "(";
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) s += ", ";
      s += v[i].is_number() ? format_readable(v[i].get<double>()) : json_text(v[i]);
    }
    return s + ")" + suffix;
  }
  return v.is_null() ? std::string{} : json_text(v);
}

/// One <td>: the readable value (exact JSON in the title), or "n/a" with the reason.
std::string value_td(const Json& doc, std::string_view path, std::string_view unit) {
  const Json* v = find_path(doc, path);
  if (!v || v->is_null()) {
    const std::string why = v ? reason_for(doc, path) : "not in metrics.json";
    return "<td class=\"na\" title=\"" + esc(why) + "\">n/a</td>";
  }
  const bool numeric = v->is_number() || v->is_array() || v->is_boolean();
  return std::string("<td class=\"") + (numeric ? "num" : "txt") + "\" title=\"" +
         esc(json_text(*v)) + "\">" + esc(readable(*v, unit)) + "</td>";
}

/// A row of a facts table: a label, a metrics.json path and the unit to show; without a unit
/// the path is a catalogued metric and the catalogue's unit is shown.
struct Row {
  std::string_view label;
  std::string_view path;
  std::optional<std::string_view> unit{};
};

/// A two-column table "quantity | value" over `rows`; rows whose path is absent are skipped.
std::string facts_table(const Json& doc, std::initializer_list<Row> rows) {
  std::string out = "<table class=\"kv\"><tbody>\n";
  for (const Row& r : rows) {
    if (!find_path(doc, r.path)) continue;
    const std::string_view unit = r.unit ? *r.unit : catalogued_metric(r.path).unit;
    out +=
        "<tr><th scope=\"row\">" + esc(r.label) + "</th>" + value_td(doc, r.path, unit) + "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

/// Element i of an array at `path` as a <td> (n/a when absent).
std::string element_td(const Json& doc, std::string_view path, std::size_t i,
                       std::string_view unit) {
  const Json* a = find_path(doc, path);
  if (!a || !a->is_array() || i >= a->size() || (*a)[i].is_null())
    return "<td class=\"na\">n/a</td>";
  const Json& v = (*a)[i];
  return "<td class=\"num\" title=\"" + esc(json_text(v)) + "\">" + esc(readable(v, unit)) +
         "</td>";
}

std::string string_at(const Json& doc, std::string_view path, std::string_view fallback = "") {
  const Json* v = find_path(doc, path);
  if (v && v->is_string()) return v->get<std::string>();
  if (v && !v->is_null()) return json_text(*v);
  return std::string(fallback);
}

bool bool_at(const Json& doc, std::string_view path, bool fallback) {
  const Json* v = find_path(doc, path);
  return v && v->is_boolean() ? v->get<bool>() : fallback;
}

std::optional<double> number_at(const Json& doc, std::string_view path) {
  const Json* v = find_path(doc, path);
  if (v && v->is_number()) return v->get<double>();
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// Images.

struct Embedded {
  std::string uri;
  std::uint32_t width{0};
  std::uint32_t height{0};
};

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
// Signature (8) + IHDR length (4) + "IHDR" (4) + width (4) + height (4).
constexpr std::size_t kPngHeaderBytes = 24;

std::uint32_t big_endian_32(const std::string& b, std::size_t at) {
  return (std::uint32_t{static_cast<unsigned char>(b[at])} << 24) |
         (std::uint32_t{static_cast<unsigned char>(b[at + 1])} << 16) |
         (std::uint32_t{static_cast<unsigned char>(b[at + 2])} << 8) |
         std::uint32_t{static_cast<unsigned char>(b[at + 3])};
}

/// The PNG file as a data: URI with its size from the IHDR chunk; nullopt with `why` set when
/// the file is missing, unreadable or not a PNG (only the header is checked: a browser that
/// cannot decode the rest shows a broken image, which the page's self-check counts).
std::optional<Embedded> embed_png(const fs::path& file, std::string& why) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    why = "missing";
    return std::nullopt;
  }
  std::ifstream in(file, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) {
    why = "cannot be read";
    return std::nullopt;
  }
  if (bytes.size() < kPngHeaderBytes ||
      !std::equal(std::begin(kPngSignature), std::end(kPngSignature), bytes.begin(),
                  [](unsigned char a, char b) { return a == static_cast<unsigned char>(b); }) ||
      bytes.compare(12, 4, "IHDR") != 0) {
    why = "not a PNG file";
    return std::nullopt;
  }
  Embedded e;
  e.width = big_endian_32(bytes, 16);
  e.height = big_endian_32(bytes, 20);
  e.uri = "data:image/png;base64," + base64_encode(bytes);
  return e;
}

std::string img_tag(const Embedded& e, std::string_view alt, std::string_view attributes = "") {
  std::string out = "<img src=\"" + e.uri + "\" width=\"" + std::to_string(e.width) +
                    "\" height=\"" + std::to_string(e.height) + "\" alt=\"" + esc(alt) + "\"";
  if (!attributes.empty()) out += " " + std::string(attributes);
  return out + ">";
}

/// What a plot shows, by the file stem render/ gives it; unknown plots get their file name.
std::string plot_caption(const std::string& stem) {
  if (stem == "joint_error") return "Joint tracking error q_ref − q of each joint vs time.";
  if (stem == "endpoint_error") return "Endpoint tracking error p_r − p (x, y, norm) vs time.";
  if (stem == "joint_angle")
    return "Joint angles q (solid) against q_ref (dashed) with the joint limits and the time "
           "at a stop shaded.";
  if (stem == "torque") return "Joint torques τ vs time.";
  if (stem == "f_ext") return "External force on the tip (x, y, norm) vs time.";
  if (stem == "path_error")
    return "The endpoint path about the reference with its deviation magnified (the factor is "
           "in the title).";
  if (stem == "mpc_solve_time") return "MPC solve time per control step.";
  return "Plot " + stem + ".";
}

/// The plots of plots/ (a .png, a .svg or both per name), each as its .png path, in a fixed
/// order: the known plots first as the pipeline lists them, then others by name.
std::vector<fs::path> list_plots(const fs::path& run_dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (fs::directory_iterator it(run_dir / "plots", ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& f = it->path();
    if (f.extension() == ".png") files.push_back(f);
    // An SVG without its PNG is listed by the PNG name it would have.
    if (f.extension() == ".svg" && !fs::exists(fs::path(f).replace_extension(".png"), ec))
      files.push_back(fs::path(f).replace_extension(".png"));
  }
  static const std::vector<std::string> known = {"joint_error", "endpoint_error", "torque",
                                                 "mpc_solve_time"};
  auto rank = [&](const fs::path& p) {
    const auto k = std::find(known.begin(), known.end(), p.stem().string());
    return static_cast<std::size_t>(k - known.begin());
  };
  std::sort(files.begin(), files.end(), [&](const fs::path& a, const fs::path& b) {
    const auto ra = rank(a), rb = rank(b);
    return ra != rb ? ra < rb : a.filename() < b.filename();
  });
  return files;
}

// ---------------------------------------------------------------------------------------------
// Page sections.

// The verdict of a run as its badge says it: PASS, FAIL (a threshold failed), DIVERGED (the
// simulation stopped; its thresholds may all have passed on the part that ran) or PINNED (the
// arm ended pressed against a stop far beyond the model's torque scale).
const char* verdict(const Json& m) {
  if (bool_at(m, "passed", false)) return "PASS";
  if (bool_at(m, "run.diverged", false)) return "DIVERGED";
  return string_at(m, "run.status") == "pinned" ? "PINNED" : "FAIL";
}

// One threshold-table row per baseline comparison: "baseline:METRIC", the baseline value and
// margin as the bound, the new value, the change in % in the message.
std::string baseline_rows(const Json& m) {
  const Json* b = find_path(m, "baseline");
  if (!b || !b->is_object() || !b->contains("metrics")) return {};
  std::string out;
  for (const auto& [metric, r] : (*b)["metrics"].items()) {
    const bool ok = bool_at(r, "passed", false);
    const std::string status = string_at(r, "status");
    const Json* base = find_path(r, "baseline");
    const Json* value = find_path(r, "value");
    const Json* change = find_path(r, "change");
    const Json* margin = find_path(r, "margin");
    const auto text = [](const Json* v) {
      return v && !v->is_null() ? readable(*v, "") : std::string("n/a");
    };
    out += std::string("<tr class=\"") + (ok ? "pass" : "fail") + " baseline\"><td><code>" +
           esc("baseline:" + metric) + "</code></td><td class=\"num\">&le; " + esc(text(base)) +
           " +" + esc(text(margin)) + " %</td><td class=\"num\">" + esc(text(value)) +
           "</td><td><span class=\"badge " + (ok ? "pass" : "fail") + "\">" +
           (status == "new" ? "NEW"
            : ok            ? "PASS"
                            : "FAIL") +
           "</span></td><td>change " + esc(text(change)) + " %: " + esc(string_at(r, "message")) +
           "</td><td>baseline " + esc(string_at(*b, "file")) + "</td></tr>\n";
  }
  return out;
}

std::string summary_section(const Json& m) {
  const bool passed = bool_at(m, "passed", false);
  std::string out = "<section id=\"summary\" class=\"summary\">\n<h2>Summary</h2>\n";
  out += std::string("<p><span id=\"overall\" class=\"badge big ") + (passed ? "pass" : "fail") +
         "\">" + verdict(m) + "</span></p>\n";
  out += facts_table(m, {{"Scenario", "context.scenario", ""},
                         {"Controller", "run.controller", ""},
                         {"Task", "run.task", ""},
                         {"Status", "run.status", ""},
                         {"Simulated time", "run.final_time", "s"},
                         {"Time step", "run.dt", "s"},
                         {"Recorded frames", "run.frames", ""},
                         {"metrics.json schema version", "schema_version", ""}});

  // Headline figures: catalogued metrics, shown with their path and the catalogue's unit.
  static const std::pair<std::string_view, std::string_view> headline[] = {
      {"Final endpoint error", "endpoint.final_error"},
      {"Endpoint error RMS", "endpoint_error.rms_norm"},
      {"Joint error RMS", "joint_error.rms_norm"},
      {"Target reached", "endpoint.reached"},
      {"Settle time", "endpoint.settle_time"},
      {"Peak |torque|", "torque.peak_abs"},
  };
  out += "<div class=\"facts\" id=\"headline\">\n";
  for (const auto& [label, path] : headline) {
    const Json* v = find_path(m, path);
    std::string text = "n/a", title;
    if (v && !v->is_null()) {
      text = readable(*v, catalogued_metric(path).unit);
      title = json_text(*v);
    } else {
      title = v ? reason_for(m, path) : "not in metrics.json";
    }
    out += "<div class=\"fact\" data-metric=\"" + esc(path) + "\"><div class=\"k\">" + esc(label) +
           " <code>" + esc(path) + "</code></div><div class=\"v\" title=\"" + esc(title) + "\">" +
           esc(text) + "</div></div>\n";
  }
  out += "</div>\n";

  out += "<h3>Thresholds</h3>\n";
  const Json* th = find_path(m, "thresholds");
  const std::string baseline = baseline_rows(m);
  if ((!th || !th->is_array() || th->empty()) && baseline.empty()) {
    out += "<p class=\"note\">No thresholds were set for this run.</p>\n";
  } else {
    out +=
        "<table id=\"thresholds\"><thead><tr><th>Metric</th><th>Bound</th><th>Value</th>"
        "<th>Result</th><th>Message</th><th>Source</th></tr></thead><tbody>\n";
    for (const Json& t : th && th->is_array() ? *th : Json::array()) {
      const bool ok = bool_at(t, "passed", false);
      const std::string op = string_at(t, "op");
      const Json* bound = find_path(t, "bound");
      const Json* value = find_path(t, "value");
      out += std::string("<tr class=\"") + (ok ? "pass" : "fail") + "\"><td><code>" +
             esc(string_at(t, "metric")) + "</code></td><td class=\"num\" title=\"" +
             esc(bound ? json_text(*bound) : "") + "\">" + esc(op) + " " +
             esc(bound ? readable(*bound, "") : "") + "</td>";
      if (value && !value->is_null())
        out += "<td class=\"num\" title=\"" + esc(json_text(*value)) + "\">" +
               esc(readable(*value, "")) + "</td>";
      else
        out += "<td class=\"na\">n/a</td>";
      out += std::string("<td><span class=\"badge ") + (ok ? "pass" : "fail") + "\">" +
             (ok ? "PASS" : "FAIL") + "</span></td><td>" + esc(string_at(t, "message")) +
             "</td><td>" + esc(string_at(t, "source")) + "</td></tr>\n";
    }
    out += baseline + "</tbody></table>\n";
  }
  return out + "</section>\n";
}

std::string divergence_banner(const Json& m) {
  if (!bool_at(m, "run.diverged", false)) return {};
  std::string out = "<div class=\"banner\" id=\"diverged\" role=\"alert\">The simulation diverged";
  if (const auto at = number_at(m, "run.diverged_at"))
    out += " at t = " + esc(format_readable(*at, 4)) + " s";
  const std::string reason = string_at(m, "run.reason");
  if (!reason.empty()) out += ": " + esc(reason);
  return out + ". The metrics cover the recorded part of the run only.</div>\n";
}

std::vector<std::string> columns_at(const Json& m, std::string_view path) {
  std::vector<std::string> names;
  const Json* c = find_path(m, path);
  if (c && c->is_array())
    for (const Json& n : *c)
      names.push_back(n.is_string() ? n.get<std::string>() : json_text(n));
  return names;
}

std::string joints_section(const Json& m) {
  std::string out = "<section id=\"joints\">\n<h2>Joint tracking error and effort</h2>\n";
  out += facts_table(m, {{"RMS |e|", "joint_error.rms_norm"},
                         {"max |e|", "joint_error.max_norm"},
                         {"mean |e|", "joint_error.mean_norm"},
                         {"final |e|", "joint_error.final_norm"},
                         {"IAE ∫|e| dt", "joint_error.iae", "rad·s"},
                         {"ISE ∫|e|² dt", "joint_error.ise", "rad²·s"},
                         {"ITAE ∫t|e| dt", "joint_error.itae", "rad·s²"}});
  std::vector<std::string> joints = columns_at(m, "joint_error.per_joint.columns");
  if (joints.empty()) joints = columns_at(m, "torque.per_joint.columns");
  if (!joints.empty()) {
    out +=
        "<h3>Per joint</h3>\n<table id=\"per-joint\"><thead><tr><th>Joint</th>"
        "<th>error RMS</th><th>error max |·|</th><th>torque peak |τ|</th><th>torque RMS</th>"
        "<th>torque bound</th><th>limit contacts</th></tr></thead><tbody>\n";
    for (std::size_t i = 0; i < joints.size(); ++i) {
      out += "<tr><th scope=\"row\">" + esc(joints[i]) + "</th>";
      out += element_td(m, "joint_error.per_joint.rms", i, "rad");
      out += element_td(m, "joint_error.per_joint.max_abs", i, "rad");
      out += element_td(m, "torque.per_joint.peak_abs", i, "N·m");
      out += element_td(m, "torque.per_joint.rms", i, "N·m");
      out += element_td(m, "torque.tau_max", i, "N·m");
      out += element_td(m, "limits.per_joint_contacts", i, "") + "</tr>\n";
    }
    out += "</tbody></table>\n";
  }
  out += "<h3>Effort</h3>\n";
  out += facts_table(m, {{"peak |τ|", "torque.peak_abs"},
                         {"RMS |τ|", "torque.rms"},
                         {"∫|τ|² dt", "torque.integral_squared"},
                         {"fraction of frames at the torque bound", "torque.saturation_fraction"},
                         {"torque bounds", "torque.tau_max", "N·m"}});
  out += "<h3>Joint limits</h3>\n";
  out += facts_table(m, {{"contacts (entries into a limit)", "limits.contacts"},
                         {"time at a limit", "limits.time_at_limit"}});
  return out + "</section>\n";
}

std::string endpoint_section(const Json& m) {
  std::string out = "<section id=\"endpoint\">\n<h2>Endpoint</h2>\n";
  out += facts_table(m, {{"start", "endpoint.start", "m"},
                         {"final", "endpoint.final", "m"},
                         {"target", "endpoint.target", "m"},
                         {"final error", "endpoint.final_error"},
                         {"tolerance", "endpoint.tolerance", "m"},
                         {"reached", "endpoint.reached"},
                         {"first time within tolerance", "endpoint.first_time_within_tolerance"},
                         {"settle time", "endpoint.settle_time"},
                         {"overshoot", "endpoint.overshoot"},
                         {"smallest error", "endpoint.min_error", "m"}});
  out += "<h3>Tracking error p(q) − p_r</h3>\n";
  out += facts_table(m, {{"RMS |e|", "endpoint_error.rms_norm"},
                         {"max |e|", "endpoint_error.max_norm"},
                         {"mean |e|", "endpoint_error.mean_norm"},
                         {"final |e|", "endpoint_error.final_norm"},
                         {"IAE ∫|e| dt", "endpoint_error.iae", "m·s"},
                         {"ISE ∫|e|² dt", "endpoint_error.ise", "m²·s"},
                         {"ITAE ∫t|e| dt", "endpoint_error.itae", "m·s²"}});
  const std::vector<std::string> axes = columns_at(m, "endpoint_error.per_axis.columns");
  if (!axes.empty()) {
    out +=
        "<table id=\"per-axis\"><thead><tr><th>Axis</th><th>error RMS</th>"
        "<th>error max |·|</th></tr></thead><tbody>\n";
    for (std::size_t i = 0; i < axes.size(); ++i)
      out += "<tr><th scope=\"row\">" + esc(axes[i]) + "</th>" +
             element_td(m, "endpoint_error.per_axis.rms", i, "m") +
             element_td(m, "endpoint_error.per_axis.max_abs", i, "m") + "</tr>\n";
    out += "</tbody></table>\n";
  }
  return out + "</section>\n";
}

/// NLopt result codes by number (nlopt.h), so the status counts read as names.
std::string_view nlopt_code_name(std::string_view code) {
  static const std::pair<std::string_view, std::string_view> names[] = {
      {"1", "success"},           {"2", "stopval reached"},    {"3", "ftol reached"},
      {"4", "xtol reached"},      {"5", "maxeval reached"},    {"6", "maxtime reached"},
      {"-1", "failure"},          {"-2", "invalid arguments"}, {"-3", "out of memory"},
      {"-4", "roundoff limited"}, {"-5", "forced stop"}};
  for (const auto& [k, v] : names)
    if (k == code) return v;
  return "";
}

std::string solver_section(const Json& m) {
  std::string out = "<section id=\"solvers\">\n<h2>Reference and solver health</h2>\n";
  out += "<h3>Inverse kinematics</h3>\n";
  out += facts_table(m, {{"IK samples", "ik.samples", ""},
                         {"samples not converged", "ik.not_converged"},
                         {"largest residual", "ik.max_residual"}});
  out += "<h3>MPC</h3>\n";
  const Json* mpc = find_path(m, "mpc");
  if (!mpc || mpc->is_null()) {
    out += "<p class=\"note\" id=\"no-mpc\">This run used no MPC controller.</p>\n";
    return out + "</section>\n";
  }
  out += "<div id=\"mpc\">";
  out += facts_table(m, {{"solves", "mpc.solves", ""},
                         {"solve time mean", "mpc.solve_time_mean"},
                         {"solve time p95", "mpc.solve_time_p95"},
                         {"solve time max", "mpc.solve_time_max"},
                         {"objective evaluations per solve (mean)", "mpc.evaluations_mean", ""},
                         {"fallbacks", "mpc.fallbacks"},
                         {"largest constraint violation", "mpc.max_violation", ""}});
  const Json* counts = find_path(m, "mpc.status_counts");
  if (counts && counts->is_object() && !counts->empty()) {
    out +=
        "<table id=\"mpc-status\"><thead><tr><th>NLopt result</th><th>solves</th></tr>"
        "</thead><tbody>\n";
    for (const auto& [code, n] : counts->items()) {
      const std::string_view name = nlopt_code_name(code);
      out += "<tr><td><code>" + esc(code) + "</code>" +
             (name.empty() ? std::string{} : " " + std::string(name)) + "</td><td class=\"num\">" +
             esc(readable(n, "")) + "</td></tr>\n";
    }
    out += "</tbody></table>\n";
  }
  return out + "</div>\n</section>\n";
}

std::string unavailable_section(const Json& m) {
  const Json* u = find_path(m, "unavailable");
  if (!u || !u->is_object() || u->empty()) return {};
  std::string out = "<section id=\"unavailable\">\n<h2>Metrics not available</h2>\n<ul>\n";
  for (const auto& [path, why] : u->items())
    out += "<li><code>" + esc(path) +
           "</code>: " + esc(why.is_string() ? why.get<std::string>() : json_text(why)) + "</li>\n";
  return out + "</ul>\n</section>\n";
}

// Elements scene_svg writes; an SVG with any other (script, foreignObject, a, use, style …)
// is not inlined.
constexpr std::string_view kSvgElements[] = {"svg",    "g",    "polyline", "polygon",
                                             "circle", "line", "rect",     "text"};

bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
         c == ':' || c == '_';
}

// Whether an attribute may appear in an inlined SVG: no event handler (on…), no link (…href),
// no style sheet text.
bool allowed_svg_attribute(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return !lower.starts_with("on") && lower.find("href") == std::string::npos && lower != "style";
}

// Checks one tag starting at text[at] == '<' and returns the index after its '>', or npos when
// it is not a tag of the allowed subset.
std::size_t check_svg_tag(std::string_view text, std::size_t at) {
  std::size_t i = at + 1;
  if (i < text.size() && text[i] == '/') ++i;
  const std::size_t name_start = i;
  while (i < text.size() && is_name_char(text[i]))
    ++i;
  const std::string_view name = text.substr(name_start, i - name_start);
  if (std::find(std::begin(kSvgElements), std::end(kSvgElements), name) == std::end(kSvgElements))
    return std::string_view::npos;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\n' || text[i] == '\t'))
      ++i;
    if (i < text.size() && text[i] == '>') return i + 1;
    if (text.substr(i, 2) == "/>") return i + 2;
    const std::size_t attr_start = i;
    while (i < text.size() && is_name_char(text[i]))
      ++i;
    if (i == attr_start || i + 1 >= text.size() || text[i] != '=' || text[i + 1] != '"' ||
        !allowed_svg_attribute(text.substr(attr_start, i - attr_start)))
      return std::string_view::npos;
    const std::size_t close = text.find('"', i + 2);
    if (close == std::string_view::npos ||
        text.substr(i + 2, close - i - 2).find('<') != std::string_view::npos)
      return std::string_view::npos;
    i = close + 1;
  }
  return std::string_view::npos;
}

/// `text` (an SVG file's contents) for inlining in the page, when it is an <svg> of the subset
/// render::scene_svg writes (its elements, quoted attributes, no script, link or style);
/// nullopt with `why` set otherwise, so a planted file cannot run script in the report.
std::optional<std::string> checked_svg(std::string text, std::string& why) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
    text.pop_back();
  bool ok = text.starts_with("<svg ") && text.ends_with("</svg>");
  for (std::size_t at = text.find('<'); ok && at != std::string::npos; at = text.find('<', at)) {
    at = check_svg_tag(text, at);
    ok = at != std::string_view::npos;
  }
  if (!ok) {
    why = "not an SVG of the elements skelarm writes (not inlined)";
    return std::nullopt;
  }
  return text;
}

/// The SVG file's markup for inlining in the page (checked_svg); nullopt with `why` set when it
/// cannot be read or is not of the subset skelarm writes.
std::optional<std::string> inline_svg(const fs::path& file, std::string& why) {
  std::ifstream in(file, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) {
    why = "cannot be read";
    return std::nullopt;
  }
  return checked_svg(std::move(text), why);
}

/// The markup of `name` (relative to the run folder) when the caller passed it in memory.
const std::string* markup_in_memory(const ReportPage& page, const std::string& name) {
  for (const auto& [file, markup] : page.svg_markup)
    if (file == name) return &markup;
  return nullptr;
}

// A figure of the page: the SVG beside `png` inlined when there is a usable one, else the PNG;
// nullopt (with the reasons in stats.skipped) when neither can be shown. `name` is the PNG's
// path relative to the run folder.
std::optional<std::string> figure_picture(const ReportPage& page, const fs::path& png,
                                          const std::string& name, std::string_view alt,
                                          ReportStats& stats, std::size_t& png_bytes,
                                          std::string& shown_name) {
  const fs::path svg_file = fs::path(png).replace_extension(".svg");
  const std::string svg_name = fs::path(name).replace_extension(".svg").generic_string();
  std::string why;
  std::error_code ec;
  const std::string* in_memory = markup_in_memory(page, svg_name);
  if (in_memory || fs::exists(svg_file, ec)) {
    if (auto svg = in_memory ? checked_svg(*in_memory, why) : inline_svg(svg_file, why)) {
      stats.svg_bytes += svg->size();
      shown_name = svg_name;
      return "<div class=\"pic svg\" role=\"img\" aria-label=\"" + esc(alt) + "\">" + *svg +
             "</div>";
    }
    stats.skipped.push_back(svg_name + ": " + why);
  }
  if (auto image = embed_png(png, why)) {
    png_bytes += image->uri.size();
    shown_name = name;
    return "<div class=\"pic\">" + img_tag(*image, alt) + "</div>";
  }
  if (why != "missing" || !fs::exists(svg_file, ec)) stats.skipped.push_back(name + ": " + why);
  return std::nullopt;
}

std::string figures_section(const ReportPage& page, ReportStats& stats) {
  const fs::path& run_dir = page.run_dir;
  const std::string& reference_note = page.reference_note;
  std::string out = "<section id=\"figures\">\n<h2>Figures</h2>\n";
  out +=
      "<p class=\"note\">Every error is reference minus actual (q_ref − q, p_r − p). Click a "
      "figure (or focus it and press Enter) to enlarge it; Escape closes.</p>\n";
  if (!reference_note.empty())
    out += "<p class=\"note\" id=\"reference-note\">" + esc(reference_note) + "</p>\n";
  out += "<div class=\"figures\">\n";
  int shown = 0;
  std::string file;
  if (auto pic = figure_picture(page, run_dir / "path.png", "path.png", "endpoint path", stats,
                                stats.path_bytes, file)) {
    out += "<figure id=\"fig-path\" class=\"zoom\" tabindex=\"0\">" + *pic + "<figcaption>" +
           esc(file) +
           ": the endpoint path against the reference, with the start, the target and ghosted "
           "arm poses.</figcaption></figure>\n";
    ++shown;
  }
  for (const fs::path& png : list_plots(run_dir)) {
    const std::string name = "plots/" + png.filename().string();
    if (auto pic = figure_picture(page, png, name, name, stats, stats.plot_bytes, file)) {
      std::string caption = plot_caption(png.stem().string());
      if (png.stem() == "joint_error" && !reference_note.empty()) caption += " " + reference_note;
      out += "<figure class=\"plot zoom\" tabindex=\"0\">" + *pic + "<figcaption>" + esc(file) +
             ": " + esc(caption) + "</figcaption></figure>\n";
      ++shown;
    }
  }
  out += "</div>\n";
  if (shown == 0)
    out +=
        "<p class=\"note\" id=\"no-figures\">This run folder has no path.png or plots "
        "(e.g. a run with --no-render).</p>\n";
  out +=
      "<div id=\"lightbox\" role=\"dialog\" aria-modal=\"true\" aria-label=\"enlarged "
      "figure\" hidden><button type=\"button\" id=\"lightbox-close\" aria-label=\"close\">"
      "×</button><div id=\"lightbox-body\"></div></div>\n";
  return out + "</section>\n";
}

std::string animation_section(const ReportPage& page, ReportStats& stats, std::string& data) {
  std::string out = "<section id=\"animation\">\n<h2>Animation</h2>\n";
  const std::vector<fs::path> files = list_frames(page.run_dir);
  stats.frames_found = files.size();
  if (files.empty()) {
    out +=
        "<p class=\"note\" id=\"no-frames\">This run folder has no animation frames "
        "(e.g. a run with --no-render, or frames = false).</p>\n";
    return out + "</section>\n";
  }
  const std::vector<std::size_t> picked = pick_frames(files.size(), page.max_frames);
  const bool exact_times = page.frame_times.size() == files.size();
  const double final_time = number_at(page.metrics, "run.final_time").value_or(0.0);
  auto time_of = [&](std::size_t k) {
    if (exact_times) return page.frame_times[k];
    return files.size() > 1 ? final_time * static_cast<double>(k) / (files.size() - 1) : 0.0;
  };

  std::string imgs;
  Json times = Json::array(), numbers = Json::array();
  std::string why;
  for (const std::size_t k : picked) {
    auto frame = embed_png(files[k], why);
    if (!frame) {
      stats.skipped.push_back("frames/" + files[k].filename().string() + ": " + why);
      continue;
    }
    stats.frame_bytes += frame->uri.size();
    const bool first = times.empty();
    imgs += img_tag(*frame, "frame " + std::to_string(k + 1),
                    std::string("class=\"frame\"") + (first ? "" : " hidden")) +
            "\n";
    times.push_back(time_of(k));
    numbers.push_back(k + 1);
  }
  stats.frames_shown = times.size();
  if (times.empty()) {
    out += "<p class=\"note\" id=\"no-frames\">No frame of this run could be embedded.</p>\n";
    return out + "</section>\n";
  }
  out += "<p class=\"note\" id=\"frame-count\">Showing " + std::to_string(times.size()) + " of " +
         std::to_string(files.size()) + " frames" +
         (times.size() < files.size()
              ? " (evenly spaced; at most " + std::to_string(page.max_frames) + " are embedded)"
              : std::string{}) +
         (exact_times ? "." : "; frame times are approximate (spread evenly over the run).") +
         "</p>\n";
  out += "<div class=\"player\"><div class=\"stage\" id=\"frames\">\n";
  out += imgs;  // the frames are most of the page: appended, not copied into a temporary
  out += "</div>\n";
  out +=
      "<div class=\"controls\"><button type=\"button\" id=\"play\">Play</button>"
      "<input type=\"range\" id=\"seek\" min=\"0\" max=\"" +
      std::to_string(times.size() - 1) +
      "\" value=\"0\" step=\"1\" aria-label=\"frame\">"
      "<output id=\"frame-time\" for=\"seek\"></output>"
      "<label>speed <select id=\"speed\"><option value=\"0.1\">0.1×</option>"
      "<option value=\"0.25\">0.25×</option><option value=\"0.5\">0.5×</option>"
      "<option value=\"1\" selected>1×</option><option value=\"2\">2×</option>"
      "<option value=\"4\">4×</option></select></label>"
      "<label><input type=\"checkbox\" id=\"loop\"> loop</label>"
      "<span class=\"note\">keys: ← → one frame, space play/pause</span></div></div>\n";
  data = script_json(Json{{"times", times}, {"frames", numbers}, {"total", files.size()}});
  out += "</section>\n";
  return out;
}

std::string scenario_section(const ReportPage& page) {
  std::string out = "<section id=\"scenario\">\n<h2>Resolved scenario</h2>\n";
  if (page.scenario_toml.empty())
    return out + "<p class=\"note\">The resolved scenario was not provided.</p>\n</section>\n";
  return out + "<pre id=\"scenario-toml\"><code>" + esc(page.scenario_toml) +
         "</code></pre>\n</section>\n";
}

std::string provenance_section(const Json& m) {
  std::string out = "<section id=\"provenance\">\n<h2>Provenance</h2>\n";
  out += facts_table(m, {{"program", "context.program", ""},
                         {"version", "context.version", ""},
                         {"git revision", "context.git_revision", ""},
                         {"build type", "context.build_type", ""},
                         {"renderer", "context.renderer", ""},
                         {"log file", "context.log_file", ""},
                         {"producer", "context.producer", ""},
                         {"created at", "context.created_at", ""},
                         {"scenario SHA-256", "context.scenario_sha256", ""}});
  const Json* wall = find_path(m, "context.wall_time_s");
  if (wall && wall->is_object() && !wall->empty()) {
    out +=
        "<h3>Wall time per stage</h3>\n<table id=\"wall-time\"><thead><tr><th>stage</th>"
        "<th>wall time</th></tr></thead><tbody>\n";
    double total = 0.0;
    for (const auto& [stage, t] : wall->items()) {
      out += "<tr><td>" + esc(stage) + "</td><td class=\"num\" title=\"" + esc(json_text(t)) +
             "\">" + esc(readable(t, "s")) + "</td></tr>\n";
      if (t.is_number()) total += t.get<double>();
    }
    out += "<tr><th scope=\"row\">total</th><td class=\"num\">" + esc(format_readable(total)) +
           " s</td></tr>\n</tbody></table>\n";
  }
  return out + "</section>\n";
}

constexpr std::string_view kPlayerCss = R"css(
.player{display:inline-block;max-width:100%}
.stage img{display:block;max-width:100%;height:auto;border:1px solid var(--line);
box-sizing:content-box}
.stage img[hidden]{display:none}
.controls{display:flex;gap:12px;align-items:center;margin-top:8px;flex-wrap:wrap}
.controls input[type=range]{flex:1;min-width:220px}
.controls output{font-variant-numeric:tabular-nums;min-width:200px}
button{font:inherit;padding:4px 14px;border:1px solid var(--accent);border-radius:6px;
background:var(--accent);color:#fff;cursor:pointer}
header{display:flex;align-items:baseline;gap:16px;flex-wrap:wrap}
.figures{display:grid;grid-template-columns:minmax(0,1fr);gap:14px}
.pic.svg svg{display:block;width:100%;height:auto}
.pic img{max-width:100%;height:auto}
figure.zoom{cursor:zoom-in}
#lightbox{position:fixed;inset:0;z-index:10;display:flex;align-items:center;
justify-content:center;background:rgba(0,0,0,.82);cursor:zoom-out}
#lightbox[hidden]{display:none}
#lightbox-body{background:#fff;max-width:98vw;max-height:96vh;overflow:auto}
#lightbox-body svg,#lightbox-body img{display:block;width:96vw;height:auto;max-height:94vh;
object-fit:contain}
#lightbox-close{position:absolute;top:10px;right:16px}
tr.pass td{color:var(--fg)}
)css";

// The animation player: shows one frame <img> at a time and plays them at the simulated times
// (scaled by the speed), so playback speed does not depend on how many frames are embedded.
// One closure over the player's state (longer than a screen: its handlers share that state).
constexpr std::string_view kPlayerJs = R"js(
(function () {
  'use strict';
  var stage = document.getElementById('frames');
  var dataNode = document.getElementById('frame-data');
  if (!stage || !dataNode) return;
  var data = JSON.parse(dataNode.textContent);
  var imgs = stage.querySelectorAll('img.frame');
  var times = data.times, n = imgs.length;
  var play = document.getElementById('play'), seek = document.getElementById('seek');
  var label = document.getElementById('frame-time'), speed = document.getElementById('speed');
  var loop = document.getElementById('loop');
  var current = 0, playing = false, startTime = 0, startWall = 0;
  function show(i) {
    imgs[current].hidden = true;
    current = i;
    imgs[i].hidden = false;
    seek.value = String(i);
    stage.dataset.current = String(i);
    label.textContent = 't = ' + times[i].toFixed(3) + ' s (frame ' + data.frames[i] + ' of ' +
        data.total + ')';
    seek.setAttribute('aria-valuetext', times[i].toFixed(3) + ' s');
  }
  // The last shown frame whose time is not after t.
  function frameAt(t) {
    var lo = 0, hi = n - 1;
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (times[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  // Playback runs on timers, not requestAnimationFrame: each tick shows the frame due at the
  // current simulated time and sleeps until the next one is due (timers also run in headless
  // browsers, where animation frames are not produced).
  var timer = 0;
  function restartClock() { startTime = times[current]; startWall = performance.now(); }
  function stop() {
    playing = false;
    clearTimeout(timer);
    play.textContent = 'Play';
  }
  function rate() { return Number(speed.value) || 1; }
  function tick() {
    if (!playing) return;
    var t = startTime + (performance.now() - startWall) / 1000 * rate();
    if (t >= times[n - 1] && loop.checked && n > 1) {  // start over from the first frame
      show(0);
      restartClock();
      timer = setTimeout(tick, 4);
      return;
    }
    if (t >= times[n - 1]) { show(n - 1); stop(); return; }
    var i = frameAt(t);
    if (i !== current) show(i);
    var wait = (times[i + 1] - t) / rate() * 1000;
    timer = setTimeout(tick, Math.max(4, Math.min(wait, 250)));
  }
  function start() {
    if (current === n - 1) show(0);
    playing = true;
    play.textContent = 'Pause';
    restartClock();
    tick();
  }
  play.addEventListener('click', function () { if (playing) stop(); else start(); });
  seek.addEventListener('input', function () { show(Number(seek.value)); restartClock(); });
  speed.addEventListener('change', restartClock);
  // ←/→ step one frame (wrapping when looping), space plays or pauses; not while typing in
  // another control, and a focused button handles its own space.
  document.addEventListener('keydown', function (e) {
    var box = document.getElementById('lightbox');
    if (box && !box.hidden) return;
    var target = e.target, tag = target && target.tagName;
    if (tag === 'SELECT' || tag === 'TEXTAREA' || (tag === 'INPUT' && target !== seek)) return;
    if (e.key === 'ArrowLeft' || e.key === 'ArrowRight') {
      e.preventDefault();
      var i = current + (e.key === 'ArrowRight' ? 1 : -1);
      i = loop.checked ? (i + n) % n : Math.max(0, Math.min(n - 1, i));
      show(i);
      restartClock();
    } else if (e.key === ' ' && tag !== 'BUTTON') {
      e.preventDefault();
      if (playing) stop(); else start();
    }
  });
  show(0);
})();
)js";

// Click to enlarge: a figure's picture is copied into a full-window overlay; a click, the close
// button or Escape closes it, Enter or space on a focused figure opens it.
constexpr std::string_view kLightboxJs = R"js(
(function () {
  'use strict';
  var box = document.getElementById('lightbox');
  if (!box) return;
  var body = document.getElementById('lightbox-body'), opener = null;
  function open(figure) {
    var pic = figure.querySelector('.pic');
    if (!pic || !pic.firstElementChild) return;
    body.textContent = '';
    body.appendChild(pic.firstElementChild.cloneNode(true));
    opener = figure;
    box.hidden = false;
    document.getElementById('lightbox-close').focus();
  }
  function close() {
    if (box.hidden) return;
    box.hidden = true;
    body.textContent = '';
    if (opener) opener.focus();
  }
  Array.prototype.forEach.call(document.querySelectorAll('figure.zoom'), function (f) {
    f.addEventListener('click', function () { open(f); });
    f.addEventListener('keydown', function (e) {
      if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); open(f); }
    });
  });
  box.addEventListener('click', close);
  document.addEventListener('keydown', function (e) {
    if (e.key === 'Escape' && !box.hidden) { e.preventDefault(); close(); }
  });
})();
)js";

}  // namespace

std::vector<fs::path> list_frames(const fs::path& run_dir) {
  std::vector<std::pair<long long, fs::path>> numbered;
  std::error_code ec;
  for (fs::directory_iterator it(run_dir / "frames", ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    constexpr std::string_view prefix = "frame_", suffix = ".png";
    if (name.size() <= prefix.size() + suffix.size() || !name.starts_with(prefix) ||
        !name.ends_with(suffix))
      continue;
    const std::string_view digits(name.data() + prefix.size(),
                                  name.size() - prefix.size() - suffix.size());
    long long number = 0;
    const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), number);
    if (r.ec != std::errc{} || r.ptr != digits.data() + digits.size()) continue;
    numbered.emplace_back(number, it->path());
  }
  std::sort(numbered.begin(), numbered.end());
  std::vector<fs::path> files;
  files.reserve(numbered.size());
  for (auto& [number, path] : numbered)
    files.push_back(std::move(path));
  return files;
}

std::vector<std::size_t> pick_frames(std::size_t total, int max_shown) {
  std::vector<std::size_t> picked;
  if (total == 0 || max_shown <= 0) return picked;
  const std::size_t m = std::min(total, static_cast<std::size_t>(max_shown));
  if (m == 1) return {0};
  picked.reserve(m);
  // k_j = round(j·(total−1)/(m−1)): first and last included; strictly increasing because the
  // spacing (total−1)/(m−1) is at least 1 when m ≤ total.
  for (std::size_t j = 0; j < m; ++j)
    picked.push_back((j * (total - 1) * 2 + (m - 1)) / (2 * (m - 1)));
  return picked;
}

std::string report_html(const ReportPage& page, ReportStats* stats_out) {
  const Json& m = page.metrics;
  const Json* version = m.is_object() ? find_path(m, "schema_version") : nullptr;
  if (!version || !version->is_number_integer() || version->get<std::int64_t>() != 1)
    throw std::invalid_argument(
        "report_html: expected a metrics document with schema_version 1, got " +
        (version ? "schema_version " + json_text(*version)
                 : std::string(m.is_object() ? "no schema_version"
                                             : "a JSON " + std::string(m.type_name()))));
  ReportStats stats;
  const std::string scenario = string_at(m, "context.scenario", "unnamed scenario");
  const std::string title = page.title.empty() ? "skelarm report — " + scenario : page.title;
  const bool passed = bool_at(m, "passed", false);

  std::string frame_data;
  const std::string animation = animation_section(page, stats, frame_data);
  const std::string figures = figures_section(page, stats);

  std::string out = detail::page_open(title, kPlayerCss);
  out.reserve(out.size() + animation.size() + figures.size() + (64 << 10));
  out += "<main>\n<header><h1>" + esc(title) + "</h1><span class=\"badge " +
         (passed ? "pass" : "fail") + "\">" + verdict(m) + "</span></header>\n";
  out += "<p class=\"note\">Scenario <strong id=\"scenario-name\">" + esc(scenario) +
         "</strong>, controller <strong>" + esc(string_at(m, "run.controller", "?")) +
         "</strong>, task <strong>" + esc(string_at(m, "run.task", "?")) + "</strong>.</p>\n";
  out += divergence_banner(m);
  out += summary_section(m);
  out += animation;
  out += figures;
  out += joints_section(m);
  out += endpoint_section(m);
  out += solver_section(m);
  out += unavailable_section(m);
  if (!stats.skipped.empty()) {
    out += "<section id=\"skipped\">\n<h2>Images left out</h2>\n<ul>\n";
    for (const std::string& s : stats.skipped)
      out += "<li>" + esc(s) + "</li>\n";
    out += "</ul>\n</section>\n";
  }
  out += scenario_section(page);
  out += provenance_section(m);
  out += "</main>\n<footer>Written by " + esc(string_at(m, "context.program", "skelarm")) + " " +
         esc(string_at(m, "context.version")) + " (" + esc(string_at(m, "context.producer")) +
         ") at " + esc(string_at(m, "context.created_at", "an unknown time")) +
         ". This page is self-contained: it loads nothing from a network.</footer>\n";
  if (!frame_data.empty())
    out += "<script type=\"application/json\" id=\"frame-data\">" + frame_data + "</script>\n";
  std::string script(kLightboxJs);
  if (!frame_data.empty()) script += kPlayerJs;
  out += detail::page_close(script);

  stats.total_bytes = out.size();
  if (stats_out) *stats_out = std::move(stats);
  return out;
}

}  // namespace skelarm::report
