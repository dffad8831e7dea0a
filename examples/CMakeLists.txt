# Examples that compile with the build. control_loop links workspan_core alone, which proves
# a robot controller needs nothing but Eigen and the standard library to run a mapping.
add_executable(control_loop control_loop.cpp)
target_link_libraries(control_loop PRIVATE workspan_core workspan_warnings)
set_target_properties(control_loop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
