# Use ccache when it is installed: a rebuild of the CGAL/PCL translation units then costs
# nothing. base_dir makes the cache shared between clones in different folders (CI builds a
# fresh clone), so it is passed to every compile, not only to CMake's own process.
find_program(WORKSPAN_CCACHE ccache)
if(WORKSPAN_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}
                                  CCACHE_NOHASHDIR=true ${WORKSPAN_CCACHE})
endif()
