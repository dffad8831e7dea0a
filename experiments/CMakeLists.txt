# One folder per figure or table (README "Reproduction"). Every experiments/<name>/*.cpp
# registers itself (lib/cli/experiment.h) and is compiled into the workspan executable, so
# `workspan reproduce` runs them all.
file(GLOB experiment_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
if(experiment_sources)
  target_sources(workspan PRIVATE ${experiment_sources})
  target_include_directories(workspan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # tab_boundaries measures the boundary methods on an analytic shape of tests/support/.
  target_link_libraries(workspan PRIVATE workspan_test_shapes)
endif()
