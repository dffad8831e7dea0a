# workspan_bench_replay: `workspan replay` (the 1 kHz control loop over a recording, with the
# clamp) for ten minutes, against issue 14's row: no deadline miss, compute p99.9 under 20 us,
# no heap allocation in the loop.
if(NOT TARGET workspan)
  return()
endif()
add_executable(workspan_bench_replay main.cpp)
# The benchmark runs the program, it links no workspan library (workspan_bench_support links
# none either).
target_link_libraries(workspan_bench_replay PRIVATE workspan_bench_support workspan_warnings)
target_compile_definitions(workspan_bench_replay PRIVATE
  WORKSPAN_EXECUTABLE="$<TARGET_FILE:workspan>")
add_dependencies(workspan_bench_replay workspan)
set_target_properties(workspan_bench_replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                       ${PROJECT_BINARY_DIR}/bin)
if(WORKSPAN_BUILD_TESTS)
  # A smoke run (two seconds of replay): it runs and writes its table (not a speed check).
  set(quick_dir ${CMAKE_CURRENT_BINARY_DIR}/quick)
  add_test(NAME bench_replay_quick
    COMMAND sh -c "rm -rf '${quick_dir}' && mkdir -p '${quick_dir}' && \
'$<TARGET_FILE:workspan_bench_replay>' --quick --out '${quick_dir}' && \
grep -q deadline '${quick_dir}/replay.csv' && grep -q '| compute p99.9' '${quick_dir}/replay.md'")
  set_tests_properties(bench_replay_quick PROPERTIES TIMEOUT 300)
endif()
