#pragma once
/// @file The off-screen GL implementations a canvas can use, by name, and the error when none
/// can make a context. Needs no GL headers, so it exists in every build.

#include <stdexcept>
#include <string_view>

namespace skelarm::render {

/// Which off-screen GL implementation to use. `automatic` tries EGL surfaceless then OSMesa
/// (or only what the build has) and takes the first that creates a context.
enum class Backend { automatic, osmesa, egl };
/// "auto", "osmesa", "egl".
const char* to_string(Backend b);
/// "auto", "osmesa", "egl"; throws std::invalid_argument naming the accepted values.
Backend parse_backend(std::string_view text);
/// Backends compiled into this build (`automatic`: at least one).
bool backend_available(Backend b);

/// No GL context could be created (or a backend is not compiled in); the message says which
/// backends were tried and why each failed.
struct GlUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace skelarm::render
