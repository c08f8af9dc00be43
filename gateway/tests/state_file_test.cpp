// The state file: the last pose and the learned calibration across restarts, with sanity bounds.
#include "navgw/gateway/state_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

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
                         "gyro_bias_dps = [0.0, 0.0, 0.4]\n# end of the navgw state\n";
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

// The configuration `navgw run` starts from when the state file is `file`: source = "stored", the
// configured pose 45 N, 7 E, 250 m, heading 10 deg.
Config stored_config(const std::filesystem::path& file) {
  Config config;
  config.init.source = InitSource::kStored;
  config.init.state_file = file;
  config.init.latitude_deg = 45.0;
  config.init.longitude_deg = 7.0;
  config.init.height_m = 250.0;
  config.init.heading_deg = 10.0;
  return config;
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// GIVEN a state file that cannot be used, WHEN the configuration applies it, THEN one warning names the
// file and `reason`, and the configured [init] pose is used: the gateway starts.
void expect_configured_pose_with_warning(const std::filesystem::path& file, const std::string& reason) {
  Config config = stored_config(file);
  std::vector<std::string> warnings;
  ASSERT_NO_THROW(warnings = apply_stored_state(config)) << reason;
  ASSERT_EQ(warnings.size(), 1U) << reason;
  EXPECT_NE(warnings[0].find(file.string()), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find(reason), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("starting from the configured [init] pose"), std::string::npos) << warnings[0];
  EXPECT_EQ(config.init.latitude_deg, 45.0);
  EXPECT_EQ(config.init.longitude_deg, 7.0);
  EXPECT_EQ(config.init.heading_deg, 10.0);
  EXPECT_FALSE(config.init.calibration.odo_scale_error.has_value());
}

constexpr const char* kGoodPose =
    "latitude_deg = 37.72\nlongitude_deg = -122.47\nheight_m = 31.6\nheading_deg = 2.0\n";
constexpr const char* kEnd = "# end of the navgw state\n";

TEST(StateFileFaults, EmptyCorruptOrImplausibleFilesFallBackToTheConfiguredPose) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"", "is empty"},
      {"\n  \n", "is empty"},
      {"\x7f\x45\x4c\x46\x02\x01\x01\x03 garbage ]]] = [\n# end of the navgw state\n", ":1:"},
      {std::string(kGoodPose) + "latitude_deg = 1.0\n" + kEnd, "latitude_deg"},  // a key twice: not TOML
      {"latitude_deg = 95.0\nlongitude_deg = 7\nheight_m = 0\nheading_deg = 0\n" + std::string(kEnd),
       "'latitude_deg' = 95 is outside (-90, 90)"},
      {"latitude_deg = 90.0\nlongitude_deg = 7\nheight_m = 0\nheading_deg = 0\n" + std::string(kEnd),
       "'latitude_deg' = 90 is outside (-90, 90)"},
      {"latitude_deg = nan\nlongitude_deg = 7\nheight_m = 0\nheading_deg = 0\n" + std::string(kEnd),
       "'latitude_deg' = nan is outside"},
      {"latitude_deg = 45\nlongitude_deg = 181\nheight_m = 0\nheading_deg = 0\n" + std::string(kEnd),
       "'longitude_deg' = 181 is outside [-180, 180]"},
      {"latitude_deg = 45\nlongitude_deg = 7\nheight_m = 1e6\nheading_deg = 0\n" + std::string(kEnd),
       "'height_m' = 1000000 is outside [-1000, 20000]"},
      {"latitude_deg = 45\nlongitude_deg = 7\nheight_m = 0\nheading_deg = 400\n" + std::string(kEnd),
       "'heading_deg' = 400 is outside [-360, 360]"},
      {"latitude_deg = 45\nlongitude_deg = 7\nheight_m = 0\nheading_deg = -inf\n" + std::string(kEnd),
       "'heading_deg' = -inf is outside"},
      {"latitude_deg = 45\nlongitude_deg = 7\nheight_m = 0\n" + std::string(kEnd),
       "'heading_deg' is missing"},
      {"latitude_deg = \"45\"\nlongitude_deg = 7\nheight_m = 0\nheading_deg = 0\n" + std::string(kEnd),
       "'latitude_deg' is missing or not a number"},
      {kGoodPose, "is truncated"},  // no end line
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::filesystem::path file = test_file("state_fault_" + std::to_string(i) + ".toml");
    std::ofstream(file, std::ios::binary) << cases[i].first;
    expect_configured_pose_with_warning(file, cases[i].second);
  }
}

TEST(StateFileFaults, EveryTruncationOfAWrittenFileIsRefused) {
  // GIVEN a state file as write_state() writes it, cut after every possible byte
  const std::filesystem::path whole = test_file("state_whole.toml");
  write_state(whole, calibrated_solution());
  const std::string text = slurp(whole);
  ASSERT_GT(text.size(), 100U);
  const std::filesystem::path cut = test_file("state_cut.toml");
  for (std::size_t n = 0; n < text.size(); ++n) {
    std::ofstream(cut, std::ios::binary | std::ios::trunc) << text.substr(0, n);
    // THEN none is taken for a state (a number cut to fewer digits would still parse as TOML)
    EXPECT_THROW((void)read_state(cut), ConfigError) << "cut after " << n << " bytes";
  }
  Config config = stored_config(cut);
  EXPECT_EQ(apply_stored_state(config).size(), 1U);
  EXPECT_EQ(config.init.latitude_deg, 45.0);
  // AND the whole file is
  EXPECT_TRUE(read_state(whole).has_value());
}

