# sim: the vehicle simulator — pure (no I/O, no clocks), deterministic from its seed. Trajectories and
# scenarios give the exact truth; the sensor models add the errors of Groves (2013) ch. 4 and 6; the frame
# generator encodes the sensor outputs into the frames of the bus contract through can_protocol.
add_library(sim
  src/trajectory.cpp
  src/scenarios.cpp
  src/sensor_sim.cpp
  src/error_profiles.cpp
  src/frame_generator.cpp
)
add_library(navgw::sim ALIAS sim)
target_include_directories(sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(sim PUBLIC navgw::nav navgw::can_protocol PRIVATE navgw::warnings)

if(NAVGW_BUILD_TESTS)
  navgw_add_gtest(sim_tests
    SOURCES
      tests/trajectory_test.cpp
      tests/sensor_sim_test.cpp
      tests/error_profiles_test.cpp
      tests/frame_generator_test.cpp
      ${PROJECT_SOURCE_DIR}/nav/tests/groves_profile.cpp
    LIBS navgw::sim)
  # The Groves profile reader is the nav tests' helper.
  target_include_directories(sim_tests PRIVATE ${PROJECT_SOURCE_DIR}/nav/tests)
endif()

navgw_add_benchmark(sim_bench SOURCES bench/sim_bench.cpp LIBS navgw::sim)
