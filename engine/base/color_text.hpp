#pragma once
/// @file Colours written as text in input files: CSS names, Matplotlib's tab10 names and
/// "#rrggbb" / "#rgb". Plain data shared by the loader (which checks a scenario's colour names)
/// and the scene (which draws them).

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace skelarm {

/// An 8-bit sRGB triple.
struct Rgb {
  std::uint8_t r{0}, g{0}, b{0};  ///< channels, 0..255
};

/// A colour name and its value.
struct NamedColor {
  std::string_view name;  ///< lower case
  Rgb color;              ///< its value
};

// CSS2's 17 basic colours, a few common CSS3 names, and Matplotlib's tab10 names, so that a
// scenario's target colour can be written the way the reference implementation's files do.
inline constexpr std::array<NamedColor, 42> kNamedColors{{
    {"black", {0, 0, 0}},
    {"silver", {192, 192, 192}},
    {"gray", {128, 128, 128}},
    {"grey", {128, 128, 128}},
    {"white", {255, 255, 255}},
    {"maroon", {128, 0, 0}},
    {"red", {255, 0, 0}},
    {"purple", {128, 0, 128}},
    {"fuchsia", {255, 0, 255}},
    {"magenta", {255, 0, 255}},
    {"green", {0, 128, 0}},
    {"lime", {0, 255, 0}},
    {"olive", {128, 128, 0}},
    {"yellow", {255, 255, 0}},
    {"navy", {0, 0, 128}},
    {"blue", {0, 0, 255}},
    {"teal", {0, 128, 128}},
    {"aqua", {0, 255, 255}},
    {"cyan", {0, 255, 255}},
    {"orange", {255, 165, 0}},
    {"brown", {165, 42, 42}},
    {"pink", {255, 192, 203}},
    {"gold", {255, 215, 0}},
    {"darkgreen", {0, 100, 0}},
    {"darkred", {139, 0, 0}},
    {"darkblue", {0, 0, 139}},
    {"darkorange", {255, 140, 0}},
    {"lightgray", {211, 211, 211}},
    {"lightgrey", {211, 211, 211}},
    {"darkgray", {169, 169, 169}},
    {"darkgrey", {169, 169, 169}},
    {"violet", {238, 130, 238}},
    {"tab:blue", {31, 119, 180}},
    {"tab:orange", {255, 127, 14}},
    {"tab:green", {44, 160, 44}},
    {"tab:red", {214, 39, 40}},
    {"tab:purple", {148, 103, 189}},
    {"tab:brown", {140, 86, 75}},
    {"tab:pink", {227, 119, 194}},
    {"tab:gray", {127, 127, 127}},
    {"tab:olive", {188, 189, 34}},
    {"tab:cyan", {23, 190, 207}},
}};

namespace detail {

inline int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

inline char lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

}  // namespace detail

/// A CSS colour name (case-insensitive), a Matplotlib tab10 name ("tab:blue" … "tab:cyan",
/// "tab:grey" too), "#rrggbb" or "#rgb"; nullopt when it is none of these.
inline std::optional<Rgb> parse_color_text(std::string_view text) {
  if (!text.empty() && text.front() == '#') {
    const std::string_view hex = text.substr(1);
    if (hex.size() != 6 && hex.size() != 3) return std::nullopt;
    std::array<int, 6> d{};
    for (std::size_t i = 0; i < hex.size(); ++i)
      if ((d[i] = detail::hex_digit(hex[i])) < 0) return std::nullopt;
    // "#rgb" is CSS shorthand for "#rrggbb".
    if (hex.size() == 3)
      return Rgb{static_cast<std::uint8_t>(d[0] * 17), static_cast<std::uint8_t>(d[1] * 17),
                 static_cast<std::uint8_t>(d[2] * 17)};
    return Rgb{static_cast<std::uint8_t>(d[0] * 16 + d[1]),
               static_cast<std::uint8_t>(d[2] * 16 + d[3]),
               static_cast<std::uint8_t>(d[4] * 16 + d[5])};
  }
  std::string name(text.size(), '\0');
  std::transform(text.begin(), text.end(), name.begin(), detail::lower);
  if (name == "tab:grey") name = "tab:gray";  // Matplotlib's alias
  for (const NamedColor& c : kNamedColors)
    if (c.name == name) return c.color;
  return std::nullopt;
}

}  // namespace skelarm
