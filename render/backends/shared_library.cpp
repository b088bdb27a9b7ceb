// Opening the GL libraries at run time (see shared_library.hpp).

#include "render/backends/shared_library.hpp"

#include <dlfcn.h>

namespace skelarm::render::detail {

SharedLibrary::SharedLibrary(std::initializer_list<const char*> sonames,
                             const char* debian_package) {
  std::string tried, reasons;
  for (const char* soname : sonames) {
    handle_ = ::dlopen(soname, RTLD_NOW | RTLD_LOCAL);
    if (handle_ != nullptr) {
      name_ = soname;
      return;
    }
    const char* why = ::dlerror();
    tried += std::string(tried.empty() ? "" : " or ") + soname;
    reasons += std::string(reasons.empty() ? "" : "; ") + (why != nullptr ? why : soname);
  }
  throw LibraryUnavailable("cannot load " + tried + " (" + reasons + "; Debian package " +
                           debian_package + ")");
}

void* SharedLibrary::address(const char* symbol) const {
  ::dlerror();
  void* p = ::dlsym(handle_, symbol);
  if (p == nullptr) throw LibraryUnavailable(name_ + ": " + symbol + " not exported");
  return p;
}

}  // namespace skelarm::render::detail
