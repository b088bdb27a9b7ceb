// OSMesa backend: a compatibility-profile context from Mesa's gallium OSMesa (llvmpipe).
// The canvas draws into framebuffer objects, so the OSMesa colour buffer is a token 16×16.

#include <GL/osmesa.h>

#include <cstdint>
#include <vector>

#include "render/backends/gl_context.hpp"

namespace skelarm::render::detail {
namespace {

// OSMesaMakeCurrent needs some buffer; nothing is drawn into it.
constexpr int kTokenBufferSize = 16;

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext() {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           0,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_COMPAT_PROFILE,
                           0};
    context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (context_ == nullptr) throw ContextError("OSMesaCreateContextAttribs failed");
    buffer_.resize(4 * kTokenBufferSize * kTokenBufferSize);
    try {
      make_current();
    } catch (...) {
      OSMesaDestroyContext(context_);
      throw;
    }
  }
  ~OsmesaContext() override {
    if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context_);
  }
  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;

  void make_current() override {
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, kTokenBufferSize,
                           kTokenBufferSize))
      throw ContextError("OSMesaMakeCurrent failed");
  }
  GlProc proc(const char* name) const override {
    return reinterpret_cast<GlProc>(OSMesaGetProcAddress(name));
  }
  Backend backend() const override { return Backend::osmesa; }

 private:
  OSMesaContext context_{nullptr};
  std::vector<std::uint8_t> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> make_osmesa_context() {
  return std::make_unique<OsmesaContext>();
}

}  // namespace skelarm::render::detail
