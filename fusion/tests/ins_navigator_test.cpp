// InsNavigator on simulated samples (sim's VehicleSimulator): a parked start, then a drive with GNSS. The
// replays of CAN logs through the whole gateway path are tools/tests/replay_navigation_test.cpp.
#include "navgw/fusion/ins_navigator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/ekf.hpp"
#include "navgw/nav/imu_grades.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/sim/sensor_sim.hpp"
#include "navgw/sim/trajectory.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;

nav::TrajectorySpec drive() {
  nav::TrajectorySpec spec;
  spec.start.pos = {48.137154 * kDegToRad, 11.576124 * kDegToRad, 567.0};
  spec.start.heading_rad = 30.0 * kDegToRad;
  spec.segments = {nav::StopSegment{30.0, true}, nav::SpeedSegment{12.0, 1.5},
                   nav::StraightSegment{300.0, 0.0},
                   nav::TurnSegment{nav::TurnDirection::kRight, 30.0, 90.0 * kDegToRad, 1.0},
                   nav::StraightSegment{200.0, 0.0}};
  return spec;
}

// A simulator epoch's IMU sample and wheel speeds, as the pipeline hands them over.
void feed_imu_and_wheels(Navigator& navigator, const nav::SimEpoch& e) {
  if (e.has(nav::SimStream::kImu))
    navigator.update(nav::ImuSample{e.t_s, e.imu.omega_ib_b_radps, e.imu.f_ib_b_mps2});
  if (e.has(nav::SimStream::kWheels)) {
    WheelSample w;
    w.t_s = e.t_s;
    w.speed = e.wheels.speed_mps;
    w.valid = {true, true, true, true};
    navigator.update(w);
  }
}

// Appends a stop of stop_s, then a turn of angle_rad (radius_m) at speed_mps and a straight of straight_m.
void add_stop_and_turn(nav::TrajectorySpec& spec, double stop_s, double speed_mps, double radius_m,
                       double angle_rad, double straight_m) {
  spec.segments.push_back(nav::SpeedSegment{0.0, 2.0});
  spec.segments.push_back(nav::StopSegment{stop_s, false});
  spec.segments.push_back(nav::SpeedSegment{speed_mps, 1.5});
  spec.segments.push_back(nav::TurnSegment{nav::TurnDirection::kLeft, radius_m, angle_rad, 1.0});
  spec.segments.push_back(nav::StraightSegment{straight_m, 0.0});
}

// The exact start of `spec`, its geometry and the baro: no GNSS or magnetometer.
InsNavigatorConfig unaided_config(const nav::TrajectorySpec& spec) {
  InsNavigatorConfig config;
  config.common.odometry.geometry = spec.vehicle.geometry;
  config.common.initial_position = spec.start.pos;
  config.common.initial_heading_rad = spec.start.heading_rad;
  config.common.has_baro = true;
  return config;
}

