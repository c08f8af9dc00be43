#include "navgw/tools/replay_files.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "json_reader.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"
#include "xml_reader.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(ReplayFiles, WritesEveryFileFromOneSolutionStream) {
  // GIVEN a 60 s northbound truth at 10 Hz and solutions at 5 Hz, 2 m east of it, that start initialising,
  // navigate, lose their position for 5 s and continue dead reckoning
  const nav::Geodetic origin{37.72 * kDegToRad, -122.47 * kDegToRad, 30.0};
  std::vector<TrajectoryPoint> truth;
  for (int i = 0; i <= 600; ++i) {
    const nav::Geodetic g = nav::geodetic_from_ned({1.5 * i, 0.0, 0.0}, origin);
    truth.push_back({100.0 + 0.1 * i, g.lat_rad, g.lon_rad, g.h_m, 15.0, 0.0, 0.0, 0.0, 0.0, 0.0});
  }
  const std::filesystem::path dir = std::filesystem::path(NAVGW_TEST_OUTPUT_DIR) / "replay_files";
  std::filesystem::remove_all(dir);
  ReplayFilesOptions options;
  options.directory = dir;
  options.name = "test drive";
  options.utc_minus_t_s = 1.7e9;
  ReplayFiles files(options, truth);
  for (int k = 0; k < 300; ++k) {
    const double t = 100.0 + 0.2 * k;
    const nav::Geodetic g = nav::geodetic_from_ned({15.0 * (t - 100.0), 2.0, 0.0}, origin);
    Solution s;
    s.t_s = t;
    s.lat_rad = g.lat_rad;
    s.lon_rad = g.lon_rad;
    s.h_m = g.h_m;
    s.distance_m = 15.0 * (t - 100.0);
    s.mode = k < 5 ? NavMode::kInitialising : k < 150 ? NavMode::kNavigating : NavMode::kDeadReckoning;
    s.valid = k < 5 || (k >= 150 && k < 175) ? 0 : kPositionValid | kAltitudeValid | kHeadingValid;
    files.add(s);
  }
  RunCounters counters;
  counters.input_frames = 1234;
  SummaryInputs inputs;
  inputs.truth = "truth.csv";
  files.finish(inputs, counters);

  // THEN the seven files exist and read back
  for (const char* name : {"trajectory.csv", "trajectory.gpx", "trajectory.geojson", "summary.json",
                           "trajectory.svg", "errors.svg"})
    EXPECT_TRUE(std::filesystem::exists(dir / name)) << name;
  EXPECT_EQ(files.files().size(), 6U);

  const TrajectoryLoad csv = load_trajectory_csv(dir / "trajectory.csv");
  ASSERT_TRUE(csv.ok());
  EXPECT_EQ(csv.points.size(), 300U - 5U - 25U);  // only solutions with a position

  const test::XmlElement gpx = test::parse_xml(slurp(dir / "trajectory.gpx"));
  EXPECT_EQ(gpx.find_all("trkseg").size(), 2U);  // split by the 5 s without position
  EXPECT_EQ(gpx.find_all("trkpt").size(), 270U);
  EXPECT_EQ(gpx.find_all("time").at(0)->text, "2023-11-14T22:15:01.000Z");  // t = 101 s + 1.7e9 s

  const test::Json geojson = test::parse_json(slurp(dir / "trajectory.geojson"));
  ASSERT_EQ(geojson["features"].array.size(), 2U);
  EXPECT_EQ(geojson["features"][0]["properties"]["mode"].string, "navigating");
  EXPECT_EQ(geojson["features"][1]["properties"]["mode"].string, "dead_reckoning");

  const test::Json summary = test::parse_json(slurp(dir / "summary.json"));
  EXPECT_EQ(summary["frames"]["input"].number, 1234.0);
  EXPECT_EQ(summary["truth"]["compared"].number, 270.0);
  EXPECT_NEAR(summary["truth"]["horizontal_m"]["rms"].number, 2.0, 1e-3);
  EXPECT_NEAR(summary["modes"]["initialising"]["seconds"].number, 1.0, 1e-6);

  EXPECT_NE(test::parse_xml(slurp(dir / "trajectory.svg")).find_id("truth"), nullptr);
  EXPECT_NE(test::parse_xml(slurp(dir / "errors.svg")).find_id("horizontal-error-0"), nullptr);
}

TEST(ReplayFiles, WithoutFinishNoFileAppearsUnderItsName) {
  // GIVEN a directory with a previous run's files and one of another program
  const std::filesystem::path dir = std::filesystem::path(NAVGW_TEST_OUTPUT_DIR) / "replay_files_unfinished";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const std::string_view name : kReplayFileNames)
    std::ofstream(dir / name) << "previous run";
  std::ofstream(dir / "notes.txt") << "mine";
  // WHEN a run starts by removing the previous run's files, and stops (an exception) before finish()
  remove_previous_run(dir, {});
  {
    ReplayFilesOptions options;
    options.directory = dir;
    ReplayFiles files(options, std::nullopt);
    Solution s;
    s.mode = NavMode::kNavigating;
    s.valid = kPositionValid;
    files.add(s);
    EXPECT_TRUE(files.files().empty());
  }
  // THEN only the other program's file is left: no trajectory cut short, no summary of the previous run
  EXPECT_EQ(std::vector<std::filesystem::path>(std::filesystem::directory_iterator(dir), {}),
            std::vector<std::filesystem::path>{dir / "notes.txt"});
}

TEST(ReplayFiles, NamesTheDirectoryItCannotCreate) {
  ReplayFilesOptions options;
  options.directory = "/proc/navgw-cannot-create";
  try {
    ReplayFiles files(options, std::nullopt);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/navgw-cannot-create"), std::string::npos);
  }
}

}  // namespace
}  // namespace navgw::gw
