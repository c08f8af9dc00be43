#include "navgw/sim/trajectory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "groves_profile.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/ins.hpp"
#include "navgw/nav/kinematics.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/sim/scenarios.hpp"

namespace navgw::nav {
namespace {

constexpr std::size_t kFL = wheel_index(WheelPosition::kFrontLeft);
constexpr std::size_t kFR = wheel_index(WheelPosition::kFrontRight);
constexpr std::size_t kRL = wheel_index(WheelPosition::kRearLeft);
constexpr std::size_t kRR = wheel_index(WheelPosition::kRearRight);

SegmentTrajectory build(const TrajectorySpec& spec) {
  TrajectoryBuildResult r = SegmentTrajectory::build(spec);
  EXPECT_TRUE(r.ok()) << (r.error ? r.error->message : "");
  return std::move(*r.trajectory);
}

VehicleTruth sample_at(const SegmentTrajectory& trajectory, double t_s, double max_step_s = 0.01) {
  TrajectorySampler sampler(trajectory, max_step_s);
  VehicleTruth truth;
  EXPECT_TRUE(sampler.sample(t_s, truth));
  return truth;
}

TrajectorySpec moving_start(double lat_deg, double heading_deg, double speed_mps) {
  TrajectorySpec spec;
  spec.start.pos = {lat_deg * kDegToRad, 10.0 * kDegToRad, 200.0};
  spec.start.heading_rad = heading_deg * kDegToRad;
  spec.start.speed_mps = speed_mps;
  return spec;
}

double heading_deg(const VehicleTruth& t) {
  return euler_from_dcm(t.nav.C_b_n).yaw_rad * kRadToDeg;
}

TEST(Trajectory, RightTurnOfRadiusREndsAtTheQuarterCircle) {
  // GIVEN 10 m/s due north at 45 deg N, a 90 deg right turn of radius 50 m without transitions.
  const double R = 50.0;
  const double v = 10.0;
  TrajectorySpec spec = moving_start(45.0, 0.0, v);
  spec.segments.emplace_back(TurnSegment{TurnDirection::kRight, R, 90.0 * kDegToRad, 0.0});
  const SegmentTrajectory trajectory = build(spec);
  // THEN it lasts a quarter circumference at v and ends at (R, R) of the start's tangent plane, heading
  // east. The tangent plane departs from the ellipsoid by d^2 / 2R_earth (0.4 mm down) and the meridians
  // converge by ~E tan(L) / R_earth (0.2 mm of along-track effect): 1 mm bounds.
  EXPECT_NEAR(trajectory.end_time_s(), 0.5 * kPi * R / v, 1e-12);
  EXPECT_NEAR(trajectory.path_length_m(), 0.5 * kPi * R, 1e-9);
  const VehicleTruth end = sample_at(trajectory, trajectory.end_time_s());
  const Vec3 ned = ned_from_geodetic(end.nav.pos, spec.start.pos);
  EXPECT_NEAR(ned.x(), R, 1e-3);
  EXPECT_NEAR(ned.y(), R, 1e-3);
  EXPECT_NEAR(ned.z(), 0.0, 1e-3);
  EXPECT_NEAR(heading_deg(end), 90.0, 1e-10);
  EXPECT_NEAR(end.nav.v_eb_n_mps.y(), v, 1e-9);
  // Half way round: (R sin 45, R (1 - cos 45)).
  const VehicleTruth mid = sample_at(trajectory, 0.5 * trajectory.end_time_s());
  const Vec3 ned_mid = ned_from_geodetic(mid.nav.pos, spec.start.pos);
  EXPECT_NEAR(ned_mid.x(), R * std::sin(kPi / 4), 1e-3);
  EXPECT_NEAR(ned_mid.y(), R * (1.0 - std::cos(kPi / 4)), 1e-3);
  EXPECT_NEAR(heading_deg(mid), 45.0, 1e-10);
}

TEST(Trajectory, LeftTurnMirrorsTheRightTurn) {
  const double R = 20.0;
  TrajectorySpec spec = moving_start(0.0, 90.0, 5.0);
  spec.segments.emplace_back(TurnSegment{TurnDirection::kLeft, R, 90.0 * kDegToRad, 0.0});
  const SegmentTrajectory trajectory = build(spec);
  const VehicleTruth end = sample_at(trajectory, trajectory.end_time_s());
  const Vec3 ned = ned_from_geodetic(end.nav.pos, spec.start.pos);
  // Heading east, turning left: ends R north and R east of the start, heading north.
  EXPECT_NEAR(ned.x(), R, 1e-3);
  EXPECT_NEAR(ned.y(), R, 1e-3);
  EXPECT_NEAR(heading_deg(end), 0.0, 1e-10);
  EXPECT_LT(end.curvature_pm, 0.0);
}

TEST(Trajectory, StraightEastAlongTheEquatorFollowsTheCircleOfRadiusAPlusH) {
  // Due east on the equator the constant-heading path is the equator itself: delta lon = d / (a + h).
  TrajectorySpec spec = moving_start(0.0, 90.0, 20.0);
  spec.segments.emplace_back(StraightSegment{1000.0, 0.0});
  const SegmentTrajectory trajectory = build(spec);
  EXPECT_NEAR(trajectory.end_time_s(), 50.0, 1e-12);
  const VehicleTruth end = sample_at(trajectory, 50.0);
  EXPECT_NEAR(end.nav.pos.lon_rad - spec.start.pos.lon_rad, 1000.0 / (wgs84::kSemiMajorAxis_m + 200.0),
              1e-15);
  EXPECT_NEAR(end.nav.pos.lat_rad, 0.0, 1e-15);
  EXPECT_NEAR(end.nav.pos.h_m, 200.0, 1e-9);
  for (double d : end.wheel_distance_m)
    EXPECT_NEAR(d, 1000.0, 1e-9);
}

TEST(Trajectory, TurnWithClothoidTransitionsMatchesAnIndependentIntegration) {
  // GIVEN a 120 deg left turn of radius 30 m at 8 m/s with 1.5 s transitions at the equator heading north.
  const double R = 30.0;
  const double v = 8.0;
  const double T = 1.5;
  const double angle = 120.0 * kDegToRad;
  TrajectorySpec spec = moving_start(0.0, 0.0, v);
  spec.segments.emplace_back(TurnSegment{TurnDirection::kLeft, R, angle, T});
  const SegmentTrajectory trajectory = build(spec);
  ASSERT_EQ(trajectory.phases().size(), 3U);
  // THEN the heading changes by exactly the angle, the curvature is continuous, and the end point agrees
  // with a midpoint-rule integration of the clothoid-arc-clothoid heading in the tangent plane.
  const double hold = angle * R / v - T;
  const double total = 2.0 * T + hold;
  EXPECT_NEAR(trajectory.end_time_s(), total, 1e-12);
  const auto heading = [&](double t) {
    const double w = v / R;  // heading rate of the arc
    if (t < T) return -0.5 * w * t * t / T;
    if (t < T + hold) return -0.5 * w * T - w * (t - T);
    const double u = total - t;  // time left in the exit ramp
    return -angle + 0.5 * w * u * u / T;
  };
  const int n = 200000;
  double north = 0.0;
  double east = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) * total / n;
    north += v * std::cos(heading(t)) * total / n;
    east += v * std::sin(heading(t)) * total / n;
  }
  const VehicleTruth end = sample_at(trajectory, total);
  const Vec3 ned = ned_from_geodetic(end.nav.pos, spec.start.pos);
  EXPECT_NEAR(ned.x(), north, 1e-3);
  EXPECT_NEAR(ned.y(), east, 1e-3);
  EXPECT_NEAR(heading_deg(end), -120.0, 1e-9);
  // Straight again: only the transport-rate curvature of a constant heading 20 m off the equator remains.
  EXPECT_NEAR(end.curvature_pm, 0.0, 1e-11);
  const VehicleTruth in_ramp = sample_at(trajectory, 0.5 * T);
  EXPECT_NEAR(in_ramp.curvature_pm, -0.5 / R, 1e-12);
  EXPECT_NEAR(in_ramp.steering_rate_radps,
              -(spec.vehicle.geometry.wheelbase_m / (R * T)) /
                  (1.0 + std::pow(spec.vehicle.geometry.wheelbase_m * 0.5 / R, 2)),
              1e-12);
}

