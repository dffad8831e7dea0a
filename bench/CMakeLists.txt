# Each bench/<name>/ with a CMakeLists.txt builds `workspan_bench_<name>` into bin/; every
# benchmark takes `--quick` (a smoke run for the test suite) and `--out DIR` (default
# results/bench) and writes <name>.csv and <name>.md there. `workspan bench` runs them all.
# bench_support/: the library the benchmarks share (workspan_bench_support), included as
# "bench_support/...".
add_subdirectory(bench_support)
file(GLOB bench_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS bench_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt AND NOT dir MATCHES "/bench_support$")
    add_subdirectory(${dir})
  endif()
endforeach()
