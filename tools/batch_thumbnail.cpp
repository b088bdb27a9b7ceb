/// @file Thumbnails of the batch index (batch_thumbnail.hpp).

#include "batch_thumbnail.hpp"

#include <stdexcept>
#include <system_error>

#include "render/png.hpp"

namespace skelarm::cli {

render::Image shrink(const render::Image& image, int max_width) {
  if (max_width <= 0 || image.width <= max_width) return image;
  const int f = (image.width + max_width - 1) / max_width;
  render::Image out(image.width / f, image.height / f);
  const int area = f * f;
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c) {
        int sum = 0;
        for (int dy = 0; dy < f; ++dy)
          for (int dx = 0; dx < f; ++dx)
            sum +=
                image.pixels[((static_cast<std::size_t>(y) * f + dy) * image.width + x * f + dx) *
                                 image.channels +
                             c];
        // Rounded to the nearest: a flat colour stays exactly that colour.
        out.pixels[(static_cast<std::size_t>(y) * out.width + x) * 3 + c] =
            static_cast<std::uint8_t>((sum + area / 2) / area);
      }
  return out;
}

std::vector<std::uint8_t> thumbnail_png(const std::filesystem::path& png_file, int max_width) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(png_file, ec)) return {};
  try {
    return render::encode_png(shrink(render::read_png(png_file), max_width));
  } catch (const std::runtime_error&) {
    return {};  // an unreadable picture: the index shows the row without one
  }
}

}  // namespace skelarm::cli