TEST(Trajectory, StopsHaveZeroVelocityAndKeepThePosition) {
  TrajectorySpec spec;
  spec.start.pos = {50.0 * kDegToRad, 8.0 * kDegToRad, 100.0};
  spec.segments.emplace_back(StopSegment{5.0, true});
  spec.segments.emplace_back(SpeedSegment{10.0, 2.0});
  spec.segments.emplace_back(SpeedSegment{0.0, 2.5});
  spec.segments.emplace_back(StopSegment{3.0, false});
  const SegmentTrajectory trajectory = build(spec);
  EXPECT_NEAR(trajectory.end_time_s(), 5.0 + 5.0 + 4.0 + 3.0, 1e-12);
  TrajectorySampler sampler(trajectory);
  VehicleTruth t;
  ASSERT_TRUE(sampler.sample(2.0, t));
  EXPECT_EQ(t.nav.v_eb_n_mps.norm(), 0.0);
  EXPECT_EQ(t.gear, Gear::kPark);
  EXPECT_EQ(ned_from_geodetic(t.nav.pos, spec.start.pos).norm(), 0.0);
  ASSERT_TRUE(sampler.sample(7.5, t));
  EXPECT_NEAR(t.speed_mps, 5.0, 1e-12);
  EXPECT_EQ(t.gear, Gear::kDrive);
  // Braking: 20 m in 4 s; then at rest 3 s with the gear left in D.
  ASSERT_TRUE(sampler.sample(14.0, t));
  const Geodetic stopped = t.nav.pos;
  EXPECT_NEAR(ned_from_geodetic(stopped, spec.start.pos).norm(), 25.0 + 20.0, 1e-6);
  ASSERT_TRUE(sampler.sample(16.0, t));
  EXPECT_EQ(t.nav.v_eb_n_mps.norm(), 0.0);
  EXPECT_EQ(t.gear, Gear::kDrive);
  EXPECT_EQ(t.nav.pos.lat_rad, stopped.lat_rad);
  EXPECT_EQ(t.nav.pos.lon_rad, stopped.lon_rad);
  for (double s_w : t.wheel_speed_mps)
    EXPECT_EQ(s_w, 0.0);
}

