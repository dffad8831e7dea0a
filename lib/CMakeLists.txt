# The library is split by what it depends on (see README "Architecture"):
#   workspan_core        common/ mesh/ tps/      Eigen (+ Highway, OpenBLAS inside .cpp): what a controller links
#                        mapping/                (mesh/: the mesh type, its check and primitives)
#   workspan_sparse      tps/sparse/             the Wendland fit (CHOLMOD in a plugin loaded
#                                                on first use)
#   workspan_io          io/                     + nlohmann_json (glTF): point and mesh files
#   workspan_geometry    boundary/ landmarks/    + CGAL, Qhull: hulls, alpha shapes, rays
#   workspan_preprocess  preprocess/             down-sampling, outlier removal (PCL's filters
#                                                in a plugin loaded on first use)
#   workspan_demo        demo/                   simulated demonstrations and object workspaces
#   workspan_pipeline    pipeline/               the stages chained: demonstrations -> mapping
#                                                (`workspan map`), presets, reports, export
#   workspan             cli/                    the command line, links all of the above and
#                                                the experiments (experiments/CMakeLists.txt)
# nlohmann_json is header-only and used inside .cpp files only.
workspan_module(workspan_core DIRS common mesh tps mapping
  PUBLIC_DEPS Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# Highway's headers only: the dispatch among its targets is ours (tps/dispatch.h), so that
# libhwy.so, whose static initialiser costs every start of the program about 4 ms, is not linked.
target_include_directories(workspan_core PRIVATE
  $<TARGET_PROPERTY:hwy::hwy,INTERFACE_INCLUDE_DIRECTORIES>)
# OpenBLAS is opened with dlopen by the first dense fit (tps/lapack.h), not linked.
target_compile_definitions(workspan_core PRIVATE WORKSPAN_VERSION="${PROJECT_VERSION}"
                                                 WORKSPAN_OPENBLAS_PATH="${WORKSPAN_OPENBLAS}")

workspan_module(workspan_sparse DIRS tps/sparse
  PUBLIC_DEPS workspan_core
  PRIVATE_DEPS ${CMAKE_DL_LIBS})
# CHOLMOD as a plugin that tps/sparse/wendland_system.cpp loads with dlopen on the first
# Wendland solve, so that CHOLMOD, LAPACK, BLAS, METIS and the Fortran run-time are not bound
# by every run of the program (bench/README.md, "Command line").
if(TARGET workspan_sparse)
  add_library(workspan_cholmod_solver MODULE
              ${PROJECT_SOURCE_DIR}/lib/tps/sparse/cholmod_plugin/cholmod_solver.cpp)
  target_include_directories(workspan_cholmod_solver PRIVATE ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(workspan_cholmod_solver PRIVATE workspan_cholmod Eigen3::Eigen
                                                        workspan_warnings)
  set_target_properties(workspan_cholmod_solver PROPERTIES LIBRARY_OUTPUT_DIRECTORY
                                                           ${PROJECT_BINARY_DIR}/bin)
  target_compile_definitions(workspan_sparse PRIVATE
    WORKSPAN_CHOLMOD_PLUGIN_PATH="$<TARGET_FILE:workspan_cholmod_solver>")
  add_dependencies(workspan_sparse workspan_cholmod_solver)
endif()

# Every point and mesh format is read by workspan's own parsers (no assimp, CGAL or PCL).
workspan_module(workspan_io DIRS io
  PUBLIC_DEPS workspan_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

set(geometry_deps workspan_core)
if(TARGET workspan_io)
  list(APPEND geometry_deps workspan_io)
endif()
workspan_module(workspan_geometry DIRS boundary landmarks mesh/exact
  PUBLIC_DEPS ${geometry_deps}
  PRIVATE_DEPS CGAL::CGAL Qhull::qhull_r)

workspan_module(workspan_preprocess DIRS preprocess
  PUBLIC_DEPS workspan_core)
# PCL's filters (the `pcl` backend) as a plugin that preprocess/pcl_filter.cpp loads with dlopen
# on first use: PCL's filter, search, k-d tree, octree and sample-consensus libraries are then
# not bound by every run of the program (bench/README.md, "Command line").
if(TARGET workspan_preprocess)
  add_library(workspan_pcl_filters MODULE
              ${PROJECT_SOURCE_DIR}/lib/preprocess/pcl_plugin/pcl_filters.cpp)
  target_include_directories(workspan_pcl_filters PRIVATE ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(workspan_pcl_filters PRIVATE workspan_pcl workspan_warnings)
  set_target_properties(workspan_pcl_filters PROPERTIES LIBRARY_OUTPUT_DIRECTORY
                                                        ${PROJECT_BINARY_DIR}/bin)
  target_compile_definitions(workspan_preprocess PRIVATE
    WORKSPAN_PCL_FILTERS_PLUGIN_PATH="$<TARGET_FILE:workspan_pcl_filters>")
  add_dependencies(workspan_preprocess workspan_pcl_filters)
endif()

set(demo_deps workspan_core)
if(TARGET workspan_geometry)
  list(APPEND demo_deps workspan_geometry)
endif()
workspan_module(workspan_demo DIRS demo PUBLIC_DEPS ${demo_deps})

# The pipeline composes every stage, so it needs every stage's module.
if(TARGET workspan_geometry AND TARGET workspan_preprocess AND TARGET workspan_sparse
   AND TARGET workspan_io)
  workspan_module(workspan_pipeline DIRS pipeline
    PUBLIC_DEPS workspan_geometry workspan_preprocess workspan_sparse workspan_io
    PRIVATE_DEPS nlohmann_json::nlohmann_json)
endif()

# Every library module that exists, for the executable, the tests and the benchmarks.
set(WORKSPAN_LIBRARIES "")
foreach(t workspan_core workspan_sparse workspan_io workspan_geometry workspan_preprocess workspan_demo
          workspan_pipeline)
  if(TARGET ${t})
    list(APPEND WORKSPAN_LIBRARIES ${t})
  endif()
endforeach()
set(WORKSPAN_LIBRARIES ${WORKSPAN_LIBRARIES} PARENT_SCOPE)

# The command line: each lib/cli/cmd_*.cpp registers its own subcommand (cli/command.h).
file(GLOB cli_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lib/cli/*.cpp)
add_executable(workspan ${cli_sources})
# One translation unit for the commands: each includes CLI11 2.1, which is header-only and
# compiles its validators and their std::functions again in every file; the 15 files took 114 s
# of CPU one by one and 21 s as one (a scratch timing of this machine's compiler, -O3).
# alloc_count.cpp (the malloc wrappers replay counts with) stays on its own.
set_target_properties(workspan PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
set_source_files_properties(${PROJECT_SOURCE_DIR}/lib/cli/alloc_count.cpp PROPERTIES
                            SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(workspan PRIVATE ${WORKSPAN_LIBRARIES} CLI11::CLI11 nlohmann_json::nlohmann_json
                                       workspan_warnings)
set_target_properties(workspan PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# `workspan replay` counts the heap allocations inside its loop (cli/cmd_replay.cpp): the C
# allocation functions of the executable's own code go through its counting wrappers.
target_link_options(workspan PRIVATE
  "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=posix_memalign,--wrap=aligned_alloc")
