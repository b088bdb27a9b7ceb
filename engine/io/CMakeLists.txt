# skelarm::io — scenario/robot TOML loading and saving, StateLog files.
file(GLOB SKELARM_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelarm_io STATIC ${SKELARM_IO_SOURCES})
add_library(skelarm::io ALIAS skelarm_io)
target_link_libraries(skelarm_io PUBLIC skelarm::engine PRIVATE tomlplusplus::tomlplusplus)
skelarm_target_defaults(skelarm_io)
