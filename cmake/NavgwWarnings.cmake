# Warning flags as an interface target that every project target links PRIVATE.
add_library(navgw_warnings INTERFACE)
add_library(navgw::warnings ALIAS navgw_warnings)
target_compile_options(navgw_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(NAVGW_WERROR)
  target_compile_options(navgw_warnings INTERFACE -Werror)
endif()
