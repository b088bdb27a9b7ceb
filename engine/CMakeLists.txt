# skelarm::engine — pure computation in SI units: no files, no TOML/JSON, no GL.
# model (arm, kinematics, dynamics, IK) → plan (references) → control (controllers) → sim.
set(SKELARM_ENGINE_STAGES base model plan control sim)
set(SKELARM_ENGINE_SOURCES "")
foreach(stage ${SKELARM_ENGINE_STAGES})
  file(GLOB stage_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp)
  list(APPEND SKELARM_ENGINE_SOURCES ${stage_sources})
endforeach()
set(SKELARM_ENGINE_SOURCES ${SKELARM_ENGINE_SOURCES} PARENT_SCOPE)
add_library(skelarm_engine STATIC ${SKELARM_ENGINE_SOURCES})
add_library(skelarm::engine ALIAS skelarm_engine)
skelarm_include_root(skelarm_engine engine ${SKELARM_ENGINE_STAGES})
target_link_libraries(skelarm_engine PUBLIC Eigen3::Eigen NLopt::nlopt Boost::headers)
skelarm_target_defaults(skelarm_engine)
