# workspan_bench_filters: the outlier filters and voxel down-sampling (this project's fast
# implementation and PCL's) beside Open3D's (bench/peers/open3d_filters.py, /usr/bin/python3)
# on simulated demonstrations of 45,000 and 10^6 samples.
if(NOT TARGET workspan_preprocess OR NOT TARGET workspan_demo OR NOT TARGET workspan_io)
  return()
endif()
add_executable(workspan_bench_filters bench_filters.cpp)
target_link_libraries(workspan_bench_filters PRIVATE ${WORKSPAN_LIBRARIES} workspan_bench_support
                      nlohmann_json::nlohmann_json workspan_warnings)
target_compile_definitions(workspan_bench_filters PRIVATE
  WORKSPAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(workspan_bench_filters PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

if(WORKSPAN_BUILD_TESTS)
  # A smoke run: it runs and writes its table (not a speed check).
  set(quick_dir ${CMAKE_CURRENT_BINARY_DIR}/quick)
  add_test(NAME bench_filters_quick
    COMMAND sh -c "rm -rf '${quick_dir}' && mkdir -p '${quick_dir}' && \
'$<TARGET_FILE:workspan_bench_filters>' --quick --out '${quick_dir}' && \
grep -q statistical '${quick_dir}/filters.csv' && grep -q '| voxel' '${quick_dir}/filters.md'")
endif()
