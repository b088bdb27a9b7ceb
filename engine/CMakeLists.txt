# skelarm::engine — pure computation: no files, no TOML/JSON, no GL.
file(GLOB SKELARM_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelarm_engine STATIC ${SKELARM_ENGINE_SOURCES})
add_library(skelarm::engine ALIAS skelarm_engine)
target_include_directories(skelarm_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skelarm_engine PUBLIC Eigen3::Eigen NLopt::nlopt Boost::headers)
skelarm_target_defaults(skelarm_engine)

add_subdirectory(io)
