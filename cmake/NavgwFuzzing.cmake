# libFuzzer targets (clang only; configured with -DNAVGW_BUILD_FUZZERS=ON). Each module's fuzz/ directory
# holds its targets and their seed/regression corpora (corpus/<name>/, the fuzzer's name without "fuzz_"
# and up to its first '_'); setup.sh runs every target for a bounded time. Run one e.g. with
#   ./fuzz_dbc_parser -max_total_time=60 -dict=can_protocol/fuzz/dbc.dict <build>/corpus-dbc can_protocol/fuzz/corpus/dbc
# (new inputs go to the first, writable directory; a crash input found there is added to the module's
# corpus as a regression case).

# Coverage feedback needs the fuzzed library instrumented too (fuzzer-no-link: no second main()).
function(navgw_instrument_for_fuzzing library)
  target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
endfunction()

function(navgw_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} navgw::warnings)
endfunction()
