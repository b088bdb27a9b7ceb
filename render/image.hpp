#pragma once
/// @file An 8-bit RGB image in memory (row 0 at the top), the hand-over between the GL canvas,
/// the PNG encoder and the pixel-probing tests.

#include <cstdint>
#include <vector>

#include "render/scene/scene.hpp"

namespace skelarm::render {

/// Pixels of one drawn scene.
struct Image {
  int width{0};                   ///< pixels per row
  int height{0};                  ///< rows
  std::vector<std::uint8_t> rgb;  ///< width·height·3 bytes, rows top to bottom

  /// An empty 0 × 0 image.
  Image() = default;
  /// A black w × h image.
  Image(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0) {}
  /// The pixel in column x of row y (0, 0 = top left).
  Color at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
  /// Same size and pixels.
  bool operator==(const Image&) const = default;
};

}  // namespace skelarm::render
