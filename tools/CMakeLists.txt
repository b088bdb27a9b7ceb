find_package(nlohmann_json 3 REQUIRED)

file(GLOB SKELARM_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(skelarm ${SKELARM_TOOL_SOURCES})
target_link_libraries(skelarm PRIVATE skelarm::engine skelarm::io CLI11::CLI11
                                      nlohmann_json::nlohmann_json)
target_compile_definitions(skelarm PRIVATE SKELARM_VERSION="${PROJECT_VERSION}")
skelarm_target_defaults(skelarm)