TEST(StateFileFaults, UnreadableOrNotARegularFileFallsBackToo) {
  // A directory where the file should be, a FIFO (which must not be opened: it would block), a file far
  // larger than a state file (not read into memory).
  const std::filesystem::path dir = test_file("state_is_a_directory");
  std::filesystem::create_directories(dir);
  expect_configured_pose_with_warning(dir, "is not a regular file");
  const std::filesystem::path fifo = test_file("state_fifo");
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_configured_pose_with_warning(fifo, "is not a regular file");
  const std::filesystem::path big = test_file("state_big.toml");
  std::ofstream(big, std::ios::binary) << std::string(kMaxStateFileBytes + 1, '#');
  expect_configured_pose_with_warning(big, "more than a state file's 65536");
  // AND a missing file is no warning at all: the first start
  Config config = stored_config(test_file("state_never_written.toml"));
  std::filesystem::remove(*config.init.state_file);
  EXPECT_TRUE(apply_stored_state(config).empty());
}

TEST(StateFile, OnlyAValidSolutionIsStored) {
  const Solution good = calibrated_solution();
  EXPECT_TRUE(storable(good));
  const auto with = [&](auto change) {
    Solution s = good;
    change(s);
    return storable(s);
  };
  EXPECT_FALSE(with([](Solution& s) { s.mode = NavMode::kInvalid; }));
  EXPECT_FALSE(with([](Solution& s) { s.mode = NavMode::kInitialising; }));
  EXPECT_FALSE(with([](Solution& s) { s.mode = NavMode::kAligning; }));
  EXPECT_TRUE(with([](Solution& s) { s.mode = NavMode::kNavigating; }));
  EXPECT_FALSE(with([](Solution& s) { s.valid = kHeadingValid; }));
  EXPECT_FALSE(with([](Solution& s) { s.valid = kPositionValid; }));
  EXPECT_FALSE(with([](Solution& s) { s.valid |= kNumericalFault; }));
  EXPECT_FALSE(with([](Solution& s) { s.lat_rad = std::numeric_limits<double>::quiet_NaN(); }));
  EXPECT_FALSE(with([](Solution& s) { s.lat_rad = 90.0 * kDeg; }));
  EXPECT_FALSE(with([](Solution& s) { s.lon_rad = -2048.4 * kDeg; }));
  EXPECT_FALSE(with([](Solution& s) { s.h_m = std::numeric_limits<double>::infinity(); }));
  EXPECT_FALSE(with([](Solution& s) { s.heading_rad = 7.0 * std::numbers::pi; }));
}

TEST(StateFile, AnUnwritablePathIsAConfigurationErrorNamingTheKey) {
  const std::filesystem::path dir = test_file("state_writable");
  std::filesystem::create_directories(dir);
  // GIVEN a directory that takes files, with the temporary a writer killed mid-write left, THEN no error,
  // and the state file and nothing else is left in it
  std::ofstream(dir / "state.toml") << "kept";
  std::ofstream(dir / ".state.toml.00000000deadbeef.tmp") << "latitude_deg = 1";
  EXPECT_NO_THROW(check_state_file_writable(dir / "state.toml"));
  EXPECT_EQ(std::vector<std::filesystem::path>(std::filesystem::directory_iterator(dir), {}),
            std::vector<std::filesystem::path>{dir / "state.toml"});
  EXPECT_EQ(slurp(dir / "state.toml"), "kept");
  std::filesystem::remove(dir / "state.toml");
  // GIVEN a missing directory, or a directory at the path, THEN the key, the path and the reason
  for (const std::filesystem::path& bad : {dir / "missing" / "state.toml", dir}) {
    try {
      check_state_file_writable(bad);
      ADD_FAILURE() << bad << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("init.state_file = \"" + bad.string() + "\": "), std::string::npos)
          << e.what();
    }
  }
}

// The state of the k-th write of the power-loss test: a position and heading that differ per write.
Solution nth_solution(int k) {
  Solution s = calibrated_solution();
  s.lat_rad = (37.0 + 1e-4 * k) * kDeg;
  s.heading_rad = (0.01 * k) * kDeg;
  return s;
}

TEST(StateFilePowerLoss, KilledWhileWritingTheFileIsTheOldStateOrTheNew) {
  // GIVEN a process that writes the state file as fast as it can, each write a new state
  const std::filesystem::path file = test_file("state_power_loss.toml");
  write_state(file, nth_solution(0));
  std::mt19937 random(20261218);  // fixed seed: the kill instants are reproducible in distribution
  std::uniform_int_distribution<int> delay_us(200, 20000);
  int killed_while_writing = 0;
  for (int round = 0; round < 25; ++round) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int k = 1;; ++k)
        write_state(file, nth_solution(k));
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(random)));
    // WHEN it is killed outright (SIGKILL: no handler, no destructor, no flush runs)
    ASSERT_EQ(::kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    // THEN the file is a whole state, one of those written, and no warning is needed to read it
    const std::optional<StoredState> s = read_state(file);
    ASSERT_TRUE(s.has_value()) << "round " << round;
    const double k = (s->latitude_deg - 37.0) / 1e-4;
    EXPECT_NEAR(k, std::round(k), 1e-3) << "round " << round;
    EXPECT_NEAR(s->heading_deg, 0.01 * std::round(k), 1e-4) << "round " << round;
    EXPECT_TRUE(s->warnings.empty());
    // Temporaries left by the killed writer (a kill between open and rename) count the kills that hit
    // a write in progress; they are never read and remove_output() clears them.
    for (const auto& entry : std::filesystem::directory_iterator(file.parent_path())) {
      const std::string name = entry.path().filename().string();
      if (name.starts_with(".state_power_loss.toml.")) {
        ++killed_while_writing;
        std::filesystem::remove(entry.path());
      }
    }
  }
  // AND the kills did land inside writes, so that the test shows something
  EXPECT_GT(killed_while_writing, 0);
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
