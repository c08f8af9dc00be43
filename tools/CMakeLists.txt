# tools: offline work on logs and trajectories — replay and its output files, trajectory I/O, truth
# comparison, summary, plots, evaluation, latency, log tools, column expressions, the offline INS, the
# DBC commands, the simulator's scenario files and the files of a simulated drive — and the SocketCAN
# port tools (listen, send, demo). Errors are reported to the caller; the CLI (cli/) maps them to exit
# codes.
add_library(navgw_tools
  src/column_expression.cpp
  src/dbc_commands.cpp
  src/evaluate.cpp
  src/ins_offline.cpp
  src/latency.cpp
  src/log_tools.cpp
  src/plots.cpp
  src/port_tools.cpp
  src/replay.cpp
  src/replay_files.cpp
  src/scenario_file.cpp
  src/sim_files.cpp
  src/summary.cpp
  src/text_escape.cpp
  src/trajectory_io.cpp
  src/truth_compare.cpp
)
add_library(navgw::tools ALIAS navgw_tools)
target_include_directories(navgw_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navgw_tools
  PUBLIC navgw::gateway navgw::can_protocol navgw::fusion navgw::sim navgw::nav Threads::Threads
  PRIVATE navgw::warnings fmt::fmt)

navgw_add_benchmark(gateway_replay_bench SOURCES bench/replay_bench.cpp LIBS navgw::tools)
if(TARGET gateway_replay_bench)
  target_compile_definitions(gateway_replay_bench
                             PRIVATE NAVGW_BENCH_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/replay_bench.out")
endif()

if(NAVGW_BUILD_TESTS)
  navgw_add_gtest(tools_tests
    SOURCES
      tests/trajectory_io_test.cpp
      tests/truth_compare_test.cpp
      tests/replay_time_gap_test.cpp
      tests/independent_drive_test.cpp
      tests/summary_test.cpp
      tests/plots_test.cpp
      tests/replay_files_test.cpp
      tests/latency_test.cpp
      tests/batch_worker_test.cpp
      tests/cli_dbc_test.cpp
      tests/cli_log_test.cpp
      tests/cli_ins_test.cpp
      tests/cli_outputs_test.cpp
      tests/cli_score_test.cpp
      tests/replay_navigation_test.cpp
    LIBS navgw::tools)
  # The shipped configurations as test inputs (shipped_config.hpp).
  target_include_directories(tools_tests PRIVATE ${PROJECT_SOURCE_DIR}/gateway/tests)
  # End-to-end tests of the command-line contracts run the real binary.
  add_dependencies(tools_tests navgw)
  target_compile_definitions(tools_tests PRIVATE NAVGW_BINARY="$<TARGET_FILE:navgw>")
endif()

if(NAVGW_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