TEST(InsNavigator, AlignsThenNavigatesWithGnssAndFillsEverySolutionField) {
  // GIVEN an industrial IMU, wheels, baro and 10 Hz GNSS from the simulator (seed 5), heading configured
  const nav::TrajectorySpec spec = drive();
  nav::TrajectoryBuildResult built = nav::SegmentTrajectory::build(spec);
  ASSERT_TRUE(built.ok());
  nav::TrajectorySampler sampler(*built.trajectory);
  nav::SimulatorConfig sc = nav::default_simulator_config(nav::ImuGrade::kIndustrial);
  sc.period_ns[nav::stream_index(nav::SimStream::kGnss)] = 100'000'000;
  nav::VehicleSimulator sim(sampler, sc, 5);

  InsNavigatorConfig config;
  config.common.odometry.geometry = spec.vehicle.geometry;
  config.common.initial_heading_rad = spec.start.heading_rad + 0.01;
  config.common.initial_heading_sigma_rad = 0.03;
  config.common.has_baro = true;
  InsNavigator navigator(config);

  Solution before;
  navigator.fill(0.0, before);
  EXPECT_EQ(before.mode, NavMode::kInitialising);

  nav::SimEpoch e;
  Solution at_rest;
  nav::VehicleTruth truth;
  while (sim.next(e) == nav::SimStatus::kOk) {
    // WHEN the samples are fed in time order as the pipeline does
    feed_imu_and_wheels(navigator, e);
    if (e.has(nav::SimStream::kBaro)) navigator.update(BaroSample{e.t_s, e.baro.pressure_pa});
    if (e.has(nav::SimStream::kGnss) && e.gnss.fix) {
      GnssSample g{e.t_s, e.gnss.pos.lat_rad, e.gnss.pos.lon_rad, e.gnss.pos.h_m, e.gnss.v_eb_n_mps};
      g.sigma_horizontal_m = 8.0;  // the simulated GNSS error is correlated over 30 s
      navigator.update(g);
    }
    if (e.has(nav::SimStream::kTruth)) truth = e.truth;
    if (std::abs(e.t_s - 25.0) < 1e-9) navigator.fill(e.t_s, at_rest);
  }
  Solution end;
  navigator.fill(truth.nav.t_s, end);

  // THEN it aligns at rest (ZUPT/ZARU active, levelled)
  EXPECT_EQ(at_rest.mode, NavMode::kAligning);
  EXPECT_NE(at_rest.events & kZuptActive, 0);
  EXPECT_NE(at_rest.valid & kAlignmentConverged, 0);
  // AND navigates with GNSS at the end, every validity bit but the fault set
  EXPECT_EQ(end.mode, NavMode::kNavigating);
  EXPECT_EQ(end.valid & kNumericalFault, 0);
  // AND the integrity outputs are the strapdown filter's innovation test ratios, inside their gates
  EXPECT_EQ(end.filter, FilterKind::kStrapdown);
  for (double ratio : {end.pos_test_ratio, end.vel_test_ratio, end.odo_test_ratio, end.hgt_test_ratio}) {
    EXPECT_GT(ratio, 0.0);
    EXPECT_LT(ratio, 1.0);
  }
  EXPECT_FALSE(end.imu_clipped);
  for (std::uint8_t bit : {kAttitudeValid, kHeadingValid, kVelocityValid, kPositionValid, kAltitudeValid,
                           kCalibrationValid, kAlignmentConverged}) {
    EXPECT_NE(end.valid & bit, 0) << static_cast<int>(bit);
  }
  EXPECT_NE(end.used & kSensorGnss, 0);
  EXPECT_NE(end.used & kSensorWheels, 0);
  EXPECT_NE(end.used & kSensorImu, 0);
  // AND the solution agrees with the truth within its accuracies
  const nav::Vec3 d = nav::ned_from_geodetic({end.lat_rad, end.lon_rad, end.h_m}, truth.nav.pos);
  EXPECT_LT(std::hypot(d.x(), d.y()), 3.0 * std::hypot(end.sigma_north_m, end.sigma_east_m) + 0.5);
  EXPECT_LT(std::abs(nav::wrap_pi(end.heading_rad - nav::euler_from_dcm(truth.nav.C_b_n).yaw_rad)),
            3.0 * end.sigma_heading_rad + 0.002);
  EXPECT_NEAR(end.speed_mps, truth.speed_mps, 0.1);
  EXPECT_NEAR(end.vn_mps, truth.nav.v_eb_n_mps.x(), 0.1);
  EXPECT_NEAR(end.ve_mps, truth.nav.v_eb_n_mps.y(), 0.1);
  // AND every accuracy is positive and the calibration state is filled
  for (double s : {end.sigma_north_m, end.sigma_east_m, end.sigma_down_m, end.sigma_vn_mps, end.sigma_ve_mps,
                   end.sigma_vd_mps, end.sigma_roll_rad, end.sigma_pitch_rad, end.sigma_heading_rad}) {
    EXPECT_GT(s, 0.0);
  }
  EXPECT_NE(end.odo_scale_error, 0.0);
  EXPECT_LT(std::abs(end.odo_scale_error), 0.05);
  EXPECT_NE(end.gyro_bias_z_radps, 0.0);
  EXPECT_NE(end.baro_bias_m, 0.0);
  EXPECT_GT(end.distance_m, 450.0);
}

