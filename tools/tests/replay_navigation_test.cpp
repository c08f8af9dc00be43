// The navigators through the whole gateway path: CAN logs (simulated with `navgw sim`, or the real RAV4
// segment) replayed by run_replay with a shipped configuration, compared with the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "navgw/gateway/config.hpp"
#include "navgw/tools/replay.hpp"
#include "shipped_config.hpp"

namespace navgw::gw {
namespace {

// The example configuration (gateway/config/vehicle_sensors.toml) switched to the Kalman filter with the
// simulated GNSS receiver mapped, its relative paths made absolute, written next to the test's outputs as
// `file_name` (one per test: ctest runs the cases in parallel processes).
std::string ins_config(const std::string& file_name) {
  std::string text = test::shipped_config_text("vehicle_sensors.toml");
  EXPECT_EQ(test::replace_all(text, "mode = \"auto\"", "mode = \"ins\""), 1U);
  test::replace_all(text, "../../dbc/", std::string(NAVGW_SOURCE_DIR) + "/dbc/");
  test::add_simulated_gnss(text);
  return test::write_test_config(text, file_name);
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
  const Config config = load_config(ins_config("ins_replay.toml"));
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
  // ins_config's configuration with the wheels' latency and GNSS for the first 150 s
  std::ifstream in(ins_config(name + "_base.toml"));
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
  EXPECT_NEAR(aligned.heading_deg.rms, prompt.heading_deg.rms, 0.02 * prompt.heading_deg.rms);
  // (the latency matters: on arrival the errors differ by several per cent, so the agreement above is the
  // alignment's doing)
  EXPECT_GT(std::abs(on_arrival.heading_deg.rms - prompt.heading_deg.rms), 0.04 * prompt.heading_deg.rms);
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
    (void)run_replay(load_config(ins_config("ins_bad_truth.toml")), o);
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

// GIVEN the real RAV4 segment with the car's wheel speeds and ESC yaw rate (offset ~0.4 deg/s) and the
// phone's GNSS as CAN frames (docs/examples/rav4_phone_imu.sh), GNSS used for the first 20 s only,
// WHEN replayed with the planar filter, THEN the final horizontal error is below the fusion issue's goal
// of 0.3 % of the 1.01 km (measured 0.193 %, docs/accuracy.md; dead reckoning without GNSS: 7.3 %).
TEST(PlanarNavigator, Rav4SegmentWithTwentySecondsOfGnssEndsWithinPointThreePercent) {
  const std::filesystem::path build = std::filesystem::path(NAVGW_BINARY).parent_path().parent_path();
  const std::string script = std::string(NAVGW_SOURCE_DIR) + "/docs/examples/rav4_phone_imu.sh";
  const std::string command = "'" + script + "' '" + build.string() + "' >/dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const Config config = load_config(std::string(NAVGW_SOURCE_DIR) + "/gateway/config/rav4_ins.toml");
  ReplayOptions o;
  o.log = build / "examples/rav4_phone/can_phone.log";
  o.truth = std::string(NAVGW_TESTDATA) + "/comma2k19_rav4/truth.csv";
  o.out_dir = std::string(NAVGW_TEST_OUTPUT_DIR) + "/rav4_ins";
  const ReplayResult r = run_replay(config, o);
  ASSERT_TRUE(r.truth.has_value());
  std::printf("RAV4 planar filter: %s\n", describe(*r.truth).c_str());
  EXPECT_GT(r.truth->compared, 5900U);
  EXPECT_GT(r.truth->truth_distance_m, 1000.0);
  EXPECT_LT(r.truth->horizontal_m.last, 0.003 * r.truth->truth_distance_m);
}

}  // namespace
}  // namespace navgw::gw
