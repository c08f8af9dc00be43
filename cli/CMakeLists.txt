# cli: the `navgw` command line — option wiring only; the work is in tools/, sim/ and gateway/.
add_library(navgw_cli
  src/cli_port.cpp
  src/cli_dbc.cpp
  src/cli_ins.cpp
  src/cli_sim.cpp
  src/cli_run.cpp
  src/cli_replay.cpp
  src/cli_log.cpp
  src/cli_latency.cpp
  src/data_files.cpp
)
add_library(navgw::cli ALIAS navgw_cli)
target_include_directories(navgw_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navgw_cli
  PUBLIC navgw::tools navgw::sim navgw::gateway
  PRIVATE navgw::warnings CLI11::CLI11 fmt::fmt)
# shipped_data_file() (cli.hpp): the build tree's binary takes the shipped data files from the source tree.
set_property(SOURCE src/data_files.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             NAVGW_BUILD_BINARY_DIR="$<TARGET_FILE_DIR:navgw>" NAVGW_BUILD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(navgw src/main.cpp)
target_link_libraries(navgw PRIVATE navgw::cli CLI11::CLI11 navgw::warnings)
# Installed by cmake/NavgwInstall.cmake, in the layout shipped_data_file() (cli.hpp) finds the default DBCs
# in: <prefix>/bin, <prefix>/share/navgw/dbc.

if(NAVGW_BUILD_TESTS)
  navgw_add_gtest(cli_tests SOURCES tests/cli_sim_test.cpp tests/cli_commands_test.cpp LIBS navgw::cli navgw::sim navgw::tools)
  add_dependencies(cli_tests navgw)
  target_compile_definitions(cli_tests PRIVATE NAVGW_BINARY="$<TARGET_FILE:navgw>")
  add_test(NAME cli.dbc_decode_cli
           COMMAND ${CMAKE_COMMAND} -DNAVGW=$<TARGET_FILE:navgw> -DDATA=${NAVGW_TESTDATA}
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/dbc_decode_cli -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/dbc_decode_cli.cmake)
  set_tests_properties(cli.dbc_decode_cli PROPERTIES LABELS unit)
endif()
