// Tests of render/png.cpp: round trips for every setting, RGBA input, deterministic bytes,
// errors that name the file, and the threaded writer's error reporting.

#include "render/png.hpp"

#include <png.h>
#include <unistd.h>
#include <zlib.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <random>

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using namespace skelarm::render;

namespace {

// A frame-like image: flat background, a gradient band and seeded noise.
Image sample_image(int w, int h) {
  Image img(w, h);
  std::mt19937 rng(20240605);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 3;
      if (y < h / 3) {
        img.pixels[i] = img.pixels[i + 1] = img.pixels[i + 2] = 255;
      } else if (y < 2 * h / 3) {
        img.pixels[i] = static_cast<std::uint8_t>(x);
        img.pixels[i + 1] = static_cast<std::uint8_t>(y);
        img.pixels[i + 2] = 128;
      } else {
        for (int c = 0; c < 3; ++c)
          img.pixels[i + c] = static_cast<std::uint8_t>(byte(rng));
      }
    }
  return img;
}

struct TempDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("skelarm_render_core_png_" + std::to_string(::getpid()));
  TempDir() { std::filesystem::create_directories(path); }
  ~TempDir() { std::filesystem::remove_all(path); }
};

}  // namespace

TEST_CASE("PNG round trip for every level, strategy and filter", "[render_core][png]") {
  const Image img = sample_image(67, 41);
  TempDir dir;
  for (const int level : {0, 1, 6, 9})
    for (const int strategy : {-1, Z_DEFAULT_STRATEGY, Z_FILTERED, Z_RLE})
      for (const int filter : {-1, PNG_FILTER_NONE, PNG_FILTER_SUB, PNG_FILTER_UP, PNG_FILTER_PAETH,
                               PNG_ALL_FILTERS}) {
        INFO("level " << level << " strategy " << strategy << " filter " << filter);
        const PngOptions o{level, strategy, filter};
        const auto bytes = encode_png(img, o);
        CHECK(bytes == encode_png(img, o));
        const auto file = dir.path / "x.png";
        write_png(img, file, o);
        CHECK(std::filesystem::file_size(file) == bytes.size());
        CHECK(read_png(file) == img);
      }
  CHECK_FALSE(std::filesystem::exists(dir.path / "x.png.tmp"));
}

TEST_CASE("read_png drops the alpha of RGBA files", "[render_core][png]") {
  TempDir dir;
  const int w = 5, h = 3;
  std::vector<std::uint8_t> rgba(w * h * 4);
  for (std::size_t i = 0; i < rgba.size(); ++i)
    rgba[i] = static_cast<std::uint8_t>(17 * i);
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = w;
  png.height = h;
  png.format = PNG_FORMAT_RGBA;
  const auto file = dir.path / "rgba.png";
  REQUIRE(png_image_write_to_file(&png, file.c_str(), 0, rgba.data(), 0, nullptr));
  const Image img = read_png(file);
  REQUIRE(img.width == w);
  REQUIRE(img.height == h);
  for (int k = 0; k < w * h; ++k) {
    INFO("pixel " << k);
    CHECK(img.pixels[3 * k] == rgba[4 * k]);
    CHECK(img.pixels[3 * k + 1] == rgba[4 * k + 1]);
    CHECK(img.pixels[3 * k + 2] == rgba[4 * k + 2]);
  }
}

TEST_CASE("an RGBA image (as the canvas reads back) encodes to its RGB image's PNG",
          "[render_core][png]") {
  const Image rgb = sample_image(37, 23);
  Image rgba(rgb.width, rgb.height, 4);
  for (std::size_t k = 0; k < std::size_t{37} * 23; ++k) {
    for (int c = 0; c < 3; ++c)
      rgba.pixels[4 * k + c] = rgb.pixels[3 * k + c];
    rgba.pixels[4 * k + 3] = static_cast<std::uint8_t>(k * 7);  // not part of the picture
  }
  CHECK(rgba == rgb);
  for (const int level : {1, 4, 9})
    CHECK(encode_png(rgba, {level, -1, -1}) == encode_png(rgb, {level, -1, -1}));
  Image short_rows = rgba;
  short_rows.pixels.pop_back();
  CHECK_THROWS_WITH(encode_png(short_rows), Contains("37x23 pixels and 4 channels"));
  Image two = rgb;
  two.channels = 2;
  CHECK_THROWS_AS(encode_png(two), std::invalid_argument);
}

TEST_CASE("PNG errors name the file and the bad value", "[render_core][png]") {
  TempDir dir;
  const auto text = dir.path / "not_a_png.png";
  std::ofstream(text) << "hello, I am text";
  CHECK_THROWS_WITH(read_png(text), StartsWith("cannot read PNG " + text.string() + ": "));
  CHECK_THROWS_WITH(read_png(dir.path / "missing.png"),
                    "cannot read PNG " + (dir.path / "missing.png").string() + ": no such file");
  const auto unwritable = dir.path / "no_such_folder" / "f.png";
  CHECK_THROWS_WITH(write_png(Image(2, 2), unwritable),
                    "cannot write " + unwritable.string() + ": No such file or directory");
  CHECK_THROWS_WITH(encode_png(Image(2, 2), PngOptions{10, -1, -1}),
                    "PNG compression level must be 0..9, got 10");
  CHECK_THROWS_WITH(encode_png(Image(2, 2), PngOptions{1, 7, -1}),
                    "PNG zlib strategy must be -1 or 0..4, got 7");
  CHECK_THROWS_WITH(encode_png(Image()),
                    "encode_png: image of 0x0 pixels and 3 channels has 0 bytes");
}

TEST_CASE("PngWriterPool writes every file and rethrows the first error once",
          "[render_core][png]") {
  TempDir dir;
  const Image img = sample_image(32, 24);
  PngWriterPool pool(2, {}, 1);  // queue of one: submit() must block, not drop
  for (int k = 0; k < 8; ++k)
    pool.submit(img, dir.path / ("ok_" + std::to_string(k) + ".png"));
  pool.submit(img, dir.path / "missing_folder" / "bad.png");
  CHECK_THROWS_WITH(pool.wait(), Contains((dir.path / "missing_folder" / "bad.png").string()));
  CHECK(pool.files_written() == 8);
  CHECK(pool.encode_seconds() > 0.0);
  for (int k = 0; k < 8; ++k)
    CHECK(read_png(dir.path / ("ok_" + std::to_string(k) + ".png")) == img);
  pool.submit(img, dir.path / "after.png");
  CHECK_NOTHROW(pool.wait());  // the error was collected
  CHECK(pool.files_written() == 9);
}

TEST_CASE("PngWriterPool hands back the buffers of written images", "[render_core][png]") {
  TempDir dir;
  PngWriterPool pool(2, {}, 2);  // keeps at most queue limit + threads = 4 spare buffers
  CHECK(pool.spare_image().pixels.capacity() == 0);  // nothing written yet: an empty image
  for (int k = 0; k < 6; ++k)
    pool.submit(sample_image(32, 24), dir.path / ("f_" + std::to_string(k) + ".png"));
  pool.wait();
  int spares = 0;
  for (Image spare = pool.spare_image(); spare.pixels.capacity() > 0; spare = pool.spare_image()) {
    CHECK(spare.pixels.capacity() >= std::size_t{32} * 24 * 3);
    ++spares;
  }
  CHECK(spares == 4);
  for (int k = 0; k < 6; ++k)
    CHECK(read_png(dir.path / ("f_" + std::to_string(k) + ".png")) == sample_image(32, 24));
}
