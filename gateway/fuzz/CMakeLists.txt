# libFuzzer target of the configuration loader (cmake/NavgwFuzzing.cmake); its corpus is also replayed by
# config_test.cpp.
navgw_instrument_for_fuzzing(navgw_gateway)
navgw_add_fuzzer(fuzz_config_loader SOURCES fuzz_config_loader.cpp LIBS navgw::gateway)
