# Tests against the real kernel SocketCAN stack. Each test case runs through vcan_run.sh, which gives it
# vcan0/vcan1 in a network namespace of the host kernel when that has vcan, or inside a User-Mode Linux
# guest otherwise; ctest lists every case with the label "vcan".
set(NAVGW_VCAN_RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/vcan_run.sh)

function(navgw_add_vcan_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main navgw::warnings)
  target_compile_definitions(${name} PRIVATE NAVGW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             NAVGW_SHARED_DATA="${NAVGW_SHARED_DATA}")
  set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR "${NAVGW_VCAN_RUNNER};--timeout;120;--")
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
    PROPERTIES LABELS vcan TIMEOUT 150)
endfunction()

navgw_add_vcan_test(vcan_port_tests SOURCES port_vcan_test.cpp LIBS navgw::gateway)

# The runner itself: a missing kernel is a failure with a clear message, and the guest's exit status comes back.
add_test(NAME vcan.runner_fails_without_kernel
         COMMAND sh -c "NAVGW_VCAN_MODE=uml NAVGW_UML_KERNEL=/nonexistent/linux.uml '${NAVGW_VCAN_RUNNER}' --timeout 20 -- true; echo exit=$?")
set_tests_properties(vcan.runner_fails_without_kernel PROPERTIES LABELS vcan
                     PASS_REGULAR_EXPRESSION "no User-Mode Linux kernel is installed.*exit=3")
add_test(NAME vcan.runner_passes_exit_status
         COMMAND sh -c "'${NAVGW_VCAN_RUNNER}' --timeout 60 -- sh -c 'ip link show vcan1 >/dev/null && exit 7'; test $? -eq 7")
set_tests_properties(vcan.runner_passes_exit_status PROPERTIES LABELS vcan TIMEOUT 90)
