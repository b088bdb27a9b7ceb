cmake_minimum_required(VERSION 3.22)
project(skelarm VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SKELARM_ENGINE_ONLY "Build and test the engine alone (Eigen, NLopt and Boost only)" OFF)
option(SKELARM_BUILD_TESTS "Build the Catch2 test suites" ON)
option(SKELARM_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(SKELARM_BUILD_NOMALLOC "Build the no-allocation test (the engine again, with EIGEN_RUNTIME_NO_MALLOC)" ON)
option(SKELARM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SKELARM_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)

# Every dependency is a Debian 12 package; nothing is downloaded. Each library finds its own;
# the engine needs only these.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(Boost 1.74 REQUIRED)  # headers only: Boost.Odeint
find_package(Threads REQUIRED)

# The skelarm binary links libstdc++, libgcc, libpng, zlib and FreeType (+ Brotli) statically
# (Debian's own .a archives of the same packages): 13 shared objects mapped and relocated at
# every start become 4 (libc, libm, libnlopt, the loader), which halves `skelarm --version`.
# Sanitizer and fuzzing builds keep the shared libraries (their runtimes interpose libstdc++).
option(SKELARM_STATIC_RUNTIME "Link libstdc++, libgcc, libpng, zlib and FreeType into the skelarm binary" ON)
if(SKELARM_SANITIZE OR SKELARM_FUZZ OR NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU"
   OR "${CMAKE_CXX_FLAGS} ${CMAKE_EXE_LINKER_FLAGS}" MATCHES "-fsanitize")
  set(SKELARM_STATIC_RUNTIME OFF)
endif()

# skelarm_static_or_shared(<target> <imported shared target> <archive>…): an interface target
# <target> that links the given Debian .a archives when SKELARM_STATIC_RUNTIME is on and all of
# them are installed, and the shared library's imported target otherwise.
function(skelarm_static_or_shared target shared)
  add_library(${target} INTERFACE)
  set(archives "")
  if(SKELARM_STATIC_RUNTIME)
    foreach(name ${ARGN})
      find_library(SKELARM_ARCHIVE_${name} NAMES ${name} NO_CACHE)
      if(NOT SKELARM_ARCHIVE_${name})
        message(STATUS "skelarm: ${name} not found, ${target} links ${shared}")
        set(archives "")
        break()
      endif()
      list(APPEND archives ${SKELARM_ARCHIVE_${name}})
    endforeach()
  endif()
  if(archives)
    get_target_property(includes ${shared} INTERFACE_INCLUDE_DIRECTORIES)
    target_include_directories(${target} INTERFACE ${includes})
    target_link_libraries(${target} INTERFACE ${archives})
  else()
    target_link_libraries(${target} INTERFACE ${shared})
  endif()
endfunction()

# Warnings and sanitizers apply to our own targets only.
function(skelarm_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(SKELARM_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

# Each library's include root holds only its own headers, so a target can include a header
# of another library only by linking it: skelarm_include_root(target PREFIX folder…) links
# ${build}/include/<target>/<PREFIX>/<folder> to the source folder and exports that root.
function(skelarm_include_root target prefix)
  set(root ${PROJECT_BINARY_DIR}/include/${target})
  file(MAKE_DIRECTORY ${root}/${prefix})
  foreach(folder ${ARGN})
    if(NOT EXISTS ${root}/${prefix}/${folder})
      file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${prefix}/${folder} ${root}/${prefix}/${folder} SYMBOLIC)
    endif()
  endforeach()
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${root}>)
endfunction()

add_subdirectory(engine)
if(NOT SKELARM_ENGINE_ONLY)
  add_subdirectory(engine/io)
  add_subdirectory(render)
  add_subdirectory(report)
  add_subdirectory(tools)
endif()
if(SKELARM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(SKELARM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
