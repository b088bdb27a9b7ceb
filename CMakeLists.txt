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
