# Every dependency is a Debian 12 package (scripts/install-deps.sh); nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)
# Google Highway: the spline's hot loops for every x86-64 instruction set, chosen at run time.
find_package(hwy 1.0 REQUIRED)
# LAPACK and BLAS for the dense fit: Debian's OpenBLAS (threaded, run-time CPU dispatch),
# linked by its own name so that the alternatives for libblas.so.3/liblapack.so.3 do not
# matter.
find_library(WORKSPAN_OPENBLAS NAMES openblas
             PATHS /usr/lib/x86_64-linux-gnu/openblas-pthread NO_DEFAULT_PATH)
find_library(WORKSPAN_OPENBLAS NAMES openblas REQUIRED)

# CGAL 5.5 is header-only; GMP/MPFR come through its own config.
find_package(CGAL 5.5 REQUIRED)
find_package(Qhull REQUIRED)
# assimp only for the tests: its exporters write glTF, GLB, STL and OBJ files that
# tests/io/test_mesh_check.cpp reads back (every format is read by workspan's own readers).
if(WORKSPAN_BUILD_TESTS)
  find_package(assimp REQUIRED)
endif()
find_package(PCL 1.13 REQUIRED COMPONENTS common filters kdtree search)

# SuiteSparse 5.x on Debian 12 ships no CMake config: find CHOLMOD by hand.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(workspan_cholmod INTERFACE)
target_include_directories(workspan_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(workspan_cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSE_CONFIG_LIBRARY})

# PCL exports plain variables, and its pcl_* targets carry all of VTK in their link interface
# (whose MPI target does not resolve in a C++-only project). Link the shared libraries of the
# PCL modules we use by path instead: what they need comes with them. Headers are SYSTEM.
# PCL's io library (and the VTK, OpenNI and Boost it brings) is not used: PCD files are read
# and written by io/points.cpp (linked into the program, it made every run start up slower:
# bench/README.md, "Command line").
set(workspan_pcl_libraries "")
foreach(module common filters kdtree search octree sample_consensus)
  find_library(WORKSPAN_PCL_${module} NAMES pcl_${module} REQUIRED)
  list(APPEND workspan_pcl_libraries ${WORKSPAN_PCL_${module}})
endforeach()
add_library(workspan_pcl INTERFACE)
target_include_directories(workspan_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(workspan_pcl INTERFACE ${workspan_pcl_libraries} Boost::system FLANN::FLANN)
target_compile_definitions(workspan_pcl INTERFACE ${PCL_DEFINITIONS})
# Under AddressSanitizer Eigen stops trusting malloc's 16-byte alignment and frees through its
# own header (handmade_aligned_free), while Debian's PCL, built without it, allocated its point
# clouds with plain malloc: the plugins' destructors of PCL's clouds then read before the block
# (a heap-buffer-overflow in `make sanitize`). The plugins' code takes PCL's choice. ASan's
# malloc is 16-byte aligned, the alignment of this build (the x86-64 baseline).
if(WORKSPAN_SANITIZE MATCHES "address" OR WORKSPAN_FUZZ)
  target_compile_definitions(workspan_pcl INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
