#pragma once
/// @file Base64 (RFC 4648 §4, standard alphabet, '=' padding), for data: URIs in the HTML pages.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace skelarm::report {

/// The base64 text of `bytes`: 4·ceil(n/3) characters, no line breaks.
std::string base64_encode(std::span<const std::uint8_t> bytes);
/// As above, for the bytes of a string.
std::string base64_encode(std::string_view bytes);

}  // namespace skelarm::report
