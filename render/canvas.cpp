// The GL canvas: context selection, multisampled framebuffer, glyph texture, one draw call
// per scene, resolve and read-back (see canvas.hpp).

#include "render/canvas.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "render/backends/gl_context.hpp"
#include "render/scene/tessellate.hpp"
#include "render/text.hpp"

namespace skelarm::render {

namespace {

using detail::ContextError;
using detail::GlContext;
using detail::GlFunctions;
using Clock = std::chrono::steady_clock;

// MSAA samples asked for: none, since the tessellation antialiases analytically (a one-pixel
// coverage band on every edge, tessellate.hpp), which is closer to the exact coverage than 4×
// MSAA and costs no resolve blit (on llvmpipe 4× MSAA made a 640×480 frame ~3.7-6 ms instead of
// ~0.9 ms, BM_CanvasDraw). $SKELARM_MSAA_SAMPLES=4 still adds multisampling on top.
constexpr int kDefaultSamples = 1;

int wanted_samples() {
  const char* env = std::getenv("SKELARM_MSAA_SAMPLES");
  if (env == nullptr || *env == '\0') return kDefaultSamples;
  char* end = nullptr;
  const long n = std::strtol(env, &end, 10);
  if (*end != '\0' || n < 1 || n > 64)
    throw std::invalid_argument(
        std::string("SKELARM_MSAA_SAMPLES must be a sample count 1..64, got \"") + env + "\"");
  return static_cast<int>(n);
}

// The canvas whose context was last made current on this thread (by id, not address, so a
// new canvas at a freed one's address is not mistaken for current), so a draw skips a
// redundant make-current.
std::atomic<std::uint64_t> g_next_canvas_id{1};
thread_local std::uint64_t t_current = 0;

// Held around every GL call of the process: creating and setting up a context, each draw
// (from make-current to read-back) and the teardown. Contexts of different threads share one
// EGL display and llvmpipe screen, and Mesa 22.3 (Debian 12) crashes now and then when two
// threads draw at once: a batch of all example scenarios with --jobs 2 segfaulted about once in
// 90 runs, with one job's thread in glClear and the other's in the MSAA blit, both inside
// swrast_dri.so. The screen's rasteriser draws one scene at a time anyway, so this costs a
// batch little: tessellation, scene building, PNG encoding and simulation stay parallel.
std::mutex g_gl_calls;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::string hex(unsigned v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04x", v);
  return buf;
}

std::unique_ptr<GlContext> try_backend(Backend b) {
  switch (b) {
#ifdef SKELARM_HAVE_EGL
    case Backend::egl:
      return detail::make_egl_context();
#endif
#ifdef SKELARM_HAVE_OSMESA
    case Backend::osmesa:
      return detail::make_osmesa_context();
#endif
    default:
      throw ContextError("not built into this skelarm");
  }
}

int gl_major_version(const char* version) {
  int major = 0;
  if (version == nullptr || std::sscanf(version, "%d", &major) != 1) return 0;
  return major;
}

}  // namespace

void detail::load_gl_functions(const GlContext& context, GlFunctions& gl) {
  auto load = [&](auto& fn, const char* name) {
    const GlProc p = context.proc(name);
    if (p == nullptr) throw ContextError(std::string(name) + " not found");
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(p);
  };
  load(gl.Viewport, "glViewport");
  load(gl.ClearColor, "glClearColor");
  load(gl.Clear, "glClear");
  load(gl.Enable, "glEnable");
  load(gl.Disable, "glDisable");
  load(gl.BlendFunc, "glBlendFunc");
  load(gl.MatrixMode, "glMatrixMode");
  load(gl.LoadIdentity, "glLoadIdentity");
  load(gl.Ortho, "glOrtho");
  load(gl.EnableClientState, "glEnableClientState");
  load(gl.VertexPointer, "glVertexPointer");
  load(gl.TexCoordPointer, "glTexCoordPointer");
  load(gl.ColorPointer, "glColorPointer");
  load(gl.DrawArrays, "glDrawArrays");
  load(gl.GenTextures, "glGenTextures");
  load(gl.DeleteTextures, "glDeleteTextures");
  load(gl.BindTexture, "glBindTexture");
  load(gl.TexImage2D, "glTexImage2D");
  load(gl.TexSubImage2D, "glTexSubImage2D");
  load(gl.TexParameteri, "glTexParameteri");
  load(gl.TexEnvi, "glTexEnvi");
  load(gl.PixelStorei, "glPixelStorei");
  load(gl.ReadPixels, "glReadPixels");
  load(gl.Finish, "glFinish");
  load(gl.GetIntegerv, "glGetIntegerv");
  load(gl.GetString, "glGetString");
  load(gl.GetError, "glGetError");
  load(gl.GenFramebuffers, "glGenFramebuffers");
  load(gl.DeleteFramebuffers, "glDeleteFramebuffers");
  load(gl.BindFramebuffer, "glBindFramebuffer");
  load(gl.FramebufferRenderbuffer, "glFramebufferRenderbuffer");
  load(gl.CheckFramebufferStatus, "glCheckFramebufferStatus");
  load(gl.GenRenderbuffers, "glGenRenderbuffers");
  load(gl.DeleteRenderbuffers, "glDeleteRenderbuffers");
  load(gl.BindRenderbuffer, "glBindRenderbuffer");
  load(gl.RenderbufferStorage, "glRenderbufferStorage");
  load(gl.RenderbufferStorageMultisample, "glRenderbufferStorageMultisample");
  load(gl.BlitFramebuffer, "glBlitFramebuffer");
}

struct Canvas::Impl {
  Font font;  // first: a missing font file fails before any GL work
  std::unique_ptr<GlContext> context;
  GlFunctions gl;
  Mesh mesh;
  Tessellator tessellator{mesh};
  GLuint fbo_ms{0}, rb_ms{0}, fbo{0}, rb{0}, texture{0};
  int samples{1};
  int max_width{0}, max_height{0};
  std::string renderer;
  CanvasTimings timings;

