# ThreadSanitizer build of the tool, used by .ci/tsan-batch.sh as
#   cmake -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread
#         -DCMAKE_PROJECT_INCLUDE=.ci/tsan.cmake ...
# It instruments the code that runs on batch and sweep worker threads and touches state shared
# between jobs: the log writer and output folders (io), the GL canvas, PNG pool and render
# driver (render), and the tool's job code. The engine (per-job objects only), the TOML loaders
# (they run before the pool starts), scene and report keep their Release flags, so their objects
# come out of ccache and the build takes minutes, not an hour. A data race is seen only when both
# sides are instrumented, and a function-local static initialised in uninstrumented code shows as
# a false race (hence run_plots.cpp and html.cpp below). SKELARM_TSAN_ALL=ON instruments everything.
option(SKELARM_TSAN_ALL "instrument every skelarm target, not only the job code" OFF)
function(skelarm_tsan_targets)
  set(opts -fsanitize=thread -O1 -g1 -fno-omit-frame-pointer)
  if(SKELARM_TSAN_ALL)
    foreach(t skelarm_engine skelarm_io skelarm_scene skelarm_render skelarm_report skelarm)
      target_compile_options(${t} PRIVATE ${opts})
    endforeach()
    return()
  endif()
  set(io atomic_file input_file libzip_loader log_export meta_toml npy output_folder printable
         run_record statelog_file work_limits scenario_save)
  foreach(f ${io})
    set_source_files_properties(${CMAKE_SOURCE_DIR}/engine/io/${f}.cpp
                                DIRECTORY ${CMAKE_SOURCE_DIR}/engine/io PROPERTIES COMPILE_OPTIONS "${opts}")
  endforeach()
  set(tools main exit_codes products run_command run_subcommands sweep_command sweep_shard
            batch_thumbnail)
  foreach(f ${tools})
    set_source_files_properties(${CMAKE_SOURCE_DIR}/tools/${f}.cpp
                                DIRECTORY ${CMAKE_SOURCE_DIR}/tools PROPERTIES COMPILE_OPTIONS "${opts}")
  endforeach()
  # Function-local statics read by every job (run_plot_files, list_plots' ranking): instrumented,
  # so that TSan sees their initialisation guard (uninstrumented, the inlined guard check shows
  # as a false race).
  set_source_files_properties(${CMAKE_SOURCE_DIR}/render/scene/run_plots.cpp
                              DIRECTORY ${CMAKE_SOURCE_DIR}/render/scene PROPERTIES COMPILE_OPTIONS "${opts}")
  set_source_files_properties(${CMAKE_SOURCE_DIR}/report/html.cpp
                              DIRECTORY ${CMAKE_SOURCE_DIR}/report PROPERTIES COMPILE_OPTIONS "${opts}")
  target_compile_options(skelarm_render PRIVATE ${opts})
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL skelarm_tsan_targets)
