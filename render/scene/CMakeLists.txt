# skelarm::scene — renderer-independent scenes as plain data: colours, items, views, layout,
# tessellation into triangles, line plots, the arm frames, path.png and the run plots.
# Needs no GL, no libpng and no FreeType: text is measured through the TextMetrics interface
# (the canvas passes its FreeType font; tests pass ApproxTextMetrics).
file(GLOB SKELARM_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelarm_scene STATIC ${SKELARM_SCENE_SOURCES})
add_library(skelarm::scene ALIAS skelarm_scene)
skelarm_include_root(skelarm_scene render scene)
target_link_libraries(skelarm_scene PUBLIC skelarm::engine)
skelarm_target_defaults(skelarm_scene)
