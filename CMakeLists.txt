# workspan: nonlinear workspace mapping for assistive teleoperation.
# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.25)
project(workspan VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WORKSPAN_WERROR "Treat warnings in project code as errors" OFF)
option(WORKSPAN_BUILD_TESTS "Build the Catch2 test binary" ON)
option(WORKSPAN_BUILD_BENCH "Build the benchmarks (bench/)" ON)
# The Python module (python/): built when Python 3 development files and pybind11 are found;
# -DWORKSPAN_PYTHON=ON makes their absence an error, OFF skips the module.
set(WORKSPAN_PYTHON AUTO CACHE STRING "Build the Python module: AUTO, ON or OFF")
# Fuzzing and sanitizer builds (tests/fuzz/README.md; `make fuzz`, `make sanitize`, `make tsan`),
# each in its own build folder; the default build is unchanged by them.
option(WORKSPAN_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only) instead of replays" OFF)
set(WORKSPAN_SANITIZE "" CACHE STRING "Sanitizers for the whole build, e.g. address,undefined or thread")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Ccache)
include(Warnings)
include(Dependencies)
include(Module)
include(Sanitize)

add_subdirectory(lib)
# The tests' analytic shapes, which an experiment and a benchmark use too (tests/support/).
add_subdirectory(tests/support)
if(WORKSPAN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(WORKSPAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NOT WORKSPAN_PYTHON MATCHES "^(OFF|Off|off|FALSE|False|false|NO|no|0)$" AND TARGET workspan_pipeline AND TARGET workspan_demo)
  set(WORKSPAN_PYTHON_REQUESTED ${WORKSPAN_PYTHON})
  add_subdirectory(python)
endif()
if(WORKSPAN_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()
# The experiments that `workspan reproduce` runs, linked into the workspan executable.
add_subdirectory(experiments)
