# Use ccache when it is installed: a rebuild of the CGAL/PCL translation units then costs nothing.
find_program(WORKSPAN_CCACHE ccache)
if(WORKSPAN_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${WORKSPAN_CCACHE})
  # Share hits between build folders (base_dir) and ignore the folder in debug info.
  set(ENV{CCACHE_BASEDIR} ${CMAKE_SOURCE_DIR})
endif()
