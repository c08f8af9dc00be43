// The state file: the last pose and the learned calibration across restarts, with sanity bounds.
#include "navgw/gateway/state_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "navgw/fusion/planar_navigator.hpp"

namespace navgw::gw {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::filesystem::path test_file(const std::string& name) {
  std::filesystem::create_directories(NAVGW_TEST_OUTPUT_DIR);
  return std::filesystem::path(NAVGW_TEST_OUTPUT_DIR) / name;
}

Solution calibrated_solution() {
  Solution s;
  s.mode = NavMode::kDeadReckoning;
  s.filter = FilterKind::kStrapdown;
  s.valid = kPositionValid | kHeadingValid | kCalibrationValid;
  s.lat_rad = 37.72 * kDeg;
  s.lon_rad = -122.47 * kDeg;
  s.h_m = 31.6;
  s.heading_rad = 2.0 * kDeg;
  s.odo_scale_error = 0.0121;
  s.mount_yaw_rad = -0.8 * kDeg;
  s.gyro_bias_x_radps = 0.001 * kDeg;
  s.gyro_bias_y_radps = -0.002 * kDeg;
  s.gyro_bias_z_radps = 0.40 * kDeg;
  return s;
}

TEST(StateFile, TheLearnedCalibrationSurvivesARestart) {
  // GIVEN a solution whose calibration is valid, written at shutdown
  const std::filesystem::path file = test_file("state_calibrated.toml");
  write_state(file, calibrated_solution());
  // WHEN it is read back at the next start
  const std::optional<StoredState> s = read_state(file);
  // THEN pose and calibration come back (to the written precision), without warnings
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->latitude_deg, 37.72, 1e-9);
  EXPECT_NEAR(s->heading_deg, 2.0, 1e-4);
  EXPECT_TRUE(s->warnings.empty());
  ASSERT_TRUE(s->calibration.odo_scale_error.has_value());
  EXPECT_NEAR(*s->calibration.odo_scale_error, 0.0121, 1e-6);
  ASSERT_TRUE(s->calibration.mount_yaw_rad.has_value());
  EXPECT_NEAR(*s->calibration.mount_yaw_rad, -0.8 * kDeg, 1e-6);
  ASSERT_TRUE(s->calibration.gyro_bias_radps.has_value());
  EXPECT_NEAR((*s->calibration.gyro_bias_radps)[2], 0.40 * kDeg, 1e-8);
  EXPECT_NEAR((*s->calibration.gyro_bias_radps)[1], -0.002 * kDeg, 1e-8);
}

TEST(StateFile, DeadReckoningStoresNoCalibration) {
  // GIVEN a calibrated-looking solution published by dead reckoning (its own mode, or behind a filter)
  Solution sol = calibrated_solution();
  sol.filter = FilterKind::kDeadReckoning;
  const std::filesystem::path file = test_file("state_dead_reckoning.toml");
  write_state(file, sol);
  // THEN only the pose is stored: dead reckoning learns no odometer scale or mounting
  const std::optional<StoredState> s = read_state(file);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->latitude_deg, 37.72, 1e-9);
  EXPECT_FALSE(s->calibration.odo_scale_error.has_value());
  EXPECT_FALSE(s->calibration.mount_yaw_rad.has_value());
}

TEST(StateFile, AnUnconvergedCalibrationIsNotStored) {
  // GIVEN a solution without CALIBRATION_VALID
  Solution sol = calibrated_solution();
  sol.valid = kPositionValid | kHeadingValid;
  const std::filesystem::path file = test_file("state_uncalibrated.toml");
  write_state(file, sol);
  // THEN only the pose is stored
  const std::optional<StoredState> s = read_state(file);
  ASSERT_TRUE(s.has_value());
  EXPECT_FALSE(s->calibration.odo_scale_error.has_value());
  EXPECT_FALSE(s->calibration.gyro_bias_radps.has_value());
}

TEST(StateFile, ACalibrationValueOutsideItsBoundIsIgnoredWithAWarningTheRestIsUsed) {
  // GIVEN a state file whose odometer scale error (40 %) is implausible
  const std::filesystem::path file = test_file("state_implausible.toml");
  std::ofstream(file) << "latitude_deg = 37.72\nlongitude_deg = -122.47\nheight_m = 31.6\nheading_deg = 2.0\n"
                         "[calibration]\nodo_scale_error = 0.4\nmount_yaw_deg = -0.8\n"
                         "gyro_bias_dps = [0.0, 0.0, 0.4]\n";
  // WHEN the configuration applies it
  Config config;
  config.init.source = InitSource::kStored;
  config.init.state_file = file;
  const std::vector<std::string> warnings = apply_stored_state(config);
  // THEN the bad value is dropped with a warning naming the file, the key and the bound; the pose and the
  // other calibration values are used
  ASSERT_EQ(warnings.size(), 1U);
  EXPECT_NE(warnings[0].find(file.string()), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("calibration.odo_scale_error"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("[-0.1, 0.1]"), std::string::npos) << warnings[0];
  EXPECT_FALSE(config.init.calibration.odo_scale_error.has_value());
  ASSERT_TRUE(config.init.calibration.gyro_bias_radps.has_value());
  EXPECT_NEAR((*config.init.calibration.gyro_bias_radps)[2], 0.4 * kDeg, 1e-12);
  EXPECT_NEAR(config.init.latitude_deg, 37.72, 1e-12);
}

TEST(StateFile, TheFilterStartsFromTheStoredCalibration) {
  // GIVEN a planar navigator configured with a stored calibration
  PlanarNavigatorConfig config;
  config.common.initial_position = nav::Geodetic{37.72 * kDeg, -122.47 * kDeg, 31.6};
  config.common.initial_heading_rad = 2.0 * kDeg;
  config.common.calibration.odo_scale_error = 0.0121;
  config.common.calibration.gyro_bias_radps = std::array<double, 3>{0.0, 0.0, 0.40 * kDeg};
  PlanarNavigator navigator(config);
  // WHEN its first yaw rate starts the filter
  navigator.update(EscSample{100.0, 0.40 * kDeg, {}, {}});
  Solution s;
  navigator.fill(100.0, s);
  // THEN the published calibration is the stored one before any aiding
  EXPECT_NE(s.mode, NavMode::kInitialising);
  EXPECT_DOUBLE_EQ(s.odo_scale_error, 0.0121);
  EXPECT_DOUBLE_EQ(s.gyro_bias_z_radps, 0.40 * kDeg);
}

}  // namespace
}  // namespace navgw::gw
