// PNG encoding/decoding with libpng and the threaded frame writer (see png.hpp).

#include "render/png.hpp"

#include <png.h>
#include <zlib.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

namespace skelarm::render {
namespace {

// Chosen by measurement on a typical 640×480 animation frame (BM_EncodePng in
// tests/bench/render_core_bench.cpp, table in the issue 5 note): with level 1, no filtering and
// the default strategy is both the fastest (~1.6 ms) and among the smallest (~15 kB): the
// frames are mostly flat background, which deflate's matches catch without any filter, while
// sub/up/paeth cost time and adaptive filtering ("all") costs 3.5×. Z_RLE is no faster and
// 1.6× larger.
constexpr int kDefaultStrategy = Z_DEFAULT_STRATEGY;
constexpr int kDefaultFilter = PNG_FILTER_NONE;

struct Sink {
  std::vector<std::uint8_t>* bytes;
  char message[256];
};

void on_error(png_structp png, png_const_charp msg) {
  auto* sink = static_cast<Sink*>(png_get_error_ptr(png));
  std::snprintf(sink->message, sizeof sink->message, "%s", msg);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

void on_write(png_structp png, png_bytep data, png_size_t size) {
  auto* sink = static_cast<Sink*>(png_get_io_ptr(png));
  sink->bytes->insert(sink->bytes->end(), data, data + size);
}

void on_flush(png_structp) {}

// libpng reports errors by longjmp: keep only trivially destructible locals here.
bool encode_into(const Image& image, int level, int strategy, int filter, Sink& sink) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, on_error, on_warning);
  if (png == nullptr) {
    std::snprintf(sink.message, sizeof sink.message, "png_create_write_struct failed");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &sink, on_write, on_flush);
  png_set_compression_level(png, level);
  png_set_compression_strategy(png, strategy);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, filter);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
  png_write_info(png, info);
  if (image.channels == 4) png_set_filler(png, 0, PNG_FILLER_AFTER);  // RGBA rows, RGB file
  const std::size_t stride = static_cast<std::size_t>(image.width) * image.channels;
  for (int y = 0; y < image.height; ++y) {
    png_write_row(png, const_cast<png_bytep>(image.pixels.data() + y * stride));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

std::string errno_text() {
  return std::strerror(errno);
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& image, const PngOptions& options) {
  if (image.width < 1 || image.height < 1 || (image.channels != 3 && image.channels != 4) ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height * image.channels)
    throw std::invalid_argument("encode_png: image of " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " pixels and " +
                                std::to_string(image.channels) + " channels has " +
                                std::to_string(image.pixels.size()) + " bytes");
  if (options.compression_level < 0 || options.compression_level > 9)
    throw std::invalid_argument("PNG compression level must be 0..9, got " +
                                std::to_string(options.compression_level));
  const int strategy = options.strategy == -1 ? kDefaultStrategy : options.strategy;
  if (strategy < Z_DEFAULT_STRATEGY || strategy > Z_FIXED)
    throw std::invalid_argument("PNG zlib strategy must be -1 or 0..4, got " +
                                std::to_string(options.strategy));
  const int filter = options.filter == -1 ? kDefaultFilter : options.filter;
  if (filter < 0 || filter > PNG_ALL_FILTERS)
    throw std::invalid_argument("PNG filter must be -1 or a mask 0..248, got " +
                                std::to_string(options.filter));
  std::vector<std::uint8_t> bytes;
  bytes.reserve(static_cast<std::size_t>(image.width) * image.height / 4);
  Sink sink{&bytes, {}};
  if (!encode_into(image, options.compression_level, strategy, filter, sink))
    throw std::runtime_error(std::string("PNG encoding failed: ") + sink.message);
  return bytes;
}

void write_png(const Image& image, const std::filesystem::path& file, const PngOptions& options) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = encode_png(image, options);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot write " + file.string() + ": " + e.what());
  }
  // Written next to the target and renamed, so a reader never sees half a file.
  std::filesystem::path tmp = file;
  tmp += ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw std::runtime_error("cannot write " + file.string() + ": " + errno_text());
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const std::string write_error = written ? "" : errno_text();
  if (std::fclose(f) != 0 || !written) {
    const std::string why = written ? errno_text() : write_error;
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + file.string() + ": " + why);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + file.string() + ": " + ec.message());
  }
}