TEST(Trajectory, SpeedChangesThroughZeroReverseWithGearR) {
  // GIVEN 5 m/s north, then a change to -3 m/s at 1 m/s^2: 5 s braking in D, 3 s pulling away in R.
  TrajectorySpec spec = moving_start(30.0, 0.0, 5.0);
  spec.segments.emplace_back(SpeedSegment{-3.0, 1.0});
  const SegmentTrajectory trajectory = build(spec);
  ASSERT_EQ(trajectory.phases().size(), 2U);
  EXPECT_NEAR(trajectory.end_time_s(), 8.0, 1e-12);
  EXPECT_NEAR(trajectory.path_length_m(), 12.5 + 4.5, 1e-9);
  TrajectorySampler sampler(trajectory);
  VehicleTruth t;
  ASSERT_TRUE(sampler.sample(4.0, t));
  EXPECT_EQ(t.gear, Gear::kDrive);
  ASSERT_TRUE(sampler.sample(7.0, t));
  EXPECT_EQ(t.gear, Gear::kReverse);
  EXPECT_NEAR(t.speed_mps, -2.0, 1e-12);
  // Backwards: the body still faces north, the velocity points south, every wheel turns backwards.
  EXPECT_NEAR(heading_deg(t), 0.0, 1e-12);
  EXPECT_NEAR(t.nav.v_eb_n_mps.x(), -2.0, 1e-12);
  for (double s_w : t.wheel_speed_mps)
    EXPECT_LT(s_w, 0.0);
  ASSERT_TRUE(sampler.sample(8.0, t));
  const Vec3 ned = ned_from_geodetic(t.nav.pos, spec.start.pos);
  EXPECT_NEAR(ned.x(), 12.5 - 4.5, 1e-6);
  for (double d : t.wheel_distance_m)
    EXPECT_NEAR(d, 12.5 - 4.5, 1e-9);
}

TEST(Trajectory, ReversingWithTheWheelsSteeredRightTurnsTheHeadingLeft) {
  TrajectorySpec spec = moving_start(30.0, 0.0, -2.0);
  spec.segments.emplace_back(TurnSegment{TurnDirection::kRight, 6.0, 90.0 * kDegToRad, 0.0});
  const SegmentTrajectory trajectory = build(spec);
  const VehicleTruth end = sample_at(trajectory, trajectory.end_time_s());
  EXPECT_NEAR(heading_deg(end), -90.0, 1e-10);
  EXPECT_EQ(end.gear, Gear::kReverse);
  EXPECT_GT(end.steering_angle_rad, 0.0);
  // Backwards and to the right of the start (the rear swings right), 6 m each way.
  const Vec3 ned = ned_from_geodetic(end.nav.pos, spec.start.pos);
  EXPECT_NEAR(ned.x(), -6.0, 1e-4);
  EXPECT_NEAR(ned.y(), 6.0, 1e-4);
}

