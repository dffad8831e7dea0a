# One Catch2 binary, its files mirroring lib/ (tests/tps/..., tests/boundary/...), each test
# registered with ctest. For quick work on one stage, `workspan_tests_<stage>` (not built by
# default) holds only tests/<stage>/.
find_package(Catch2 2.13 REQUIRED)
include(Catch)

file(GLOB test_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
set(all_test_sources "")
set(stage_dirs "")
foreach(dir IN LISTS test_dirs)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir} AND NOT dir STREQUAL "support" AND NOT dir STREQUAL "fuzz")
    file(GLOB_RECURSE found CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
    if(found)
      list(APPEND all_test_sources ${found})
      list(APPEND stage_dirs ${dir})
      set(sources_${dir} ${found})
    endif()
  endif()
endforeach()

# The test code is compiled at -O1 in Release builds: the library it calls keeps -O3, and
# floating-point results do not depend on the level (no -ffast-math; no FMA at the x86-64
# baseline), so only the tests' own loops run slower while their files compile in about a
# fifth less time (per-file user time, all test files: 252 s at -O3, 205 s at -O1).
add_library(workspan_test_flags INTERFACE)
target_compile_options(workspan_test_flags INTERFACE $<$<CONFIG:Release>:-O1>)

# Catch2's main, compiled once for every test binary (tests/, bench/bench_support/): the
# linker takes main() from the archive.
add_library(workspan_catch_main STATIC main.cpp)
target_link_libraries(workspan_catch_main PUBLIC Catch2::Catch2 PRIVATE workspan_test_flags)
add_library(workspan_test_support OBJECT support/support.cpp support/voxel_shapes.cpp)
# Highway's library in the tests only: tests/tps/test_simd.cpp checks that the program's own
# CPU detection (tps/simd.cpp) finds the targets hwy::SupportedTargets() finds.
target_link_libraries(workspan_test_support PUBLIC hwy::hwy)
target_link_libraries(workspan_test_support PUBLIC workspan_catch_main ${WORKSPAN_LIBRARIES}
                      workspan_test_shapes workspan_warnings workspan_test_flags)
target_include_directories(workspan_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# VTK's vtkThinPlateSplineTransform is the reference the spline is checked against
# (tests/tps/test_vtk_agreement.cpp). Tests only: VTK must never enter lib/.
find_package(VTK COMPONENTS CommonCore CommonTransforms QUIET)
if(VTK_FOUND)
  target_link_libraries(workspan_test_support PUBLIC VTK::CommonCore VTK::CommonTransforms)
  target_compile_definitions(workspan_test_support PUBLIC WORKSPAN_HAVE_VTK=1)
endif()
target_compile_definitions(workspan_test_support PUBLIC
  WORKSPAN_EXE="$<TARGET_FILE:workspan>"
  WORKSPAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WORKSPAN_BINARY_DIR="${PROJECT_BINARY_DIR}")

add_executable(workspan_tests ${all_test_sources})
# Tests that a sanitizer build cannot run as written (they WARN and return there): an
# address-space or stack limit that ASan's shadow memory and frames exceed, and the benchmark
# programs, which `make sanitize` does not build. Per file, so no other test object changes.
if(WORKSPAN_SANITIZE MATCHES "address")
  set_property(SOURCE cli/test_cli_hostile3.cpp cli/test_cli_hostile9.cpp APPEND
               PROPERTY COMPILE_DEFINITIONS WORKSPAN_TESTS_ASAN=1)
endif()
if(NOT WORKSPAN_BUILD_BENCH)
  set_property(SOURCE cli/test_cli_hostile10.cpp APPEND
               PROPERTY COMPILE_DEFINITIONS WORKSPAN_TESTS_NO_BENCH=1)
endif()
# assimp's exporters write the glTF, GLB and STL files tests/io/test_mesh_check.cpp reads back:
# only the binaries that compile that file link it (this one and workspan_tests_io).
target_link_libraries(workspan_tests PRIVATE workspan_test_support assimp::assimp)
# No precompiled header: it saved about a second a test file, but GCC writes the folder into
# the .gch, so in a fresh clone in another folder (CI) ccache missed every test file.
add_dependencies(workspan_tests workspan)
catch_discover_tests(workspan_tests DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

foreach(dir IN LISTS stage_dirs)
  add_executable(workspan_tests_${dir} EXCLUDE_FROM_ALL ${sources_${dir}})
  target_link_libraries(workspan_tests_${dir} PRIVATE workspan_test_support)
  if(dir STREQUAL "io")
    target_link_libraries(workspan_tests_${dir} PRIVATE assimp::assimp)
  endif()
endforeach()

# make tsan (WORKSPAN_SANITIZE=thread): the tests of the stages with threaded code -- the batch
# evaluators of tps/ and mapping/ (common/parallel.h), the sparse Wendland evaluator, the k-d
# tree queries of preprocess/ -- in one binary linked only with the modules they use, so the
# ThreadSanitizer build compiles no CGAL geometry. Not built by default. The landmark
# directions these tests take (landmarks/ray_sets.cpp: Eigen only) are in workspan_geometry,
# with the CGAL code: that one source is compiled in instead of linking the module.
if(WORKSPAN_SANITIZE MATCHES "thread" AND TARGET workspan_sparse AND TARGET workspan_io
   AND TARGET workspan_preprocess)
  file(GLOB tsan_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tps/*.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/tps_sparse/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/mapping/*.cpp)
  add_executable(workspan_tests_threads EXCLUDE_FROM_ALL main.cpp support/support.cpp
                 ${tsan_sources} ${CMAKE_CURRENT_SOURCE_DIR}/preprocess/test_filters.cpp
                 ${PROJECT_SOURCE_DIR}/lib/landmarks/ray_sets.cpp)
  target_include_directories(workspan_tests_threads PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # hwy: tps/test_simd.cpp compares the CPU detection with hwy::SupportedTargets(), as
  # workspan_test_support links it for the other test binaries (without it the link failed).
  target_link_libraries(workspan_tests_threads PRIVATE Catch2::Catch2 workspan_core workspan_sparse
                        workspan_io workspan_preprocess workspan_warnings hwy::hwy)
  target_compile_definitions(workspan_tests_threads PRIVATE
    WORKSPAN_EXE="$<TARGET_FILE:workspan>"
    WORKSPAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    WORKSPAN_BINARY_DIR="${PROJECT_BINARY_DIR}")
endif()

# The fuzz targets' replays of their corpus and crash reproducers (tests/fuzz/README.md); a
# WORKSPAN_FUZZ build adds the libFuzzer targets from the top level instead.
if(NOT WORKSPAN_FUZZ)
  add_subdirectory(fuzz)
endif()
