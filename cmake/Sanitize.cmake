# Sanitizer and fuzzing builds (tests/fuzz/README.md). Both apply to every target of the build
# folder they are configured in, third-party headers included; neither is on by default.
#
# WORKSPAN_SANITIZE=address,undefined (`make sanitize`, GCC, build-sanitize/) or thread
# (`make tsan`, build-tsan/). UBSan also checks float-to-integer casts (not part of GCC's
# -fsanitize=undefined) and stops at the first report, so a test fails instead of printing.
if(WORKSPAN_SANITIZE)
  set(flags -fsanitize=${WORKSPAN_SANITIZE} -fno-omit-frame-pointer -g)
  if(WORKSPAN_SANITIZE MATCHES "undefined")
    list(APPEND flags -fsanitize=float-cast-overflow -fno-sanitize-recover=all)
  endif()
  add_compile_options(${flags})
  add_link_options(-fsanitize=${WORKSPAN_SANITIZE})
  if(WORKSPAN_SANITIZE MATCHES "undefined")
    add_link_options(-fsanitize=float-cast-overflow)
  endif()
  message(STATUS "workspan: sanitizers ${WORKSPAN_SANITIZE}")
endif()

# WORKSPAN_FUZZ=ON (`make fuzz`, clang-14, build-fuzz/): every object gets libFuzzer's coverage
# instrumentation (-fsanitize=fuzzer-no-link) with ASan and UBSan; tests/fuzz links the
# targets with -fsanitize=fuzzer.
if(WORKSPAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WORKSPAN_FUZZ needs clang (libFuzzer): configure with "
                        "CC=clang-14 CXX=clang++-14 in a build folder of its own (make fuzz)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