  const std::uint64_t id{g_next_canvas_id++};

  void make_current() {
    if (t_current == id) return;
    context->make_current();
    t_current = id;
  }

  ~Impl() {
    if (!context) return;
    const std::lock_guard<std::mutex> lock(g_gl_calls);
    try {
      make_current();
      if (texture) gl.DeleteTextures(1, &texture);
      const GLuint fbos[] = {fbo_ms, fbo};
      const GLuint rbs[] = {rb_ms, rb};
      gl.DeleteFramebuffers(2, fbos);
      gl.DeleteRenderbuffers(2, rbs);
    } catch (const std::exception&) {
      // The context goes away with its objects anyway.
    }
    context.reset();
    t_current = 0;  // EGL released this thread's current context, whichever canvas it was
  }

  // A framebuffer with one colour renderbuffer; false when incomplete.
  bool make_framebuffer(GLuint& fb, GLuint& rbo, int sample_count) {
    gl.GenFramebuffers(1, &fb);
    gl.GenRenderbuffers(1, &rbo);
    gl.BindRenderbuffer(GL_RENDERBUFFER, rbo);
    if (sample_count > 1) {
      gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, sample_count, GL_RGBA8, max_width,
                                        max_height);
    } else {
      gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, max_width, max_height);
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, fb);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rbo);
    const bool ok = gl.GetError() == GL_NO_ERROR &&
                    gl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    if (!ok) {
      gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
      gl.DeleteFramebuffers(1, &fb);
      gl.DeleteRenderbuffers(1, &rbo);
      fb = rbo = 0;
    }
    return ok;
  }

  void setup() {
    const char* name = reinterpret_cast<const char*>(gl.GetString(GL_RENDERER));
    const char* version = reinterpret_cast<const char*>(gl.GetString(GL_VERSION));
    renderer = std::string(name ? name : "?") + "; " + (version ? version : "?") + "; " +
               to_string(context->backend());
    // eglGetProcAddress returns stubs for any name, so check the version, not the pointers.
    if (gl_major_version(version) < 3)
      throw ContextError("OpenGL 3.0 or newer needed for framebuffer objects, got " + renderer);

    GLint max_rb = 0, max_viewport[2] = {0, 0}, max_samples = 0;
    gl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
    gl.GetIntegerv(GL_MAX_VIEWPORT_DIMS, max_viewport);
    gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
    const int max_w = std::min(max_rb, max_viewport[0]);
    const int max_h = std::min(max_rb, max_viewport[1]);
    if (max_width > max_w || max_height > max_h)
      throw std::invalid_argument(
          "canvas size " + std::to_string(max_width) + "x" + std::to_string(max_height) +
          " exceeds the GL limit " + std::to_string(max_w) + "x" + std::to_string(max_h) +
          " (GL_MAX_RENDERBUFFER_SIZE, GL_MAX_VIEWPORT_DIMS) of " + renderer);

    if (!make_framebuffer(fbo, rb, 1))
      throw ContextError("a " + std::to_string(max_width) + "x" + std::to_string(max_height) +
                         " RGBA8 framebuffer is incomplete on " + renderer);
    samples = std::min(wanted_samples(), static_cast<int>(max_samples));
    if (samples > 1 && !make_framebuffer(fbo_ms, rb_ms, samples)) samples = 1;

    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.GenTextures(1, &texture);
    gl.BindTexture(GL_TEXTURE_2D, texture);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    GlyphAtlas& atlas = font.atlas();
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_ALPHA8, GlyphAtlas::kSize, GlyphAtlas::kSize, 0, GL_ALPHA,
                  GL_UNSIGNED_BYTE, atlas.alpha.data());
    atlas.dirty_y0 = atlas.dirty_y1 = 0;
    // Solid geometry samples the middle of the atlas' opaque corner block.
    mesh.solid_u = mesh.solid_v = 2.0F / GlyphAtlas::kSize;

    // Vertex colour × atlas coverage, blended over what is below; opaque shapes overwrite.
    gl.Enable(GL_TEXTURE_2D);
    gl.TexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_DITHER);
    gl.Enable(GL_MULTISAMPLE);
    gl.EnableClientState(GL_VERTEX_ARRAY);
    gl.EnableClientState(GL_TEXTURE_COORD_ARRAY);
    gl.EnableClientState(GL_COLOR_ARRAY);
    if (const GLenum e = gl.GetError(); e != GL_NO_ERROR)
      throw ContextError("GL error " + hex(e) + " while setting up on " + renderer);
  }

  void tessellate(const Scene& scene) {
    for (int attempt = 0; attempt < 2; ++attempt) {
      mesh.clear();
      bool complete = true;
      for (const Item& item : scene.items) {
        if (tessellator.item(item, scene.view)) continue;
        const Text& text = std::get<Text>(item);
        const Vec2 anchor =
            text.space == Space::world ? scene.view.to_pixel(text.anchor) : text.anchor;
        if (!font.append(text, anchor, mesh)) {
          complete = false;
          break;
        }
      }
      if (complete) return;
    }
    throw std::runtime_error("the scene's text needs more glyphs than one " +
                             std::to_string(GlyphAtlas::kSize) + "² glyph atlas holds");
  }
};

