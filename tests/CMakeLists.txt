find_package(Catch2 2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(Catch)

# Fixtures of the Python reference implementation live beside the repository.
set(SKELARM_REFERENCE_DIR "${PROJECT_SOURCE_DIR}/../shared/reference" CACHE PATH
    "Folder with the reference implementation's figures")

# SKELARM_TEST_GLOB narrows the suite to some files while developing (e.g. "ik*").
set(SKELARM_TEST_GLOB "*" CACHE STRING "File-name pattern of the test sources to build")
file(GLOB SKELARM_TEST_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/engine/${SKELARM_TEST_GLOB}.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/io/${SKELARM_TEST_GLOB}.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/render/${SKELARM_TEST_GLOB}.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/report/${SKELARM_TEST_GLOB}.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/tools/${SKELARM_TEST_GLOB}.cpp)
add_executable(skelarm_tests ${SKELARM_TEST_SOURCES})
target_link_libraries(skelarm_tests PRIVATE skelarm::engine skelarm::io skelarm::render skelarm::report Catch2::Catch2
                                            nlohmann_json::nlohmann_json)
target_compile_definitions(skelarm_tests PRIVATE
  SKELARM_REFERENCE_DIR="${SKELARM_REFERENCE_DIR}"
  SKELARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SKELARM_BINARY="$<TARGET_FILE:skelarm>")
target_include_directories(skelarm_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
skelarm_target_defaults(skelarm_tests)
add_dependencies(skelarm_tests skelarm)
catch_discover_tests(skelarm_tests)

if(SKELARM_BUILD_NOMALLOC)
  get_target_property(SKELARM_ENGINE_SOURCES_FOR_NOMALLOC skelarm_engine SOURCES)
  # The no-allocation test needs EIGEN_RUNTIME_NO_MALLOC in every translation unit it touches,
  # so it builds the engine sources again into its own executable.
  add_executable(skelarm_nomalloc_tests ${CMAKE_CURRENT_SOURCE_DIR}/nomalloc/nomalloc_test.cpp
                                        ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp
                                        ${SKELARM_ENGINE_SOURCES_FOR_NOMALLOC})
  target_include_directories(skelarm_nomalloc_tests PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(skelarm_nomalloc_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  # Eigen checks the no-malloc flag with eigen_assert: keep asserts live in every build type.
  target_compile_options(skelarm_nomalloc_tests PRIVATE -UNDEBUG)
  target_link_libraries(skelarm_nomalloc_tests PRIVATE Eigen3::Eigen NLopt::nlopt Boost::headers Catch2::Catch2)
  skelarm_target_defaults(skelarm_nomalloc_tests)
  catch_discover_tests(skelarm_nomalloc_tests TEST_PREFIX "nomalloc: ")
endif()

if(SKELARM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
