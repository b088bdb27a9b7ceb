// The canvas of a build configured without any off-screen GL library (neither libegl-dev nor
// libosmesa6-dev): scenes, plots and PNG still work, but creating a canvas throws
// GlUnavailable saying what to install. Replaces canvas.cpp in such a build.

#include <stdexcept>
#include <string>

#include "render/canvas.hpp"

namespace skelarm::render {

namespace {

constexpr const char* kInstallHint =
    " (this skelarm was configured without an off-screen GL library: install libegl-dev or "
    "libosmesa6-dev and configure again)";

}  // namespace

// Never constructed: every Canvas constructor throws before an Impl exists.
struct Canvas::Impl {
  std::string renderer;
  CanvasTimings timings;
};

Canvas::Canvas(Backend backend, int max_width, int max_height) {
  if (max_width < 1 || max_height < 1)
    throw std::invalid_argument("canvas size must be positive, got " + std::to_string(max_width) +
                                "x" + std::to_string(max_height));
  const std::string egl = std::string(to_string(Backend::egl)) + ": not built into this skelarm";
  const std::string osmesa =
      std::string(to_string(Backend::osmesa)) + ": not built into this skelarm";
  const std::string reasons = backend == Backend::automatic ? egl + "; " + osmesa
                              : backend == Backend::egl     ? egl
                                                            : osmesa;
  throw GlUnavailable("no off-screen GL context: " + reasons + kInstallHint);
}

Canvas::~Canvas() = default;

void Canvas::draw(const Scene&, Image&) {
  throw GlUnavailable("no off-screen GL context" + std::string(kInstallHint));
}

const TextMetrics& Canvas::text_metrics() const {
  static const ApproxTextMetrics approx;
  return approx;
}
const std::string& Canvas::renderer() const {
  return impl_->renderer;
}
Backend Canvas::backend() const {
  return Backend::automatic;
}
const CanvasTimings& Canvas::timings() const {
  return impl_->timings;
}
int Canvas::samples() const {
  return 1;
}

}  // namespace skelarm::render
