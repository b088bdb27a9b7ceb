cmake_minimum_required(VERSION 3.22)
project(skelarm VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SKELARM_BUILD_TESTS "Build the Catch2 test suite" ON)
option(SKELARM_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(SKELARM_BUILD_NOMALLOC "Build the no-allocation test (the engine again, with EIGEN_RUNTIME_NO_MALLOC)" ON)
option(SKELARM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SKELARM_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)

# Every dependency is a Debian 12 package; nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(Boost 1.74 REQUIRED)          # headers only: Boost.Odeint
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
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

add_subdirectory(engine)
add_subdirectory(render)
add_subdirectory(report)
add_subdirectory(tools)
if(SKELARM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(SKELARM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
