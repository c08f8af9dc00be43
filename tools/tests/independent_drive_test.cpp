// The independent drive (testdata/independent_drive: a simulator that is not navgw's, with its own vehicle
// and sensor error models, consumer IMU) through the whole gateway path: its CSVs encoded into frames of
// dbc/vehicle_sensors.dbc with `navgw log encode-csv`, merged with `navgw log merge`, fed to the pipeline of
// the shipped vehicle_sensors.toml with only [init] (the truth's first row), imu_grade = "consumer", the
// validity bound lifted (every solution compared) and, for the GNSS case, [inputs.gnss] with
// stop_after_s = 300. Issue #12's protocol and goals: GNSS for 300 s then none, final horizontal error
// over the distance driven after 300 s <= 1.5 % and heading error while moving <= 1.5 deg after 300 s; no
// GNSS with the exact start <= 2 %; and over every stop the solution moves by no more than 3 sigma of the
// accuracy it gained there (issue #12 point 1: the jumps of metres at rest).
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "log_drive.hpp"
#include "navgw/can/candump.hpp"
#include "navgw/gateway/config.hpp"
#include "navgw/gateway/pipeline.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/tools/trajectory_io.hpp"
#include "navgw/tools/truth_compare.hpp"
#include "shipped_config.hpp"

