# Use ccache when it is installed: a rebuild of the CGAL/PCL translation units then costs
# nothing. base_dir makes the cache shared between clones in different folders (CI builds a
# fresh clone), so it is passed to every compile, not only to CMake's own process. The
# sloppiness lets ccache cache the files compiled with a precompiled header (workspan_tests):
# without it every one of them is "Could not use precompiled header" and compiles again.
find_program(WORKSPAN_CCACHE ccache)
if(WORKSPAN_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=true
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      ${WORKSPAN_CCACHE})
endif()
