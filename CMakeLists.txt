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
list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake")
include(NavgwWarnings)
include(NavgwSanitizers)
include(NavgwTesting)
include(NavgwFuzzing)
include(NavgwTestData)
if(NAVGW_BUILD_TESTS OR NAVGW_BUILD_BENCHMARKS)
  navgw_mirror_testdata()
endif()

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
include(NavgwInstall)
if(NAVGW_BUILD_TESTS)
  add_subdirectory(vcan_tests)
  # The pure libraries (can_protocol, nav, sim, fusion): no Asio, sockets, logging or console output, and
  # each sees only the modules below it (cmake/CheckPurity.cmake).
  add_test(NAME architecture.pure_libraries
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/CheckPurity.cmake)
  set_tests_properties(architecture.pure_libraries PROPERTIES LABELS unit)
  # The repository needs nothing outside itself: its HEAD, cloned where no other directory exists, builds
  # and passes the tests that read testdata/ (cmake/SelfContainedClone.cmake). A test that reads testdata/
  # belongs in this list (ctest name regexes; each must select at least one test of the clone).
  set(navgw_real_data_tests
      CandumpRealLogs RealDbc E2eRealData CodecGolden.Rav4 TimeoutMonitor.Rav4 DbcParser.LoadFromPath
      DbcParser.LoadForUse GrovesProfiles PlanarIns.Groves ProfileTrajectory.CarProfile TrajectoryCsvReader.ReadsThe
      PlanarNavigator.Rav4 MergeLogs.MergesTheRav4 TruthComparison.AGrovesProfile InsCliEndToEnd.ReproducesGroves
      DbcDecode.ToyotaChecksums DbcDecode.EveryToyotaChecksum SimCli.GrovesProfile cli.dbc_decode_cli
      IndependentDrive)
  list(JOIN navgw_real_data_tests "|" navgw_real_data_regex)
  add_test(NAME selfcontained.clone_real_data
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DWORK_DIR=${CMAKE_BINARY_DIR}/selfcontained
                   "-DGENERATOR=${CMAKE_GENERATOR}" -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                   "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
                   -DTARGETS=can_protocol_tests,nav_tests,sim_tests,tools_tests,cli_tests,navgw
                   "-DTESTS=${navgw_real_data_regex}" -DJOBS=2 -P ${CMAKE_SOURCE_DIR}/cmake/SelfContainedClone.cmake)
  # Not "unit": it builds a second tree, so the sanitizer pass (ctest -L unit) leaves it to the release pass.
  set_tests_properties(selfcontained.clone_real_data PROPERTIES LABELS selfcontained PROCESSORS 2 TIMEOUT 1800)
  # The installation (cmake/NavgwInstall.cmake): the Debian package unpacked and run, and the libraries used
  # by a project outside the tree. Label "package": they install the whole build, so not in the sanitizer pass.
  add_test(NAME package.deb
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DWORK_DIR=${CMAKE_BINARY_DIR}/package-test
                   -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/packaging/tests/DebPackage.cmake)
  add_test(NAME package.install_consumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                   -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer-test "-DGENERATOR=${CMAKE_GENERATOR}"
                   -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -P ${CMAKE_SOURCE_DIR}/packaging/tests/InstallConsumer.cmake)
  set_tests_properties(package.deb package.install_consumer PROPERTIES LABELS package TIMEOUT 600)
endif()