Image read_png(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw std::runtime_error("cannot read PNG " + file.string() + ": no such file");
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, file.c_str()))
    throw std::runtime_error("cannot read PNG " + file.string() + ": " + png.message);
  png.format = PNG_FORMAT_RGBA;
  std::vector<std::uint8_t> rgba(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, rgba.data(), 0, nullptr)) {
    const std::string why = png.message;
    png_image_free(&png);
    throw std::runtime_error("cannot read PNG " + file.string() + ": " + why);
  }
  Image out(static_cast<int>(png.width), static_cast<int>(png.height));
  const std::size_t n = static_cast<std::size_t>(out.width) * out.height;
  for (std::size_t i = 0; i < n; ++i) {
    out.pixels[3 * i] = rgba[4 * i];
    out.pixels[3 * i + 1] = rgba[4 * i + 1];
    out.pixels[3 * i + 2] = rgba[4 * i + 2];
  }
  return out;
}

struct PngWriterPool::Impl {
  PngOptions options;
  std::size_t queue_limit{1};
  mutable std::mutex mutex;
  std::condition_variable has_work, has_room, idle;
  std::deque<std::pair<Image, std::filesystem::path>> queue;
  std::vector<Image> spare;  ///< buffers of written images, for spare_image()
  int busy{0};
  bool stopping{false};
  std::exception_ptr first_error;
  double encode_seconds{0.0};
  long files{0};
  std::vector<std::thread> workers;

  void run() {
    for (;;) {
      std::pair<Image, std::filesystem::path> job;
      {
        std::unique_lock lock(mutex);
        has_work.wait(lock, [&] { return stopping || !queue.empty(); });
        if (queue.empty()) return;
        job = std::move(queue.front());
        queue.pop_front();
        ++busy;
      }
      has_room.notify_one();
      const auto t0 = std::chrono::steady_clock::now();
      std::exception_ptr error;
      try {
        write_png(job.first, job.second, options);
      } catch (...) {
        error = std::current_exception();
      }
      const double dt =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      {
        std::lock_guard lock(mutex);
        --busy;
        encode_seconds += dt;
        if (spare.size() < queue_limit + workers.size()) spare.push_back(std::move(job.first));
        if (error) {
          if (!first_error) first_error = error;
        } else {
          ++files;
        }
      }
      idle.notify_all();
    }
  }
};

PngWriterPool::PngWriterPool(int threads, PngOptions options, int queue_limit)
    : impl_(std::make_unique<Impl>()) {
  encode_png(Image(1, 1), options);  // reject bad options here, not on a worker
  if (threads <= 0) threads = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  impl_->options = options;
  impl_->queue_limit = static_cast<std::size_t>(queue_limit > 0 ? queue_limit : 2 * threads);
  try {
    for (int i = 0; i < threads; ++i)
      impl_->workers.emplace_back([this] { impl_->run(); });
  } catch (...) {  // a thread could not start (no memory for its stack): stop the started ones
    {
      std::lock_guard lock(impl_->mutex);
      impl_->stopping = true;
    }
    impl_->has_work.notify_all();
    for (std::thread& t : impl_->workers)
      t.join();
    throw;
  }
}

Image PngWriterPool::spare_image() {
  std::lock_guard lock(impl_->mutex);
  if (impl_->spare.empty()) return {};
  Image image = std::move(impl_->spare.back());
  impl_->spare.pop_back();
  return image;
}

PngWriterPool::~PngWriterPool() {
  {
    std::unique_lock lock(impl_->mutex);
    impl_->idle.wait(lock, [&] { return impl_->queue.empty() && impl_->busy == 0; });
    impl_->stopping = true;
  }
  impl_->has_work.notify_all();
  for (std::thread& t : impl_->workers)
    t.join();
}

void PngWriterPool::submit(Image image, std::filesystem::path file) {
  {
    std::unique_lock lock(impl_->mutex);
    impl_->has_room.wait(lock, [&] { return impl_->queue.size() < impl_->queue_limit; });
    impl_->queue.emplace_back(std::move(image), std::move(file));
  }
  impl_->has_work.notify_one();
}

void PngWriterPool::wait() {
  std::unique_lock lock(impl_->mutex);
  impl_->idle.wait(lock, [&] { return impl_->queue.empty() && impl_->busy == 0; });
  if (impl_->first_error) {
    std::exception_ptr e = std::exchange(impl_->first_error, nullptr);
    std::rethrow_exception(e);
  }
}

double PngWriterPool::encode_seconds() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->encode_seconds;
}

int PngWriterPool::threads() const {
  return static_cast<int>(impl_->workers.size());
}

long PngWriterPool::files_written() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->files;
}

}  // namespace skelarm::render
