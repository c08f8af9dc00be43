#include "navgw/tools/truth_compare.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;
using nav::kRadToDeg;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const nav::Geodetic kStart{51.0 * kDegToRad, -1.0 * kDegToRad, 100.0};

// A truth driving north at 10 m/s from kStart, one point per second for `seconds` s, heading 0.
std::vector<TrajectoryPoint> northbound_truth(int seconds) {
  std::vector<TrajectoryPoint> truth;
  for (int i = 0; i <= seconds; ++i) {
    const nav::Geodetic g = nav::geodetic_from_ned({10.0 * i, 0.0, 0.0}, kStart);
    TrajectoryPoint p;
    p.t_s = i;
    p.lat_rad = g.lat_rad;
    p.lon_rad = g.lon_rad;
    p.h_m = g.h_m;
    p.vn_mps = 10.0;
    truth.push_back(p);
  }
  return truth;
}

Solution solution_at(const nav::Geodetic& g, double t_s, double heading_deg = 0.0) {
  Solution s;
  s.t_s = t_s;
  s.mode = NavMode::kNavigating;
  s.valid = kPositionValid | kAltitudeValid | kHeadingValid;
  s.lat_rad = g.lat_rad;
  s.lon_rad = g.lon_rad;
  s.h_m = g.h_m;
  s.heading_rad = heading_deg * kDegToRad;
  return s;
}

TEST(ErrorStatistics, MatchesHandComputedValues) {
  // |e| sorted = 1 2 3 4; type-7 p50 = 2.5, p95: h = 3 * 0.95 = 2.85 -> 3 + 0.85 = 3.85
  const std::vector<double> e{1.0, -2.0, kNaN, 3.0, -4.0};
  const ErrorStatistics s = error_statistics(e);
  EXPECT_EQ(s.count, 4U);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(30.0 / 4.0));
  EXPECT_DOUBLE_EQ(s.mean, -0.5);
  EXPECT_DOUBLE_EQ(s.max_abs, 4.0);
  EXPECT_DOUBLE_EQ(s.p50_abs, 2.5);
  EXPECT_DOUBLE_EQ(s.p95_abs, 3.85);
  EXPECT_DOUBLE_EQ(s.last, -4.0);

  const ErrorStatistics one = error_statistics(std::vector<double>{-7.0});
  EXPECT_EQ(one.p50_abs, 7.0);
  EXPECT_EQ(one.p95_abs, 7.0);
  EXPECT_EQ(error_statistics(std::vector<double>{kNaN}).count, 0U);
}

TEST(TruthComparison, AConstantEastOffsetGivesThatHorizontalError) {
  // GIVEN a 100 s northbound truth and a solution 3 m east and 2 m above it, at times between the
  // truth points (so the truth is interpolated)
  TruthComparison cmp(northbound_truth(100));
  for (int k = 0; k < 400; ++k) {
    const double t = 0.25 * k + 0.1;
    const nav::Geodetic g = nav::geodetic_from_ned({10.0 * t, 3.0, -2.0}, kStart);
    cmp.add(solution_at(g, t));
  }
  // THEN every sample shows 3 m east, 0 m north, 2 m up
  ASSERT_EQ(cmp.samples().size(), 400U);
  for (const ErrorSample& e : cmp.samples()) {
    EXPECT_NEAR(e.east_m, 3.0, 1e-3);
    EXPECT_NEAR(e.north_m, 0.0, 1e-3);
    EXPECT_NEAR(e.horizontal_m, 3.0, 1e-3);
    EXPECT_NEAR(e.vertical_m, 2.0, 1e-3);
    EXPECT_NEAR(e.heading_deg, 0.0, 1e-9);
  }
  const TruthComparisonReport r = cmp.report();
  EXPECT_EQ(r.compared, 400U);
  EXPECT_NEAR(r.horizontal_m.rms, 3.0, 1e-3);
  EXPECT_NEAR(r.horizontal_m.max_abs, 3.0, 1e-3);
  EXPECT_NEAR(r.horizontal_m.p50_abs, 3.0, 1e-3);
  EXPECT_NEAR(r.horizontal_m.last, 3.0, 1e-3);
  EXPECT_NEAR(r.vertical_m.mean, 2.0, 1e-3);
  // AND the distances cover t = 0.1 .. 99.85 s at 10 m/s
  EXPECT_NEAR(r.t_first_s, 0.1, 1e-12);
  EXPECT_NEAR(r.t_last_s, 99.85, 1e-12);
  EXPECT_NEAR(r.truth_distance_m, 997.5, 1e-3);
  EXPECT_NEAR(r.solution_distance_m, 997.5, 1e-2);
  EXPECT_NEAR(r.final_horizontal_percent, 100.0 * 3.0 / 997.5, 1e-4);
}

