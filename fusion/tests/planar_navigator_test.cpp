// PlanarNavigator (navigation.mode = "ins" with an ESC cluster) on simulated samples (sim's
// VehicleSimulator: ESC grade yaw rate, wheels, GNSS). Its replay of the real RAV4 segment is in
// tools/tests/replay_navigation_test.cpp.
#include "navgw/fusion/planar_navigator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "navgw/fusion/dr_navigator.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/sim/sensor_sim.hpp"
#include "navgw/sim/trajectory.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;

constexpr double kGnssOffS = 70.0;  // GNSS for the first 70 s of the drive, then none

nav::TrajectorySpec drive() {
  nav::TrajectorySpec spec;
  spec.start.pos = {48.137154 * kDegToRad, 11.576124 * kDegToRad, 567.0};
  spec.start.heading_rad = 30.0 * kDegToRad;
  using nav::TurnDirection;
  spec.segments = {nav::StopSegment{5.0, false},
                   nav::SpeedSegment{10.0, 1.5},
                   nav::StraightSegment{150.0, 0.0},
                   nav::TurnSegment{TurnDirection::kRight, 30.0, 90.0 * kDegToRad, 1.0},
                   nav::SpeedSegment{18.0, 1.0},
                   nav::StraightSegment{400.0, 0.0},
                   nav::TurnSegment{TurnDirection::kLeft, 60.0, 120.0 * kDegToRad, 1.0},
                   nav::SpeedSegment{8.0, 1.0},
                   nav::StraightSegment{300.0, 0.0},
                   nav::SpeedSegment{0.0, 1.5},
                   nav::StopSegment{10.0, false},  // a traffic light: zero-rate updates recalibrate
                   nav::SpeedSegment{8.0, 1.5},
                   nav::TurnSegment{TurnDirection::kLeft, 25.0, 90.0 * kDegToRad, 1.0},
                   nav::SpeedSegment{15.0, 1.0},
                   nav::StraightSegment{600.0, 0.0}};
  return spec;
}

