/// @file summary.md and index.html of a sweep (sweep_summary.hpp), with the sweep plots drawn as
/// inline SVG: each thresholded metric against the first swept parameter (a line per value of
/// the second) with the threshold, a heat map for each pair of swept parameters of a grid
/// (failing cells hatched), and for random (Monte-Carlo) axes its histogram with the
/// 5/50/95 % quantiles.

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "report/escape.hpp"
#include "report/html_text.hpp"
#include "report/sweep_summary.hpp"

namespace skelarm::report {

using Json = nlohmann::ordered_json;

namespace {

constexpr double kW = 480, kH = 260, kLeft = 64, kRight = 12, kTop = 14, kBottom = 40;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

/// The value at fraction p of the sorted values (linear between neighbours).
double quantile(const std::vector<double>& sorted, double p) {
  const double k = p * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(k));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (sorted[hi] - sorted[lo]) * (k - static_cast<double>(lo));
}

struct Frame {
  double x0, x1, y0, y1;
  double x(double v) const { return kLeft + (v - x0) / (x1 - x0) * (kW - kLeft - kRight); }
  double y(double v) const { return kH - kBottom - (v - y0) / (y1 - y0) * (kH - kTop - kBottom); }
};

Frame frame_of(double x0, double x1, double y0, double y1) {
  if (!(x1 > x0)) x0 -= 0.5, x1 += 0.5;
  if (!(y1 > y0))
    y0 -= 0.5 * std::max(1e-12, std::abs(y0)), y1 += 0.5 * std::max(1e-12, std::abs(y1));
  return {x0, x1, y0, y1};
}

std::string svg_open(const Frame& f, const std::string& title, const std::string& xlabel) {
  std::string out = "<figure><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(kW) +
                    "\" height=\"" + num(kH) + "\" role=\"img\" aria-label=\"" +
                    escape(title, Markup::html) + "\">";
  out += "<rect x=\"" + num(kLeft) + "\" y=\"" + num(kTop) + "\" width=\"" +
         num(kW - kLeft - kRight) + "\" height=\"" + num(kH - kTop - kBottom) +
         "\" fill=\"none\" stroke=\"#888\"/>";
  const auto label = [](double x, double y, const std::string& t, const char* anchor) {
    return "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"11\" text-anchor=\"" +
           anchor + "\">" + escape(t, Markup::html) + "</text>";
  };
  out += label(kLeft, kH - kBottom + 14, format_readable(f.x0), "start");
  out += label(kW - kRight, kH - kBottom + 14, format_readable(f.x1), "end");
  out += label(kLeft - 4, kH - kBottom, format_readable(f.y0), "end");
  out += label(kLeft - 4, kTop + 10, format_readable(f.y1), "end");
  out += label((kLeft + kW - kRight) / 2, kH - 8, xlabel, "middle");
  return out;
}

std::string svg_close(const std::string& caption) {
  return "</svg><figcaption>" + escape(caption, Markup::html) + "</figcaption></figure>\n";
}

std::string hline(const Frame& f, double y, const char* colour) {
  return "<line x1=\"" + num(kLeft) + "\" x2=\"" + num(kW - kRight) + "\" y1=\"" + num(f.y(y)) +
         "\" y2=\"" + num(f.y(y)) + "\" stroke=\"" + colour + "\" stroke-dasharray=\"6 3\"/>";
}

std::string vline(const Frame& f, double x, const char* colour) {
  return "<line x1=\"" + num(f.x(x)) + "\" x2=\"" + num(f.x(x)) + "\" y1=\"" + num(kTop) +
         "\" y2=\"" + num(kH - kBottom) + "\" stroke=\"" + colour + "\" stroke-dasharray=\"4 3\"/>";
}

std::optional<double> number(const Json& v) {
  return v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt;
}

/// metric against the first deterministic axis, one line per value of the second.
std::string line_plot(const std::string& metric, const Json& bound, const std::string& x_key,
                      const std::string& group_key, const std::vector<Json>& values,
                      const std::vector<Json>& thresholded) {
  std::map<std::string, std::vector<std::pair<double, double>>> lines;
  std::vector<double> xs, ys;
  for (std::size_t r = 0; r < values.size(); ++r) {
    const auto x = number(values[r].value(x_key, Json(nullptr)));
    const auto y = number(thresholded[r].value(metric, Json(nullptr)));
    if (!x || !y) continue;
    const std::string group = group_key.empty() ? "" : values[r].value(group_key, Json()).dump();
    lines[group].emplace_back(*x, *y);
    xs.push_back(*x);
    ys.push_back(*y);
  }
  if (xs.empty()) return "";
  if (bound.is_number()) ys.push_back(bound.get<double>());
  const Frame f =
      frame_of(*std::min_element(xs.begin(), xs.end()), *std::max_element(xs.begin(), xs.end()),
               *std::min_element(ys.begin(), ys.end()), *std::max_element(ys.begin(), ys.end()));
  static const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#17becf"};
  std::string out = svg_open(f, metric + " against " + x_key, x_key);
  std::size_t k = 0;
  std::string legend;
  for (auto& [group, points] : lines) {
    std::sort(points.begin(), points.end());
    const char* c = colours[k++ % 6];
    // Every run as a dot; the line joins the median at each x (over any further axes).
    std::string pts;
    for (std::size_t i = 0; i < points.size();) {
      std::vector<double> at_x;
      const double x = points[i].first;
      for (; i < points.size() && points[i].first == x; ++i) {
        at_x.push_back(points[i].second);
        out += "<circle cx=\"" + num(f.x(x)) + "\" cy=\"" + num(f.y(points[i].second)) +
               "\" r=\"2\" fill=\"" + c + "\"/>";
      }
      pts += num(f.x(x)) + "," + num(f.y(quantile(at_x, 0.5))) + " ";
    }
    out += "<polyline fill=\"none\" stroke=\"" + std::string(c) + "\" points=\"" + pts + "\"/>";
    if (!group.empty()) legend += (legend.empty() ? "" : ", ") + group_key + " = " + group;
  }
  if (bound.is_number()) out += hline(f, bound.get<double>(), "#d62728");
  return out + svg_close(metric + " against " + x_key +
                         (legend.empty() ? "" : " (lines: " + legend + ")") +
                         "; dots: runs, lines: medians; dashed red: the threshold");
}

/// The distribution of a metric: a 20-bin histogram with the 5/50/95 % quantiles.
std::string histogram(const std::string& metric, const Json& bound,
                      const std::vector<Json>& thresholded) {
  std::vector<double> v;
  for (const Json& t : thresholded)
    if (const auto y = number(t.value(metric, Json(nullptr)))) v.push_back(*y);
  if (v.size() < 2) return "";
  std::sort(v.begin(), v.end());
  constexpr std::size_t bins = 20;
  std::vector<std::size_t> count(bins, 0);
  const double lo = v.front(), width = (v.back() - v.front()) / bins;
  for (const double y : v)
    ++count[width > 0 ? std::min(bins - 1, static_cast<std::size_t>((y - lo) / width)) : 0];
  double x1 = v.back() > lo ? v.back() : lo + 1.0;
  if (bound.is_number()) x1 = std::max(x1, bound.get<double>());
  const Frame f = frame_of(std::min(lo, bound.is_number() ? bound.get<double>() : lo), x1, 0.0,
                           static_cast<double>(*std::max_element(count.begin(), count.end())));
  std::string out = svg_open(f, metric + " distribution", metric);
  for (std::size_t b = 0; b < bins; ++b) {
    const double a = lo + width * b, z = width > 0 ? a + width : lo + 1.0 / bins;
    out += "<rect x=\"" + num(f.x(a)) + "\" y=\"" + num(f.y(count[b])) + "\" width=\"" +
           num(std::max(0.5, f.x(z) - f.x(a) - 1)) + "\" height=\"" + num(f.y(0) - f.y(count[b])) +
           "\" fill=\"#1f77b4\"/>";
  }
  const double q5 = quantile(v, 0.05), q50 = quantile(v, 0.5), q95 = quantile(v, 0.95);
  out += vline(f, q5, "#444") + vline(f, q50, "#000") + vline(f, q95, "#444");
  if (bound.is_number()) out += vline(f, bound.get<double>(), "#d62728");
  return out + svg_close(metric + " over " + std::to_string(v.size()) + " runs: 5 % " +
                         format_readable(q5) + ", median " + format_readable(q50) + ", 95 % " +
                         format_readable(q95) + "; red: the threshold");
}

/// A colour on the viridis ramp (perceptually uniform, lightness rising with t in [0, 1]),
/// linear between five of its published anchor colours.
std::string ramp_colour(double t) {
  static constexpr int anchors[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double w = t - i;
  char buf[8];
  int c[3];
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<int>(std::lround(anchors[i][k] + (anchors[i + 1][k] - anchors[i][k]) * w));
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

/// The distinct values of one swept key, numbers in numeric order, other values after them.
std::vector<Json> distinct_values(const std::vector<Json>& values, const std::string& key) {
  std::vector<Json> out;
  for (const Json& v : values)
    if (const Json& x = v.value(key, Json(nullptr)); !x.is_null()) out.push_back(x);
  const auto less = [](const Json& a, const Json& b) {
    if (a.is_number() != b.is_number()) return a.is_number();
    return a.is_number() ? a.get<double>() < b.get<double>() : a.dump() < b.dump();
  };
  std::sort(out.begin(), out.end(), less);
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

/// One heat-map cell: the worst (largest, thresholds being inclusive maxima) value of the
/// runs at this pair, and whether any of them failed the metric's threshold.
struct Cell {
  std::optional<double> worst;
  bool failed{false};
};

constexpr double kCell = 36, kMinCell = 4, kLegend = 70;

std::string svg_text(double x, double y, const std::string& t, const char* anchor) {
  return "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"11\" text-anchor=\"" +
         anchor + "\">" + escape(t, Markup::html) + "</text>";
}

/// The vertical colour legend right of the cells: the ramp from `lo` (bottom) to `hi` (top).
std::string ramp_legend(double x, double top, double height, double lo, double hi, int id) {
  std::string out = "<defs><linearGradient id=\"ramp-" + std::to_string(id) +
                    "\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">";
  for (int k = 0; k <= 4; ++k)
    out += "<stop offset=\"" + num(k * 25.0) + "%\" stop-color=\"" + ramp_colour(k / 4.0) + "\"/>";
  out += "</linearGradient></defs><rect x=\"" + num(x) + "\" y=\"" + num(top) +
         "\" width=\"12\" height=\"" + num(height) + "\" fill=\"url(#ramp-" + std::to_string(id) +
         ")\"/>";
  return out + svg_text(x + 16, top + 10, format_readable(hi), "start") +
         svg_text(x + 16, top + height, format_readable(lo), "start");
}

/// metric over the pairs of two swept keys: a cell per pair coloured on the ramp, the cells
/// whose runs failed the threshold hatched and outlined in red.
std::string heat_map(const std::string& metric, const Json& bound, const std::string& a_key,
                     const std::string& b_key, const std::vector<Json>& values,
                     const std::vector<Json>& thresholded, const std::vector<bool>& failed,
                     int id) {
  const std::vector<Json> as = distinct_values(values, a_key), bs = distinct_values(values, b_key);
  if (as.empty() || bs.empty()) return "";
  std::vector<Cell> cells(as.size() * bs.size());
  const auto index_of = [](const std::vector<Json>& axis, const Json& v) {
    return static_cast<std::size_t>(std::find(axis.begin(), axis.end(), v) - axis.begin());
  };
  for (std::size_t r = 0; r < values.size(); ++r) {
    const auto y = number(thresholded[r].value(metric, Json(nullptr)));
    const Json &a = values[r].value(a_key, Json(nullptr)),
               &b = values[r].value(b_key, Json(nullptr));
    if (!y || a.is_null() || b.is_null()) continue;
    Cell& c = cells[index_of(bs, b) * as.size() + index_of(as, a)];
    c.worst = c.worst ? std::max(*c.worst, *y) : *y;
    c.failed = c.failed || failed[r];
  }
  double lo = INFINITY, hi = -INFINITY;
  for (const Cell& c : cells)
    if (c.worst) lo = std::min(lo, *c.worst), hi = std::max(hi, *c.worst);
  if (!(hi >= lo)) return "";
  // Cells of 36 px, smaller for long axes so that a map stays about a line plot's size; then
  // only every n-th value is labelled.
  const double cw = std::clamp((kW - kLeft) / as.size(), kMinCell, kCell);
  const double ch = std::clamp((kH - kTop - kBottom) / bs.size(), kMinCell, kCell);
  const std::size_t a_step = static_cast<std::size_t>(std::ceil(36.0 / cw));
  const std::size_t b_step = static_cast<std::size_t>(std::ceil(14.0 / ch));
  const double left = kLeft + 36, width = cw * as.size(), height = ch * bs.size();
  const double total_w = left + width + kLegend, total_h = kTop + height + kBottom;
  const std::string title = metric + " over " + a_key + " and " + b_key;
  const std::string hatch = "hatch-" + std::to_string(id);
  std::string out = "<figure><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(total_w) +
                    "\" height=\"" + num(total_h) + "\" role=\"img\" aria-label=\"" +
                    escape(title, Markup::html) + "\"><defs><pattern id=\"" + hatch +
                    "\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" "
                    "patternTransform=\"rotate(45)\"><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"6\" "
                    "stroke=\"#d62728\" stroke-width=\"2\"/></pattern></defs>";
  for (std::size_t j = 0; j < bs.size(); ++j)
    for (std::size_t i = 0; i < as.size(); ++i) {
      const Cell& c = cells[j * as.size() + i];
      // The first value of b at the bottom, as on a plot's y axis.
      const double x = left + cw * i, y = kTop + ch * (bs.size() - 1 - j);
      const std::string at = "x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" +
                             num(std::max(1.0, cw - 1)) + "\" height=\"" +
                             num(std::max(1.0, ch - 1)) + "\"";
      if (!c.worst) {
        out += "<rect class=\"cell empty\" " + at + " fill=\"#eeeeee\"/>";
        continue;
      }
      const double t = hi > lo ? (*c.worst - lo) / (hi - lo) : 0.5;
      out += "<rect class=\"cell" + std::string(c.failed ? " failed" : "") + "\" " + at +
             " fill=\"" + ramp_colour(t) + "\"" +
             (c.failed ? " stroke=\"#d62728\" stroke-width=\"2\"" : "") + "><title>" +
             escape(a_key + " = " + as[i].dump() + ", " + b_key + " = " + bs[j].dump() + ": " +
                        format_readable(*c.worst),
                    Markup::html) +
             "</title></rect>";
      if (c.failed) out += "<rect " + at + " fill=\"url(#" + hatch + ")\"/>";
    }
  for (std::size_t i = 0; i < as.size(); i += a_step)
    out += svg_text(left + cw * (i + 0.5), kTop + height + 14, as[i].dump(), "middle");
  for (std::size_t j = 0; j < bs.size(); j += b_step)
    out += svg_text(left - 4, kTop + ch * (bs.size() - j - 0.5) + 4, bs[j].dump(), "end");
  out += svg_text(left + width / 2, total_h - 8, a_key, "middle");
  out += "<text transform=\"translate(14," + num(kTop + height / 2) +
         ") rotate(-90)\" font-size=\"11\" text-anchor=\"middle\">" + escape(b_key, Markup::html) +
         "</text>";
  out += ramp_legend(left + width + 12, kTop, height, lo, hi, id);
  if (bound.is_number() && bound.get<double>() >= lo && bound.get<double>() <= hi && hi > lo) {
    // The threshold on the legend's scale.
    const double y = kTop + height * (hi - bound.get<double>()) / (hi - lo);
    out += "<line x1=\"" + num(left + width + 8) + "\" x2=\"" + num(left + width + 28) +
           "\" y1=\"" + num(y) + "\" y2=\"" + num(y) + "\" stroke=\"#d62728\" stroke-width=\"2\"/>";
  }
  const std::string threshold =
      bound.is_number() ? metric + " <= " + format_readable(bound.get<double>()) : "";
  return out + svg_close(title + "; colour: the worst (largest) value of the runs at each pair" +
                         (threshold.empty()
                              ? ""
                              : "; hatched, outlined in red: a run there fails " + threshold));
}

}  // namespace

std::string SweepSummary::plots_html() const {
  std::vector<std::string> keys;
  bool random = false;
  for (const Json& a : header_.value("axes", Json::array())) {
    const std::string kind = a.value("kind", "");
    if (kind == "list" || kind == "range")
      keys.push_back(a.value("key", ""));
    else
      random = true;
  }
  // A heat map for every pair of deterministic axes of a grid (a zip pairs the values, so it
  // fills only a diagonal), each cell the worst value over the further axes.
  const bool grid = header_.value("mode", "grid") != "zip";
  std::string out;
  int plot_id = 0;
  for (const auto& [metric, b] : bounds_.items()) {
    const Json bound = b.value("bound", Json(nullptr));
    if (!keys.empty())
      out +=
          line_plot(metric, bound, keys[0], keys.size() > 1 ? keys[1] : "", values_, thresholded_);
    std::vector<bool> failed(rows_.size(), false);
    for (std::size_t r = 0; r < rows_.size(); ++r)
      for (const Failure& f : failures_of_[r])
        failed[r] = failed[r] || f.metric == metric;
    for (std::size_t i = 0; grid && i < keys.size(); ++i)
      for (std::size_t j = i + 1; j < keys.size(); ++j)
        out += heat_map(metric, bound, keys[i], keys[j], values_, thresholded_, failed, plot_id++);
    if (random) out += histogram(metric, bound, thresholded_);
  }
  return out.empty() ? "" : "<section id=\"plots\"><h2>Sweep plots</h2>\n" + out + "</section>\n";
}

std::string SweepSummary::summary_md() const {
  const std::string scenario = header_.value("scenario", "");
  const bool ok = missing_.empty() && passed() == rows_.size();
  std::string out = "# Sweep of " + scenario + ": " + (ok ? "PASS" : "FAIL") + "\n\n";
  out += std::to_string(runs_total_) + " runs expanded, " + std::to_string(rows_.size()) +
         " merged, " + std::to_string(passed()) + " passed, " +
         std::to_string(rows_.size() - passed()) + " failed, " + std::to_string(missing_.size()) +
         " missing.\n";
  if (!missing_.empty()) {
    out += "\n## Missing runs\n\n";
    for (const std::string& m : missing_)
      out += "- " + m + "\n";
  }
  bool any = false;
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    if (rows_[r].passed) continue;
    if (!any) out += "\n## Failed runs\n\n| run | values | failed thresholds |\n|---|---|---|\n";
    any = true;
    std::string why = rows_[r].diverged ? "diverged; " : "";
    for (const Failure& f : failures_of_[r])
      why += f.metric + " = " + f.value + " (bound " + f.op + " " + f.bound + "); ";
    if (why.ends_with("; ")) why.resize(why.size() - 2);
    out += "| " + rows_[r].name + " | " + value_text_[r] + " | " + why + " |\n";
  }
  out +=
      "\n## Key metrics\n\n| metric | min | 5 % | median | 95 % | max "
      "|\n|---|---|---|---|---|---|\n";
  for (const BatchColumn& c : batch_columns()) {
    std::vector<double> v;
    for (const BatchRow& row : rows_)
      if (const Json* x = find_path(row.metrics, c.path); x && x->is_number())
        v.push_back(x->get<double>());
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    out += "| " + std::string(c.path) + " (" + std::string(c.unit) + ")";
    for (const double p : {0.0, 0.05, 0.5, 0.95, 1.0})
      out += " | " + format_readable(quantile(v, p));
    out += " |\n";
  }
  return out;
}

std::string SweepSummary::index_html() const {
  std::string page =
      batch_index_html(rows_, "skelarm sweep of " + header_.value("scenario", std::string()));
  std::string extra;
  if (!missing_.empty()) {
    extra += "<section id=\"missing\"><h2>Missing runs</h2><ul>\n";
    for (const std::string& m : missing_)
      extra += "<li>" + escape(m, Markup::html) + "</li>\n";
    extra += "</ul></section>\n";
  }
  std::string failed;
  for (std::size_t r = 0; r < rows_.size(); ++r)
    if (!rows_[r].passed)
      failed += "<li><a href=\"" +
                escape(url_path_escape(rows_[r].report.generic_string()), Markup::html) + "\">" +
                escape(rows_[r].name, Markup::html) +
                "</a>: " + escape(value_text_[r], Markup::html) + "</li>\n";
  if (!failed.empty())
    extra +=
        "<section id=\"failed\"><h2>Runs that failed</h2><ul>\n" + failed + "</ul></section>\n";
  extra += plots_html();
  const std::size_t at = page.rfind("</main>");
  return at == std::string::npos ? page + extra : page.insert(at, extra);
}

}  // namespace skelarm::report
