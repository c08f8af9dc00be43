# libFuzzer targets of the DBC parser and the candump reader (cmake/NavgwFuzzing.cmake); their corpora
# are also replayed by gtests (dbc_fuzz_corpus_test.cpp).
navgw_instrument_for_fuzzing(can_protocol)
navgw_add_fuzzer(fuzz_dbc_parser SOURCES fuzz_dbc_parser.cpp LIBS navgw::can_protocol)
navgw_add_fuzzer(fuzz_candump_reader SOURCES fuzz_candump_reader.cpp LIBS navgw::can_protocol)
