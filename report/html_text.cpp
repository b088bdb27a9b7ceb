#include "report/html_text.hpp"

#include "report/escape.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace skelarm::report {

std::string script_json(const nlohmann::ordered_json& value) {
  const std::string text =
      value.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '<':
        out += "\\u003c";
        break;
      case '>':
        out += "\\u003e";
        break;
      case '&':
        out += "\\u0026";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string url_path_escape(std::string_view path) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char c : path) {
    const auto u = static_cast<unsigned char>(c);
    const bool keep = (u >= 'A' && u <= 'Z') || (u >= 'a' && u <= 'z') || (u >= '0' && u <= '9') ||
                      c == '-' || c == '.' || c == '_' || c == '~' || c == '/';
    if (keep) {
      out += c;
    } else {
      out += '%';
      out += kHex[u >> 4];
      out += kHex[u & 15];
    }
  }
  return out;
}

namespace {

// "1.2300" → "1.23", "2.000" → "2"; only called on text that has a decimal point.
void drop_trailing_zeros(std::string& s) {
  while (!s.empty() && s.back() == '0')
    s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
}

}  // namespace

std::string format_readable(double v, int significant) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0.0) return "0";
  if (significant < 1) significant = 1;
  char buf[64];
  const double a = std::fabs(v);
  // Fixed notation reads best in the range where it needs at most 3 leading zeros.
  if (a >= 1e-3 && a < 1e5) {
    const int magnitude = static_cast<int>(std::floor(std::log10(a)));
    const int decimals = std::max(0, significant - 1 - magnitude);
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    std::string s(buf);
    if (decimals > 0) drop_trailing_zeros(s);
    return s;
  }
  std::snprintf(buf, sizeof buf, "%.*e", significant - 1, v);
  std::string s(buf);
  const auto e = s.find('e');
  std::string mantissa = s.substr(0, e);
  if (mantissa.find('.') != std::string::npos) drop_trailing_zeros(mantissa);
  // "e-05" → "e-5", "e+06" → "e6".
  const int exponent = std::stoi(s.substr(e + 1));
  return mantissa + "e" + std::to_string(exponent);
}

const nlohmann::ordered_json* find_path(const nlohmann::ordered_json& doc,
                                        std::string_view dotted) {
  const nlohmann::ordered_json* node = &doc;
  while (!dotted.empty()) {
    const auto dot = dotted.find('.');
    const std::string key(dotted.substr(0, dot));
    if (!node->is_object()) return nullptr;
    const auto it = node->find(key);
    if (it == node->end()) return nullptr;
    node = &*it;
    dotted = dot == std::string_view::npos ? std::string_view{} : dotted.substr(dot + 1);
  }
  return node;
}

}  // namespace skelarm::report

namespace skelarm::report::detail {

namespace {

// One style sheet for the report and the batch index; system fonts only (nothing to fetch).
constexpr std::string_view kCss = R"css(
:root{--fg:#1d2330;--muted:#5b6475;--line:#d8dde6;--bg:#f5f7fa;--card:#fff;--pass:#1f7a3a;
--pass-bg:#e3f4e8;--fail:#b3261e;--fail-bg:#fbe4e2;--accent:#3b5bdb}
*{box-sizing:border-box}
body{margin:0;background:var(--bg);color:var(--fg);font:15px/1.45 system-ui,-apple-system,"Segoe UI",
"DejaVu Sans",sans-serif}
main{max-width:1120px;margin:0 auto;padding:24px 20px 8px}
h1{font-size:24px;margin:0 0 4px}h2{font-size:19px;margin:28px 0 10px}h3{font-size:16px;margin:18px 0 8px}
section,.card{background:var(--card);border:1px solid var(--line);border-radius:8px;padding:14px 18px;
margin:0 0 18px}
section>h2:first-child{margin-top:0}
.badge{display:inline-block;padding:2px 10px;border-radius:999px;font-weight:700;font-size:14px;
letter-spacing:.04em}
.pass{color:var(--pass)}.fail{color:var(--fail)}
.badge.pass{background:var(--pass-bg)}.badge.fail{background:var(--fail-bg)}
.badge.big{font-size:20px;padding:4px 16px}
.banner{background:var(--fail-bg);color:var(--fail);border:1px solid var(--fail);border-radius:8px;
padding:10px 16px;margin:0 0 18px;font-weight:600}
.note{color:var(--muted);font-size:13.5px}
table{border-collapse:collapse;margin:4px 0 10px;font-variant-numeric:tabular-nums}
th,td{border-bottom:1px solid var(--line);padding:5px 10px;text-align:left;vertical-align:top}
th{font-weight:600;background:#eef1f6}
td.num{text-align:right;white-space:nowrap}
td.na{color:var(--muted);text-align:right}
.facts{display:grid;grid-template-columns:repeat(auto-fill,minmax(190px,1fr));gap:10px;margin:10px 0}
.fact{border:1px solid var(--line);border-radius:6px;padding:8px 10px}
.fact .k{color:var(--muted);font-size:12.5px}.fact .v{font-size:18px;font-weight:600}
figure{margin:0 0 18px}
/* content-box: the border must not shrink an image below its declared width × height */
figure img{max-width:100%;height:auto;border:1px solid var(--line);box-sizing:content-box}
figcaption{color:var(--muted);font-size:13.5px;margin-top:4px}
pre{background:#f0f2f6;border:1px solid var(--line);border-radius:6px;padding:10px;overflow:auto;
font:13px/1.4 "DejaVu Sans Mono",monospace;max-height:520px}
code{font-family:"DejaVu Sans Mono",monospace;font-size:13px}
footer{max-width:1120px;margin:0 auto;padding:6px 20px 28px;color:var(--muted);font-size:13px}
)css";

constexpr std::string_view kSelfCheck = R"js(
(function () {
  'use strict';
  // Counts images that did not decode, so a headless browser can check the page.
  function selfCheck() {
    var broken = 0;
    for (var i = 0; i < document.images.length; ++i) {
      var img = document.images[i];
      if (!img.complete || img.naturalWidth === 0) ++broken;
    }
    document.body.dataset.brokenImages = String(broken);
    document.body.dataset.ready = '1';
  }
  if (document.readyState === 'complete') selfCheck();
  else window.addEventListener('load', selfCheck);
})();
)js";

}  // namespace

std::string page_open(std::string_view title, std::string_view extra_css) {
  std::string out;
  out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  out +=
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; "
      "style-src 'unsafe-inline'; script-src 'unsafe-inline'; base-uri 'none'; form-action "
      "'none'\">\n";
  out += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  out += "<title>" + escape(title, Markup::html) + "</title>\n<style>";
  out += kCss;
  out += extra_css;
  out += "</style>\n</head>\n<body data-ready=\"0\" data-broken-images=\"-1\">\n";
  return out;
}

std::string page_close(std::string_view script) {
  std::string out = "<script>";
  out += script;
  out += kSelfCheck;
  out += "</script>\n</body>\n</html>\n";
  return out;
}

}  // namespace skelarm::report::detail
