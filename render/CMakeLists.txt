# skelarm::scene (render/scene/) — plain-data scenes, no GL. Built first and always.
add_subdirectory(scene)

# skelarm::render — off-screen GL canvas (OSMesa and/or EGL surfaceless), font, PNG, run
# rendering, video. Draws the scenes of skelarm::scene.
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)
skelarm_static_or_shared(skelarm_png PNG::PNG libpng16.a libz.a)
# libfreetype.a needs libpng, zlib and Brotli (`pkg-config --static --libs freetype2`).
skelarm_static_or_shared(skelarm_freetype Freetype::Freetype libfreetype.a libpng16.a libz.a
                         libbrotlidec.a libbrotlicommon.a)
find_package(PkgConfig REQUIRED)

# The backends need only the headers at build time: the binary does not link libEGL or
# libOSMesa (which pull in libLLVM, z3, ICU …) but opens them with dlopen when the first canvas
# is made, so a process that draws nothing starts without them (backends/shared_library.hpp).
option(SKELARM_WITH_OSMESA "Build the OSMesa off-screen backend when libosmesa6-dev is present" ON)
option(SKELARM_WITH_EGL "Build the EGL surfaceless backend when libegl-dev is present" ON)
if(SKELARM_WITH_OSMESA)
  pkg_check_modules(OSMESA osmesa)
endif()
if(SKELARM_WITH_EGL)
  pkg_check_modules(EGL egl)
endif()

file(GLOB SKELARM_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT OSMESA_FOUND AND NOT EGL_FOUND)
  # Scenes, plots and PNG still build; the canvas is backends/no_gl_canvas.cpp, which throws
  # GlUnavailable (saying what to install) when a picture is to be drawn.
  message(WARNING "skelarm: no off-screen GL library found (libegl-dev or libosmesa6-dev): "
                  "rendering pictures will fail at run time with GlUnavailable")
  list(REMOVE_ITEM SKELARM_RENDER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/canvas.cpp)
  list(APPEND SKELARM_RENDER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/backends/no_gl_canvas.cpp)
endif()
add_library(skelarm_render STATIC ${SKELARM_RENDER_SOURCES}
                           ${CMAKE_CURRENT_SOURCE_DIR}/backends/shared_library.cpp)
add_library(skelarm::render ALIAS skelarm_render)
skelarm_include_root(skelarm_render . render)
target_link_libraries(skelarm_render PUBLIC skelarm::scene skelarm::engine
                                     PRIVATE skelarm_png skelarm_freetype Threads::Threads ${CMAKE_DL_LIBS})
if(OSMESA_FOUND)
  target_sources(skelarm_render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/backends/osmesa_context.cpp)
  target_include_directories(skelarm_render PRIVATE ${OSMESA_INCLUDE_DIRS})
  target_compile_options(skelarm_render PRIVATE ${OSMESA_CFLAGS_OTHER})
  target_compile_definitions(skelarm_render PRIVATE SKELARM_HAVE_OSMESA=1)
endif()
if(EGL_FOUND)
  target_sources(skelarm_render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/backends/egl_context.cpp)
  target_include_directories(skelarm_render PRIVATE ${EGL_INCLUDE_DIRS})
  target_compile_options(skelarm_render PRIVATE ${EGL_CFLAGS_OTHER})
  target_compile_definitions(skelarm_render PRIVATE SKELARM_HAVE_EGL=1)
endif()
# The font text is drawn with (fonts-dejavu-core); SKELARM_FONT overrides it at run time.
set(SKELARM_FONT_DIR "/usr/share/fonts/truetype/dejavu" CACHE PATH "Folder with DejaVuSans.ttf")
target_compile_definitions(skelarm_render PRIVATE SKELARM_FONT_DIR="${SKELARM_FONT_DIR}")
skelarm_target_defaults(skelarm_render)
set(SKELARM_RENDER_BACKENDS "")
if(OSMESA_FOUND)
  list(APPEND SKELARM_RENDER_BACKENDS osmesa)
endif()
if(EGL_FOUND)
  list(APPEND SKELARM_RENDER_BACKENDS egl)
endif()
if(NOT SKELARM_RENDER_BACKENDS)
  set(SKELARM_RENDER_BACKENDS "none")
endif()
message(STATUS "skelarm render backends: ${SKELARM_RENDER_BACKENDS}")