Canvas::Canvas(Backend backend, int max_width, int max_height) : impl_(std::make_unique<Impl>()) {
  if (max_width < 1 || max_height < 1)
    throw std::invalid_argument("canvas size must be positive, got " + std::to_string(max_width) +
                                "x" + std::to_string(max_height));
  impl_->max_width = max_width;
  impl_->max_height = max_height;
  // EGL first: both give the same llvmpipe at the same speed here (BM_CanvasDraw, and the
  // pictures are byte-identical), and OSMesa is deprecated upstream; OSMesa remains for
  // systems without a working libEGL.
  std::vector<Backend> order;
  if (backend == Backend::automatic) {
    order = {Backend::egl, Backend::osmesa};
  } else {
    order = {backend};
  }
  std::string reasons;
  for (const Backend b : order) {
    try {
      const std::lock_guard<std::mutex> lock(g_gl_calls);
      impl_->context = try_backend(b);
      t_current = impl_->id;
      detail::load_gl_functions(*impl_->context, impl_->gl);
      impl_->setup();
      return;
    } catch (const ContextError& e) {
      {
        const std::lock_guard<std::mutex> lock(g_gl_calls);
        impl_->context.reset();
      }
      t_current = 0;  // as in ~Impl: destroying it released this thread's current context
      reasons += std::string(reasons.empty() ? "" : "; ") + to_string(b) + ": " + e.what();
    }
  }
  throw GlUnavailable("no off-screen GL context: " + reasons);
}

