# Warnings for project code only; third-party headers come in as SYSTEM so they stay quiet.
add_library(workspan_warnings INTERFACE)
target_compile_options(workspan_warnings INTERFACE -Wall -Wextra -Wpedantic -Wnon-virtual-dtor
                                                   -Wno-psabi)
# GCC's -Wshadow=local; clang (the fuzz build) spells it -Wshadow-uncaptured-local.
target_compile_options(workspan_warnings INTERFACE
  $<IF:$<CXX_COMPILER_ID:GNU>,-Wshadow=local,-Wshadow-uncaptured-local>)
# GCC 12 at -O3 reports impossible memcpy overlaps inside std::string concatenation
# (GCC bug 105329): a false positive in the standard library, not in our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(workspan_warnings INTERFACE -Wno-restrict)
endif()
if(WORKSPAN_WERROR)
  target_compile_options(workspan_warnings INTERFACE -Werror)
endif()
