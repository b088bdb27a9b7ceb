find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# The default scenario is compiled into the binary so `skelarm` works from any folder.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/reach.toml)
file(READ ${PROJECT_SOURCE_DIR}/scenarios/reach.toml SKELARM_DEFAULT_SCENARIO)
configure_file(default_scenario.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp @ONLY)

# Revision of the source tree for provenance ("unknown" outside a git checkout).
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE SKELARM_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE SKELARM_GIT_RESULT)
if(NOT SKELARM_GIT_RESULT EQUAL 0)
  set(SKELARM_GIT_REVISION "unknown")
endif()

file(GLOB SKELARM_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(skelarm ${SKELARM_TOOL_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp)
target_include_directories(skelarm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(skelarm PRIVATE skelarm::engine skelarm::io skelarm::render skelarm::report CLI11::CLI11
                                      nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(skelarm PRIVATE SKELARM_VERSION="${PROJECT_VERSION}"
                                           SKELARM_GIT_REVISION="${SKELARM_GIT_REVISION}"
                                           SKELARM_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
skelarm_target_defaults(skelarm)
if(SKELARM_STATIC_RUNTIME)
  # libstdc++ and libgcc inside the binary (top-level CMakeLists.txt says why). The GL drivers
  # opened later with dlopen bring their own shared libstdc++; no C++ object crosses to them.
  target_link_options(skelarm PRIVATE -static-libstdc++ -static-libgcc)
endif()
