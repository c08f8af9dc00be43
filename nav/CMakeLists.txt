# nav: pure navigation library (Eigen only; no I/O, no clocks, deterministic).
add_library(nav
  src/earth.cpp
  src/ekf_models.cpp
  src/ekf_predict.cpp
  src/ekf_state.cpp
  src/ekf_update.cpp
  src/ins.cpp
  src/kinematics.cpp
  src/planar_ekf.cpp
  src/planar_ins.cpp
  src/rotation.cpp
  src/alignment.cpp
  src/baro.cpp
  src/dead_reckoning.cpp
  src/heading.cpp
  src/imu_grades.cpp
  src/imu_model.cpp
  src/magnetometer.cpp
  src/odometry.cpp
  src/odometry_gyro_bias.cpp
  src/sample_interval.cpp
)
add_library(navgw::nav ALIAS nav)
target_include_directories(nav PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(nav PUBLIC Eigen3::Eigen PRIVATE navgw::warnings)

if(NAVGW_BUILD_TESTS)
  navgw_add_gtest(nav_tests
    SOURCES
      tests/earth_test.cpp
      tests/ekf_drive.cpp
      tests/ekf_fault_test.cpp
      tests/ekf_golden_test.cpp
      tests/ekf_jacobian_test.cpp
      tests/ekf_test.cpp
      tests/groves_profile.cpp
      tests/ins_test.cpp
      tests/kinematics_test.cpp
      tests/planar_ekf_test.cpp
      tests/planar_ins_test.cpp
      tests/profile_test.cpp
      tests/rotation_test.cpp
      tests/trajectories.cpp
      tests/alignment_test.cpp
      tests/baro_test.cpp
      tests/dead_reckoning_test.cpp
      tests/heading_test.cpp
      tests/imu_model_test.cpp
      tests/magnetometer_test.cpp
      tests/odometry_test.cpp
      tests/sample_interval_test.cpp
    LIBS navgw::nav navgw::sim)
endif()

navgw_add_benchmark(nav_bench SOURCES bench/ins_bench.cpp LIBS navgw::nav)
navgw_add_benchmark(nav_dr_bench SOURCES bench/dr_bench.cpp LIBS navgw::nav)
navgw_add_benchmark(nav_ekf_bench SOURCES bench/ekf_bench.cpp LIBS navgw::nav)
navgw_add_benchmark(nav_ekf_accuracy SOURCES bench/ekf_accuracy.cpp tests/ekf_drive.cpp LIBS navgw::nav navgw::sim)
