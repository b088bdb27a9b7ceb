/// @file summary.md and index.html of a sweep (sweep_summary.hpp), with the sweep plots drawn as
/// inline SVG: each thresholded metric against the first swept parameter (a line per value of
/// the second) with the threshold, and for random (Monte-Carlo) axes its histogram with the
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
  std::string out;
  for (const auto& [metric, b] : bounds_.items()) {
    const Json bound = b.value("bound", Json(nullptr));
    if (!keys.empty())
      out +=
          line_plot(metric, bound, keys[0], keys.size() > 1 ? keys[1] : "", values_, thresholded_);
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
