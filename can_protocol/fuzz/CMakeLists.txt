# libFuzzer targets (clang only; configured with -DNAVGW_BUILD_FUZZERS=ON). Each target links the
# library it fuzzes; its seed/regression corpus lives in corpus/<name>/ and is also replayed by a gtest.
# Run e.g. (new inputs go to the first, writable directory; a crash input found there is added to
# corpus/<name>/ as a regression case):
#   ./fuzz_dbc_parser -max_total_time=60 -dict=can_protocol/fuzz/dbc.dict <build>/corpus-dbc can_protocol/fuzz/corpus/dbc
# Coverage feedback needs the fuzzed library instrumented too (fuzzer-no-link: no second main()).
target_compile_options(can_protocol PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)

function(navgw_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} navgw::warnings)
endfunction()

navgw_add_fuzzer(fuzz_dbc_parser SOURCES fuzz_dbc_parser.cpp LIBS navgw::can_protocol)
navgw_add_fuzzer(fuzz_candump_reader SOURCES fuzz_candump_reader.cpp LIBS navgw::can_protocol)
