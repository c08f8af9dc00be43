# gateway: the only module with I/O (SocketCAN, event loop, config, CLI). Nothing depends on it.
add_library(navgw_gateway
  src/socketcan_port.cpp
  src/fake_port.cpp
  src/cli_port.cpp
  src/cli_dbc.cpp
  src/cli_ins.cpp
  src/cli_sim.cpp
  src/ins_offline.cpp
  src/dbc_commands.cpp
  src/id_list.cpp
  src/config.cpp
  src/navigator.cpp
  src/delay_aligner.cpp
  src/fallback_navigator.cpp
  src/dr_navigator.cpp
  src/ins_navigator.cpp
  src/planar_navigator.cpp
  src/output.cpp
  src/output_quantities.cpp
  src/solution_decoder.cpp
  src/pipeline.cpp
  src/state_file.cpp
  src/daemon.cpp
  src/cli_run.cpp
  src/replay.cpp
  src/cli_replay.cpp
  src/text_escape.cpp
  src/trajectory_io.cpp
  src/truth_compare.cpp
  src/summary.cpp
  src/plots.cpp
  src/replay_files.cpp
  src/column_expression.cpp
  src/log_tools.cpp
  src/cli_log.cpp
  src/evaluate.cpp
  src/latency.cpp
  src/cli_latency.cpp
)
add_library(navgw::gateway ALIAS navgw_gateway)
target_include_directories(navgw_gateway PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navgw_gateway
  PUBLIC navgw::can_protocol navgw::nav Boost::headers Threads::Threads
  PRIVATE navgw::warnings CLI11::CLI11 fmt::fmt spdlog::spdlog PkgConfig::TOMLPP PkgConfig::SYSTEMD)
# Asio without its deprecated interfaces, so that the code stays valid for newer Boost releases.
target_compile_definitions(navgw_gateway PUBLIC BOOST_ASIO_NO_DEPRECATED)

add_executable(navgw app/main.cpp)
target_link_libraries(navgw PRIVATE navgw::gateway CLI11::CLI11 navgw::warnings)

navgw_add_benchmark(gateway_replay_bench SOURCES bench/replay_bench.cpp LIBS navgw::gateway CLI11::CLI11)
if(TARGET gateway_replay_bench)
  target_compile_definitions(gateway_replay_bench
                             PRIVATE NAVGW_BENCH_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/replay_bench.out")
endif()

if(NAVGW_BUILD_TESTS)
  navgw_add_gtest(gateway_tests
    SOURCES
      tests/cli_ins_test.cpp
      tests/cli_sim_test.cpp
      tests/fake_port_test.cpp
      tests/ins_navigator_test.cpp
      tests/planar_navigator_test.cpp
      tests/state_file_test.cpp
      tests/cli_dbc_test.cpp
      tests/config_test.cpp
      tests/pipeline_test.cpp
      tests/trajectory_io_test.cpp
      tests/truth_compare_test.cpp
      tests/summary_test.cpp
      tests/plots_test.cpp
      tests/cli_log_test.cpp
      tests/replay_files_test.cpp
      tests/solution_decoder_test.cpp
      tests/latency_test.cpp
      tests/batch_worker_test.cpp
      tests/delay_aligner_test.cpp
      tests/fallback_navigator_test.cpp
    LIBS navgw::gateway)
  # End-to-end tests of the command-line contracts run the real binary.
  add_dependencies(gateway_tests navgw)
  target_compile_definitions(gateway_tests PRIVATE NAVGW_BINARY="$<TARGET_FILE:navgw>")
  add_test(NAME gateway.dbc_decode_cli
           COMMAND ${CMAKE_COMMAND} -DNAVGW=$<TARGET_FILE:navgw> -DDATA=${NAVGW_SHARED_DATA}
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/dbc_decode_cli -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/dbc_decode_cli.cmake)
  set_tests_properties(gateway.dbc_decode_cli PROPERTIES LABELS unit)
endif()
