#include "navgw/nav/planar_ins.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "groves_profile.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/kinematics.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

constexpr double kDeg = kDegToRad;

TEST(PlanarIns, LevelsAtRestFromTheTwoAccelerometers) {
  // GIVEN a car parked with pitch 3 deg and roll -2 deg THEN f_x = g sin(pitch), f_y = -g sin(roll)
  // cos(pitch) give both angles back exactly.
  PlanarState s;
  s.pos = {48 * kDeg, 11 * kDeg, 500.0};
  s.speed_mps = 1.0;
  PlanarIns ins(s);
  const double g = gravity_n(s.pos).z();
  const double pitch = 3 * kDeg, roll = -2 * kDeg;
  ins.level_at_rest(g * std::sin(pitch), -g * std::sin(roll) * std::cos(pitch));
  EXPECT_NEAR(ins.state().pitch_rad, pitch, 1e-15);
  EXPECT_NEAR(ins.state().roll_rad, roll, 1e-15);
  EXPECT_EQ(ins.state().speed_mps, 0.0);
}

// Reduced IMU output of a steady turn on a banked road (roll constant, pitch 0, turning about the local
// vertical at yaw rate r): omega_z = r cos(roll) + (C_n_b omega_in_n)_z, f_x = 0 (constant speed),
// f_y = v r cos(roll) - g sin(roll).
PlanarImuSample banked_turn_imu(const PlanarState& s, double yaw_rate, double t_s) {
  const NavState n = to_nav_state(s);
  const Vec3 w_in = omega_ie_n(n.pos.lat_rad) + omega_en_n(n.pos, n.v_eb_n_mps);
  const double g = gravity_n(n.pos).z();
  return {t_s, yaw_rate * std::cos(s.roll_rad) + n.C_b_n.col(2).dot(w_in), 0.0,
          s.speed_mps * yaw_rate * std::cos(s.roll_rad) - g * std::sin(s.roll_rad)};
}

TEST(PlanarIns, BankedTurnClosesTheCircleAndObservesTheRoll) {
  // GIVEN a 10 m/s turn at 0.2 rad/s on a road banked by 4 deg, the estimator starting with zero roll
  // WHEN driving one full circle at 100 Hz THEN the roll is recovered from the lateral accelerometer, the
  // heading turns by 2 pi and the car returns to its start point.
  PlanarState start;
  start.pos = {45 * kDeg, 7 * kDeg, 100.0};
  start.speed_mps = 10.0;
  start.yaw_rad = 0.3;
  PlanarState truth = start;
  truth.roll_rad = 4 * kDeg;
  PlanarIns ins(start);
  const int steps = 3000;
  const double dt = 0.01, r = 2 * kPi / (steps * dt);  // one lap in exactly 3000 steps, ~0.21 rad/s
  for (int i = 1; i <= steps; ++i) {
    // The truth state only matters through its roll, speed and (slowly varying) position and heading.
    truth.yaw_rad = start.yaw_rad + r * (i - 0.5) * dt;
    truth.pos = ins.state().pos;
    ASSERT_EQ(ins.step(banked_turn_imu(truth, r, i * dt)), StepStatus::kOk);
  }
  const double step_angle = r * dt;
  EXPECT_NEAR(ins.state().roll_rad, 4 * kDeg, 1e-8);
  EXPECT_NEAR(wrap_pi(ins.state().yaw_rad - start.yaw_rad - steps * step_angle), 0.0, 2 * step_angle);
  // One lap is 2 pi v / r = 300 m; the first steps still use a roll near 0 (a yaw-rate scale error of up
  // to 1 - cos(4 deg)), so allow a few millimetres.
  const double miss = ned_from_geodetic(ins.state().pos, start.pos).norm();
  std::printf("planar banked turn, one lap: miss %.3e m\n", miss);
  EXPECT_LT(miss, 0.005);
  EXPECT_NEAR(ins.state().speed_mps, 10.0, 1e-12);
}

struct PlanarResult {
  double horizontal_m = 0.0;
  double max_pitch_error_rad = 0.0;
  double max_roll_error_rad = 0.0;
};

