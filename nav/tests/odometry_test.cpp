#include "navgw/nav/odometry.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace navgw::nav {
namespace {

constexpr std::size_t kFL = wheel_index(WheelPosition::kFrontLeft);
constexpr std::size_t kFR = wheel_index(WheelPosition::kFrontRight);
constexpr std::size_t kRL = wheel_index(WheelPosition::kRearLeft);
constexpr std::size_t kRR = wheel_index(WheelPosition::kRearRight);

// A car turning steadily about an instantaneous centre on the rear-axle line, y = R (R > 0: right turn).
// Every contact point moves at omega times its distance from that centre (rigid body, no side slip).
struct SteadyTurn {
  VehicleGeometry geo{2.8, 1.58, 1.62};
  double radius_m = 20.0;
  double speed_mps = 10.0;  // reference point (rear axle centre)

  double omega_radps() const { return speed_mps / radius_m; }
  double bicycle_angle_rad() const { return std::atan(geo.wheelbase_m / radius_m); }
  std::array<double, kWheelCount> wheel_speeds() const {
    const double w = omega_radps();
    const double L = geo.wheelbase_m;
    const double R = radius_m;
    std::array<double, kWheelCount> s{};
    s[kFL] = std::abs(w) * std::hypot(L, R + 0.5 * geo.track_front_m);
    s[kFR] = std::abs(w) * std::hypot(L, R - 0.5 * geo.track_front_m);
    s[kRL] = std::abs(w) * std::abs(R + 0.5 * geo.track_rear_m);
    s[kRR] = std::abs(w) * std::abs(R - 0.5 * geo.track_rear_m);
    return s;
  }
};

OdometryConfig four_wheel_config(const VehicleGeometry& geo, TurnCompensation comp) {
  OdometryConfig c;
  c.geometry = geo;
  c.compensation = comp;
  c.speed_wheels = SpeedWheels::kAllFour;
  return c;
}

TEST(Odometry, LeverArmsAreFromTheRearAxleCentre) {
  const VehicleGeometry g{2.7, 1.5, 1.6};
  EXPECT_DOUBLE_EQ(wheel_lever_arm(g, WheelPosition::kFrontLeft).x_m, 2.7);
  EXPECT_DOUBLE_EQ(wheel_lever_arm(g, WheelPosition::kFrontLeft).y_m, -0.75);
  EXPECT_DOUBLE_EQ(wheel_lever_arm(g, WheelPosition::kFrontRight).y_m, 0.75);
  EXPECT_DOUBLE_EQ(wheel_lever_arm(g, WheelPosition::kRearLeft).x_m, 0.0);
  EXPECT_DOUBLE_EQ(wheel_lever_arm(g, WheelPosition::kRearRight).y_m, 0.8);
}

TEST(Odometry, AckermannInnerWheelSteersMore) {
  // GIVEN a right turn about the centre (0, R): the wheel at (L, y) points at atan(L / (R - y)).
  const SteadyTurn turn;
  const double L = turn.geo.wheelbase_m;
  const double R = turn.radius_m;
  const double fr = ackermann_wheel_angle_rad(turn.geo, WheelPosition::kFrontRight, turn.bicycle_angle_rad());
  const double fl = ackermann_wheel_angle_rad(turn.geo, WheelPosition::kFrontLeft, turn.bicycle_angle_rad());
  EXPECT_NEAR(fr, std::atan(L / (R - 0.5 * turn.geo.track_front_m)), 1e-12);
  EXPECT_NEAR(fl, std::atan(L / (R + 0.5 * turn.geo.track_front_m)), 1e-12);
  EXPECT_GT(fr, fl);
  EXPECT_EQ(ackermann_wheel_angle_rad(turn.geo, WheelPosition::kRearLeft, 0.3), 0.0);
}

TEST(Odometry, TickDeltaIsRolloverSafe) {
  EXPECT_EQ(tick_delta(65500U, 64U, 16, false), 100);
  EXPECT_EQ(tick_delta(250U, 4U, 8, false), 10);
  EXPECT_EQ(tick_delta(0xFFFFFFF0U, 0x10U, 32, false), 32);
  // Signed: a counter that counts down when rolling backwards, crossing zero.
  EXPECT_EQ(tick_delta(3U, 65533U, 16, true), -6);
  EXPECT_EQ(tick_delta(65533U, 3U, 16, true), 6);
  EXPECT_EQ(tick_delta(5U, 2U, 32, true), -3);
  // Bits above the counter width are ignored (a 12-bit counter packed in a wider signal).
  EXPECT_EQ(tick_delta(0xF000U | 4090U, 0xA000U | 5U, 12, false), 11);
}

TEST(Odometry, TurnCompensationWithGyroRecoversReferenceSpeedOnACircle) {
  for (const double radius : {20.0, -15.0, 8.0}) {
    SteadyTurn turn;
    turn.radius_m = radius;
    WheelOdometer odo(four_wheel_config(turn.geo, TurnCompensation::kLeverArm));
    OdometryInput in;
    in.wheel_speed = turn.wheel_speeds();
    in.yaw_rate_radps = turn.omega_radps();
    const OdometryOutput out = odo.update(in);
    ASSERT_TRUE(out.trusted()) << "R=" << radius << " flags=" << out.flags;
    for (std::size_t i = 0; i < kWheelCount; ++i) {
      EXPECT_NEAR(out.reference_speed_mps[i], turn.speed_mps, 1e-12) << "wheel " << i << " R=" << radius;
    }
    EXPECT_NEAR(out.speed_mps, turn.speed_mps, 1e-12);
    ASSERT_TRUE(out.yaw_rate_radps.has_value());
    EXPECT_NEAR(*out.yaw_rate_radps, turn.omega_radps(), 1e-12);  // z down: right turn positive
  }
}

TEST(Odometry, TurnCompensationFromSteeringAngleAloneOrWithGyro) {
  const SteadyTurn turn;
  for (const bool with_gyro : {false, true}) {
    WheelOdometer odo(four_wheel_config(turn.geo, TurnCompensation::kLeverArm));
    OdometryInput in;
    in.wheel_speed = turn.wheel_speeds();
    in.steering_angle_rad = turn.bicycle_angle_rad();
    if (with_gyro) in.yaw_rate_radps = turn.omega_radps();
    const OdometryOutput out = odo.update(in);
    ASSERT_TRUE(out.trusted()) << out.flags;
    for (std::size_t i = 0; i < kWheelCount; ++i)
      EXPECT_NEAR(out.reference_speed_mps[i], 10.0, 1e-12) << i;
  }
}

TEST(Odometry, AxleAverageIsExactOnTheRearAxleAndBiasedOnTheFront) {
  const SteadyTurn turn;
  const std::array<double, kWheelCount> s = turn.wheel_speeds();
  // WHEN averaging without a steering angle, the front axle reads its own (faster) path.
  WheelOdometer plain(four_wheel_config(turn.geo, TurnCompensation::kAxleAverage));
  OdometryInput in;
  in.wheel_speed = s;
  const double front_mean = 0.5 * (s[kFL] + s[kFR]);
  const double expected = 0.5 * (front_mean + 10.0);
  const OdometryOutput biased = plain.update(in);
  EXPECT_NEAR(biased.speed_mps, expected, 1e-12);
  // The front axle runs ~L^2 / (2 R^2) = 0.98 % long at L = 2.8 m, R = 20 m; the four-wheel mean half of it.
  EXPECT_GT(front_mean, 10.095);
  EXPECT_GT(biased.speed_mps, 10.045);

  // Rear axle only: averaging is exact.
  OdometryConfig rear = four_wheel_config(turn.geo, TurnCompensation::kAxleAverage);
  rear.speed_wheels = SpeedWheels::kRearAxle;
  WheelOdometer rear_odo(rear);
  EXPECT_NEAR(rear_odo.update(in).speed_mps, 10.0, 1e-12);

  // With the steering angle the front wheels are projected with cos(delta_i): exact again.
  WheelOdometer steered(four_wheel_config(turn.geo, TurnCompensation::kAxleAverage));
  in.steering_angle_rad = turn.bicycle_angle_rad();
  EXPECT_NEAR(steered.update(in).speed_mps, 10.0, 1e-12);
}

TEST(Odometry, LeverArmModeWithoutYawSourceIsFlagged) {
  // GIVEN front wheels only, no gyro, no steering, no rear wheels for differential odometry.
  OdometryConfig c;
  c.speed_wheels = SpeedWheels::kFrontAxle;
  WheelOdometer odo(c);
  OdometryInput in;
  in.wheel_speed = {5.0, 5.0, 0.0, 0.0};
  in.wheel_valid = {true, true, false, false};
  const OdometryOutput out = odo.update(in);
  EXPECT_TRUE(out.has(OdometryFlag::kNoTurnCompensation));
  EXPECT_TRUE(out.usable());
  EXPECT_DOUBLE_EQ(out.speed_mps, 5.0);
  EXPECT_TRUE(out.has(WheelPosition::kRearLeft, WheelFlag::kInvalidInput));
}

TEST(Odometry, AngularSpeedsUseRadiusAndScalePerWheel) {
  OdometryConfig c;
  c.input = WheelInputKind::kAngularSpeedRadps;
  c.wheels[kRL] = {0.30, 1.01};
  c.wheels[kRR] = {0.32, 0.99};
  WheelOdometer odo(c);
  OdometryInput in;
  in.wheel_speed = {0.0, 0.0, 20.0, 20.0};
  in.yaw_rate_radps = 0.0;
  const OdometryOutput out = odo.update(in);
  EXPECT_NEAR(out.wheel_speed_mps[kRL], 20.0 * 0.30 * 1.01, 1e-12);
  EXPECT_NEAR(out.wheel_speed_mps[kRR], 20.0 * 0.32 * 0.99, 1e-12);
  EXPECT_NEAR(out.speed_mps, 0.5 * (6.06 + 6.336), 1e-12);
}

TEST(Odometry, TicksAcrossRolloverGiveRevolutionsTimesCircumference) {
  OdometryConfig c;
  c.input = WheelInputKind::kTickCounter;
  c.ticks = {16, 48.0};
  c.wheels[kRL] = {0.3, 1.0};
  c.wheels[kRR] = {0.3, 1.0};
  WheelOdometer odo(c);
  OdometryInput in;
  in.wheel_valid = {false, false, true, true};
  in.wheel_ticks[kRL] = 65500U;
  in.wheel_ticks[kRR] = 65500U;
  const OdometryOutput first = odo.update(in);
  EXPECT_TRUE(first.has(OdometryFlag::kInitialising));
  EXPECT_FALSE(first.usable());

  // 96 ticks = 2 revolutions in 0.5 s, the counter wrapping through 65535 -> 0.
  in.t_s = 0.5;
  in.wheel_ticks[kRL] = (65500U + 96U) & 0xFFFFU;
  in.wheel_ticks[kRR] = (65500U + 96U) & 0xFFFFU;
  const OdometryOutput out = odo.update(in);
  ASSERT_TRUE(out.usable());
  const double expected_m = 2.0 * 2.0 * std::numbers::pi * 0.3;
  EXPECT_NEAR(out.distance_m, expected_m, 1e-12);
  EXPECT_NEAR(out.speed_mps, expected_m / 0.5, 1e-12);
  EXPECT_FALSE(out.has(OdometryFlag::kReverse));
}

TEST(Odometry, ReverseFromGearWithMagnitudeInputs) {
  OdometryConfig c;
  c.sign = SpeedSign::kMagnitudeWithGear;
  WheelOdometer odo(c);
  OdometryInput in;
  in.wheel_speed = {0.0, 0.0, 2.0, 2.0};
  in.gear = Gear::kReverse;
  const OdometryOutput out = odo.update(in);
  EXPECT_DOUBLE_EQ(out.speed_mps, -2.0);
  EXPECT_TRUE(out.has(OdometryFlag::kReverse));

  in.t_s = 1.0;
  in.gear = Gear::kDrive;
  const OdometryOutput fwd = odo.update(in);
  EXPECT_DOUBLE_EQ(fwd.speed_mps, 2.0);
  EXPECT_FALSE(fwd.has(OdometryFlag::kReverse));
  EXPECT_DOUBLE_EQ(fwd.distance_m, 0.0);  // trapezoid of -2 and +2 m/s
}

TEST(Odometry, ReverseFromSignedSpeedsAndDownCountingTicks) {
  WheelOdometer speeds{OdometryConfig{}};
  OdometryInput in;
  in.wheel_speed = {0.0, 0.0, -1.5, -1.5};
  const OdometryOutput out = speeds.update(in);
  EXPECT_DOUBLE_EQ(out.speed_mps, -1.5);
  EXPECT_TRUE(out.has(OdometryFlag::kReverse));

  OdometryConfig c;
  c.input = WheelInputKind::kTickCounter;
  c.ticks = {8, 100.0};
  c.wheels[kRL] = {0.5, 1.0};
  c.wheels[kRR] = {0.5, 1.0};
  WheelOdometer ticks(c);
  OdometryInput t;
  t.wheel_ticks[kRL] = 10U;
  t.wheel_ticks[kRR] = 10U;
  ticks.update(t);
  t.t_s = 1.0;
  t.wheel_ticks[kRL] = 250U;  // 10 -> 250 on 8 bits = -16 ticks
  t.wheel_ticks[kRR] = 250U;
  const OdometryOutput back = ticks.update(t);
  EXPECT_NEAR(back.distance_m, -0.16 * 2.0 * std::numbers::pi * 0.5, 1e-12);
  EXPECT_TRUE(back.has(OdometryFlag::kReverse));
}

TEST(Odometry, TrapezoidalDistanceIsExactForConstantAcceleration) {
  WheelOdometer odo{OdometryConfig{}};
  double distance_m = 0.0;
  for (int k = 0; k <= 100; ++k) {
    OdometryInput in;
    in.t_s = 0.01 * k;
    in.wheel_speed = {0.0, 0.0, 3.0 * in.t_s, 3.0 * in.t_s};
    distance_m += odo.update(in).distance_m;
  }
  EXPECT_NEAR(distance_m, 0.5 * 3.0 * 1.0 * 1.0, 1e-12);
}

TEST(Odometry, NonIncreasingTimeIsRejectedWithoutStateChange) {
  WheelOdometer odo{OdometryConfig{}};
  OdometryInput in;
  in.t_s = 1.0;
  in.wheel_speed = {0.0, 0.0, 4.0, 4.0};
  odo.update(in);
  in.wheel_speed = {0.0, 0.0, 100.0, 100.0};
  const OdometryOutput stale = odo.update(in);
  EXPECT_TRUE(stale.has(OdometryFlag::kTimeNotIncreasing));
  EXPECT_FALSE(stale.usable());
  in.t_s = 2.0;
  in.wheel_speed = {0.0, 0.0, 4.0, 4.0};
  EXPECT_DOUBLE_EQ(odo.update(in).distance_m, 4.0);  // integrates from the last accepted sample
}

TEST(Odometry, SpinningWheelIsFlaggedAndExcludedAmongFour) {
  // GIVEN a steady right turn where the rear-left wheel spins 20 % fast.
  const SteadyTurn turn;
  WheelOdometer odo(four_wheel_config(turn.geo, TurnCompensation::kLeverArm));
  OdometryInput in;
  in.wheel_speed = turn.wheel_speeds();
  in.wheel_speed[kRL] *= 1.2;
  in.yaw_rate_radps = turn.omega_radps();
  const OdometryOutput out = odo.update(in);
  // THEN the wheel is flagged and left out, and the speed stays correct.
  EXPECT_TRUE(out.has(OdometryFlag::kWheelsInconsistent));
  EXPECT_TRUE(out.has(WheelPosition::kRearLeft, WheelFlag::kInconsistent));
  EXPECT_TRUE(out.has(WheelPosition::kRearLeft, WheelFlag::kExcluded));
  EXPECT_FALSE(out.has(WheelPosition::kFrontLeft, WheelFlag::kInconsistent));
  EXPECT_NEAR(out.speed_mps, turn.speed_mps, 1e-12);
  // The rear differential now claims a much sharper turn than the gyro.
  EXPECT_TRUE(out.has(OdometryFlag::kYawRateMismatch));
  EXPECT_FALSE(out.trusted());
}

TEST(Odometry, TwoWheelSpinUpDisagreesWithImuAcceleration) {
  // GIVEN rear-wheel drive on ice: both driven wheels spin up together (wheel-to-wheel consistent).
  OdometryConfig c;
  c.speed_wheels = SpeedWheels::kRearAxle;
  WheelOdometer odo(c);
  OdometryInput in;
  in.yaw_rate_radps = 0.0;
  in.specific_force_x_mps2 = 0.5;
  in.pitch_rad = 0.0;
  double v = 5.0;
  for (int k = 0; k < 10; ++k) {  // genuine 0.5 m/s^2 acceleration at 100 Hz
    in.t_s = 0.01 * k;
    v = 5.0 + 0.5 * in.t_s;
    in.wheel_speed = {0.0, 0.0, v, v};
    ASSERT_TRUE(odo.update(in).trusted()) << k;
  }
  // WHEN both wheels gain 0.1 m/s in 10 ms (10 m/s^2) while the IMU still reads 0.5 m/s^2
  in.t_s = 0.10;
  in.wheel_speed = {0.0, 0.0, v + 0.105, v + 0.105};
  const OdometryOutput out = odo.update(in);
  // THEN the spin is flagged on both wheels although they agree with each other.
  EXPECT_FALSE(out.has(OdometryFlag::kWheelsInconsistent));
  EXPECT_TRUE(out.has(OdometryFlag::kAccelMismatch));
  EXPECT_TRUE(out.has(WheelPosition::kRearLeft, WheelFlag::kAccelMismatch));
  EXPECT_TRUE(out.has(WheelPosition::kRearRight, WheelFlag::kAccelMismatch));
  EXPECT_FALSE(out.trusted());
  EXPECT_TRUE(out.usable());
}

TEST(Odometry, AccelCheckRemovesGravityWithPitch) {
  // On a 10 % grade at constant speed f_x = g sin(pitch) ~ 0.98 m/s^2 while the wheels do not accelerate.
  OdometryConfig c;
  c.slip.accel_mismatch_mps2 = 0.3;
  WheelOdometer odo(c);
  OdometryInput in;
  in.wheel_speed = {0.0, 0.0, 8.0, 8.0};
  const double pitch = std::atan(0.1);
  in.specific_force_x_mps2 = 9.80665 * std::sin(pitch);
  for (int k = 0; k < 3; ++k) {
    in.t_s = 0.1 * k;
    in.pitch_rad = pitch;
    EXPECT_FALSE(odo.update(in).has(OdometryFlag::kAccelMismatch)) << k;
  }
  in.t_s = 0.3;
  in.pitch_rad.reset();  // without the pitch the grade looks like a 0.98 m/s^2 mismatch
  EXPECT_TRUE(odo.update(in).has(OdometryFlag::kAccelMismatch));
}

TEST(Odometry, TwoWheelDisagreementFlagsBothWithoutExclusion) {
  WheelOdometer odo{OdometryConfig{}};
  OdometryInput in;
  in.wheel_speed = {0.0, 0.0, 10.0, 12.0};
  in.steering_angle_rad = 0.0;  // straight: no yaw-rate source hides the difference
  const OdometryOutput out = odo.update(in);
  EXPECT_TRUE(out.has(WheelPosition::kRearLeft, WheelFlag::kInconsistent));
  EXPECT_TRUE(out.has(WheelPosition::kRearRight, WheelFlag::kInconsistent));
  EXPECT_FALSE(out.has(WheelPosition::kRearLeft, WheelFlag::kExcluded));
  EXPECT_DOUBLE_EQ(out.speed_mps, 11.0);
}

TEST(Odometry, FrontWheelSlowerThanItsTurnGeometryIsRejected) {
  // A locked front wheel (0 m/s) in a 0.5 rad/s turn cannot be moved to the reference point.
  const SteadyTurn turn;
  WheelOdometer odo(four_wheel_config(turn.geo, TurnCompensation::kLeverArm));
  OdometryInput in;
  in.wheel_speed = turn.wheel_speeds();
  in.wheel_speed[kFL] = 0.0;
  in.yaw_rate_radps = turn.omega_radps();
  const OdometryOutput out = odo.update(in);
  EXPECT_TRUE(out.has(WheelPosition::kFrontLeft, WheelFlag::kGeometry));
  EXPECT_TRUE(out.has(WheelPosition::kFrontLeft, WheelFlag::kExcluded));
  EXPECT_NEAR(out.speed_mps, turn.speed_mps, 1e-12);
}

TEST(Odometry, AllWheelsInvalidGivesNoValidWheel) {
  WheelOdometer odo{OdometryConfig{}};
  OdometryInput in;
  in.wheel_valid = {false, false, false, false};
  const OdometryOutput out = odo.update(in);
  EXPECT_TRUE(out.has(OdometryFlag::kNoValidWheel));
  EXPECT_FALSE(out.usable());
}

}  // namespace
}  // namespace navgw::nav
