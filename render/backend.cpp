// Backend names and which backends this build has (SKELARM_HAVE_* come from render/CMakeLists.txt).

#include "render/backend.hpp"

#include <string>

namespace skelarm::render {

const char* to_string(Backend b) {
  switch (b) {
    case Backend::automatic:
      return "auto";
    case Backend::osmesa:
      return "osmesa";
    case Backend::egl:
      return "egl";
  }
  return "?";
}

Backend parse_backend(std::string_view text) {
  if (text == "auto") return Backend::automatic;
  if (text == "osmesa") return Backend::osmesa;
  if (text == "egl") return Backend::egl;
  throw std::invalid_argument("unknown GL backend \"" + std::string(text) +
                              "\": expected auto, osmesa or egl");
}

bool backend_available(Backend b) {
  switch (b) {
    case Backend::automatic:
      return backend_available(Backend::osmesa) || backend_available(Backend::egl);
#ifdef SKELARM_HAVE_OSMESA
    case Backend::osmesa:
      return true;
#endif
#ifdef SKELARM_HAVE_EGL
    case Backend::egl:
      return true;
#endif
    default:
      return false;
  }
}

}  // namespace skelarm::render
