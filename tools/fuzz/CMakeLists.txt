# libFuzzer target of the `--map` column expression parser (cmake/NavgwFuzzing.cmake); its corpus is also
# replayed by cli_log_test.cpp.
navgw_instrument_for_fuzzing(navgw_tools)
navgw_add_fuzzer(fuzz_column_expression SOURCES fuzz_column_expression.cpp LIBS navgw::tools)