Canvas::~Canvas() = default;

void Canvas::draw(const Scene& scene, Image& out) {
  Impl& m = *impl_;
  if (scene.width < 1 || scene.height < 1 || scene.width > m.max_width ||
      scene.height > m.max_height)
    throw std::invalid_argument("scene size " + std::to_string(scene.width) + "x" +
                                std::to_string(scene.height) + " is outside this canvas' 1x1 to " +
                                std::to_string(m.max_width) + "x" + std::to_string(m.max_height));
  const GlFunctions& gl = m.gl;
  const auto t0 = Clock::now();
  m.tessellate(scene);  // CPU only: outside the process-wide GL lock
  const std::lock_guard<std::mutex> lock(g_gl_calls);
  m.make_current();

  GlyphAtlas& atlas = m.font.atlas();
  if (atlas.dirty_y1 > atlas.dirty_y0) {
    gl.TexSubImage2D(
        GL_TEXTURE_2D, 0, 0, atlas.dirty_y0, GlyphAtlas::kSize, atlas.dirty_y1 - atlas.dirty_y0,
        GL_ALPHA, GL_UNSIGNED_BYTE,
        atlas.alpha.data() + static_cast<std::ptrdiff_t>(atlas.dirty_y0) * GlyphAtlas::kSize);
    atlas.dirty_y0 = atlas.dirty_y1 = 0;
  }
  const int w = scene.width, h = scene.height;
  gl.BindFramebuffer(GL_FRAMEBUFFER, m.samples > 1 ? m.fbo_ms : m.fbo);
  gl.Viewport(0, 0, w, h);
  // y = 0 (the image's top row) onto framebuffer row 0, which glReadPixels returns first:
  // rows come back top to bottom with no flip.
  gl.MatrixMode(GL_PROJECTION);
  gl.LoadIdentity();
  gl.Ortho(0.0, w, 0.0, h, -1.0, 1.0);
  gl.MatrixMode(GL_MODELVIEW);
  gl.LoadIdentity();
  const Color bg = scene.background;
  gl.ClearColor(bg.r / 255.0F, bg.g / 255.0F, bg.b / 255.0F, 1.0F);
  gl.Clear(GL_COLOR_BUFFER_BIT);
  if (!m.mesh.vertices.empty()) {
    const Vertex* v = m.mesh.vertices.data();
    gl.VertexPointer(2, GL_FLOAT, sizeof(Vertex), &v->x);
    gl.TexCoordPointer(2, GL_FLOAT, sizeof(Vertex), &v->u);
    gl.ColorPointer(4, GL_UNSIGNED_BYTE, sizeof(Vertex), &v->r);
    gl.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(m.mesh.vertices.size()));
  }
  gl.Finish();
  const auto t1 = Clock::now();

  if (m.samples > 1) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo_ms);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, m.fbo);
    gl.BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  gl.BindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo);
  // RGBA, llvmpipe's own layout: 0.07-0.10 ms for 640x480 against 0.31-0.38 ms for RGB
  // (docs/notes/frames-measurements.md). The PNG encoder drops the 4th byte on its thread.
  out.width = w;
  out.height = h;
  out.channels = 4;
  out.pixels.resize(static_cast<std::size_t>(w) * h * 4);
  gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, out.pixels.data());
  if (const GLenum e = gl.GetError(); e != GL_NO_ERROR)
    throw std::runtime_error("GL error " + hex(e) + " while drawing a " + std::to_string(w) + "x" +
                             std::to_string(h) + " scene on " + m.renderer);
  const auto t2 = Clock::now();
  m.timings.draw += seconds(t0, t1);
  m.timings.readback += seconds(t1, t2);
  ++m.timings.images;
}

const TextMetrics& Canvas::text_metrics() const {
  return impl_->font;
}
const std::string& Canvas::renderer() const {
  return impl_->renderer;
}
Backend Canvas::backend() const {
  return impl_->context->backend();
}
const CanvasTimings& Canvas::timings() const {
  return impl_->timings;
}
int Canvas::samples() const {
  return impl_->samples;
}

}  // namespace skelarm::render
