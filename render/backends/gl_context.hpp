#pragma once
/// @file Internal: an off-screen GL context behind a small interface, and the table of GL
/// functions the canvas calls. libOSMesa exports its own gl* symbols and libglvnd others, so
/// to keep both backends in one binary nothing links libGL/libOpenGL and every GL function is
/// loaded through the backend's GetProcAddress; the backend libraries themselves are opened
/// with dlopen at the first context (shared_library.hpp). <GL/gl.h> is used for types and
/// constants only.

#include <GL/gl.h>
#include <GL/glext.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "render/canvas.hpp"

namespace skelarm::render::detail {

using GlProc = void (*)();

/// An off-screen GL context (no window, no default framebuffer worth drawing into: the canvas
/// renders into framebuffer objects). Destroyed with the object.
class GlContext {
 public:
  virtual ~GlContext() = default;
  /// Make the context current on the calling thread; throws std::runtime_error on failure.
  virtual void make_current() = 0;
  /// The address of a GL entry point, or nullptr.
  virtual GlProc proc(const char* name) const = 0;
  virtual Backend backend() const = 0;
};

/// Why a backend could not create a context (the text goes into GlUnavailable's message).
struct ContextError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

#ifdef SKELARM_HAVE_OSMESA
/// OSMesa (gallium llvmpipe) compatibility-profile context; throws ContextError.
std::unique_ptr<GlContext> make_osmesa_context();
#endif
#ifdef SKELARM_HAVE_EGL
/// EGL on EGL_PLATFORM_SURFACELESS_MESA, desktop OpenGL, no surface; throws ContextError.
std::unique_ptr<GlContext> make_egl_context();
#endif

/// The GL 1.x fixed-function pipeline plus framebuffer objects (GL 3.0 / ARB_framebuffer_object).
struct GlFunctions {
  // clang-format off
  void (APIENTRY* Viewport)(GLint, GLint, GLsizei, GLsizei){};
  void (APIENTRY* ClearColor)(GLclampf, GLclampf, GLclampf, GLclampf){};
  void (APIENTRY* Clear)(GLbitfield){};
  void (APIENTRY* Enable)(GLenum){};
  void (APIENTRY* Disable)(GLenum){};
  void (APIENTRY* BlendFunc)(GLenum, GLenum){};
  void (APIENTRY* MatrixMode)(GLenum){};
  void (APIENTRY* LoadIdentity)(){};
  void (APIENTRY* Ortho)(GLdouble, GLdouble, GLdouble, GLdouble, GLdouble, GLdouble){};
  void (APIENTRY* EnableClientState)(GLenum){};
  void (APIENTRY* VertexPointer)(GLint, GLenum, GLsizei, const void*){};
  void (APIENTRY* TexCoordPointer)(GLint, GLenum, GLsizei, const void*){};
  void (APIENTRY* ColorPointer)(GLint, GLenum, GLsizei, const void*){};
  void (APIENTRY* DrawArrays)(GLenum, GLint, GLsizei){};
  void (APIENTRY* GenTextures)(GLsizei, GLuint*){};
  void (APIENTRY* DeleteTextures)(GLsizei, const GLuint*){};
  void (APIENTRY* BindTexture)(GLenum, GLuint){};
  void (APIENTRY* TexImage2D)(GLenum, GLint, GLint, GLsizei, GLsizei, GLint, GLenum, GLenum, const void*){};
  void (APIENTRY* TexSubImage2D)(GLenum, GLint, GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, const void*){};
  void (APIENTRY* TexParameteri)(GLenum, GLenum, GLint){};
  void (APIENTRY* TexEnvi)(GLenum, GLenum, GLint){};
  void (APIENTRY* PixelStorei)(GLenum, GLint){};
  void (APIENTRY* ReadPixels)(GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void*){};
  void (APIENTRY* Finish)(){};
  void (APIENTRY* GetIntegerv)(GLenum, GLint*){};
  const GLubyte* (APIENTRY* GetString)(GLenum){};
  GLenum (APIENTRY* GetError)(){};
  void (APIENTRY* GenFramebuffers)(GLsizei, GLuint*){};
  void (APIENTRY* DeleteFramebuffers)(GLsizei, const GLuint*){};
  void (APIENTRY* BindFramebuffer)(GLenum, GLuint){};
  void (APIENTRY* FramebufferRenderbuffer)(GLenum, GLenum, GLenum, GLuint){};
  GLenum (APIENTRY* CheckFramebufferStatus)(GLenum){};
  void (APIENTRY* GenRenderbuffers)(GLsizei, GLuint*){};
  void (APIENTRY* DeleteRenderbuffers)(GLsizei, const GLuint*){};
  void (APIENTRY* BindRenderbuffer)(GLenum, GLuint){};
  void (APIENTRY* RenderbufferStorage)(GLenum, GLenum, GLsizei, GLsizei){};
  void (APIENTRY* RenderbufferStorageMultisample)(GLenum, GLsizei, GLenum, GLsizei, GLsizei){};
  void (APIENTRY* BlitFramebuffer)(GLint, GLint, GLint, GLint, GLint, GLint, GLint, GLint, GLbitfield, GLenum){};
  // clang-format on
};

/// Fill `gl` from the context; throws ContextError naming the first missing function.
void load_gl_functions(const GlContext& context, GlFunctions& gl);

}  // namespace skelarm::render::detail
