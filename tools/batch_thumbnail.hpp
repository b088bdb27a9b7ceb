#pragma once
/// @file The small pictures of the batch index: a run's path.png shrunk by whole-pixel box
/// averaging, as PNG bytes the index embeds.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "render/image.hpp"

namespace skelarm::cli {

/// Widest thumbnail of the batch index (px).
inline constexpr int kThumbnailWidth = 160;

/// `image` shrunk by the smallest whole factor that makes it at most `max_width` pixels wide,
/// each output pixel the mean of its factor × factor block (a partial block at the right or
/// bottom edge is dropped). An image already narrow enough is returned as it is.
render::Image shrink(const render::Image& image, int max_width);

/// The PNG of `png_file` shrunk to at most `max_width` pixels wide; empty when the file is
/// missing or unreadable (the index then shows no thumbnail).
std::vector<std::uint8_t> thumbnail_png(const std::filesystem::path& png_file,
                                        int max_width = kThumbnailWidth);

}  // namespace skelarm::cli
