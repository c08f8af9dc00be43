# navgw_add_gtest(<name> SOURCES <files...> LIBS <targets...> [LABELS <labels...>])
# One GoogleTest executable, linked against the libraries it tests (never recompiling their sources),
# its cases discovered at test time so that ctest lists each one. Tests get the test data root
# (NAVGW_TESTDATA, cmake/NavgwTestData.cmake) and the source tree as compile definitions and must write only into the build tree.
function(navgw_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gmock GTest::gtest_main navgw::warnings)
  target_compile_definitions(${name} PRIVATE
    NAVGW_TESTDATA="${NAVGW_TESTDATA}"
    NAVGW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    NAVGW_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/${name}.out")
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 120
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
    PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

# navgw_add_benchmark(<name> SOURCES <files...> LIBS <targets...>)
function(navgw_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT NAVGW_BUILD_BENCHMARKS)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark navgw::warnings)
  target_compile_definitions(${name} PRIVATE NAVGW_TESTDATA="${NAVGW_TESTDATA}"
                                             NAVGW_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()
