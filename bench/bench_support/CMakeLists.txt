# workspan_bench_support: what the benchmarks share (bench_support/*.h, included as
# "bench_support/..."): timing and percentiles (timing.h), the machine header (machine.h;
# runtime.h, header-only, for benchmarks that link workspan_core), the command line (args.h),
# the peer runner (peer.h: posix_spawn, a pipe, a timeout), what a signal ends (interrupt.h: the
# running peers and the scratch folders), the scipy peer's job and arrays
# (scipy_peer.h), table cells (report.h), the two tables written whole or not at all (tables.h)
# the machine's own stalls under a real-time thread (stalls.h) and how fast it hands out fresh
# memory (first_touch.h).
# It links no workspan library: lib/ only for the header-only common/format.h and quantile.h.
add_library(workspan_bench_support STATIC args.cpp first_touch.cpp interrupt.cpp machine.cpp peer.cpp
                                          scipy_peer.cpp stalls.cpp tables.cpp timing.cpp)
target_include_directories(workspan_bench_support PUBLIC ${PROJECT_SOURCE_DIR}/bench
                                                         ${PROJECT_SOURCE_DIR}/lib)
target_compile_definitions(workspan_bench_support PRIVATE
  WORKSPAN_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  WORKSPAN_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  WORKSPAN_SCIPY_PEER="${PROJECT_SOURCE_DIR}/bench/peers/scipy_rbf.py")
target_link_libraries(workspan_bench_support PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                      PRIVATE workspan_warnings Threads::Threads)

if(WORKSPAN_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
  add_executable(workspan_test_bench_support test_bench_support.cpp)
  target_link_libraries(workspan_test_bench_support PRIVATE workspan_bench_support
                                                             workspan_catch_main workspan_warnings)
  add_test(NAME bench_support COMMAND workspan_test_bench_support)
endif()