TEST(InsNavigator, LateFixIsCarriedForwardByTheVelocityAndTheAcceleration) {
  // GIVEN a fix on the equator at 0 m (R_N = a (1 - e^2) = 6335439.327 m, R_E = a = 6378137 m) that is
  // 0.1 s old, the filter moving at (10, 5, -1) m/s NED and accelerating at (1.5, -0.5, 0.2) m/s^2
  const nav::Geodetic p{0.0, 0.3, 0.0};
  const nav::Vec3 v_fix(9.8, 5.1, -1.0);
  const nav::Vec3 v_now(10.0, 5.0, -1.0);
  const nav::Vec3 a_now(1.5, -0.5, 0.2);
  // WHEN it is aligned to the filter's time
  const AlignedFix f = align_late_fix(p, v_fix, 0.1, v_now, a_now);
  // THEN the position moves on by v * 0.1 s: 1 m north, 0.5 m east, 0.1 m up
  EXPECT_NEAR(f.position.lat_rad, 1.0 / 6335439.327, 1e-13);
  EXPECT_NEAR(f.position.lon_rad, 0.3 + 0.5 / 6378137.0, 1e-13);
  EXPECT_NEAR(f.position.h_m, 0.1, 1e-12);
  // AND the measured velocity by a * 0.1 s
  ASSERT_TRUE(f.v_n_mps.has_value());
  EXPECT_NEAR(f.v_n_mps->x(), 9.95, 1e-12);
  EXPECT_NEAR(f.v_n_mps->y(), 5.05, 1e-12);
  EXPECT_NEAR(f.v_n_mps->z(), -0.98, 1e-12);
  // AND a fix without velocity stays without; a fix of age 0 is unchanged
  EXPECT_FALSE(align_late_fix(p, std::nullopt, 0.1, v_now, a_now).v_n_mps.has_value());
  const AlignedFix now = align_late_fix(p, v_fix, 0.0, v_now, a_now);
  EXPECT_EQ(now.position.lat_rad, p.lat_rad);
  EXPECT_EQ(now.position.lon_rad, p.lon_rad);
  EXPECT_EQ(now.position.h_m, p.h_m);
  EXPECT_EQ(*now.v_n_mps, v_fix);
}

// The INS navigator on a simulated start and 20 s of acceleration at 1 m/s^2 to 20 m/s (industrial IMU,
// seed 9), each 10 Hz GNSS fix handed over `latency_s` after its time with age_s = latency_s; the solution
// at the end of the acceleration.
Solution accelerating_with_late_gnss(double latency_s) {
  nav::TrajectorySpec spec;
  spec.start.pos = {48.137154 * kDegToRad, 11.576124 * kDegToRad, 567.0};
  spec.segments = {nav::StopSegment{30.0, true}, nav::SpeedSegment{20.0, 1.0},
                   nav::StraightSegment{50.0, 0.0}};
  nav::TrajectoryBuildResult built = nav::SegmentTrajectory::build(spec);
  EXPECT_TRUE(built.ok());
  nav::TrajectorySampler sampler(*built.trajectory);
  nav::SimulatorConfig sc = nav::default_simulator_config(nav::ImuGrade::kIndustrial);
  sc.period_ns[nav::stream_index(nav::SimStream::kGnss)] = 100'000'000;
  nav::VehicleSimulator sim(sampler, sc, 9);
  InsNavigatorConfig config;
  config.common.odometry.geometry = spec.vehicle.geometry;
  config.common.initial_heading_sigma_rad = 0.03;
  InsNavigator navigator(config);
  std::vector<GnssSample> pending;
  Solution out;
  nav::SimEpoch e;
  while (sim.next(e) == nav::SimStatus::kOk && e.t_s <= 50.0) {
    feed_imu_and_wheels(navigator, e);
    if (e.has(nav::SimStream::kGnss) && e.gnss.fix) {
      GnssSample g{e.t_s, e.gnss.pos.lat_rad, e.gnss.pos.lon_rad, e.gnss.pos.h_m, e.gnss.v_eb_n_mps};
      g.sigma_horizontal_m = 8.0;  // the simulated GNSS error is correlated over 30 s
      g.age_s = latency_s;
      pending.push_back(g);
    }
    while (!pending.empty() && e.t_s >= pending.front().t_s + latency_s - 1e-9) {
      GnssSample g = pending.front();
      pending.erase(pending.begin());
      g.t_s = e.t_s;
      navigator.update(g);
    }
    navigator.fill(e.t_s, out);
  }
  return out;
}

