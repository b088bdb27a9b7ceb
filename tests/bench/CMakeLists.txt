find_package(benchmark REQUIRED)
file(GLOB SKELARM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(skelarm_bench ${SKELARM_BENCH_SOURCES})
target_link_libraries(skelarm_bench PRIVATE skelarm::engine skelarm::io skelarm::render skelarm::report nlohmann_json::nlohmann_json benchmark::benchmark_main)
target_compile_definitions(skelarm_bench PRIVATE SKELARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(skelarm_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
skelarm_target_defaults(skelarm_bench)
# log_bench.cpp compares zlib's methods directly.
target_link_libraries(skelarm_bench PRIVATE skelarm_zlib)