TEST(TruthComparison, HeadingErrorsWrapAcrossNorth) {
  // GIVEN a truth turning from 350 deg through north to 10 deg in one second
  std::vector<TrajectoryPoint> truth = northbound_truth(1);
  truth[0].yaw_rad = 350.0 * kDegToRad;
  truth[1].yaw_rad = 10.0 * kDegToRad;
  TruthComparison cmp(truth);
  // WHEN solutions near the turn report headings on both sides of north
  const nav::Geodetic g = nav::geodetic_from_ned({5.0, 0.0, 0.0}, kStart);
  cmp.add(solution_at(g, 0.5, 359.0));   // truth at 0.5 s: 0 deg (the short way, not 180)
  cmp.add(solution_at(g, 0.25, 1.0));    // truth 355 deg: error +6
  cmp.add(solution_at(g, 0.75, 350.0));  // truth 5 deg: error -15
  // THEN the errors are the small signed differences
  ASSERT_EQ(cmp.samples().size(), 3U);
  EXPECT_NEAR(cmp.samples()[0].heading_deg, -1.0, 1e-9);
  EXPECT_NEAR(cmp.samples()[1].heading_deg, 6.0, 1e-9);
  EXPECT_NEAR(cmp.samples()[2].heading_deg, -15.0, 1e-9);
  // AND the interpolated yaw is reported in [-180, 180)
  EXPECT_NEAR(cmp.truth_at(0.5).yaw_rad, 0.0, 1e-12);
  EXPECT_NEAR(cmp.truth_at(0.25).yaw_rad * kRadToDeg, -5.0, 1e-9);
}

TEST(TruthComparison, HeadingErrorIsWrappedToPlusMinus180) {
  std::vector<TrajectoryPoint> truth = northbound_truth(1);
  truth[0].yaw_rad = truth[1].yaw_rad = -170.0 * kDegToRad;  // the Groves files' signed form
  TruthComparison cmp(truth);
  cmp.add(solution_at(kStart, 0.0, 170.0));  // 170 - (-170) = 340 -> -20
  cmp.add(solution_at(kStart, 1.0, 100.0));  // 100 - (-170) = 270 -> -90
  EXPECT_NEAR(cmp.samples()[0].heading_deg, -20.0, 1e-9);
  EXPECT_NEAR(cmp.samples()[1].heading_deg, -90.0, 1e-9);
}

