// InsNavigator on simulated samples (nav's VehicleSimulator): a parked start, then a drive with GNSS.
#include "navgw/fusion/ins_navigator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "navgw/gateway/config.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/sim/sensor_sim.hpp"
#include "navgw/sim/trajectory.hpp"
#include "navgw/tools/replay.hpp"
#include "shipped_config.hpp"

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
  if (e.has(nav::SimStream::kImu)) navigator.on_imu({e.t_s, e.imu.omega_ib_b_radps, e.imu.f_ib_b_mps2});
  if (e.has(nav::SimStream::kWheels)) {
    WheelSample w;
    w.t_s = e.t_s;
    w.speed = e.wheels.speed_mps;
    w.valid = {true, true, true, true};
    navigator.on_wheels(w);
  }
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
  config.odometry.geometry = spec.vehicle.geometry;
  config.initial_heading_rad = spec.start.heading_rad + 0.01;
  config.initial_heading_sigma_rad = 0.03;
  config.has_baro = true;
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
    if (e.has(nav::SimStream::kBaro)) navigator.on_baro(e.t_s, e.baro.pressure_pa);
    if (e.has(nav::SimStream::kGnss) && e.gnss.fix) {
      GnssSample g{e.t_s, e.gnss.pos.lat_rad, e.gnss.pos.lon_rad, e.gnss.pos.h_m, e.gnss.v_eb_n_mps};
      g.sigma_horizontal_m = 8.0;  // the simulated GNSS error is correlated over 30 s
      navigator.on_gnss(g);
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
  config.odometry.geometry = spec.vehicle.geometry;
  config.initial_heading_sigma_rad = 0.03;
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
      navigator.on_gnss(g);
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

TEST(InsNavigator, AStoredMountingYawTurnsTheImuAttitudeNotTheVehicleHeading) {
  // GIVEN a stored calibration whose IMU sits 2 deg yawed in the vehicle, heading configured (seed 5)
  const nav::TrajectorySpec spec = drive();
  nav::TrajectoryBuildResult built = nav::SegmentTrajectory::build(spec);
  ASSERT_TRUE(built.ok());
  nav::TrajectorySampler sampler(*built.trajectory);
  nav::VehicleSimulator sim(sampler, nav::default_simulator_config(nav::ImuGrade::kIndustrial), 5);
  InsNavigatorConfig config;
  config.odometry.geometry = spec.vehicle.geometry;
  config.initial_position = spec.start.pos;
  config.initial_heading_rad = spec.start.heading_rad;
  config.calibration.mount_yaw_rad = 2.0 * kDegToRad;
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

// The example configuration (gateway/config/vehicle_sensors.toml) switched to the Kalman filter with the
// simulated GNSS receiver mapped, its relative paths made absolute, written next to the test's outputs.
std::string ins_config() {
  std::string text = test::shipped_config_text("vehicle_sensors.toml");
  EXPECT_EQ(test::replace_all(text, "mode = \"auto\"", "mode = \"ins\""), 1U);
  test::replace_all(text, "../../dbc/", std::string(NAVGW_SOURCE_DIR) + "/dbc/");
  test::replace_all(text, "[output]", R"([inputs.gnss]
bus = "vehicle"
latitude = "GNSS_POSITION.GNSS_LATITUDE"
longitude = "GNSS_POSITION.GNSS_LONGITUDE"
altitude = "GNSS_ALTITUDE.GNSS_ALTITUDE"
vel_n = "GNSS_VELOCITY.GNSS_VEL_N"
vel_e = "GNSS_VELOCITY.GNSS_VEL_E"
vel_d = "GNSS_VELOCITY.GNSS_VEL_D"
fix = "GNSS_ALTITUDE.GNSS_FIX_TYPE"
min_fix = 3

[output])");
  return test::write_test_config(text, "ins.toml");
}

// GIVEN two minutes of the simulated urban drive with GNSS (industrial IMU, seed 3), WHEN replayed with
// navigation.mode = "ins", THEN the gateway runs the Kalman filter: it navigates with GNSS for most of the
// drive and stays within a few metres of the truth.
TEST(InsMode, ReplayOfASimulatedDriveWithGnssNavigatesOnTheFilter) {
  const std::string dir = NAVGW_TEST_OUTPUT_DIR;
  const std::string log = dir + "/ins_drive.log";
  const std::string truth = dir + "/ins_truth.csv";
  const std::string command = std::string("'") + NAVGW_BINARY +
                              "' sim urban --duration 120 --gnss --seed 3 --dbc '" + NAVGW_SOURCE_DIR +
                              "/dbc/vehicle_sensors.dbc' --out-log '" + log + "' --truth '" + truth +
                              "' 2>/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const Config config = load_config(ins_config());
  EXPECT_EQ(config.navigation.mode, NavigationMode::kFilter);
  ReplayOptions o;
  o.log = log;
  o.truth = truth;
  o.out_dir = dir + "/ins_replay";
  const ReplayResult r = run_replay(config, o);
  ASSERT_TRUE(r.truth.has_value());
  std::printf("INS replay: %s\n", describe(*r.truth).c_str());
  EXPECT_GT(r.truth->compared, 9000U);
  EXPECT_LT(r.truth->horizontal_m.rms, 5.0);
  EXPECT_LT(r.truth->heading_deg.rms, 2.0);
}

// A scenario of six town blocks (stops, 90 degree turns, 50 km/h; parked facing east like the shipped
// configuration's start) whose wheel-speed frames leave
// `wheel_latency_ms` after the instant they describe; simulated into `log` and `truth`.
void simulate_town_blocks(double wheel_latency_ms, const std::string& log, const std::string& truth) {
  std::string scenario =
      "name = \"town blocks\"\n[start]\nlat_deg = 48.137154\nlon_deg = 11.576124\n"
      "h_m = 567\nheading_deg = 90\n[sensors]\ngrade = \"industrial\"\n"
      "[sensors.latency_ms]\nwheels = " +
      std::to_string(wheel_latency_ms) + "\n[[segment]]\ntype = \"stop\"\nduration_s = 30\n";
  for (int i = 0; i < 6; ++i) {
    scenario += std::string("[[segment]]\ntype = \"speed\"\nspeed_kmh = 50\naccel_mps2 = 2.0\n") +
                "[[segment]]\ntype = \"straight\"\ndistance_m = 300\n[[segment]]\ntype = \"turn\"\n" +
                "direction = \"" + (i % 2 == 0 ? "right" : "left") +
                "\"\nradius_m = 30\nangle_deg = 90\ntransition_s = 1\n" +
                "[[segment]]\ntype = \"straight\"\ndistance_m = 200\n[[segment]]\ntype = \"speed\"\n" +
                "speed_mps = 0\naccel_mps2 = 2.0\n[[segment]]\ntype = \"stop\"\nduration_s = 10\n";
  }
  const std::string path = test::write_test_config(scenario, "town_blocks.toml");
  const std::string command = std::string("'") + NAVGW_BINARY + "' sim --scenario '" + path +
                              "' --gnss --seed 4 --dbc '" + NAVGW_SOURCE_DIR +
                              "/dbc/vehicle_sensors.dbc' --out-log '" + log + "' --truth '" + truth +
                              "' 2>/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

TruthComparisonReport replay_town_blocks(const std::string& log, const std::string& truth,
                                         const std::string& wheel_delay, const std::string& name) {
  // ins_config() with the wheels' latency and GNSS for the first 150 s
  std::ifstream in(ins_config());
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  EXPECT_EQ(test::replace_all(text, "signed = false", "signed = false\n" + wheel_delay), 1U);
  EXPECT_EQ(test::replace_all(text, "min_fix = 3", "min_fix = 3\nstop_after_s = 150"), 1U);
  const std::string config_path = test::write_test_config(text, name + ".toml");
  const std::string dir = NAVGW_TEST_OUTPUT_DIR;
  ReplayOptions o;
  o.log = log;
  o.truth = truth;
  o.out_dir = dir + "/" + name;
  const ReplayResult r = run_replay(load_config(config_path), o);
  EXPECT_TRUE(r.truth.has_value());
  std::printf("%s: %s\n", name.c_str(), describe(*r.truth).c_str());
  return *r.truth;
}

// GIVEN six town blocks whose wheel speeds reach the bus 80 ms after the instant they describe (a slow
// ESC), GNSS for the first 150 s, WHEN replayed with inputs.wheels.delay_s = 0.08, THEN the filter fuses
// each wheel speed with the IMU of its time and navigates exactly as on the same drive without latency,
// where fusing on arrival pairs each speed with the IMU of 80 ms later and navigates differently.
TEST(InsMode, WheelSpeedLatencyIsAlignedToImuTime) {
  const std::string dir = NAVGW_TEST_OUTPUT_DIR;
  simulate_town_blocks(80.0, dir + "/late_wheels.log", dir + "/late_wheels_truth.csv");
  simulate_town_blocks(0.0, dir + "/prompt_wheels.log", dir + "/prompt_wheels_truth.csv");
  const TruthComparisonReport aligned = replay_town_blocks(
      dir + "/late_wheels.log", dir + "/late_wheels_truth.csv", "delay_s = 0.08", "aligned");
  const TruthComparisonReport on_arrival =
      replay_town_blocks(dir + "/late_wheels.log", dir + "/late_wheels_truth.csv", "", "on_arrival");
  const TruthComparisonReport prompt =
      replay_town_blocks(dir + "/prompt_wheels.log", dir + "/prompt_wheels_truth.csv", "", "prompt");
  EXPECT_NEAR(aligned.horizontal_m.rms, prompt.horizontal_m.rms, 0.01 * prompt.horizontal_m.rms);
  EXPECT_NEAR(aligned.horizontal_m.max_abs, prompt.horizontal_m.max_abs, 0.01 * prompt.horizontal_m.max_abs);
  EXPECT_NEAR(aligned.heading_deg.rms, prompt.heading_deg.rms, 0.01 * prompt.heading_deg.rms);
  // (the latency matters: on arrival the errors differ by several per cent, so the agreement above is the
  // alignment's doing)
  EXPECT_GT(std::abs(on_arrival.horizontal_m.rms - prompt.horizontal_m.rms), 0.05 * prompt.horizontal_m.rms);
  // The output is for the present: the solutions span the drive as without the horizon.
  EXPECT_NEAR(static_cast<double>(aligned.compared), static_cast<double>(prompt.compared), 20.0);
}

// GIVEN a truth file with a bad number on line 3, WHEN a replay compares with it (the truth loads beside
// the replay), THEN the replay fails with the file, line and field.
TEST(InsMode, ABadTruthFileFailsTheReplayWithItsLine) {
  const std::string dir = NAVGW_TEST_OUTPUT_DIR;
  const std::string truth = dir + "/bad_truth.csv";
  std::ofstream(truth) << "t,lat_deg,lon_deg,h_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg\n"
                       << "1700000000,48.1,11.5,567,0,0,0,0,0,90\n"
                       << "1700000001,48.1,11.5,5x7,0,0,0,0,0,90\n";
  const std::string log = dir + "/short_drive.log";
  const std::string command = std::string("'") + NAVGW_BINARY + "' sim urban --duration 5 --dbc '" +
                              NAVGW_SOURCE_DIR + "/dbc/vehicle_sensors.dbc' --out-log '" + log +
                              "' 2>/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  ReplayOptions o;
  o.log = log;
  o.truth = truth;
  o.out_dir = dir + "/bad_truth_replay";
  try {
    (void)run_replay(load_config(ins_config()), o);
    ADD_FAILURE() << "replayed against a bad truth file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad_truth.csv:3: field 4 (h_m): '5x7' is not a number"),
              std::string::npos)
        << e.what();
  }
}

// GIVEN navigation.mode = "ins" with neither a six-axis IMU nor an ESC yaw rate (heading from odometry),
// THEN the configuration is refused with the reason.
TEST(InsMode, NeedsAnImuOrAnEscYawRate) {
  std::string text = test::shipped_config_text("rav4.toml");
  ASSERT_EQ(test::replace_all(text, "mode = \"dead_reckoning\"", "mode = \"ins\""), 1U);
  ASSERT_EQ(test::replace_all(text, "heading = \"gyro\"", "heading = \"odometry\""), 1U);
  const std::size_t esc = text.find("[inputs.esc]");
  ASSERT_NE(esc, std::string::npos);
  text.erase(esc, text.find("[output]") - esc);
  const std::string probe = test::write_test_config(text, "ins_no_rate.toml");
  try {
    (void)load_config(probe);
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(
        std::string(e.what()).find("needs a six-axis [inputs.imu] (the strapdown filter) or an [inputs.esc]"),
        std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace navgw::gw
