# fusion: the navigators — pure (no I/O, no clocks): they turn measurements in SI units into a Solution.
# Dead reckoning, the strapdown and planar Kalman filters, the fallback between them and the delayed
# fusion horizon. The gateway's navigator factory configures them.
add_library(fusion
  src/validity.cpp
  src/vehicle_inputs.cpp
  src/dr_navigator.cpp
  src/ins_navigator.cpp
  src/planar_navigator.cpp
  src/fallback_navigator.cpp
  src/delay_aligner.cpp
)
add_library(navgw::fusion ALIAS fusion)
target_include_directories(fusion PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(fusion PUBLIC navgw::nav PRIVATE navgw::warnings)

if(NAVGW_BUILD_TESTS)
  navgw_add_gtest(fusion_tests
    SOURCES
      tests/delay_aligner_test.cpp
      tests/fallback_navigator_test.cpp
      tests/ins_navigator_test.cpp
      tests/planar_navigator_test.cpp
      tests/validity_test.cpp
      tests/vehicle_inputs_test.cpp
    LIBS navgw::fusion navgw::sim)
endif()
