# workspan_bench_boundary: the four boundary methods (and both hull engines) beside Open3D's
# convex hull and alpha shape, on a convex and a C-shaped cloud of 10^4 .. 10^6 samples.
add_executable(workspan_bench_boundary bench_boundary.cpp)
target_link_libraries(workspan_bench_boundary PRIVATE ${WORKSPAN_LIBRARIES} workspan_test_shapes
                      workspan_bench_support nlohmann_json::nlohmann_json workspan_warnings)
target_compile_definitions(workspan_bench_boundary PRIVATE
  WORKSPAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(workspan_bench_boundary PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

if(WORKSPAN_BUILD_TESTS)
  # A smoke run: it runs and writes its table (not a speed check).
  set(quick_dir ${CMAKE_CURRENT_BINARY_DIR}/quick)
  add_test(NAME bench_boundary_quick
    COMMAND sh -c "rm -rf '${quick_dir}' && mkdir -p '${quick_dir}' && \
'$<TARGET_FILE:workspan_bench_boundary>' --quick --out '${quick_dir}' && \
grep -q alpha-wrap '${quick_dir}/boundary.csv' && grep -q '| convex' '${quick_dir}/boundary.md'")
endif()