TEST(TruthComparison, CountsAndExcludesSolutionsOutsideTheSpanOrWithoutPosition) {
  TruthComparison cmp(northbound_truth(10));
  cmp.add(solution_at(kStart, -0.5));  // before
  cmp.add(solution_at(kStart, 0.0));   // the first truth time is inside
  Solution initialising = solution_at(kStart, 1.0);
  initialising.mode = NavMode::kInitialising;
  cmp.add(initialising);
  Solution no_fix = solution_at(kStart, 2.0);
  no_fix.valid = kHeadingValid;
  cmp.add(no_fix);
  Solution no_altitude = solution_at(nav::geodetic_from_ned({30.0, 0, 0}, kStart), 3.0);
  no_altitude.valid = kPositionValid;  // position only
  cmp.add(no_altitude);
  cmp.add(solution_at(kStart, 10.0));   // the last truth time is inside
  cmp.add(solution_at(kStart, 10.01));  // after
  const TruthComparisonReport r = cmp.report();
  EXPECT_EQ(r.solutions, 7U);
  EXPECT_EQ(r.compared, 3U);
  EXPECT_EQ(r.before_truth, 1U);
  EXPECT_EQ(r.after_truth, 1U);
  EXPECT_EQ(r.without_position, 2U);
  EXPECT_EQ(r.horizontal_m.count, 3U);
  EXPECT_EQ(r.vertical_m.count, 2U);  // the position-only solution has no vertical or heading error
  EXPECT_EQ(r.heading_deg.count, 2U);
  EXPECT_TRUE(std::isnan(cmp.samples()[1].vertical_m));
  EXPECT_NEAR(cmp.samples()[1].horizontal_m, 0.0, 1e-6);  // 30 m north at t = 3 s is on the truth
  // The final solution is back at the start while the truth is 100 m north.
  EXPECT_NEAR(r.horizontal_m.last, 100.0, 1e-3);
  EXPECT_NEAR(r.truth_distance_m, 100.0, 1e-3);
  EXPECT_NEAR(r.final_horizontal_percent, 100.0, 1e-3);
}

TEST(TruthComparison, WithoutComparedSolutionsThePercentageIsUndefined) {
  TruthComparison cmp(northbound_truth(10));
  cmp.add(solution_at(kStart, 20.0));
  const TruthComparisonReport r = cmp.report();
  EXPECT_EQ(r.compared, 0U);
  EXPECT_EQ(r.truth_distance_m, 0.0);
  EXPECT_TRUE(std::isnan(r.final_horizontal_percent));
}

TEST(TruthComparison, ScoresFromAStartOverTheDistanceSinceAndTheStepsAtRest) {
  // GIVEN a truth northbound at 10 m/s for 50 s, then parked for 50 s (100 points a second apart)
  std::vector<TrajectoryPoint> truth = northbound_truth(100);
  for (TrajectoryPoint& p : truth) {
    if (p.t_s <= 50.0) continue;
    p.lat_rad = truth[50].lat_rad;
    p.vn_mps = 0.0;
  }
  truth[50].vn_mps = 0.0;
  for (TrajectoryPoint& p : truth)
    p.t_s += 1000.0;  // a time base that does not start at 0: the start counts from the first point
  // AND a score start 20 s after the first point
  TruthComparison cmp(truth, 20.0);
  // WHEN the solution runs 2 m east and 1 m per 10 s further north while moving, with a heading error of
  // 3 deg before the start and 1 deg after it, and at rest steps 0.2 m east once and back
  for (int k = 0; k <= 100; ++k) {
    const double t = 1000.0 + k;
    const double north = std::min(10.0 * k, 500.0) + 0.1 * std::min(k, 50);
    const double east = 2.0 + (k == 70 ? 0.2 : 0.0);
    cmp.add(solution_at(nav::geodetic_from_ned({north, east, 0.0}, kStart), t, k < 20 ? 3.0 : -1.0));
  }
  // THEN the score covers t >= 1020: 300 m of truth path, the final error sqrt(5^2 + 2^2)
  const TruthComparisonReport r = cmp.report();
  ASSERT_TRUE(r.score.has_value());
  const ScoreReport& s = *r.score;
  EXPECT_EQ(s.from_s, 20.0);
  EXPECT_EQ(s.start_t_s, 1020.0);
  EXPECT_EQ(s.compared, 81U);
  EXPECT_NEAR(s.distance_m, 300.0, 1e-3);
  EXPECT_NEAR(s.final_horizontal_m, std::hypot(5.0, 2.0), 1e-3);
  EXPECT_NEAR(s.final_horizontal_percent, 100.0 * std::hypot(5.0, 2.0) / 300.0, 1e-4);
  // AND the heading error while moving is the one after the start (3 deg before it is not scored)
  EXPECT_NEAR(s.max_heading_moving_deg, 1.0, 1e-9);
  // AND at rest (t = 1050..1100, 50 consecutive pairs) the largest step is the 0.2 m one
  EXPECT_EQ(s.rest_steps, 50U);
  EXPECT_NEAR(s.max_step_at_rest_m, 0.2, 1e-6);
  // AND the console line says so
  EXPECT_NE(describe(r).find("largest position step at rest 0.200 m (50 steps)"), std::string::npos)
      << describe(r);
  // A comparison without a start has no score; a negative start is refused.
  EXPECT_FALSE(TruthComparison(northbound_truth(10)).report().score.has_value());
  EXPECT_THROW(TruthComparison(northbound_truth(10), -1.0), std::invalid_argument);
}