TEST(Trajectory, GradeChangesPitchAndHeightAsTheVerticalCurveSays) {
  // GIVEN a vertical curve from 0 to 10 % over 100 m, then 100 m at 10 %, at 10 m/s.
  TrajectorySpec spec = moving_start(45.0, 30.0, 10.0);
  spec.segments.emplace_back(GradeSegment{0.1, 100.0});
  spec.segments.emplace_back(StraightSegment{100.0, 0.0});
  const SegmentTrajectory trajectory = build(spec);
  // THEN dh/ds = sin(atan G) = G / sqrt(1 + G^2) with G = 0.001 s on the curve: integral 1000 (sqrt(1.01) -
  // 1) over the curve, then 100 * 0.1 / sqrt(1.01).
  const double curve_gain = 1000.0 * (std::sqrt(1.01) - 1.0);
  const double straight_gain = 10.0 / std::sqrt(1.01);
  TrajectorySampler sampler(trajectory);
  VehicleTruth t;
  ASSERT_TRUE(sampler.sample(10.0, t));
  EXPECT_NEAR(t.nav.pos.h_m - 200.0, curve_gain, 1e-9);
  ASSERT_TRUE(sampler.sample(20.0, t));
  EXPECT_NEAR(t.nav.pos.h_m - 200.0, curve_gain + straight_gain, 1e-9);
  const Euler e = euler_from_dcm(t.nav.C_b_n);
  EXPECT_NEAR(e.pitch_rad, std::atan(0.1), 1e-12);
  EXPECT_NEAR(e.yaw_rad, 30.0 * kDegToRad, 1e-12);
  // The velocity stays along body x (no vertical or lateral slip).
  const Vec3 v_b = t.nav.C_b_n.transpose() * t.nav.v_eb_n_mps;
  EXPECT_NEAR(v_b.x(), 10.0, 1e-12);
  EXPECT_NEAR(v_b.y(), 0.0, 1e-12);
  EXPECT_NEAR(v_b.z(), 0.0, 1e-12);
}

TEST(Trajectory, HillReturnsToItsStartHeight) {
  TrajectorySpec spec = moving_start(45.0, 0.0, 15.0);
  append_hill(spec.segments, 0.08, 600.0, 50.0);
  const SegmentTrajectory trajectory = build(spec);
  EXPECT_NEAR(trajectory.path_length_m(), 600.0, 1e-9);
  TrajectorySampler sampler(trajectory);
  VehicleTruth t;
  double peak = -1e9;
  for (double time = 0.0; time <= trajectory.end_time_s(); time += 0.1) {
    ASSERT_TRUE(sampler.sample(time, t));
    peak = std::max(peak, t.nav.pos.h_m - 200.0);
  }
  ASSERT_TRUE(sampler.sample(trajectory.end_time_s(), t));
  EXPECT_NEAR(t.nav.pos.h_m, 200.0, 1e-9);
  // Peak ~ G (L/2 - T) = 20 m, less the cos(pitch) of the slope (0.3 %).
  EXPECT_NEAR(peak, 20.0, 0.1);
}

TEST(Trajectory, BodyRollsOutwardWithTheLateralAcceleration) {
  TrajectorySpec spec = moving_start(45.0, 0.0, 12.0);
  spec.vehicle.roll_per_lateral_accel_rad_per_mps2 = 0.007;
  spec.segments.emplace_back(TurnSegment{TurnDirection::kRight, 40.0, 90.0 * kDegToRad, 1.0});
  const SegmentTrajectory trajectory = build(spec);
  const VehicleTruth t = sample_at(trajectory, 0.5 * trajectory.end_time_s());
  // Right turn: centripetal acceleration 12^2 / 40 = 3.6 m/s^2 to the right; the body leans left.
  EXPECT_NEAR(euler_from_dcm(t.nav.C_b_n).roll_rad, -0.007 * 3.6, 1e-12);
  // Roll about body x keeps the velocity along body x.
  const Vec3 v_b = t.nav.C_b_n.transpose() * t.nav.v_eb_n_mps;
  EXPECT_NEAR(v_b.y(), 0.0, 1e-12);
  EXPECT_NEAR(v_b.z(), 0.0, 1e-12);
}

