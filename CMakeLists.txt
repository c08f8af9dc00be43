cmake_minimum_required(VERSION 3.25)
project(navgw VERSION 0.1.0 DESCRIPTION "CAN-bus navigation gateway" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(NAVGW_WERROR "Treat compiler warnings as errors" OFF)
option(NAVGW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(NAVGW_BUILD_TESTS "Build unit and vcan tests" ON)
option(NAVGW_BUILD_BENCHMARKS "Build Google Benchmark programs" ON)
option(NAVGW_BUILD_FUZZERS "Build libFuzzer targets (clang only)" OFF)
# The real and reference data sets (RAV4 log, CAN-logger drives, Groves' profiles) are read in place,
# never copied into the tree. They sit next to the checkout (../shared/data) on our machines; elsewhere
# pass -DNAVGW_SHARED_DATA=DIR or set the environment variable of that name.
if(NOT DEFINED NAVGW_SHARED_DATA)
  set(_navgw_data_candidates "$ENV{NAVGW_SHARED_DATA}" "${CMAKE_SOURCE_DIR}/../shared/data" "/work/shared/data")
  set(_navgw_data "${CMAKE_SOURCE_DIR}/../shared/data")
  foreach(_dir IN LISTS _navgw_data_candidates)
    if(_dir AND EXISTS "${_dir}/comma2k19_rav4/can.log")
      set(_navgw_data "${_dir}")
      break()
    endif()
  endforeach()
endif()
set(NAVGW_SHARED_DATA "${_navgw_data}" CACHE PATH
    "Directory of the shared real/reference data sets (read in place, never copied)")
if(NAVGW_BUILD_TESTS AND NOT EXISTS "${NAVGW_SHARED_DATA}/comma2k19_rav4/can.log")
  message(WARNING "navgw: the shared data sets were not found at '${NAVGW_SHARED_DATA}'; the real-data "
                  "tests will fail (test shared_data.present says why). Pass -DNAVGW_SHARED_DATA=DIR.")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake")
include(NavgwWarnings)
include(NavgwSanitizers)
include(NavgwTesting)
include(NavgwFuzzing)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

if(NAVGW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(NAVGW_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(can_protocol)
add_subdirectory(nav)
add_subdirectory(sim)
add_subdirectory(fusion)
add_subdirectory(gateway)
add_subdirectory(tools)
add_subdirectory(cli)
if(NAVGW_BUILD_TESTS)
  add_subdirectory(vcan_tests)
  # The pure libraries (can_protocol, nav, sim, fusion): no Asio, sockets, logging or console output, and
  # each sees only the modules below it (cmake/CheckPurity.cmake).
  add_test(NAME architecture.pure_libraries
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/CheckPurity.cmake)
  set_tests_properties(architecture.pure_libraries PROPERTIES LABELS unit)
  # Says plainly why the real-data tests fail when the data sets are not where the build looked.
  add_test(NAME shared_data.present COMMAND test -r "${NAVGW_SHARED_DATA}/comma2k19_rav4/can.log"
                                            -a -d "${NAVGW_SHARED_DATA}/groves_profiles"
                                            -a -d "${NAVGW_SHARED_DATA}/css_canmod_gps")
  set_tests_properties(shared_data.present PROPERTIES LABELS unit)
endif()
