// EGL backend: Mesa's surfaceless platform (no window system, no device needed: llvmpipe
// without /dev/dri), desktop OpenGL compatibility profile, made current with EGL_NO_SURFACE.
// libEGL is opened at the first context (the headers give only types and constants).

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstring>
#include <string>

#include "render/backends/gl_context.hpp"
#include "render/backends/shared_library.hpp"

namespace skelarm::render::detail {
namespace {

// The EGL 1.4 entry points the context uses, from libEGL.so.1 (libglvnd's dispatcher, which
// finds Mesa through its vendor files).
struct EglApi {
  SharedLibrary library{{"libEGL.so.1"}, "libegl1"};
  decltype(&eglGetError) GetError{};
  decltype(&eglQueryString) QueryString{};
  decltype(&eglGetProcAddress) GetProcAddress{};
  decltype(&eglInitialize) Initialize{};
  decltype(&eglBindAPI) BindAPI{};
  decltype(&eglChooseConfig) ChooseConfig{};
  decltype(&eglCreateContext) CreateContext{};
  decltype(&eglDestroyContext) DestroyContext{};
  decltype(&eglMakeCurrent) MakeCurrent{};
  decltype(&eglGetCurrentContext) GetCurrentContext{};
  decltype(&eglReleaseThread) ReleaseThread{};

  EglApi() {
    library.load(GetError, "eglGetError");
    library.load(QueryString, "eglQueryString");
    library.load(GetProcAddress, "eglGetProcAddress");
    library.load(Initialize, "eglInitialize");
    library.load(BindAPI, "eglBindAPI");
    library.load(ChooseConfig, "eglChooseConfig");
    library.load(CreateContext, "eglCreateContext");
    library.load(DestroyContext, "eglDestroyContext");
    library.load(MakeCurrent, "eglMakeCurrent");
    library.load(GetCurrentContext, "eglGetCurrentContext");
    library.load(ReleaseThread, "eglReleaseThread");
  }
};

// Loaded once per process on first use; a failed load is tried again by the next canvas.
const EglApi& egl() {
  try {
    static const EglApi api;
    return api;
  } catch (const LibraryUnavailable& e) {
    throw ContextError(e.what());
  }
}

std::string egl_error_name(EGLint code) {
  switch (code) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    default:
      return "EGL error " + std::to_string(code);
  }
}

[[noreturn]] void fail(const char* what) {
  throw ContextError(std::string(what) + " failed (" + egl_error_name(egl().GetError()) + ")");
}

bool has_extension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

class EglContext final : public GlContext {
 public:
  EglContext() {
    const char* client = egl().QueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!has_extension(client, "EGL_MESA_platform_surfaceless"))
      throw ContextError("EGL_MESA_platform_surfaceless not supported (client extensions: " +
                         std::string(client && *client ? client : "none") + ")");
    const auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        egl().GetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_display == nullptr) throw ContextError("eglGetPlatformDisplayEXT not found");
    display_ = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY) fail("eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA)");
    // The display is never terminated: EGL displays are per process, and eglTerminate would
    // pull the rug from under every other canvas on it.
    EGLint major = 0, minor = 0;
    if (!egl().Initialize(display_, &major, &minor)) fail("eglInitialize");
    const char* extensions = egl().QueryString(display_, EGL_EXTENSIONS);
    if (!has_extension(extensions, "EGL_KHR_surfaceless_context"))
      throw ContextError("EGL_KHR_surfaceless_context not supported");
    if (!egl().BindAPI(EGL_OPENGL_API)) fail("eglBindAPI(EGL_OPENGL_API)");
    EGLConfig config = EGL_NO_CONFIG_KHR;
    if (!has_extension(extensions, "EGL_KHR_no_config_context")) {
      const EGLint wanted[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
      EGLint count = 0;
      if (!egl().ChooseConfig(display_, wanted, &config, 1, &count) || count < 1)
        fail("eglChooseConfig(EGL_OPENGL_BIT)");
    }
    // No version or profile attributes: Mesa then gives its highest compatibility profile.
    const EGLint attribs[] = {EGL_NONE};
    context_ = egl().CreateContext(display_, config, EGL_NO_CONTEXT, attribs);
    if (context_ == EGL_NO_CONTEXT) fail("eglCreateContext");
    try {
      make_current();
    } catch (...) {
      egl().DestroyContext(display_, context_);
      throw;
    }
  }
  ~EglContext() override {
    if (egl().GetCurrentContext() == context_)
      egl().MakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    egl().DestroyContext(display_, context_);
    // Free this thread's EGL state (current context, bound API) now, while the library is in a
    // known state, rather than in libglvnd's thread-exit destructors beside another thread's
    // live context (a suspect of the intermittent late-batch crash). The canvas forgets which
    // context is current on this thread, so another canvas here makes its own current again.
    egl().ReleaseThread();
  }
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void make_current() override {
    // The bound API is per thread; a canvas may be used on a thread other than its creator's.
    if (!egl().BindAPI(EGL_OPENGL_API)) fail("eglBindAPI(EGL_OPENGL_API)");
    if (!egl().MakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      fail("eglMakeCurrent(EGL_NO_SURFACE)");
  }
  GlProc proc(const char* name) const override {
    return reinterpret_cast<GlProc>(egl().GetProcAddress(name));
  }
  Backend backend() const override { return Backend::egl; }

 private:
  EGLDisplay display_{EGL_NO_DISPLAY};
  EGLContext context_{EGL_NO_CONTEXT};
};

}  // namespace

std::unique_ptr<GlContext> make_egl_context() {
  return std::make_unique<EglContext>();
}

}  // namespace skelarm::render::detail
