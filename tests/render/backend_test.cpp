// Tests of render/backend.cpp: backend names both ways and which backends a build has. No GL.

#include "render/backend.hpp"

#include <catch2/catch.hpp>
#include <string>

using namespace skelarm::render;

TEST_CASE("backend names parse back to their backend", "[render_core][canvas]") {
  for (const Backend b : {Backend::automatic, Backend::osmesa, Backend::egl})
    CHECK(parse_backend(to_string(b)) == b);
  CHECK(std::string(to_string(Backend::automatic)) == "auto");
  CHECK(parse_backend("egl") == Backend::egl);
  CHECK_THROWS_WITH(parse_backend("opengl"),
                    "unknown GL backend \"opengl\": expected auto, osmesa or egl");
}

TEST_CASE("the automatic backend is available when one backend is built in",
          "[render_core][canvas]") {
  CHECK(backend_available(Backend::automatic) ==
        (backend_available(Backend::osmesa) || backend_available(Backend::egl)));
}
