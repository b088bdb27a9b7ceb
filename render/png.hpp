#pragma once
/// @file PNG encoding and decoding with libpng; a frame writer that encodes on worker threads.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "render/image.hpp"

namespace skelarm::render {

/// Encoder settings; the defaults are the measured fast setting (see the issue 5 note).
struct PngOptions {
  /// zlib level 0..9. 3: the default run's report.html, which inlines its 61 frames, stays
  /// within its 1.5 MB (15.9 kB a frame, 1.64 ms; level 1 16.5 kB, 1.53 ms, went past it;
  /// level 4, 12.2 kB for 2.8 ms, cost the default run 55 ms: its slow deflate is 60 % of the
  /// run's CPU).
  int compression_level{3};
  int strategy{-1};  ///< zlib strategy; -1 = the default chosen by measurement
  int filter{-1};    ///< PNG filter mask; -1 = the default chosen by measurement
};

/// Encode `image` as an 8-bit RGB PNG. Same image and options → same bytes.
std::vector<std::uint8_t> encode_png(const Image& image, const PngOptions& options = {});
/// Write a PNG file (throws std::runtime_error naming the file on failure).
void write_png(const Image& image, const std::filesystem::path& file,
               const PngOptions& options = {});
/// Read an 8-bit RGB or RGBA PNG (alpha dropped); throws std::runtime_error naming the file.
Image read_png(const std::filesystem::path& file);

/// Encodes and writes PNG files on worker threads. submit() blocks while `queue_limit` images
/// wait, so memory stays bounded; wait() finishes every file and rethrows the first error.
/// Output bytes do not depend on the thread count or scheduling.
class PngWriterPool {
 public:
  /// threads ≤ 0: one per hardware thread.
  explicit PngWriterPool(int threads = 0, PngOptions options = {}, int queue_limit = 0);
  ~PngWriterPool();  ///< waits; errors not yet collected by wait() are dropped
  PngWriterPool(const PngWriterPool&) = delete;
  PngWriterPool& operator=(const PngWriterPool&) = delete;

  void submit(Image image, std::filesystem::path file);
  void wait();
  /// The memory of an image whose file is written (its pixels are stale), or an empty image
  /// when none is free: Canvas::draw into it reuses the buffer instead of allocating and
  /// zero-filling a new one per frame. At most queue limit + threads buffers are kept.
  Image spare_image();
  /// Sum of encode + write time over all workers (seconds) and files written so far.
  double encode_seconds() const;
  long files_written() const;
  /// Encoder threads.
  int threads() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skelarm::render
