// The vehicle inputs every navigator shares (vehicle_inputs.hpp), alone and through each navigator.
#include "navgw/fusion/vehicle_inputs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "navgw/fusion/dr_navigator.hpp"
#include "navgw/fusion/ins_navigator.hpp"
#include "navgw/fusion/planar_navigator.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;

constexpr double kTicksPerRevolution = 48.0;
constexpr double kRadiusM = 0.31;
constexpr std::uint32_t kTicksPerSample = 10;  // every 20 ms: 0.405 m, 20.3 m/s

// Tick counters (magnitudes whose sign the gear gives) on the rear wheels' ABS rings.
nav::OdometryConfig tick_odometer() {
  nav::OdometryConfig o;
  o.input = nav::WheelInputKind::kTickCounter;
  o.sign = nav::SpeedSign::kMagnitudeWithGear;
  o.ticks.ticks_per_revolution = kTicksPerRevolution;
  o.ticks.width_bits = 16;
  for (nav::WheelCalibration& w : o.wheels)
    w.radius_m = kRadiusM;
  return o;
}

WheelSample ticks_at(int k, bool backwards) {
  WheelSample w;
  w.t_s = 0.02 * k;
  w.valid = {true, true, true, true};
  for (std::size_t i = 0; i < nav::kWheelCount; ++i) {
    w.ticks[i] = static_cast<std::uint32_t>(k) * kTicksPerSample;
    w.backwards[i] = backwards;
  }
  return w;
}

TEST(VehicleInputs, ATickCounterDirectionSignalMeansReverse) {
  // GIVEN tick counters and the gear in drive
  VehicleInputs inputs(tick_odometer());
  inputs.on(GearSample{0.0, nav::Gear::kDrive});
  // WHEN the wheels' direction signals say backwards, THEN the odometer is told the vehicle reverses
  EXPECT_EQ(inputs.odometry_input(ticks_at(1, true)).gear, nav::Gear::kReverse);
  // AND forwards it keeps the gear
  EXPECT_EQ(inputs.odometry_input(ticks_at(1, false)).gear, nav::Gear::kDrive);
}

TEST(VehicleInputs, ASpeedInputDirectionSignalNegatesThatWheelOnly) {
  // GIVEN linear wheel speeds in m/s and one wheel's direction signal saying backwards
  VehicleInputs inputs(nav::OdometryConfig{});
  inputs.on(SteeringSample{0.0, 2.0 * kDegToRad});
  WheelSample w;
  w.t_s = 0.02;
  w.speed = {3.0, 3.0, 3.0, 3.0};
  w.backwards[2] = true;
  // THEN that wheel's speed is negated, the gear is not touched, the steering angle is passed on
  const nav::OdometryInput in = inputs.odometry_input(w);
  EXPECT_EQ(in.wheel_speed[2], -3.0);
  EXPECT_EQ(in.wheel_speed[3], 3.0);
  EXPECT_EQ(in.gear, nav::Gear::kUnknown);
  ASSERT_TRUE(in.steering_angle_rad.has_value());
  EXPECT_EQ(*in.steering_angle_rad, 2.0 * kDegToRad);
}

TEST(VehicleInputs, ASampleWhoseTimeDidNotIncreaseChangesNothing) {
  // GIVEN two samples of the same time
  VehicleInputs inputs(nav::OdometryConfig{});
  WheelSample w;
  w.t_s = 1.0;
  w.valid = {true, true, true, true};
  w.speed = {5.0, 5.0, 5.0, 5.0};
  ASSERT_TRUE(inputs.update_odometer(inputs.odometry_input(w)));
  const double speed = inputs.odometer_speed_mps();
  w.speed = {9.0, 9.0, 9.0, 9.0};
  // THEN the second is refused and the odometry is the first's
  EXPECT_FALSE(inputs.update_odometer(inputs.odometry_input(w)));
  EXPECT_EQ(inputs.odometer_speed_mps(), speed);
  EXPECT_TRUE(inputs.have_odometry());
  EXPECT_DOUBLE_EQ(speed, 5.0);
}

TEST(VehicleInputs, TheFiltersModeFollowsUsabilityMotionAndGnss) {
  VehicleInputs inputs(nav::OdometryConfig{});
  EXPECT_EQ(inputs.filter_mode(10.0, false, true), NavMode::kInvalid);
  EXPECT_EQ(inputs.filter_mode(10.0, true, false), NavMode::kAligning);
  EXPECT_EQ(inputs.filter_mode(10.0, true, true), NavMode::kCoasting);  // no GNSS yet
  GnssOutcome used;
  used.used = true;
  inputs.note_gnss(10.0, used);
  EXPECT_EQ(inputs.filter_mode(10.0 + kUsedHoldS, true, true), NavMode::kNavigating);
  EXPECT_EQ(inputs.filter_mode(10.1 + kUsedHoldS, true, true), NavMode::kCoasting);
  EXPECT_DOUBLE_EQ(inputs.dead_reckoning_s(12.0, 0.0), 2.0);
  EXPECT_DOUBLE_EQ(inputs.dead_reckoning_s(12.0, 11.0), 1.0);  // started after the last fix
  // AND a rejected fix shows in the events, without counting as used
  GnssOutcome rejected;
  rejected.rejected = true;
  inputs.note_gnss(20.0, rejected);
  Solution s;
  inputs.fill_status(20.0, s);
  EXPECT_NE(s.events & kGnssRejected, 0);
  EXPECT_EQ(s.used & kSensorGnss, 0);
}

// Every navigator, configured for tick counters with a known start and no gear signal.
std::vector<std::pair<std::string, std::unique_ptr<Navigator>>> navigators_on_tick_counters() {
  CommonNavigatorConfig common;
  common.odometry = tick_odometer();
  common.initial_position = nav::Geodetic{48.0 * kDegToRad, 11.0 * kDegToRad, 500.0};
  common.initial_heading_rad = 0.0;
  DrNavigatorConfig dr;
  dr.common = common;
  InsNavigatorConfig ins;
  ins.common = common;
  PlanarNavigatorConfig planar;
  planar.common = common;
  std::vector<std::pair<std::string, std::unique_ptr<Navigator>>> out;
  out.emplace_back("dead reckoning", std::make_unique<DeadReckoningNavigator>(dr));
  out.emplace_back("strapdown filter", std::make_unique<InsNavigator>(ins));
  out.emplace_back("planar filter", std::make_unique<PlanarNavigator>(planar));
  return out;
}

TEST(VehicleInputs, EveryNavigatorCountsTickCountersReversingAsBackwards) {
  // GIVEN each navigator on tick counters whose direction signals say backwards, with no gear signal
  for (auto& [name, navigator] : navigators_on_tick_counters()) {
    // WHEN the wheels turn for one second (50 samples of 10 ticks; the first primes the counters)
    for (int k = 1; k <= 51; ++k)
      navigator->update(ticks_at(k, true));
    Solution s;
    navigator->fill(1.02, s);
    // THEN the speed and the distance are negative: 50 x 10 ticks of a 0.31 m wheel, 20.3 m back
    const double expected_m =
        50.0 * kTicksPerSample / kTicksPerRevolution * 2.0 * std::numbers::pi * kRadiusM;
    EXPECT_LT(s.speed_mps, -20.0) << name;
    if (name != "dead reckoning") {
      // (dead reckoning's distance is its reckoner's, which moves only once a rate source runs it)
      EXPECT_NEAR(s.distance_m, -expected_m, 1e-6 * expected_m) << name;
    }
  }
}

}  // namespace
}  // namespace navgw::gw
