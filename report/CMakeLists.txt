# skelarm::report — metrics, metrics.json, thresholds, junit.xml, report.html, batch index.
# Never calls GL: it embeds the PNG files render/ wrote.
find_package(nlohmann_json 3 REQUIRED)
file(GLOB SKELARM_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(skelarm_report STATIC ${SKELARM_REPORT_SOURCES})
add_library(skelarm::report ALIAS skelarm_report)
skelarm_include_root(skelarm_report . report)
target_link_libraries(skelarm_report PUBLIC skelarm::engine skelarm::io nlohmann_json::nlohmann_json)
skelarm_target_defaults(skelarm_report)
