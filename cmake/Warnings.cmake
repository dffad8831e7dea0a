# Warnings for project code only; third-party headers come in as SYSTEM so they stay quiet.
add_library(workspan_warnings INTERFACE)
target_compile_options(workspan_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local
                                                   -Wnon-virtual-dtor -Wno-psabi)
if(WORKSPAN_WERROR)
  target_compile_options(workspan_warnings INTERFACE -Werror)
endif()
