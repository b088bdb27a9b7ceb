#pragma once
/// @file An 8-bit image in memory (row 0 at the top), the hand-over between the GL canvas,
/// the PNG encoder and the pixel-probing tests: RGB, or RGBA as the canvas reads it back
/// (llvmpipe's own layout, 3-4x faster to read than RGB; the 4th byte is not part of the
/// picture and the PNG encoder drops it).

#include <cstdint>
#include <vector>

#include "render/scene/scene.hpp"

namespace skelarm::render {

/// Pixels of one drawn scene.
struct Image {
  int width{0};                      ///< pixels per row
  int height{0};                     ///< rows
  int channels{3};                   ///< bytes per pixel: 3 (R, G, B) or 4 (R, G, B, unused)
  std::vector<std::uint8_t> pixels;  ///< width·height·channels bytes, rows top to bottom

  /// An empty 0 × 0 image.
  Image() = default;
  /// A black w × h image of `channels` bytes per pixel.
  Image(int w, int h, int channels = 3)
      : width(w),
        height(h),
        channels(channels),
        pixels(static_cast<std::size_t>(w) * h * channels, 0) {}
  /// The pixel in column x of row y (0, 0 = top left).
  Color at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * channels;
    return {pixels[i], pixels[i + 1], pixels[i + 2]};
  }
  /// Same size and the same colour at every pixel, whatever the channels.
  bool operator==(const Image& other) const {
    if (width != other.width || height != other.height) return false;
    if (channels == 3 && other.channels == 3) return pixels == other.pixels;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        if (!(at(x, y) == other.at(x, y))) return false;
    return true;
  }
};

}  // namespace skelarm::render
