# The analytic test shapes (support/shapes.h): a fixture of the tests that the tab_boundaries
# experiment and the boundary benchmark also use, so it is built whatever WORKSPAN_BUILD_TESTS
# says. It needs only the core library (the primitives of mesh/primitives.h).
add_library(workspan_test_shapes STATIC shapes.cpp)
target_include_directories(workspan_test_shapes PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(workspan_test_shapes PUBLIC workspan_core PRIVATE workspan_warnings)
