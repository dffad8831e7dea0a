# workspan_bench_cli: `workspan tps fit` and `workspan apply` as whole processes against the
# library's own calls in one process (issue 11: the command line must not waste what the
# library gains), and `workspan apply` against scipy's in-process evaluation
# (bench/peers/scipy_rbf.py).
if(NOT TARGET workspan_pipeline)
  return()
endif()
add_executable(workspan_bench_cli main.cpp)
target_link_libraries(workspan_bench_cli PRIVATE ${WORKSPAN_LIBRARIES} workspan_bench_support
                      workspan_warnings)
target_compile_definitions(workspan_bench_cli PRIVATE
  WORKSPAN_EXECUTABLE="$<TARGET_FILE:workspan>")
add_dependencies(workspan_bench_cli workspan)
set_target_properties(workspan_bench_cli PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                    ${PROJECT_BINARY_DIR}/bin)
if(WORKSPAN_BUILD_TESTS)
  add_test(NAME bench_cli_quick COMMAND workspan_bench_cli --quick --out
                                        ${CMAKE_CURRENT_BINARY_DIR}/quick)
  set_tests_properties(bench_cli_quick PROPERTIES TIMEOUT 300)
endif()
