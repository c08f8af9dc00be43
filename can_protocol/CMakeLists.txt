# can_protocol: pure C++ library (no sockets, no Asio, no console output, no Eigen).
add_library(can_protocol
  src/frame_text.cpp
  src/e2e_dbc.cpp
  src/dbc.cpp
  src/dbc_lexer.cpp
  src/dbc_number.cpp
  src/dbc_parser.cpp
  src/dbc_builder.cpp
  src/dbc_lint.cpp
  src/dbc_writer.cpp
  src/candump.cpp
  src/file_input.cpp
  src/e2e.cpp
  src/timing.cpp
  src/bits.cpp
  src/codec.cpp
  src/id_filter.cpp
)
add_library(navgw::can_protocol ALIAS can_protocol)
target_include_directories(can_protocol PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(can_protocol PRIVATE navgw::warnings)

if(NAVGW_BUILD_TESTS)
  navgw_add_gtest(can_protocol_tests
    SOURCES
      tests/frame_text_test.cpp
      tests/dbc_parser_test.cpp
      tests/dbc_errors_test.cpp
      tests/dbc_lint_test.cpp
      tests/dbc_writer_test.cpp
      tests/dbc_numbers_test.cpp
      tests/dbc_fuzz_corpus_test.cpp
      tests/candump_test.cpp
      tests/file_input_test.cpp
      tests/e2e_test.cpp
      tests/timing_test.cpp
      tests/bits_test.cpp
      tests/codec_test.cpp
    LIBS navgw::can_protocol)
endif()

if(NAVGW_BUILD_BENCHMARKS)
  navgw_add_benchmark(can_protocol_bench
    SOURCES
      bench/candump_bench.cpp
    LIBS navgw::can_protocol)
  navgw_add_benchmark(codec_bench
    SOURCES
      bench/codec_bench.cpp
    LIBS navgw::can_protocol)
endif()

if(NAVGW_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
