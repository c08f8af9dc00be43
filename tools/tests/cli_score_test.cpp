// `navgw replay --score-from`: the real binary on a short simulated drive, its summary.json score checked
// against the truth file read here.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "json_reader.hpp"
#include "navgw/tools/trajectory_io.hpp"
#include "navgw/tools/truth_compare.hpp"
#include "test_files.hpp"

namespace navgw::gw {
namespace {

const std::string kSource = NAVGW_SOURCE_DIR;

// The exit status of `navgw ARGS`, its console into `console`.
int navgw(const std::string& args, const std::filesystem::path& console) {
  const std::string command =
      std::string("'") + NAVGW_BINARY + "' " + args + " >'" + console.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// GIVEN 150 s of the urban drive (parked for the first 20 s, a traffic-light stop later), WHEN replayed with
// the shipped configuration and --score-from 60, THEN summary.json's truth.score covers the truth after
// 60 s: its distance is the truth's path length from there, its final error the comparison's final error,
// and the parked start is not part of it; with --score-from 0 the parked start's steps are.
TEST(ReplayScore, ScoreFromReportsTheDistanceHeadingAndStepsAfterTheStart) {
  const std::filesystem::path dir = test::test_dir("replay_score");
  ASSERT_EQ(
      navgw("sim urban --duration 150 --seed 4 --dbc '" + kSource + "/dbc/vehicle_sensors.dbc' --out-log '" +
                (dir / "drive.log").string() + "' --truth '" + (dir / "truth.csv").string() + "'",
            dir / "sim.txt"),
      0)
      << test::slurp(dir / "sim.txt");
  const auto replay = [&](const std::string& from, const std::string& out) {
    return navgw("replay --config '" + kSource + "/gateway/config/vehicle_sensors.toml' '" +
                     (dir / "drive.log").string() + "' --truth '" + (dir / "truth.csv").string() +
                     "' --out '" + (dir / out).string() + "' --score-from " + from,
                 dir / (out + ".txt"));
  };
  ASSERT_EQ(replay("60", "from60"), 0) << test::slurp(dir / "from60.txt");
  ASSERT_EQ(replay("0", "from0"), 0) << test::slurp(dir / "from0.txt");

  const TrajectoryLoad truth = load_trajectory_csv(dir / "truth.csv");
  ASSERT_TRUE(truth.ok());
  const TruthComparison reference(truth.points);
  const test::Json summary = test::parse_json(test::slurp(dir / "from60" / "summary.json"));
  const test::Json& t = summary["truth"];
  const test::Json& s = t["score"];
  const double start_s = truth.points.front().t_s + 60.0;
  EXPECT_EQ(s["from_s"].number, 60.0);
  EXPECT_NEAR(s["start_s"].number, start_s, 1e-6);
  const double last_s = summary["time"]["last_solution_s"].number;
  EXPECT_NEAR(s["last_s"].number, last_s, 0.02);  // the position stays valid to the end
  EXPECT_NEAR(s["distance_m"].number,
              reference.truth_distance_to(s["last_s"].number) - reference.truth_distance_to(start_s), 0.05);
  EXPECT_GT(s["distance_m"].number, 500.0);
  EXPECT_EQ(s["final_horizontal_m"].number, t["horizontal_m"]["final"].number);
  EXPECT_NEAR(s["final_horizontal_percent_of_distance"].number,
              100.0 * s["final_horizontal_m"].number / s["distance_m"].number, 1e-4);
  EXPECT_GT(s["max_heading_error_moving_deg"].number, 0.0);
  EXPECT_LE(s["max_heading_error_moving_deg"].number, t["heading_deg"]["max"].number);
  EXPECT_LT(s["compared"].number, t["compared"].number);
  // The whole drive from 0: the 20 s parked start adds ~2000 steps at rest.
  const test::Json all = test::parse_json(test::slurp(dir / "from0" / "summary.json"))["truth"]["score"];
  EXPECT_GT(all["rest_steps"].number, s["rest_steps"].number + 1500.0);
  EXPECT_GE(all["max_position_step_at_rest_m"].number, s["max_position_step_at_rest_m"].number);
  EXPECT_LT(all["max_position_step_at_rest_m"].number, 1.0);
  // AND the console reports the score
  EXPECT_NE(test::slurp(dir / "from60.txt").find("scored from 60 s"), std::string::npos)
      << test::slurp(dir / "from60.txt");

  // --score-from needs a truth and a time >= 0.
  EXPECT_NE(
      navgw("replay --config '" + kSource + "/gateway/config/vehicle_sensors.toml' '" +
                (dir / "drive.log").string() + "' --out '" + (dir / "none").string() + "' --score-from 10",
            dir / "no_truth.txt"),
      0);
  EXPECT_NE(test::slurp(dir / "no_truth.txt").find("--score-from needs --truth"), std::string::npos)
      << test::slurp(dir / "no_truth.txt");
  EXPECT_NE(replay("-5", "negative"), 0);
}

}  // namespace
}  // namespace navgw::gw