TEST(InsNavigator, LateGnssWithItsAgeCalibratesTheOdometerAsGnssOnTime) {
  // GIVEN the same simulated samples with the GNSS fixes on time and 0.2 s late (their age given)
  // WHEN the navigator accelerates through 20 s of GNSS
  const Solution on_time = accelerating_with_late_gnss(0.0);
  const Solution late = accelerating_with_late_gnss(0.2);
  // THEN the late fixes, carried forward by the filter's velocity and acceleration, calibrate the
  // odometer scale as the fixes on time do: uncompensated, the 0.2 s old velocity would read 0.2 m/s low
  // throughout, 2 % of the mean 10 m/s (measured: a scale 0.7 % apart; with it 0.005 %)
  EXPECT_NEAR(late.odo_scale_error, on_time.odo_scale_error, 1e-3);
  EXPECT_NEAR(late.speed_mps, on_time.speed_mps, 0.02);
  // AND the positions agree within a decimetre
  const nav::Vec3 d = nav::ned_from_geodetic({late.lat_rad, late.lon_rad, late.h_m},
                                             {on_time.lat_rad, on_time.lon_rad, on_time.h_m});
  EXPECT_LT(std::hypot(d.x(), d.y()), 0.1);
}

// GIVEN a perfect IMU (no bias, noise, scale factor, cross-coupling or quantization), the simulator's real
// wheels (radius errors, noise) and baro, the exact initial heading with the default 2 deg sigma and no
// GNSS or magnetometer, on a drive with a stop, turns and straights
// WHEN the strapdown filter navigates
// THEN its heading never moves away from the truth: nothing observes the absolute heading, and every
// update that moved it would feed it information that is not there (issue #12; before the unaided heading
// became a consider state of the yaw-invariant updates, ekf.hpp, the odometer, constraints and baro moved
// it by 0.1 deg and took its sigma from 2.0 to 1.76 deg); its sigma does not shrink either.
TEST(InsNavigator, WithAPerfectImuAndNoAbsoluteAidingTheExactHeadingDoesNotMove) {
  nav::TrajectorySpec spec = drive();
  add_stop_and_turn(spec, 10.0, 10.0, 20.0, 180.0 * kDegToRad, 300.0);
  nav::TrajectoryBuildResult built = nav::SegmentTrajectory::build(spec);
  ASSERT_TRUE(built.ok());
  nav::TrajectorySampler sampler(*built.trajectory);
  nav::SimulatorConfig sc = nav::default_simulator_config(nav::ImuGrade::kIndustrial);
  sc.imu.gyro = nav::InertialTriadErrors{};
  sc.imu.accel = nav::InertialTriadErrors{};
  sc.imu.gyro_g_sensitivity_sigma = 0.0;
  nav::VehicleSimulator sim(sampler, sc, 11);

  InsNavigatorConfig config = unaided_config(spec);
  config.common.initial_heading_sigma_rad = 2.0 * kDegToRad;
  InsNavigator navigator(config);

  nav::SimEpoch e;
  nav::VehicleTruth truth;
  double worst_rad = 0.0;
  double least_sigma_rad = 1.0;
  std::size_t compared = 0;
  while (sim.next(e) == nav::SimStatus::kOk) {
    feed_imu_and_wheels(navigator, e);
    if (e.has(nav::SimStream::kBaro)) navigator.update(BaroSample{e.t_s, e.baro.pressure_pa});
    if (!e.has(nav::SimStream::kTruth)) continue;
    truth = e.truth;
    Solution s;
    navigator.fill(e.t_s, s);
    if ((s.valid & kHeadingValid) == 0) continue;
    ++compared;
    const double error = nav::wrap_pi(s.heading_rad - nav::euler_from_dcm(truth.nav.C_b_n).yaw_rad);
    worst_rad = std::max(worst_rad, std::abs(error));
    least_sigma_rad = std::min(least_sigma_rad, s.sigma_heading_rad);
  }
  std::printf("perfect IMU: worst heading error %.4f deg over %zu solutions, least sigma %.3f deg\n",
              worst_rad / kDegToRad, compared, least_sigma_rad / kDegToRad);
  EXPECT_GT(compared, 10'000U);
  EXPECT_LT(worst_rad, 0.02 * kDegToRad);
  EXPECT_GT(least_sigma_rad, 0.95 * 2.0 * kDegToRad);
}

// GIVEN an industrial IMU whose z gyro bias is its turn-on bias plus the in-run Gauss-Markov wander (the
// errors without states switched off, so that the bias is what the filter can see at rest), wheels, no GNSS,
// and a drive of turns and 600 m straights between three 15 s stops
// WHEN the strapdown filter navigates
// THEN at the end of every stop its z gyro bias is within 3 sigma of the truth's, sigma being what 14 s of
// zero-rate updates allow (the gyro's ARW over the rest after the detector's 1 s window): the bias is
// re-pinned at every stop (issue #12), whatever the drive between did to it (without the zero-rate
// updates after the first stop all three checks fail).
TEST(InsNavigator, TheZGyroBiasIsPinnedAgainAtEveryStop) {
  nav::TrajectorySpec spec = drive();
  for (int stop = 0; stop < 3; ++stop)
    add_stop_and_turn(spec, 15.0, 12.0, 25.0, 90.0 * kDegToRad, 600.0);
  nav::TrajectoryBuildResult built = nav::SegmentTrajectory::build(spec);
  ASSERT_TRUE(built.ok());
  nav::TrajectorySampler sampler(*built.trajectory);
  nav::SimulatorConfig sc = nav::default_simulator_config(nav::ImuGrade::kIndustrial);
  sc.imu.gyro.scale_factor_sigma = sc.imu.gyro.cross_coupling_sigma = 0.0;
  sc.imu.gyro_g_sensitivity_sigma = 0.0;
  nav::VehicleSimulator sim(sampler, sc, 3);

  InsNavigatorConfig config = unaided_config(spec);
  const nav::ImuSensorConfig grade = nav::imu_grade_config(nav::ImuGrade::kIndustrial);
  config.ekf.process = nav::process_noise_from_imu(grade, 1.0);
  config.ekf.initial = nav::initial_sigma_from_imu(grade);
  InsNavigator navigator(config);

  const double sigma_at_stop_end = grade.gyro.noise_density / std::sqrt(14.0);
  nav::SimEpoch e;
  bool was_at_rest = false;
  Solution last_at_rest;
  double truth_bias_z = 0.0;
  int stops_checked = 0;
  while (sim.next(e) == nav::SimStatus::kOk) {
    feed_imu_and_wheels(navigator, e);
    if (e.has(nav::SimStream::kBaro)) navigator.update(BaroSample{e.t_s, e.baro.pressure_pa});
    if (!e.has(nav::SimStream::kTruth)) continue;
    const bool at_rest = e.truth.speed_mps < 1e-3;
    if (at_rest && e.t_s > 40.0) {
      navigator.fill(e.t_s, last_at_rest);
      truth_bias_z = sim.imu().gyro_bias_radps().z();
    }
    if (was_at_rest && !at_rest && e.t_s > 40.0) {
      // THEN, the last solution of the stop
      ++stops_checked;
      EXPECT_NEAR(last_at_rest.gyro_bias_z_radps, truth_bias_z, 3.0 * sigma_at_stop_end)
          << "stop ending at " << e.t_s << " s";
    }
    was_at_rest = at_rest;
  }
  EXPECT_EQ(stops_checked, 3);
}

TEST(InsNavigator, AStoredMountingYawTurnsTheImuAttitudeNotTheVehicleHeading) {
  // GIVEN a stored calibration whose IMU sits 2 deg yawed in the vehicle, heading configured (seed 5)
  const nav::TrajectorySpec spec = drive();
  nav::TrajectoryBuildResult built = nav::SegmentTrajectory::build(spec);
  ASSERT_TRUE(built.ok());
  nav::TrajectorySampler sampler(*built.trajectory);
  nav::VehicleSimulator sim(sampler, nav::default_simulator_config(nav::ImuGrade::kIndustrial), 5);
  InsNavigatorConfig config;
  config.common.odometry.geometry = spec.vehicle.geometry;
  config.common.initial_position = spec.start.pos;
  config.common.initial_heading_rad = spec.start.heading_rad;
  config.common.calibration.mount_yaw_rad = 2.0 * kDegToRad;
  InsNavigator navigator(config);
  // WHEN it starts at rest
  nav::SimEpoch e;
  while (!navigator.ekf().initialized() && sim.next(e) == nav::SimStatus::kOk) {
    feed_imu_and_wheels(navigator, e);
  }
  ASSERT_TRUE(navigator.ekf().initialized());
  // THEN the IMU's attitude is the vehicle heading plus the mounting yaw, and the published (vehicle)
  // heading is the configured one
  const nav::Euler imu = nav::euler_from_dcm(navigator.ekf().state().nav.C_b_n);
  EXPECT_NEAR(nav::wrap_pi(imu.yaw_rad - spec.start.heading_rad), 2.0 * kDegToRad, 1e-3);
  Solution s;
  navigator.fill(e.t_s, s);
  EXPECT_NEAR(nav::wrap_pi(s.heading_rad - spec.start.heading_rad), 0.0, 1e-3);
}

}  // namespace
}  // namespace navgw::gw
