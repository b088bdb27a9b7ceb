# skelarm::io — scenario/robot TOML loading and saving, StateLog files.
file(GLOB SKELARM_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelarm_io STATIC ${SKELARM_IO_SOURCES})
add_library(skelarm::io ALIAS skelarm_io)
# toml++ (Debian's libtomlplusplus-dev) is compiled into skelarm_io from its own header
# (toml_library.cpp defines TOML_IMPLEMENTATION) instead of linking libtomlplusplus.so: the
# shared library would bring the shared libstdc++ into every process.
find_path(SKELARM_TOMLPLUSPLUS_INCLUDE toml++/toml.h REQUIRED)
skelarm_include_root(skelarm_io engine io)
target_include_directories(skelarm_io SYSTEM PRIVATE ${SKELARM_TOMLPLUSPLUS_INCLUDE})
target_compile_definitions(skelarm_io PRIVATE TOML_HEADER_ONLY=0)
# toml++'s own code keeps the settings Debian's libtomlplusplus.so is built with: assertions off
# and no sanitizer instrumentation, also in the sanitizer and fuzzing builds. Instrumented, the
# fuzzers stop inside toml++ 3.3.0 itself (an assumption in parse_key, an unreachable branch in
# is_non_ascii_horizontal_whitespace); see docs/notes/toml-plusplus.md.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/toml_library.cpp PROPERTIES
                            COMPILE_OPTIONS "-fno-sanitize=all")
target_link_libraries(skelarm_io PUBLIC skelarm::engine)
skelarm_target_defaults(skelarm_io)
# .sklog.npz archives are written with zlib (npz_writer.cpp: raw deflate on several threads)
# and read with libzip (statelog_file.cpp). Found through
# pkg-config: Debian 12's libzip CMake config fails unless the zipcmp/zipmerge/ziptool
# packages are installed too. Only its header is used at build time: libzip_loader.cpp opens
# libzip.so.4 at the first archive read, so processes that read none start without it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED libzip>=1.6)  # 1.6: zip_file_set_dostime
target_include_directories(skelarm_io PRIVATE ${LIBZIP_INCLUDE_DIRS})
target_compile_options(skelarm_io PRIVATE ${LIBZIP_CFLAGS_OTHER})
target_link_libraries(skelarm_io PRIVATE ${CMAKE_DL_LIBS})
find_package(ZLIB REQUIRED)
skelarm_static_or_shared(skelarm_zlib ZLIB::ZLIB libz.a)
target_link_libraries(skelarm_io PRIVATE skelarm_zlib Threads::Threads)