namespace navgw::gw {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kRestSpeedMps = 0.05;     // truth speed below which the vehicle is at rest
constexpr double kMovingSpeedMps = 1.0;    // ... above which a heading error counts
constexpr double kStepResolutionM = 0.05;  // below any accuracy model's resolution: a wheel tick

// The drive's frames, encoded once per process (ctest runs the cases in parallel processes).
const test::LogDrive& drive() {
  static const test::LogDrive d = [] {
    const std::string data = std::string(NAVGW_TESTDATA) + "/independent_drive/";
    const std::string dir = std::string(NAVGW_TEST_OUTPUT_DIR) + "/independent_" + std::to_string(::getpid());
    std::filesystem::create_directories(dir);
    const std::string dbc = std::string(NAVGW_SOURCE_DIR) + "/dbc/vehicle_sensors.dbc";
    std::vector<std::string> logs;
    // The units of dbc/vehicle_sensors.dbc: deg/s, m/s^2, km/h, Pa; GNSS without an alive counter on the
    // position frame (the DBC has no room for one).
    const auto encode = [&](const std::string& csv, const std::string& message, const std::string& maps,
                            bool e2e) {
      const std::string log = dir + "/" + message + ".log";
      const std::string command = std::string("'") + NAVGW_BINARY + "' log encode-csv --dbc '" + dbc +
                                  "' --message " + message + " --csv '" + data + csv + "' " + maps +
                                  (e2e ? " --e2e" : "") + " --out '" + log + "' 2>/dev/null";
      EXPECT_EQ(std::system(command.c_str()), 0) << command;
      logs.push_back(log);
    };
    encode("imu_consumer.csv", "IMU_RATES",
           "--map 'RATE_X=deg(wx)' --map 'RATE_Y=deg(wy)' --map 'RATE_Z=deg(wz)'", true);
    encode("imu_consumer.csv", "IMU_ACCEL", "--map ACCEL_X=fx --map ACCEL_Y=fy --map ACCEL_Z=fz", true);
    encode("wheels.csv", "WHEEL_SPEEDS",
           "--map 'WHEEL_SPEED_FL=fl_mps*3.6' --map 'WHEEL_SPEED_FR=fr_mps*3.6' "
           "--map 'WHEEL_SPEED_RL=rl_mps*3.6' --map 'WHEEL_SPEED_RR=rr_mps*3.6'",
           true);
    encode("baro.csv", "BARO", "--map BARO_PRESSURE=pressure_pa --map BARO_TEMPERATURE=15", true);
    encode("gnss.csv", "GNSS_POSITION", "--map GNSS_LATITUDE=lat_deg --map GNSS_LONGITUDE=lon_deg", false);
    encode("gnss.csv", "GNSS_ALTITUDE",
           "--map GNSS_ALTITUDE=h_m --map GNSS_FIX_TYPE=3 --map GNSS_H_ACCURACY=1.5 --map GNSS_V_ACCURACY=3",
           true);
    encode("gnss.csv", "GNSS_VELOCITY",
           "--map GNSS_VEL_N=vn --map GNSS_VEL_E=ve --map GNSS_VEL_D=vd --map GNSS_SPEED_ACCURACY=0.1", true);
    const std::string merged = dir + "/drive.log";
    std::string command = std::string("'") + NAVGW_BINARY + "' log merge";
    for (const std::string& log : logs)
      command += " '" + log + "'";
    command += " --out '" + merged + "' 2>/dev/null";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    test::LogDrive out = test::load_log_drive(merged, data + "truth.csv");
    std::filesystem::remove_all(dir);
    return out;
  }();
  return d;
}

double horizontal_distance_m(const Solution& a, const Solution& b) {
  const nav::RadiiOfCurvature r = nav::radii_of_curvature(a.lat_rad);
  const double d_n = (a.lat_rad - b.lat_rad) * (r.R_N_m + a.h_m);
  const double d_e = (a.lon_rad - b.lon_rad) * (r.R_E_m + a.h_m) * std::cos(a.lat_rad);
  return std::hypot(d_n, d_e);
}

struct Score {
  double final_error_m = 0.0;
  double scored_distance_m = 0.0;
  double max_heading_error_rad = 0.0;
  double worst_rest_step_m = 0.0;
  std::size_t rest_steps = 0;
  std::size_t rest_steps_beyond_bound = 0;
  double worst_rest_step_ratio = 0.0;
  std::size_t stops = 0;
  double worst_stop_ratio = 0.0;  // displacement over a stop / its bound
  double worst_stop_t_s = 0.0;    // ... the end of that stop
  std::size_t stops_beyond_bound = 0;
  std::size_t compared = 0;
};

Score run(bool gnss, double score_from_s) {
  std::string text = test::shipped_config_text("vehicle_sensors.toml");
  test::replace_all(text, "../../dbc/", std::string(NAVGW_SOURCE_DIR) + "/dbc/");
  const TrajectoryPoint& start = drive().truth.front();
  EXPECT_EQ(test::replace_all(text, "latitude_deg = 48.137154", "latitude_deg = 48.1"), 1U);
  EXPECT_EQ(test::replace_all(text, "longitude_deg = 11.576124", "longitude_deg = 11.5"), 1U);
  EXPECT_EQ(test::replace_all(text, "height_m = 567.0", "height_m = 50.0"), 1U);
  EXPECT_EQ(test::replace_all(text, "heading_deg = 90.0", "heading_deg = 30.0"), 1U);
  EXPECT_EQ(test::replace_all(text, "[navigation]\n",
                              "[navigation]\nimu_grade = \"consumer\"\nmax_position_sigma_m = 1e9\n"),
            1U);
  if (gnss) {
    test::add_simulated_gnss(text);
    EXPECT_EQ(test::replace_all(text, "min_fix = 3", "min_fix = 3\nstop_after_s = 300"), 1U);
  }
  EXPECT_NEAR(start.lat_rad / kDeg, 48.1, 1e-9);
  EXPECT_NEAR(start.yaw_rad / kDeg, 30.0, 1e-9);
  Pipeline pipeline(load_config(
      test::write_test_config(text, gnss ? "independent_gnss.toml" : "independent_no_gnss.toml")));
  TruthComparison truth(drive().truth);
  Score score;
  Solution previous;
  bool have_previous = false;
  Solution stop_start;
  bool in_stop = false;
  double stop_end_ratio = 0.0;
  double stop_end_t_s = 0.0;
  const auto finish_stop = [&] {
    ++score.stops;
    if (stop_end_ratio > score.worst_stop_ratio) {
      score.worst_stop_ratio = stop_end_ratio;
      score.worst_stop_t_s = stop_end_t_s;
    }
    if (stop_end_ratio > 1.0) ++score.stops_beyond_bound;
    in_stop = false;
  };
  pipeline.set_observer([&](const Solution& s) {
    if (s.mode == NavMode::kInitialising || s.mode == NavMode::kInvalid) return;
    if (s.t_s < truth.truth().front().t_s || s.t_s > truth.truth().back().t_s) return;
    const TrajectoryPoint p = truth.truth_at(s.t_s);
    const nav::RadiiOfCurvature r = nav::radii_of_curvature(p.lat_rad);
    const double e_n = (s.lat_rad - p.lat_rad) * (r.R_N_m + p.h_m);
    const double e_e = (s.lon_rad - p.lon_rad) * (r.R_E_m + p.h_m) * std::cos(p.lat_rad);
    const double speed = std::hypot(p.vn_mps, p.ve_mps);
    ++score.compared;
    score.final_error_m = std::hypot(e_n, e_e);
    if (s.t_s >= score_from_s && speed > kMovingSpeedMps)
      score.max_heading_error_rad =
          std::max(score.max_heading_error_rad, std::abs(nav::wrap_pi(s.heading_rad - p.yaw_rad)));
    const double var_h = s.sigma_north_m * s.sigma_north_m + s.sigma_east_m * s.sigma_east_m;
    const bool at_rest = speed < kRestSpeedMps;
    if (at_rest && have_previous) {
      const double step = horizontal_distance_m(s, previous);
      score.worst_rest_step_m = std::max(score.worst_rest_step_m, step);
      if (s.filter == previous.filter) {
        // One correction's step against 3 sigma of what it took off the solution's accuracy.
        const double var_before =
            previous.sigma_north_m * previous.sigma_north_m + previous.sigma_east_m * previous.sigma_east_m;
        const double ratio = step / (3.0 * std::sqrt(std::max(var_before - var_h, 0.0)) + kStepResolutionM);
        ++score.rest_steps;
        if (ratio > 1.0) ++score.rest_steps_beyond_bound;
        score.worst_rest_step_ratio = std::max(score.worst_rest_step_ratio, ratio);
      }
      // A stop starts at the last solution before it (the one the stop's corrections move away from); a
      // hand-over between navigators (the fallback's solution until the filter starts) starts it afresh.
      if (in_stop && s.filter != stop_start.filter) finish_stop();
      if (!in_stop) {
        stop_start = s.filter == previous.filter ? previous : s;
        in_stop = true;
      }
      // Nothing is integrated at rest: the solution moves only by the filter's corrections, whose
      // covariance for a consistent Kalman filter is what they took off the solution's own, P(start) -
      // P(now). The displacement since the stop's start is held to 3 sigma of that.
      const double var_start = stop_start.sigma_north_m * stop_start.sigma_north_m +
                               stop_start.sigma_east_m * stop_start.sigma_east_m;
      stop_end_ratio = horizontal_distance_m(s, stop_start) /
                       (3.0 * std::sqrt(std::max(var_start - var_h, 0.0)) + kStepResolutionM);
      stop_end_t_s = s.t_s;
    } else if (in_stop) {
      finish_stop();
    }
    previous = s;
    have_previous = true;
  });
  const auto sink = [](std::int64_t, const can::Frame&) {};
  for (const can::TimedFrame& f : drive().frames)
    pipeline.on_frame(0, f, sink);
  if (in_stop) finish_stop();
  score.scored_distance_m =
      truth.truth_distance_to(truth.truth().back().t_s) - truth.truth_distance_to(score_from_s);
  std::printf(
      "%s: final %.2f m over %.0f m = %.3f %%, max heading error while moving %.2f deg, largest step at "
      "rest %.2f m (%zu of %zu steps beyond 3 sigma of their own change, worst %.2f); %zu stops, the largest "
      "displacement over one %.2f of its bound (stop ending %.2f s), %zu "
      "beyond; %zu solutions\n",
      gnss ? "GNSS 300 s then none" : "no GNSS, exact start", score.final_error_m, score.scored_distance_m,
      100.0 * score.final_error_m / score.scored_distance_m, score.max_heading_error_rad / kDeg,
      score.worst_rest_step_m, score.rest_steps_beyond_bound, score.rest_steps, score.worst_rest_step_ratio,
      score.stops, score.worst_stop_ratio, score.worst_stop_t_s, score.stops_beyond_bound, score.compared);
  return score;
}

// At rest nothing is integrated: the solution moves only by the filter's corrections, and a consistent
// Kalman update's correction has the covariance it takes off the solution's, P- - P+. Two checks: over every
// stop the displacement stays within 3 sigma of the accuracy the stop gained; and no single 10 ms step
// exceeds 1.25 x 3 sigma of its own accuracy change (a step's ratio to 3 sigma is at most 5/3 when the 5
// sigma gate lets its innovation through; before the fix of the zero-rate update's noise the worst steps,
// 15.7 and 16.3 m, reached 1.49 and 1.45, with 12 and 22 of the 9,909 steps at rest beyond 3 sigma; after
// it the worst is 0.99 and none is beyond).
void expect_consistent_at_rest(const Score& s) {
  EXPECT_GE(s.stops, 6U);
  EXPECT_EQ(s.stops_beyond_bound, 0U);
  EXPECT_GT(s.rest_steps, 5'000U);
  EXPECT_LT(s.worst_rest_step_ratio, 1.25);
}

TEST(IndependentDrive, ConsumerImuGnssForFiveMinutesThenNoneMeetsTheGoals) {
  const Score s = run(true, 300.0);
  EXPECT_GT(s.compared, 70'000U);
  EXPECT_LT(s.final_error_m / s.scored_distance_m, 0.015);
  EXPECT_LT(s.max_heading_error_rad, 1.5 * kDeg);
  expect_consistent_at_rest(s);
}

TEST(IndependentDrive, ConsumerImuWithoutGnssFromTheExactStartMeetsTheGoals) {
  const Score s = run(false, 0.0);
  EXPECT_GT(s.compared, 70'000U);
  EXPECT_LT(s.final_error_m / s.scored_distance_m, 0.02);
  expect_consistent_at_rest(s);
}

}  // namespace
}  // namespace navgw::gw