TEST(TruthComparison, RejectsATruthThatCannotBeInterpolated) {
  EXPECT_THROW(TruthComparison(northbound_truth(0)), std::invalid_argument);
  std::vector<TrajectoryPoint> repeated = northbound_truth(2);
  repeated[2].t_s = repeated[1].t_s;
  EXPECT_THROW(TruthComparison(std::move(repeated)), std::invalid_argument);
}

TEST(Interpolate, LongitudeTakesTheShortWayAcrossTheAntimeridian) {
  TrajectoryPoint a;
  TrajectoryPoint b;
  a.t_s = 0;
  b.t_s = 2;
  a.lon_rad = 179.9 * kDegToRad;
  b.lon_rad = -179.9 * kDegToRad;
  a.roll_rad = 179.0 * kDegToRad;
  b.roll_rad = -179.0 * kDegToRad;
  a.pitch_rad = 10.0 * kDegToRad;
  b.pitch_rad = 20.0 * kDegToRad;
  const TrajectoryPoint m = interpolate(a, b, 1.0);
  EXPECT_NEAR(std::abs(m.lon_rad) * kRadToDeg, 180.0, 1e-9);
  EXPECT_NEAR(std::abs(nav::wrap_pi(m.roll_rad)) * kRadToDeg, 180.0, 1e-9);
  EXPECT_NEAR(m.pitch_rad * kRadToDeg, 15.0, 1e-12);
  const TrajectoryPoint q = interpolate(a, b, 0.5);
  EXPECT_NEAR(q.lon_rad * kRadToDeg, 179.95, 1e-9);
}

TEST(TruthComparison, AGrovesProfileAgainstItselfHasNoErrorAndItsPublishedLength) {
  // Profile_1 (car, two 90-degree turns): the README gives 1,023 m. Solutions at the profile's own
  // points, shifted by half a sample, only see the linear interpolation error of a 100 Hz car track.
  const TrajectoryLoad load =
      load_trajectory_csv(std::string(NAVGW_TESTDATA) + "/groves_profiles/Profile_1.csv");
  ASSERT_TRUE(load.ok());
  TruthComparison cmp(load.points);
  for (std::size_t i = 0; i + 1 < load.points.size(); ++i) {
    const TrajectoryPoint mid = interpolate(load.points[i], load.points[i + 1], load.points[i].t_s + 0.005);
    Solution s =
        solution_at({mid.lat_rad, mid.lon_rad, mid.h_m}, mid.t_s, nav::wrap_pi(mid.yaw_rad) * kRadToDeg);
    cmp.add(s);
  }
  const TruthComparisonReport r = cmp.report();
  EXPECT_EQ(r.compared, 6000U);
  EXPECT_LT(r.horizontal_m.max_abs, 1e-6);
  EXPECT_LT(r.heading_deg.max_abs, 1e-9);
  EXPECT_NEAR(r.truth_distance_m, 1023.0, 1.0);
  EXPECT_NEAR(cmp.truth_distance_to(60.0), 1023.0, 1.0);
  EXPECT_NEAR(r.solution_distance_m, r.truth_distance_m, 0.1);
}

}  // namespace
}  // namespace navgw::gw
