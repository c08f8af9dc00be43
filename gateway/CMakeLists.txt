# gateway: the runtime and the only I/O (SocketCAN ports, event loop, configuration, pipeline, outputs,
# state file, daemon). The navigator factory is the only code that turns the configuration into the
# navigators' configurations.
add_library(navgw_gateway
  src/atomic_file.cpp
  src/socketcan_port.cpp
  src/fake_port.cpp
  src/toml_reader.cpp
  src/config.cpp
  src/navigator_factory.cpp
  src/output.cpp
  src/output_link.cpp
  src/output_quantities.cpp
  src/solution_decoder.cpp
  src/pipeline.cpp
  src/state_file.cpp
  src/daemon.cpp
)
add_library(navgw::gateway ALIAS navgw_gateway)
target_include_directories(navgw_gateway PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navgw_gateway
  PUBLIC navgw::can_protocol navgw::fusion Boost::headers Threads::Threads
  PRIVATE navgw::warnings fmt::fmt spdlog::spdlog PkgConfig::TOMLPP PkgConfig::SYSTEMD)
# Asio without its deprecated interfaces, so that the code stays valid for newer Boost releases.
target_compile_definitions(navgw_gateway PUBLIC BOOST_ASIO_NO_DEPRECATED)

if(NAVGW_BUILD_TESTS)
  navgw_add_gtest(gateway_tests
    SOURCES
      tests/atomic_file_test.cpp
      tests/fake_port_test.cpp
      tests/receive_clock_test.cpp
      tests/output_link_test.cpp
      tests/state_file_test.cpp
      tests/toml_reader_test.cpp
      tests/config_test.cpp
      tests/daemon_test.cpp
      tests/pipeline_test.cpp
      tests/solution_decoder_test.cpp
    LIBS navgw::gateway navgw::tools)
endif()

if(NAVGW_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
