# libFuzzer targets for the parsers of untrusted files and what follows them (SKELARM_FUZZ=ON,
# clang only):
#   scenario_fuzz   skelarm::io::parse_scenario    (scenario TOML)
#   npz_fuzz        skelarm::io::read_state_log_bytes (.sklog.npz)
#   export_fuzz     a parsed log -> CSV / JSON / .sklog.npz export and export-config's TOML
#   meta_toml_fuzz  skelarm::io::meta_from_toml / meta_to_toml (a log's metadata TOML)
# A separate configuration, e.g. (tests/fuzz/run.sh does this and runs both for a bounded time):
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DSKELARM_FUZZ=ON \
#     -DSKELARM_BUILD_TESTS=OFF -DSKELARM_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SKELARM_FUZZ needs clang's libFuzzer: configure with CC=clang CXX=clang++ "
                      "(found ${CMAKE_CXX_COMPILER_ID})")
endif()
if(SKELARM_SANITIZE)
  message(FATAL_ERROR "SKELARM_FUZZ brings its own sanitizers; leave SKELARM_SANITIZE off")
endif()

# Every UBSan finding aborts (so libFuzzer reports it), and assertions (Eigen's bounds checks
# among them) stay on even in RelWithDebInfo: a failed assertion on some input is a finding.
set(SKELARM_FUZZ_COMMON_FLAGS -fno-sanitize-recover=all -fno-omit-frame-pointer -UNDEBUG)

# The libraries under test get coverage instrumentation and the sanitizers, PRIVATE so neither
# these flags nor the libraries' warnings reach anyone else; whatever links them (the fuzz
# targets, and the skelarm tool, which this configuration also builds) links the sanitizer
# runtimes through the INTERFACE link option.
foreach(lib skelarm_engine skelarm_io)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                        ${SKELARM_FUZZ_COMMON_FLAGS})
  target_link_options(${lib} INTERFACE -fsanitize=address,undefined)
endforeach()

find_package(nlohmann_json 3 REQUIRED)  # the log targets check that the JSON export parses

foreach(target scenario_fuzz npz_fuzz export_fuzz meta_toml_fuzz)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE skelarm::io skelarm::engine nlohmann_json::nlohmann_json)
  skelarm_target_defaults(${target})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined
                                           ${SKELARM_FUZZ_COMMON_FLAGS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

# The seed corpus of npz_fuzz (corpus/npz/) is written by skelarm's own writer:
#   cmake --build build-fuzz --target skelarm_npz_seeds && build-fuzz/tests/fuzz/skelarm_npz_seeds tests/fuzz/corpus/npz
# Same source as npz_fuzz, with a main() instead of the fuzzer entry points.
add_executable(skelarm_npz_seeds EXCLUDE_FROM_ALL npz_fuzz.cpp)
target_compile_definitions(skelarm_npz_seeds PRIVATE SKELARM_NPZ_WRITE_SEEDS)
target_link_libraries(skelarm_npz_seeds PRIVATE skelarm::io skelarm::engine
                                                nlohmann_json::nlohmann_json)
skelarm_target_defaults(skelarm_npz_seeds)
target_compile_options(skelarm_npz_seeds PRIVATE -fsanitize=address,undefined
                                                 ${SKELARM_FUZZ_COMMON_FLAGS})