TEST(Trajectory, WheelSpeedsInATurnAreTheYawRateTimesTheDistanceToTheTurnCentre) {
  // GIVEN a steady right turn of radius R: the centre lies on the rear-axle line at y = R.
  const double R = 15.0;
  const double v = 6.0;
  TrajectorySpec spec = moving_start(48.0, 0.0, v);
  spec.vehicle.geometry = {2.8, 1.58, 1.62};
  spec.segments.emplace_back(TurnSegment{TurnDirection::kRight, R, 180.0 * kDegToRad, 0.0});
  const SegmentTrajectory trajectory = build(spec);
  const VehicleTruth t = sample_at(trajectory, 0.5 * trajectory.end_time_s());
  const VehicleGeometry& g = spec.vehicle.geometry;
  const double w = t.yaw_rate_radps;
  // The yaw rate is v / R plus the transport rate (~1e-6 rad/s here), which moves the instantaneous
  // centre to R_c = v / w (15 um closer).
  EXPECT_NEAR(w, v / R, 1e-5);
  const double Rc = v / w;
  EXPECT_NEAR(Rc, R, 1e-4);
  EXPECT_NEAR(t.wheel_speed_mps[kRL], w * (Rc + 0.5 * g.track_rear_m), 1e-12);
  EXPECT_NEAR(t.wheel_speed_mps[kRR], w * (Rc - 0.5 * g.track_rear_m), 1e-12);
  EXPECT_NEAR(t.wheel_speed_mps[kFL], w * std::hypot(g.wheelbase_m, Rc + 0.5 * g.track_front_m), 1e-12);
  EXPECT_NEAR(t.wheel_speed_mps[kFR], w * std::hypot(g.wheelbase_m, Rc - 0.5 * g.track_front_m), 1e-12);
  EXPECT_NEAR(t.steering_angle_rad, std::atan(g.wheelbase_m / Rc), 1e-12);
  // Differential odometry (odometry.hpp): omega = (s_left - s_right) / track.
  EXPECT_NEAR((t.wheel_speed_mps[kRL] - t.wheel_speed_mps[kRR]) / g.track_rear_m, w, 1e-12);
  // Distances after the half circle: pi times each rear wheel's radius.
  const VehicleTruth end = sample_at(trajectory, trajectory.end_time_s());
  EXPECT_NEAR(end.wheel_distance_m[kRL], kPi * (R + 0.5 * g.track_rear_m), 1e-4);
  EXPECT_NEAR(end.wheel_distance_m[kRR], kPi * (R - 0.5 * g.track_rear_m), 1e-4);
}

TEST(Trajectory, SamplingRateDoesNotChangeTheTruth) {
  // The integration converges: 1 kHz steps and 100 ms steps agree to far below a millimetre.
  const std::optional<TrajectorySpec> spec = builtin_scenario("urban");
  ASSERT_TRUE(spec.has_value());
  const SegmentTrajectory trajectory = build(*spec);
  TrajectorySampler fine(trajectory, 0.001);
  TrajectorySampler coarse(trajectory, 0.1);
  VehicleTruth a;
  VehicleTruth b;
  double worst_m = 0.0;
  for (double t = 0.0; t <= trajectory.end_time_s(); t += 7.3) {
    ASSERT_TRUE(fine.sample(t, a));
    ASSERT_TRUE(coarse.sample(t, b));
    worst_m = std::max(worst_m, ned_from_geodetic(a.nav.pos, b.nav.pos).norm());
    for (std::size_t w = 0; w < kWheelCount; ++w)
      EXPECT_NEAR(a.wheel_distance_m[w], b.wheel_distance_m[w], 1e-6);
  }
  EXPECT_LT(worst_m, 1e-6);
}

