# Fuzz targets (tests/fuzz/README.md). One source per target defines LLVMFuzzerTestOneInput.
#  - WORKSPAN_FUZZ=ON (clang, build-fuzz/ via `make fuzz`): fuzz_<target>, linked with
#    libFuzzer, ASan and UBSan, into build-fuzz/fuzz/.
#  - otherwise (the normal GCC build): fuzz_replay_<target>, the same source with replay_main.cpp
#    instead of libFuzzer, registered with ctest to replay corpus/<target>/ and
#    crashes/<target>/ so that a fixed crash stays fixed.
set(WORKSPAN_FUZZ_TARGETS csv xyz ply_points pcd ply_mesh off obj stl_ascii stl_binary gltf glb
                          mapping_file mapping_eval filter_spec)
set(fuzz_libs workspan_core workspan_io workspan_preprocess)
foreach(lib IN LISTS fuzz_libs)
  if(NOT TARGET ${lib})
    message(STATUS "fuzz targets skipped: ${lib} is not built")
    return()
  endif()
endforeach()

if(WORKSPAN_FUZZ)
  set(all "")
  foreach(t IN LISTS WORKSPAN_FUZZ_TARGETS)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_libraries(fuzz_${t} PRIVATE ${fuzz_libs})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
    list(APPEND all fuzz_${t})
  endforeach()
  add_custom_target(fuzz_targets DEPENDS ${all})
else()
  foreach(t IN LISTS WORKSPAN_FUZZ_TARGETS)
    add_executable(fuzz_replay_${t} fuzz_${t}.cpp replay_main.cpp)
    target_link_libraries(fuzz_replay_${t} PRIVATE ${fuzz_libs} workspan_warnings)
    set_target_properties(fuzz_replay_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                      ${PROJECT_BINARY_DIR}/fuzz)
    add_test(NAME fuzz_replay_${t}
             COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t}
                     ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${t})
    set_tests_properties(fuzz_replay_${t} PROPERTIES LABELS fuzz TIMEOUT 120)
  endforeach()
endif()
