// OSMesa backend: a compatibility-profile context from Mesa's gallium OSMesa (llvmpipe).
// The canvas draws into framebuffer objects, so the OSMesa colour buffer is a token 16×16.
// libOSMesa is opened at the first context (the header gives only types and constants).

#include <GL/osmesa.h>

#include <cstdint>
#include <vector>

#include "render/backends/gl_context.hpp"
#include "render/backends/shared_library.hpp"

namespace skelarm::render::detail {
namespace {

// The OSMesa entry points the context uses (Mesa's gallium OSMesa has had soname 8 since
// Mesa 10; the unversioned name is the -dev package's link).
struct OsmesaApi {
  SharedLibrary library{{"libOSMesa.so.8", "libOSMesa.so"}, "libosmesa6"};
  decltype(&OSMesaCreateContextAttribs) CreateContextAttribs{};
  decltype(&OSMesaDestroyContext) DestroyContext{};
  decltype(&OSMesaMakeCurrent) MakeCurrent{};
  decltype(&OSMesaGetCurrentContext) GetCurrentContext{};
  decltype(&OSMesaGetProcAddress) GetProcAddress{};

  OsmesaApi() {
    library.load(CreateContextAttribs, "OSMesaCreateContextAttribs");
    library.load(DestroyContext, "OSMesaDestroyContext");
    library.load(MakeCurrent, "OSMesaMakeCurrent");
    library.load(GetCurrentContext, "OSMesaGetCurrentContext");
    library.load(GetProcAddress, "OSMesaGetProcAddress");
  }
};

// Loaded once per process on first use; a failed load is tried again by the next canvas.
const OsmesaApi& osmesa() {
  try {
    static const OsmesaApi api;
    return api;
  } catch (const LibraryUnavailable& e) {
    throw ContextError(e.what());
  }
}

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
    context_ = osmesa().CreateContextAttribs(attribs, nullptr);
    if (context_ == nullptr) throw ContextError("OSMesaCreateContextAttribs failed");
    buffer_.resize(4 * kTokenBufferSize * kTokenBufferSize);
    try {
      make_current();
    } catch (...) {
      osmesa().DestroyContext(context_);
      throw;
    }
  }
  ~OsmesaContext() override {
    if (osmesa().GetCurrentContext() == context_) osmesa().MakeCurrent(nullptr, nullptr, 0, 0, 0);
    osmesa().DestroyContext(context_);
  }
  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;

  void make_current() override {
    if (!osmesa().MakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, kTokenBufferSize,
                              kTokenBufferSize))
      throw ContextError("OSMesaMakeCurrent failed");
  }
  GlProc proc(const char* name) const override {
    return reinterpret_cast<GlProc>(osmesa().GetProcAddress(name));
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
