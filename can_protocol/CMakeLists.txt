# can_protocol: pure C++ library (no sockets, no Asio, no console output, no Eigen).
add_library(can_protocol
  src/frame_text.cpp
)
add_library(navgw::can_protocol ALIAS can_protocol)
target_include_directories(can_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(can_protocol PRIVATE navgw::warnings)

if(NAVGW_BUILD_TESTS)
  navgw_add_gtest(can_protocol_tests
    SOURCES
      tests/frame_text_test.cpp
    LIBS navgw::can_protocol)
endif()