TEST(PlanarNavigator, GnssCalibratesTheEscYawRateThenTheFilterDeadReckonsOnIt) {
  // GIVEN an ESC cluster (yaw rate of the ESC grade: 0.5 deg/s turn-on bias, 1 % scale factor,
  // Gauss-Markov bias wander), rear wheels with radius errors and 10 Hz GNSS from the simulator (seed 7),
  // the pose configured at the start; and, on the same samples, the dead reckoner with its bias learned at
  // standstill
  const nav::TrajectorySpec spec = drive();
  nav::TrajectoryBuildResult built = nav::SegmentTrajectory::build(spec);
  ASSERT_TRUE(built.ok());
  nav::TrajectorySampler sampler(*built.trajectory);
  nav::SimulatorConfig sc = nav::default_simulator_config(nav::ImuGrade::kIndustrial);
  sc.period_ns[nav::stream_index(nav::SimStream::kGnss)] = 100'000'000;
  nav::VehicleSimulator sim(sampler, sc, 7);

  PlanarNavigatorConfig config;
  config.common.odometry.geometry = spec.vehicle.geometry;
  const nav::ImuSensorConfig esc = nav::imu_grade_config(nav::ImuGrade::kAutomotiveEsc);
  config.ekf.process = nav::planar_process_noise_from_imu(esc);
  config.ekf.initial = nav::planar_initial_sigma_from_imu(esc);
  config.common.initial_position = spec.start.pos;
  config.common.initial_heading_rad = spec.start.heading_rad + 0.02;
  config.common.initial_heading_sigma_rad = 0.05;
  config.initial_position_sigma_m = 1.0;
  PlanarNavigator navigator(config);
  DrNavigatorConfig dr_config;
  dr_config.common.odometry.geometry = spec.vehicle.geometry;
  dr_config.rate_source = RateSource::kEsc;
  dr_config.common.initial_position = spec.start.pos;
  dr_config.common.initial_heading_rad = spec.start.heading_rad + 0.02;
  DeadReckoningNavigator dead_reckoner(dr_config);

  nav::SimEpoch e;
  nav::VehicleTruth truth;
  Solution at_rest, with_gnss;
  double distance_unaided_m = 0.0, max_error_unaided_m = 0.0, max_error_dr_m = 0.0;
  nav::Vec3 last_pos_ned = nav::Vec3::Zero();
  nav::ImuMeasurement last_imu;  // the six-axis IMU stands in for the true rates and specific force
  const auto horizontal_error = [&](const Navigator& n, double t_s) {
    Solution s;
    n.fill(t_s, s);
    const nav::Vec3 d = nav::ned_from_geodetic({s.lat_rad, s.lon_rad, s.h_m}, truth.nav.pos);
    return std::hypot(d.x(), d.y());
  };
  while (sim.next(e) == nav::SimStatus::kOk) {
    // WHEN the samples are fed in time order as the pipeline does, GNSS only for the first 70 s
    const double t = e.t_s;  // the segment trajectory's time starts at 0
    if (e.has(nav::SimStream::kEsc)) {
      const EscSample rate{e.t_s, e.esc.omega_ib_b_radps.z(), {}, {}};
      navigator.update(rate);
      dead_reckoner.update(rate);
    }
    if (e.has(nav::SimStream::kWheels)) {
      WheelSample w;
      w.t_s = e.t_s;
      w.speed = e.wheels.speed_mps;
      w.valid = {true, true, true, true};
      navigator.update(w);
      dead_reckoner.update(w);
    }
    if (e.has(nav::SimStream::kGnss) && e.gnss.fix && t < kGnssOffS) {
      GnssSample g{e.t_s, e.gnss.pos.lat_rad, e.gnss.pos.lon_rad, e.gnss.pos.h_m, e.gnss.v_eb_n_mps};
      g.sigma_horizontal_m = 4.0;  // the simulated GNSS error is correlated over 30 s
      g.sigma_velocity_mps = 0.1;
      navigator.update(g);
    }
    if (e.has(nav::SimStream::kImu)) last_imu = e.imu;
    if (e.has(nav::SimStream::kTruth)) {
      truth = e.truth;
      const nav::Vec3 p = nav::ned_from_geodetic(truth.nav.pos, spec.start.pos);
      if (t >= kGnssOffS) {
        distance_unaided_m += (p - last_pos_ned).head<2>().norm();
        max_error_unaided_m = std::max(max_error_unaided_m, horizontal_error(navigator, e.t_s));
      }
      max_error_dr_m = std::max(max_error_dr_m, horizontal_error(dead_reckoner, e.t_s));
      last_pos_ned = p;
    }
    if (std::abs(t - 3.0) < 1e-9) navigator.fill(e.t_s, at_rest);
    if (std::abs(t - (kGnssOffS - 1.0)) < 1e-9) navigator.fill(e.t_s, with_gnss);
  }
  Solution end;
  navigator.fill(truth.nav.t_s, end);
  // The bias the filter can see: the ESC's bias plus its g-sensitivity and cross-coupling acting on the
  // current specific force and rates (imu_model.hpp); its scale factor is the filter's k.
  const nav::ImuErrorModel& m = sim.esc().switch_on_errors();
  nav::Mat3 cross = m.M_g;
  cross.diagonal().setZero();
  const double bias_truth = sim.esc().gyro_bias_radps().z() +
                            (m.G_g_radps_per_mps2 * last_imu.f_ib_b_mps2).z() +
                            (cross * last_imu.omega_ib_b_radps).z();
  const double sigma_bias = navigator.ekf().sigmas()(nav::planar_ekf::kYawRateBias);
  std::printf(
      "planar filter: yaw-rate bias %.4f deg/s (truth %.4f, sigma %.4f), yaw-rate scale %.4f (truth %.4f), "
      "max horizontal error %.2f m over %.0f m without GNSS; dead reckoning without GNSS: max %.2f m\n",
      end.gyro_bias_z_radps / kDegToRad, bias_truth / kDegToRad, sigma_bias / kDegToRad,
      navigator.ekf().state().yaw_rate_scale_error, -m.M_g(2, 2) / (1.0 + m.M_g(2, 2)), max_error_unaided_m,
      distance_unaided_m, max_error_dr_m);

  // THEN it holds still at rest (zero-rate updates), navigates with GNSS, and dead-reckons after it
  EXPECT_EQ(at_rest.mode, NavMode::kAligning);
  EXPECT_NE(at_rest.events & kZaruActive, 0);
  EXPECT_EQ(with_gnss.mode, NavMode::kNavigating);
  EXPECT_NE(with_gnss.used & kSensorGnss, 0);
  // AND its integrity outputs are the planar filter's: GNSS innovations inside the gate, nothing rejected
  EXPECT_EQ(with_gnss.filter, FilterKind::kPlanar);
  EXPECT_GT(with_gnss.pos_test_ratio, 0.0);
  EXPECT_LT(with_gnss.pos_test_ratio, 1.0);
  EXPECT_GT(with_gnss.vel_test_ratio, 0.0);
  EXPECT_GT(with_gnss.odo_test_ratio, 0.0);
  EXPECT_EQ(with_gnss.gnss_rejects, 0U);
  EXPECT_EQ(with_gnss.filter_resets, 0U);
  EXPECT_EQ(end.mode, NavMode::kCoasting);
  EXPECT_EQ(end.valid & kNumericalFault, 0);
  EXPECT_EQ(end.valid & kAttitudeValid, 0);  // roll and pitch are not estimated
  for (std::uint8_t bit : {kHeadingValid, kVelocityValid, kPositionValid, kCalibrationValid})
    EXPECT_NE(end.valid & bit, 0) << static_cast<int>(bit);
  // AND the yaw-rate bias and scale factor are found (the scale within 0.3 % of the truth's 2.1 %)
  EXPECT_NEAR(end.gyro_bias_z_radps, bias_truth, 3.0 * sigma_bias);
  EXPECT_NEAR(navigator.ekf().state().yaw_rate_scale_error, -m.M_g(2, 2) / (1.0 + m.M_g(2, 2)), 0.003);
  // AND without GNSS the calibrated filter drifts far less than dead reckoning on the raw ESC, whose
  // turn-on bias is learned only at the stops (measured: 31.9 m against 62.8 m over the whole drive), and
  // stays below 3 % of the distance (the ESC's Gauss-Markov bias wander of 0.05 deg/s sets the floor)
  EXPECT_GT(distance_unaided_m, 1000.0);
  EXPECT_LT(max_error_unaided_m, 0.75 * max_error_dr_m);
  EXPECT_LT(max_error_unaided_m, 0.03 * distance_unaided_m);
}

}  // namespace
}  // namespace navgw::gw
