# One Catch2 executable per library, each linking only that library (and what it depends on).
find_package(Catch2 2 REQUIRED)
include(Catch)

# Fixtures of the Python reference implementation live beside the repository. A test whose
# fixture is missing prints "SKIPPED:" and ctest counts it as skipped; CI (CI=true) makes a
# missing fixture folder a failure instead.
set(SKELARM_REFERENCE_DIR "${PROJECT_SOURCE_DIR}/../shared/reference" CACHE PATH
    "Folder with the reference implementation's figures")

# SKELARM_TEST_GLOB narrows the suites to some files while developing (e.g. "ik*").
set(SKELARM_TEST_GLOB "*" CACHE STRING "File-name pattern of the test sources to build")

add_library(skelarm_test_main OBJECT test_main.cpp)
target_link_libraries(skelarm_test_main PUBLIC Catch2::Catch2)
skelarm_target_defaults(skelarm_test_main)

# skelarm_test_suite(NAME FOLDERS folder… LIBS target…): tests/<folder>/*.cpp as one executable.
function(skelarm_test_suite name)
  cmake_parse_arguments(SUITE "" "" "FOLDERS;LIBS" ${ARGN})
  set(sources "")
  foreach(folder ${SUITE_FOLDERS})
    file(GLOB folder_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/${SKELARM_TEST_GLOB}.cpp)
    list(APPEND sources ${folder_sources})
  endforeach()
  if(NOT sources)
    return()
  endif()
  add_executable(skelarm_${name}_tests ${sources})
  target_link_libraries(skelarm_${name}_tests PRIVATE skelarm_test_main ${SUITE_LIBS} Catch2::Catch2)
  target_compile_definitions(skelarm_${name}_tests PRIVATE
    SKELARM_REFERENCE_DIR="${SKELARM_REFERENCE_DIR}"
    SKELARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(skelarm_${name}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  skelarm_target_defaults(skelarm_${name}_tests)
  catch_discover_tests(skelarm_${name}_tests TEST_PREFIX "${name}: "
                       PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
endfunction()

skelarm_test_suite(engine FOLDERS engine/model engine/plan engine/control engine/sim support LIBS skelarm::engine)
# Orocos KDL (liborocos-kdl-dev), when present, for the IK comparison in ik_kdl_test.cpp.
find_package(orocos_kdl QUIET)
# Not in sanitizer builds: Debian's liborocos-kdl was built against Eigen without them, and its
# solver frees under ASan what our inlined Eigen allocated (the Release stage runs the comparison).
if(orocos_kdl_FOUND AND TARGET skelarm_engine_tests AND NOT SKELARM_SANITIZE)
  target_include_directories(skelarm_engine_tests SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(skelarm_engine_tests PRIVATE ${orocos_kdl_LIBRARIES})
  target_compile_definitions(skelarm_engine_tests PRIVATE SKELARM_HAVE_KDL)
endif()
if(NOT SKELARM_ENGINE_ONLY)
  find_package(nlohmann_json 3 REQUIRED)
  skelarm_test_suite(io FOLDERS engine/io LIBS skelarm::io nlohmann_json::nlohmann_json)
  skelarm_test_suite(scene FOLDERS render/scene LIBS skelarm::scene)
  skelarm_test_suite(render FOLDERS render render/backends LIBS skelarm::render skelarm::io nlohmann_json::nlohmann_json)
  skelarm_test_suite(report FOLDERS report LIBS skelarm::report skelarm::io skelarm::render nlohmann_json::nlohmann_json)
  skelarm_test_suite(cli FOLDERS tools LIBS skelarm::io nlohmann_json::nlohmann_json)
  if(TARGET skelarm_cli_tests)
    target_compile_definitions(skelarm_cli_tests PRIVATE SKELARM_BINARY="$<TARGET_FILE:skelarm>")
    if(SKELARM_STATIC_RUNTIME)
      target_compile_definitions(skelarm_cli_tests PRIVATE SKELARM_STATIC_RUNTIME=1)
    endif()
    add_dependencies(skelarm_cli_tests skelarm)
    # The hostile-input suite (every test case tagged [hostile]) as one ctest entry labelled
    # "hostile", so CI runs it as its own stage: ctest -L hostile. Catch2 v2's test discovery
    # cannot turn tags into labels itself. --warn NoTests: a filter that matches nothing fails.
    add_test(NAME "cli:hostile" COMMAND skelarm_cli_tests "[hostile]" --warn NoTests)
    set_tests_properties("cli:hostile" PROPERTIES LABELS hostile SKIP_REGULAR_EXPRESSION "SKIPPED:")
  endif()
endif()

if(SKELARM_BUILD_NOMALLOC)
  # The no-allocation test needs EIGEN_RUNTIME_NO_MALLOC in every translation unit it touches,
  # so it builds the engine sources again into its own executable.
  add_executable(skelarm_nomalloc_tests ${CMAKE_CURRENT_SOURCE_DIR}/nomalloc/nomalloc_test.cpp
                                      ${CMAKE_CURRENT_SOURCE_DIR}/nomalloc/nomalloc_control_test.cpp
                                        ${SKELARM_ENGINE_SOURCES})
  get_target_property(SKELARM_ENGINE_INCLUDE_ROOT skelarm_engine INCLUDE_DIRECTORIES)
  target_include_directories(skelarm_nomalloc_tests PRIVATE ${SKELARM_ENGINE_INCLUDE_ROOT} ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(skelarm_nomalloc_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  # Eigen checks the no-malloc flag with eigen_assert: keep asserts live in every build type.
  target_compile_options(skelarm_nomalloc_tests PRIVATE -UNDEBUG)
  target_link_libraries(skelarm_nomalloc_tests PRIVATE skelarm_test_main Eigen3::Eigen NLopt::nlopt Boost::headers Catch2::Catch2)
  # Route nlopt_optimize through the test's counting wrapper (GNU-style linkers), so that the MPC
  # test can tell NLopt's own allocations from the control step's.
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND NOT APPLE)
    target_link_options(skelarm_nomalloc_tests PRIVATE -Wl,--wrap=nlopt_optimize)
    target_compile_definitions(skelarm_nomalloc_tests PRIVATE SKELARM_WRAP_NLOPT)
  endif()
  skelarm_target_defaults(skelarm_nomalloc_tests)
  catch_discover_tests(skelarm_nomalloc_tests TEST_PREFIX "nomalloc: "
                       PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
endif()

if(SKELARM_BUILD_BENCH AND NOT SKELARM_ENGINE_ONLY)
  add_subdirectory(bench)
endif()