TEST(Trajectory, InvalidSegmentsAreNamed) {
  struct Case {
    std::vector<Segment> segments;
    std::size_t segment;
    const char* text;
  };
  const std::vector<Case> cases{
      {{TurnSegment{TurnDirection::kRight, 20.0, 1.0, 0.0}}, 0, "turn: needs a non-zero speed"},
      {{SpeedSegment{5.0, 1.0}, StopSegment{2.0, false}}, 1, "stop: the vehicle is moving"},
      {{SpeedSegment{5.0, 1.0}, TurnSegment{TurnDirection::kLeft, 10.0, 0.1, 2.0}}, 1, "transitions alone"},
      {{SpeedSegment{5.0, 1.0}, TurnSegment{TurnDirection::kLeft, 0.5, 1.0, 0.0}}, 1, "half the track"},
      {{StraightSegment{10.0, 10.0}}, 0, "exactly one"},
      {{SpeedSegment{0.0, 1.0}}, 0, "already at the target"},
      {{SpeedSegment{5.0, 0.0}}, 0, "accel_mps2 positive"},
      {{SpeedSegment{5.0, 1.0}, GradeSegment{1.5, 10.0}}, 1, "grade"},
      {{}, 0, "no segments"},
  };
  for (const Case& c : cases) {
    TrajectorySpec spec;
    spec.segments = c.segments;
    const TrajectoryBuildResult r = SegmentTrajectory::build(spec);
    ASSERT_FALSE(r.ok()) << c.text;
    ASSERT_TRUE(r.error.has_value());
    EXPECT_EQ(r.error->segment, c.segment) << r.error->message;
    EXPECT_NE(r.error->message.find(c.text), std::string::npos) << r.error->message;
  }
}

TEST(Trajectory, EveryBuiltinScenarioBuildsStartsParkedAndEndsAtRest) {
  for (std::string_view name : builtin_scenario_names()) {
    const std::optional<TrajectorySpec> spec = builtin_scenario(name);
    ASSERT_TRUE(spec.has_value()) << name;
    const TrajectoryBuildResult r = SegmentTrajectory::build(*spec);
    ASSERT_TRUE(r.ok()) << name << ": segment " << r.error->segment << ": " << r.error->message;
    const VehicleTruth start = sample_at(*r.trajectory, 0.0);
    EXPECT_EQ(start.gear, Gear::kPark) << name;
    const VehicleTruth end = sample_at(*r.trajectory, r.trajectory->end_time_s());
    EXPECT_EQ(end.speed_mps, 0.0) << name;
    std::printf("%-8s %6.1f s  %7.0f m\n", std::string(name).c_str(), r.trajectory->end_time_s(),
                r.trajectory->path_length_m());
  }
  EXPECT_FALSE(builtin_scenario("nowhere").has_value());
}

// The precision mechanization fed with the ideal IMU of each built-in scenario (kinematics.hpp) reproduces
// the trajectory; the errors are written to the test output directory.
TEST(Trajectory, IdealImuThroughThePrecisionInsReproducesEveryScenario) {
  std::string table =
      "| scenario | duration s | distance m | max position error m | final velocity error m/s | "
      "final attitude error rad |\n|---|---|---|---|---|---|\n";
  for (std::string_view name : builtin_scenario_names()) {
    const SegmentTrajectory trajectory = build(*builtin_scenario(name));
    TrajectorySampler sampler(trajectory);
    std::vector<NavState> truth;
    VehicleTruth t;
    for (int k = 0;; ++k) {
      const double time = 0.01 * k;
      if (time > trajectory.end_time_s()) break;
      ASSERT_TRUE(sampler.sample(time, t));
      truth.push_back(t.nav);
    }
    const std::vector<ImuIncrement> imu = ideal_imu(truth);
    PrecisionNedIns ins(truth.front());
    double max_position_m = 0.0;
    for (std::size_t i = 0; i < imu.size(); ++i) {
      ASSERT_EQ(ins.step(imu[i]), StepStatus::kOk);
      max_position_m = std::max(max_position_m, ned_from_geodetic(ins.state().pos, truth[i + 1].pos).norm());
    }
    const double velocity_mps = (ins.state().v_eb_n_mps - truth.back().v_eb_n_mps).norm();
    const double attitude_rad = rotvec_from_dcm(ins.state().C_b_n.transpose() * truth.back().C_b_n).norm();
    char row[256];
    std::snprintf(row, sizeof row, "| %s | %.0f | %.0f | %.1e | %.1e | %.1e |\n", std::string(name).c_str(),
                  trajectory.end_time_s(), trajectory.path_length_m(), max_position_m, velocity_mps,
                  attitude_rad);
    table += row;
    // Recorded: 0.02-0.1 mm, 1e-9-4e-8 m/s, 2e-12-1e-11 rad (10 ms steps; the trajectory's acceleration
    // and curvature steps fall between samples, which the two-sample inversion does not model).
    EXPECT_LT(max_position_m, 1e-3) << name;
    EXPECT_LT(velocity_mps, 1e-6) << name;
    EXPECT_LT(attitude_rad, 1e-9) << name;
  }
  std::printf("%s", table.c_str());
  std::filesystem::create_directories(NAVGW_TEST_OUTPUT_DIR);
  std::ofstream(std::string(NAVGW_TEST_OUTPUT_DIR) + "/sim_ins_accuracy.md") << table;
}

