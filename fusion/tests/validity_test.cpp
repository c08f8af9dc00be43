#include "navgw/fusion/validity.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace navgw::gw {
namespace {

constexpr std::uint8_t kAll =
    kAttitudeValid | kHeadingValid | kVelocityValid | kPositionValid | kAltitudeValid;

Solution available() {
  Solution s;
  s.mode = NavMode::kDeadReckoning;
  s.valid = kAll | kCalibrationValid;
  s.sigma_north_m = s.sigma_east_m = 3.0;
  s.sigma_down_m = 5.0;
  s.sigma_vn_mps = s.sigma_ve_mps = s.sigma_vd_mps = 0.1;
  s.sigma_roll_rad = s.sigma_pitch_rad = 0.01;
  s.sigma_heading_rad = 0.02;
  return s;
}

TEST(Validity, AnAvailableQuantityIsValidWhileItsAccuracyIsWithinTheLimit) {
  Solution s = available();
  finish_validity(s, ValidityLimits{});
  EXPECT_EQ(s.valid, kAll | kCalibrationValid);
  // GIVEN each accuracy just beyond its limit THEN only its bit goes
  const ValidityLimits l;
  const auto without = [&](auto change, std::uint8_t bit) {
    Solution t = available();
    change(t);
    finish_validity(t, l);
    EXPECT_EQ(t.valid, static_cast<std::uint8_t>((kAll | kCalibrationValid) & ~bit));
  };
  without([&](Solution& t) { t.sigma_north_m = t.sigma_east_m = l.max_position_sigma_m; }, kPositionValid);
  without([&](Solution& t) { t.sigma_down_m = 1.01 * l.max_altitude_sigma_m; }, kAltitudeValid);
  without([&](Solution& t) { t.sigma_vn_mps = t.sigma_ve_mps = l.max_velocity_sigma_mps; }, kVelocityValid);
  without([&](Solution& t) { t.sigma_heading_rad = 1.01 * l.max_heading_sigma_rad; }, kHeadingValid);
  without([&](Solution& t) { t.sigma_pitch_rad = 1.01 * l.max_level_sigma_rad; }, kAttitudeValid);
}

TEST(Validity, NothingIsValidWhileInitialising) {
  Solution s = available();
  s.mode = NavMode::kInitialising;
  finish_validity(s, ValidityLimits{});
  EXPECT_EQ(s.valid, kCalibrationValid);
}

TEST(Validity, ANonFiniteOrImpossibleSolutionIsANumericalFaultWithZeroValues) {
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -2048.4 * 3.14159 / 180.0}) {
    Solution s = available();
    s.lat_rad = bad;
    s.lon_rad = 0.2;
    s.time_faults.gaps = 3;
    finish_validity(s, ValidityLimits{});
    EXPECT_EQ(s.valid, kNumericalFault);
    EXPECT_EQ(s.mode, NavMode::kInvalid);
    EXPECT_EQ(s.lat_rad, 0.0);
    EXPECT_EQ(s.lon_rad, 0.0);
    EXPECT_EQ(s.time_faults.gaps, 3U);  // the status is kept
  }
}

}  // namespace
}  // namespace navgw::gw
