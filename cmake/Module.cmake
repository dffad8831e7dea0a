# workspan_module(NAME DIRS d1 [d2...] [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One static library built from every .cpp in the named folders under lib/ (a pipeline stage
# each). A module whose folders hold no .cpp yet is simply not created; dependents test
# `if(TARGET ...)`. Public headers are included as "stage/header.h" from lib/.
function(workspan_module NAME)
  cmake_parse_arguments(M "" "" "DIRS;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(sources "")
  foreach(dir IN LISTS M_DIRS)
    file(GLOB found CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lib/${dir}/*.cpp)
    list(APPEND sources ${found})
  endforeach()
  if(NOT sources)
    return()
  endif()
  add_library(${NAME} STATIC ${sources})
  target_include_directories(${NAME} PUBLIC ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(${NAME} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS} workspan_warnings)
  set_target_properties(${NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