// Drives a Groves car profile with the ESC subset (omega_z, f_x, f_y) of its ideal IMU and, when aided,
// the truth forward speed as odometry.
PlanarResult run_profile(int index, bool speed_aid) {
  const std::vector<NavState> truth = test::read_groves_profile(test::groves_profile_path(index));
  const std::vector<ImuIncrement> imu = ideal_imu(truth);
  const Euler e0 = euler_from_dcm(truth.front().C_b_n);
  PlanarState s0;
  s0.t_s = truth.front().t_s;
  s0.pos = truth.front().pos;
  s0.speed_mps = (truth.front().C_b_n.transpose() * truth.front().v_eb_n_mps).x();
  s0.roll_rad = e0.roll_rad;
  s0.pitch_rad = e0.pitch_rad;
  s0.yaw_rad = e0.yaw_rad;
  PlanarIns ins(s0, {0.5});
  PlanarResult r;
  for (std::size_t i = 0; i < imu.size(); ++i) {
    const ImuSample m = to_sample(imu[i]);
    const PlanarImuSample p{m.t_s, m.omega_ib_b_radps.z(), m.f_ib_b_mps2.x(), m.f_ib_b_mps2.y()};
    const NavState& t = truth[i + 1];
    const StepStatus status = speed_aid ? ins.step(p, (t.C_b_n.transpose() * t.v_eb_n_mps).x()) : ins.step(p);
    EXPECT_EQ(status, StepStatus::kOk);
    // Tilt is compared once the 0.5 s filter has settled.
    if (t.t_s > 5.0) {
      const Euler te = euler_from_dcm(t.C_b_n);
      r.max_pitch_error_rad = std::max(r.max_pitch_error_rad, std::abs(ins.state().pitch_rad - te.pitch_rad));
      r.max_roll_error_rad = std::max(r.max_roll_error_rad, std::abs(ins.state().roll_rad - te.roll_rad));
    }
  }
  Vec3 d = ned_from_geodetic(ins.state().pos, truth.back().pos);
  r.horizontal_m = d.head<2>().norm();
  return r;
}

TEST(PlanarIns, GrovesCarProfilesWithTheEscSubset) {
  // GIVEN the car profiles reduced to yaw rate, longitudinal and lateral specific force WHEN aided by the
  // true forward speed THEN position follows the truth within 2 m and the filtered tilt within 2 deg.
  // The profiles violate the model a little: their body-frame lateral velocity (side slip) reaches
  // 0.2 m/s and changes quickly, which the lateral channel reads as roll (up to ~1.4 deg in profile 1's
  // turns). Unaided, profile 1's climb (pitch up to 1.7 deg, held at 0) costs ~0.1 m/s^2 of speed error.
  for (const int index : {1, 2}) {
    const PlanarResult aided = run_profile(index, true);
    const PlanarResult free = run_profile(index, false);
    std::printf("planar, profile %d: aided %.3f m (pitch err %.2e rad, roll err %.2e rad); unaided %.3f m\n",
                index, aided.horizontal_m, aided.max_pitch_error_rad, aided.max_roll_error_rad,
                free.horizontal_m);
    EXPECT_LT(aided.horizontal_m, 2.0);
    EXPECT_LT(aided.max_pitch_error_rad, 0.5 * kDeg);
    EXPECT_LT(aided.max_roll_error_rad, 2.0 * kDeg);
    if (index == 2) {
      EXPECT_LT(free.horizontal_m, 0.5);  // flat: the held zero pitch is right
    }
  }
}

TEST(PlanarIns, RejectsBadSamples) {
  PlanarIns ins(PlanarState{});
  EXPECT_EQ(ins.step(PlanarImuSample{0.0, 0.0, 0.0, 0.0}), StepStatus::kBadInterval);
  EXPECT_EQ(ins.step(PlanarImuSample{-1.0, 0.0, 0.0, 0.0}), StepStatus::kBadInterval);
  EXPECT_EQ(ins.step(PlanarImuSample{0.01, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}),
            StepStatus::kBadIncrement);
  EXPECT_EQ(ins.step(PlanarImuSample{0.01, 0.0, 0.0, 0.0}, std::numeric_limits<double>::infinity()),
            StepStatus::kBadIncrement);
  EXPECT_EQ(ins.state().t_s, 0.0);
  EXPECT_EQ(ins.step(PlanarImuSample{0.01, 0.0, 0.0, 0.0}), StepStatus::kOk);
  EXPECT_EQ(ins.state().t_s, 0.01);
}

}  // namespace
}  // namespace navgw::nav