// ---- Profiles ---------------------------------------------------------------------------------------

std::vector<GrovesRow> profile_rows(int index) {
  std::vector<GrovesRow> rows;
  for (const NavState& s : test::read_groves_profile(test::groves_profile_path(index))) {
    rows.push_back(groves_from_nav_state(s));
  }
  return rows;
}

TEST(ProfileTrajectory, GrovesRowsRoundTrip) {
  const GrovesRow row{1.5, 51.2, -0.3, 12.0, 3.0, -4.0, 0.5, 2.0, -3.0, 170.0};
  const GrovesRow back = groves_from_nav_state(nav_state_from_groves(row));
  EXPECT_DOUBLE_EQ(back.t_s, row.t_s);
  EXPECT_NEAR(back.lat_deg, row.lat_deg, 1e-12);
  EXPECT_NEAR(back.lon_deg, row.lon_deg, 1e-12);
  EXPECT_NEAR(back.roll_deg, row.roll_deg, 1e-10);
  EXPECT_NEAR(back.pitch_deg, row.pitch_deg, 1e-10);
  EXPECT_NEAR(back.yaw_deg, row.yaw_deg, 1e-10);
  EXPECT_DOUBLE_EQ(back.v_down_mps, row.v_down_mps);
}

TEST(ProfileTrajectory, CarProfileGivesWheelKinematics) {
  // Profile 1: a car with two 90 deg turns.
  const std::vector<GrovesRow> rows = profile_rows(1);
  VehicleModel vehicle;
  ProfileBuildResult r = ProfileTrajectory::build(rows, vehicle);
  ASSERT_TRUE(r.ok());
  ProfileTrajectory& p = *r.trajectory;
  double max_yaw_rate = 0.0;
  double max_distance_m = 0.0;
  for (const VehicleTruth& s : p.samples()) {
    max_yaw_rate = std::max(max_yaw_rate, std::abs(s.yaw_rate_radps));
    // The mean of the rear wheels is the reference-point speed (the lever arms are symmetric).
    EXPECT_NEAR(0.5 * (s.wheel_speed_mps[kRL] + s.wheel_speed_mps[kRR]), s.speed_mps, 1e-9);
    max_distance_m = std::max(max_distance_m, s.wheel_distance_m[kRL]);
  }
  EXPECT_GT(max_yaw_rate, 0.05);
  // README: 1,023 m driven.
  EXPECT_NEAR(0.5 * (p.samples().back().wheel_distance_m[kRL] + p.samples().back().wheel_distance_m[kRR]),
              1023.0, 2.0);
  // Sampling: at row times only, forward only.
  VehicleTruth t;
  EXPECT_TRUE(p.sample(10.0, t));
  EXPECT_NEAR(t.nav.t_s, 10.0, 1e-9);
  EXPECT_FALSE(p.sample(10.005, t));
  EXPECT_FALSE(p.sample(5.0, t));
  p.rewind();
  EXPECT_TRUE(p.sample(5.0, t));
}

TEST(ProfileTrajectory, BadRowsAreRejectedWithTheirIndex) {
  std::vector<GrovesRow> rows(3);
  rows[0].t_s = 0.0;
  rows[1].t_s = 0.01;
  rows[2].t_s = 0.01;
  ProfileBuildResult r = ProfileTrajectory::build(rows, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error->row, 2U);
  rows[2].t_s = 0.02;
  rows[1].h_m = std::nan("");
  r = ProfileTrajectory::build(rows, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error->row, 1U);
  EXPECT_FALSE(ProfileTrajectory::build(std::span<const GrovesRow>(rows.data(), 1), {}).ok());
}

}  // namespace
}  // namespace navgw::nav
