# workspan_bench_spline: fit, evaluation, latency and Jacobian of the spline against VTK's
# vtkThinPlateSplineTransform (linked here only) and scipy's RBFInterpolator
# (bench/peers/scipy_rbf.py, run with /usr/bin/python3).
find_package(VTK COMPONENTS CommonCore CommonTransforms)
if(NOT VTK_FOUND)
  message(STATUS "bench/spline: VTK not found, workspan_bench_spline not built")
  return()
endif()
if(NOT TARGET workspan_sparse)
  return()
endif()
add_executable(workspan_bench_spline main.cpp)
target_link_libraries(workspan_bench_spline PRIVATE workspan_sparse workspan_bench_support
                                                    VTK::CommonCore VTK::CommonTransforms
                                                    nlohmann_json::nlohmann_json workspan_warnings)
set_target_properties(workspan_bench_spline PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                       ${PROJECT_BINARY_DIR}/bin)
if(WORKSPAN_BUILD_TESTS)
  add_test(NAME bench_spline_quick
           COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:workspan_bench_spline>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/quick -P ${CMAKE_CURRENT_SOURCE_DIR}/quick.cmake)
  set_tests_properties(bench_spline_quick PROPERTIES TIMEOUT 300)
endif()
