# The Python module `workspan` (pybind11): python/workspan.cpp, tested by python/tests/.
# Debian's interpreter (/usr/bin/python3) is the one with python3-numpy and python3-pytest; a
# pyenv or virtualenv python3 first on PATH would have neither, so it is preferred here unless
# Python3_EXECUTABLE is given.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  if(WORKSPAN_PYTHON_REQUESTED MATCHES "^(ON|On|on|TRUE|True|true|YES|yes|1)$")
    message(FATAL_ERROR "WORKSPAN_PYTHON=ON needs Python 3 (python3-dev) and pybind11 "
                        "(pybind11-dev): scripts/install-deps.sh installs them")
  endif()
  message(STATUS "workspan: Python module not built (python3-dev or pybind11-dev missing)")
  return()
endif()
message(STATUS "workspan: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")

# NO_EXTRAS: no link-time optimisation (the static libraries are not LTO objects; it only
# slowed the link and printed lto-wrapper notes) and no strip.
pybind11_add_module(workspan_python NO_EXTRAS workspan.cpp)
target_link_libraries(workspan_python PRIVATE ${WORKSPAN_LIBRARIES} workspan_warnings)
# The module is imported as `workspan`: build/python/workspan.cpython-*.so.
set_target_properties(workspan_python PROPERTIES OUTPUT_NAME workspan
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)

set(WORKSPAN_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the Python module (relative to the prefix)")
install(TARGETS workspan_python LIBRARY DESTINATION ${WORKSPAN_PYTHON_INSTALL_DIR})
# The plugins (lib/preprocess/pcl_plugin, lib/tps/sparse/cholmod_plugin), looked up beside the
# module that runs a PCL filter or solves a Wendland system.
foreach(plugin workspan_pcl_filters workspan_cholmod_solver)
  if(TARGET ${plugin})
    install(TARGETS ${plugin} LIBRARY DESTINATION ${WORKSPAN_PYTHON_INSTALL_DIR})
  endif()
endforeach()

if(WORKSPAN_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;WORKSPAN_EXE=$<TARGET_FILE:workspan>;WORKSPAN_SOURCE_DIR=${PROJECT_SOURCE_DIR};WORKSPAN_BINARY_DIR=${PROJECT_BINARY_DIR};WORKSPAN_CMAKE=${CMAKE_COMMAND};WORKSPAN_PYTHON_INSTALL_DIR=${WORKSPAN_PYTHON_INSTALL_DIR}"
    TIMEOUT 900)
endif()
