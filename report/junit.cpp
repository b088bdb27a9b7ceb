#include "report/junit.hpp"

#include <cmath>

#include "engine/base/text.hpp"

namespace skelarm::report {

namespace {

constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD

/// Length of the valid UTF-8 sequence at s[i] encoding a character XML 1.0 allows, or 0.
std::size_t valid_char(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  std::size_t len = 0;
  char32_t cp = 0;
  if (c < 0x80) {
    len = 1;
    cp = c;
  } else if ((c & 0xE0) == 0xC0) {
    len = 2;
    cp = c & 0x1F;
  } else if ((c & 0xF0) == 0xE0) {
    len = 3;
    cp = c & 0x0F;
  } else if ((c & 0xF8) == 0xF0) {
    len = 4;
    cp = c & 0x07;
  } else {
    return 0;
  }
  if (i + len > s.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3F);
  }
  static constexpr char32_t kMinForLength[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMinForLength[len] || cp > 0x10FFFF) return 0;  // overlong or out of range
  // XML 1.0 Char: #x9 | #xA | #xD | [#x20-#xD7FF] | [#xE000-#xFFFD] | [#x10000-#x10FFFF]
  const bool allowed = cp == 0x9 || cp == 0xA || cp == 0xD || (cp >= 0x20 && cp <= 0xD7FF) ||
                       (cp >= 0xE000 && cp <= 0xFFFD) || cp >= 0x10000;
  return allowed ? len : 0;
}

std::string attr(std::string_view s) {
  return xml_escape(s, true);
}

std::string seconds(double s) {
  return format_number(std::isfinite(s) && s > 0 ? s : 0.0);
}

}  // namespace

std::string xml_escape(std::string_view text, bool attribute) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t len = valid_char(text, i);
    if (len == 0) {
      out += kReplacement;
      ++i;
      continue;
    }
    if (len > 1) {
      out.append(text.substr(i, len));
      i += len;
      continue;
    }
    const char c = text[i++];
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      case '\t':
        out += attribute ? "&#9;" : "\t";
        break;
      case '\n':
        out += attribute ? "&#10;" : "\n";
        break;
      case '\r':
        out += "&#13;";
        break;  // a literal CR is normalised away by parsers
      default:
        out += c;
    }
  }
  return out;
}

std::optional<Divergence> divergence(const Metrics& m) {
  if (!m.run.diverged()) return std::nullopt;
  return Divergence{m.run.diverged_at.value_or(m.run.final_time), m.run.reason};
}

std::string junit_xml(std::string_view suite, const std::vector<ThresholdResult>& results,
                      const std::optional<Divergence>& divergence, double time_s) {
  std::size_t failures = divergence ? 1 : 0;
  for (const ThresholdResult& r : results)
    if (!r.passed) ++failures;
  const std::string tests = std::to_string(results.size() + 1);
  const std::string fails = std::to_string(failures);
  const std::string name = attr(suite);

  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuites name=\"skelarm\" tests=\"" + tests + "\" failures=\"" + fails +
       "\" errors=\"0\" time=\"" + seconds(time_s) + "\">\n";
  x += "  <testsuite name=\"" + name + "\" tests=\"" + tests + "\" failures=\"" + fails +
       "\" errors=\"0\" skipped=\"0\" time=\"" + seconds(time_s) + "\">\n";

  x += "    <testcase classname=\"" + name + "\" name=\"run completes\" time=\"" + seconds(time_s) +
       "\"";
  if (divergence) {
    const std::string message =
        "the run diverged at t = " + format_number(divergence->time) + " s: " + divergence->reason;
    x += ">\n      <failure message=\"" + attr(message) + "\" type=\"diverged\">" +
         xml_escape(message, false) + "</failure>\n    </testcase>\n";
  } else {
    x += "/>\n";
  }

  for (const ThresholdResult& r : results) {
    const Threshold& t = r.threshold;
    x += "    <testcase classname=\"" + name + "\" name=\"" + attr(describe(t)) + "\" time=\"0\"";
    if (r.passed) {
      x += "/>\n";
      continue;
    }
    const std::string body = r.message + "\nmetric: " + t.metric + "\nthreshold: " + describe(t) +
                             "\nsource: " + t.source;
    x += ">\n      <failure message=\"" + attr(r.message) + "\" type=\"threshold\">" +
         xml_escape(body, false) + "</failure>\n    </testcase>\n";
  }
  x += "  </testsuite>\n</testsuites>\n";
  return x;
}

}  // namespace skelarm::report
