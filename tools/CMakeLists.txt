file(GLOB SKELARM_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(skelarm ${SKELARM_TOOL_SOURCES})
target_link_libraries(skelarm PRIVATE skelarm::engine skelarm::io CLI11::CLI11)
skelarm_target_defaults(skelarm)
