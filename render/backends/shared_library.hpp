#pragma once
/// @file Internal: a shared library opened at run time (dlopen), so that the GL libraries
/// (libEGL, libOSMesa and, through them, libLLVM) are loaded only when a picture is drawn and
/// a process that draws nothing never maps them. Needs no GL headers.

#include <initializer_list>
#include <stdexcept>
#include <string>

namespace skelarm::render::detail {

/// A library or one of its functions could not be loaded; the message names the library.
struct LibraryUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// An opened shared library. The handle is never closed: Mesa keeps threads and process-wide
/// state (EGL displays) alive until exit, so unloading it under them is not safe.
class SharedLibrary {
 public:
  /// Open the first of `sonames` that loads (RTLD_NOW | RTLD_LOCAL). Throws
  /// LibraryUnavailable "cannot load A or B (the loader's reasons; Debian package P)" when
  /// none does.
  SharedLibrary(std::initializer_list<const char*> sonames, const char* debian_package);

  /// The soname that was loaded, e.g. "libEGL.so.1".
  const std::string& name() const { return name_; }

  /// Point `fn` at the exported function `symbol`; throws LibraryUnavailable
  /// "NAME: SYMBOL not exported" when the library lacks it.
  template <typename Fn>
  void load(Fn& fn, const char* symbol) const {
    fn = reinterpret_cast<Fn>(address(symbol));
  }

 private:
  void* address(const char* symbol) const;

  void* handle_{nullptr};
  std::string name_;
};

}  // namespace skelarm::render::detail
