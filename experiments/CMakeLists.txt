# The experiments, one folder per figure or table (README "Reproduction"), as their own target:
#   workspan_experiments   experiments/   the registry (experiment.h), the tables (table.h) and
#                                         every experiments/<name>/*.cpp; links the library
# Each experiment registers itself with a static object (experiment.h), so the target is an
# object library: the workspan executable links every one of its object files (a static
# library would drop the ones nothing refers to), and `workspan reproduce` runs them all.
file(GLOB experiment_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(workspan_experiments OBJECT ${experiment_sources})
# Included as "experiments/experiment.h", "experiments/table.h", beside the library's headers.
target_include_directories(workspan_experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(workspan_experiments PUBLIC ${WORKSPAN_LIBRARIES} PRIVATE workspan_warnings)
# tab_boundaries measures the boundary methods on an analytic shape of tests/support/.
target_link_libraries(workspan_experiments PRIVATE workspan_test_shapes)
target_link_libraries(workspan PRIVATE workspan_experiments)
