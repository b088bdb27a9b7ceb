#pragma once
/// @file Text helpers shared by the HTML pages: escaping for <script> and URLs (escape.hpp
/// escapes HTML text), readable
/// number formatting, dotted-path lookup in a metrics document.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace skelarm::report {

/// `value` as JSON text that is safe inside a <script> element: every <, > and & (which JSON
/// only has inside strings) is written as \u003c, \u003e, \u0026, so no "</script" or "<!--"
/// can appear. Invalid UTF-8 in strings becomes U+FFFD instead of throwing.
std::string script_json(const nlohmann::ordered_json& value);

/// A relative path as a URL path: bytes other than A–Z a–z 0–9 - . _ ~ / are %XX-encoded, so
/// "#", "?", ":" and spaces in a file name cannot change what the link means.
std::string url_path_escape(std::string_view path);

/// `v` to `significant` digits for reading, not for reading back: fixed notation for
/// 1e-3 ≤ |v| < 1e5 ("0.0731", "1580"), otherwise scientific with a short exponent ("1.85e-5");
/// trailing zeros dropped. "nan"/"inf" for non-finite values.
std::string format_readable(double v, int significant = 3);

/// The JSON value at a dotted path ("endpoint.final_error"), or nullptr when a key is missing
/// or a step is not an object.
const nlohmann::ordered_json* find_path(const nlohmann::ordered_json& doc, std::string_view dotted);

}  // namespace skelarm::report

namespace skelarm::report::detail {

/// "<!DOCTYPE html>…<body …>" of a page: charset, a Content-Security-Policy that allows only
/// inline style/script and data: images (so nothing can be fetched even by mistake), the shared
/// style sheet plus `extra_css`, and a body that starts with data-ready="0".
std::string page_open(std::string_view title, std::string_view extra_css);
/// The page's script (the caller's `script` followed by the load-time self-check that sets
/// body data-broken-images and data-ready="1") and "</body></html>".
std::string page_close(std::string_view script);

}  // namespace skelarm::report::detail
