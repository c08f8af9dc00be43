# Warning flags as an interface target that every project target links PRIVATE.
add_library(navgw_warnings INTERFACE)
add_library(navgw::warnings ALIAS navgw_warnings)
target_compile_options(navgw_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
# GCC 12 at -O3 reports -Wrestrict on std::string concatenation inside libstdc++ itself
# (GCC PR105329, fixed in GCC 13); the warning is kept on every other compiler.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(navgw_warnings INTERFACE -Wno-restrict)
endif()
if(NAVGW_WERROR)
  target_compile_options(navgw_warnings INTERFACE -Werror)
endif()
