# gateway: the only module with I/O (SocketCAN, event loop, config, CLI). Nothing depends on it.
add_library(navgw_gateway
  src/socketcan_port.cpp
  src/fake_port.cpp
  src/cli_port.cpp
  src/id_list.cpp
)
add_library(navgw::gateway ALIAS navgw_gateway)
target_include_directories(navgw_gateway PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(navgw_gateway
  PUBLIC navgw::can_protocol navgw::nav Boost::headers Threads::Threads
  PRIVATE navgw::warnings CLI11::CLI11 fmt::fmt spdlog::spdlog PkgConfig::TOMLPP PkgConfig::SYSTEMD)
# Asio without its deprecated interfaces, so that the code stays valid for newer Boost releases.
target_compile_definitions(navgw_gateway PUBLIC BOOST_ASIO_NO_DEPRECATED)

add_executable(navgw app/main.cpp)
target_link_libraries(navgw PRIVATE navgw::gateway CLI11::CLI11 navgw::warnings)

if(NAVGW_BUILD_TESTS)
  navgw_add_gtest(gateway_tests
    SOURCES
      tests/fake_port_test.cpp
    LIBS navgw::gateway)
endif()
