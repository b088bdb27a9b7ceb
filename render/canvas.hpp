#pragma once
/// @file Turning a Scene into pixels with an off-screen OpenGL context (OSMesa or EGL
/// surfaceless, both Mesa llvmpipe on a machine without a GPU), multisampled.

#include <memory>
#include <string>

#include "render/backend.hpp"
#include "render/image.hpp"
#include "render/scene/scene.hpp"

namespace skelarm::render {

/// Cumulative wall time spent by a canvas (seconds), for the draw / read-back split.
struct CanvasTimings {
  double draw{0.0};      ///< tessellation, GL calls and glFinish
  double readback{0.0};  ///< MSAA resolve + glReadPixels
  long images{0};
};

/// Draws scenes into images. Owns the GL context, the multisampled framebuffer and the font.
/// Not thread-safe: one Canvas per thread (the context is made current on construction and
/// on each draw).
class Canvas {
 public:
  /// Create a context able to draw images up to max_width × max_height. The first canvas of
  /// a process opens the backend's library (libEGL.so.1, libOSMesa.so.8): the binary does not
  /// link them. Throws GlUnavailable (naming a library that cannot be loaded, and always in a
  /// build configured without any GL library).
  Canvas(Backend backend, int max_width, int max_height);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  /// Draw `scene` (its width/height ≤ the maxima) into `out` (resized to the scene's size).
  void draw(const Scene& scene, Image& out);

  /// Metrics of the font the canvas draws text with (for scene layout).
  const TextMetrics& text_metrics() const;
  /// GL_RENDERER, GL_VERSION and the backend, e.g. "llvmpipe (LLVM 15.0.6, 256 bits); 4.5
  /// (Compatibility Profile) Mesa 22.3.6; osmesa".
  const std::string& renderer() const;
  /// The backend actually in use (never `automatic`).
  Backend backend() const;
  const CanvasTimings& timings() const;
  /// MSAA samples in use (1 when multisampling is unavailable).
  int samples() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skelarm::render
