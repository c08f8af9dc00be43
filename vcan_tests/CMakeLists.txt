# Tests against the real kernel SocketCAN stack. Each test case runs through vcan_run.sh, which gives it
# vcan0/vcan1 in a network namespace of the host kernel when that has vcan, or inside a User-Mode Linux
# guest otherwise; ctest lists every case with the label "vcan".
set(NAVGW_VCAN_RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/vcan_run.sh)

# SERIAL: the cases run alone (RUN_SERIAL), for tests that play traffic in real time and would measure the
# machine's load instead of the gateway if other tests competed for the two cores.
function(navgw_add_vcan_test name)
  cmake_parse_arguments(ARG "SERIAL" "" "SOURCES;LIBS" ${ARGN})
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main navgw::warnings)
  target_compile_definitions(${name} PRIVATE NAVGW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             NAVGW_TESTDATA="${NAVGW_TESTDATA}")
  set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR "${NAVGW_VCAN_RUNNER};--timeout;120;--")
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
    PROPERTIES LABELS vcan TIMEOUT 150 RUN_SERIAL ${serial})
endfunction()

navgw_add_vcan_test(vcan_port_tests SOURCES port_vcan_test.cpp LIBS navgw::gateway)
navgw_add_vcan_test(vcan_gateway_tests SERIAL SOURCES gateway_vcan_test.cpp LIBS navgw::gateway navgw::tools)
target_compile_definitions(vcan_gateway_tests PRIVATE NAVGW_BINARY="$<TARGET_FILE:navgw>")
add_dependencies(vcan_gateway_tests navgw)

# The runner itself: a missing kernel is a failure with a clear message, and the guest's exit status comes back.
add_test(NAME vcan.runner_fails_without_kernel
         COMMAND sh -c "NAVGW_VCAN_MODE=uml NAVGW_UML_KERNEL=/nonexistent/linux.uml '${NAVGW_VCAN_RUNNER}' --timeout 20 -- true; echo exit=$?")
set_tests_properties(vcan.runner_fails_without_kernel PROPERTIES LABELS vcan
                     PASS_REGULAR_EXPRESSION "no User-Mode Linux kernel is installed.*exit=3")
add_test(NAME vcan.runner_passes_exit_status
         COMMAND sh -c "'${NAVGW_VCAN_RUNNER}' --timeout 60 -- sh -c 'ip link show vcan1 >/dev/null && exit 7'; test $? -eq 7")
set_tests_properties(vcan.runner_passes_exit_status PROPERTIES LABELS vcan TIMEOUT 90)
