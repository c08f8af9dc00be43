#include "navgw/nav/dead_reckoning.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "gaussian_rng.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/odometry.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

constexpr double kDt = 0.01;  // 100 Hz
constexpr double kSpeed = 20.0;
const double kTrackHeading = 30.0 * kDegToRad;

// Along- and cross-track (positive right) components of a horizontal position error on a straight track.
struct TrackError {
  double along_m;
  double cross_m;
};
TrackError track_error(const Vec3& r_n, double t_s) {
  const Vec3 along(std::cos(kTrackHeading), std::sin(kTrackHeading), 0.0);
  const Vec3 right(-std::sin(kTrackHeading), std::cos(kTrackHeading), 0.0);
  const Vec3 e = r_n - along * (kSpeed * t_s);
  return {e.dot(along), e.dot(right)};
}

// Drives a straight track at kSpeed with a configurable sensor corruption and reports the track errors at
// the checkpoints (seconds).
struct StraightDrive {
  double wheel_scale_error = 0.0;  // odometer reads (1 + s) v
  double initial_heading_error_rad = 0.0;
  double gyro_bias_radps = 0.0;
  std::vector<double> checkpoints_s{60.0, 300.0, 600.0};

  std::vector<TrackError> run() const {
    OdometryConfig oc;
    oc.wheels[wheel_index(WheelPosition::kRearLeft)].scale = 1.0 + wheel_scale_error;
    oc.wheels[wheel_index(WheelPosition::kRearRight)].scale = 1.0 + wheel_scale_error;
    WheelOdometer odo(oc);
    DeadReckoningConfig dc;
    DeadReckoner dr(dc,
                    {0.0, kTrackHeading + initial_heading_error_rad, kSpeed * (1.0 + wheel_scale_error), {}});
    std::vector<TrackError> out;
    std::size_t next = 0;
    for (long k = 1; next < checkpoints_s.size(); ++k) {
      const double t = static_cast<double>(k) * kDt;
      OdometryInput oi;
      oi.t_s = t;
      oi.wheel_speed = {0.0, 0.0, kSpeed, kSpeed};
      oi.yaw_rate_radps = gyro_bias_radps;
      const OdometryOutput o = odo.update(oi);
      DrInput in;
      in.t_s = t;
      in.speed_mps = o.speed_mps;
      in.yaw_rate_radps = gyro_bias_radps;  // truth is a straight line: the gyro reads its bias
      const DrSolution& s = dr.step(in);
      if (std::abs(t - checkpoints_s[next]) < 0.5 * kDt) {
        out.push_back(track_error(s.r_n_m, t));
        ++next;
      }
    }
    return out;
  }
};

TEST(DeadReckoningErrors, ScaleFactorGivesAlongTrackErrorProportionalToDistance) {
  StraightDrive d;
  d.wheel_scale_error = 0.01;
  const std::vector<TrackError> e = d.run();
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double dist = kSpeed * d.checkpoints_s[i];
    std::printf("[figure] 1 %% scale factor: t=%4.0f s d=%6.0f m along %.4f m (%.4f %% of d), cross %.1e m\n",
                d.checkpoints_s[i], dist, e[i].along_m, 100.0 * e[i].along_m / dist, e[i].cross_m);
    EXPECT_NEAR(e[i].along_m, 0.01 * dist, 1e-9 * dist);
    EXPECT_NEAR(e[i].cross_m, 0.0, 1e-9 * dist);
  }
}

TEST(DeadReckoningErrors, InitialHeadingErrorGivesCrossTrackProportionalToDistance) {
  StraightDrive d;
  d.initial_heading_error_rad = 0.5 * kDegToRad;
  const std::vector<TrackError> e = d.run();
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double dist = kSpeed * d.checkpoints_s[i];
    std::printf("[figure] 0.5 deg heading error: t=%4.0f s cross %.3f m (%.4f %% of d)\n", d.checkpoints_s[i],
                e[i].cross_m, 100.0 * e[i].cross_m / dist);
    // Rotating the track clockwise moves it right: cross = d sin(dpsi) (0.873 % of d), along = -d (1 - cos).
    EXPECT_NEAR(e[i].cross_m, dist * std::sin(d.initial_heading_error_rad), 1e-9 * dist);
    EXPECT_NEAR(e[i].along_m, -dist * (1.0 - std::cos(d.initial_heading_error_rad)), 1e-9 * dist);
  }
}

TEST(DeadReckoningErrors, GyroBiasGivesCrossTrackQuadraticInTime) {
  // The course's table: cross-track ~ (b t / 2) of the distance; exactly y = v (1 - cos(b t)) / b.
  for (const double bias_deg_h : {10.0, 100.0}) {
    StraightDrive d;
    d.gyro_bias_radps = bias_deg_h * kDegToRad / 3600.0;
    const std::vector<TrackError> e = d.run();
    for (std::size_t i = 0; i < e.size(); ++i) {
      const double t = d.checkpoints_s[i];
      const double dist = kSpeed * t;
      const double bt = d.gyro_bias_radps * t;
      const double exact = kSpeed * (1.0 - std::cos(bt)) / d.gyro_bias_radps;
      std::printf(
          "[figure] gyro bias %5.1f deg/h: t=%4.0f s cross %.3f m = %.3f %% of d (b t / 2 = %.3f %%)\n",
          bias_deg_h, t, e[i].cross_m, 100.0 * e[i].cross_m / dist, 100.0 * 0.5 * bt);
      EXPECT_NEAR(e[i].cross_m, exact, 1e-8 * dist);
      EXPECT_NEAR(e[i].cross_m / dist, 0.5 * bt, bt * bt * bt / 24.0 + 1e-12);
    }
  }
  // Quadratic in time: ten times the time, a hundred times the cross-track error (to O((b t)^2)).
  StraightDrive d;
  d.gyro_bias_radps = 10.0 * kDegToRad / 3600.0;
  d.checkpoints_s = {60.0, 600.0};
  const std::vector<TrackError> e = d.run();
  EXPECT_NEAR(e[1].cross_m / e[0].cross_m, 100.0, 0.1);
}

struct NoiseStats {
  std::vector<double> std_along_m;
  std::vector<double> std_heading_rad;
  std::vector<double> std_cross_m;
};

// Monte Carlo over straight drives with white noise on the speed and on the gyro.
NoiseStats monte_carlo(double speed_sigma_mps, double gyro_sigma_radps,
                       const std::vector<double>& checkpoints_s, int runs, std::uint64_t seed) {
  testing::GaussianRng rng(seed);
  const std::size_t n = checkpoints_s.size();
  std::vector<double> ss_along(n, 0.0), ss_heading(n, 0.0), ss_cross(n, 0.0);
  for (int r = 0; r < runs; ++r) {
    DeadReckoner dr({}, {0.0, kTrackHeading, kSpeed, {}});
    std::size_t next = 0;
    for (long k = 1; next < n; ++k) {
      const double t = static_cast<double>(k) * kDt;
      DrInput in;
      in.t_s = t;
      in.speed_mps = kSpeed + speed_sigma_mps * rng();
      in.yaw_rate_radps = gyro_sigma_radps * rng();
      const DrSolution& s = dr.step(in);
      if (std::abs(t - checkpoints_s[next]) < 0.5 * kDt) {
        const TrackError e = track_error(s.r_n_m, t);
        const double he = wrap_pi(s.heading_rad - kTrackHeading);
        ss_along[next] += e.along_m * e.along_m;
        ss_cross[next] += e.cross_m * e.cross_m;
        ss_heading[next] += he * he;
        ++next;
      }
    }
  }
  NoiseStats st;
  for (std::size_t i = 0; i < n; ++i) {
    st.std_along_m.push_back(std::sqrt(ss_along[i] / runs));
    st.std_heading_rad.push_back(std::sqrt(ss_heading[i] / runs));
    st.std_cross_m.push_back(std::sqrt(ss_cross[i] / runs));
  }
  return st;
}

TEST(DeadReckoningErrors, SpeedWhiteNoiseGrowsWithSquareRootOfTime) {
  // GIVEN white noise sigma_v on every 100 Hz speed sample, 300 fixed-seed runs
  constexpr std::uint64_t kSeed = 1234567;
  constexpr int kRuns = 300;
  const double sigma_v = 0.2;
  const std::vector<double> cps{25.0, 100.0, 400.0};
  std::printf("[seed] SpeedWhiteNoiseGrowsWithSquareRootOfTime seed=%llu runs=%d\n",
              static_cast<unsigned long long>(kSeed), kRuns);
  const NoiseStats st = monte_carlo(sigma_v, 0.0, cps, kRuns, kSeed);
  for (std::size_t i = 0; i < cps.size(); ++i) {
    // Trapezoid with an exact initial speed: error = dt (n_1 + ... + n_{N-1} + n_N / 2),
    // var = sigma^2 dt^2 (N - 3/4) ~ sigma^2 dt t.
    const double N = cps[i] / kDt;
    const double expected = sigma_v * kDt * std::sqrt(N - 0.75);
    std::printf("[figure] speed noise %.2f m/s @100 Hz: t=%3.0f s along-track std %.4f m (theory %.4f m)\n",
                sigma_v, cps[i], st.std_along_m[i], expected);
    // 300 runs: the sample std has a 4 % standard error.
    EXPECT_NEAR(st.std_along_m[i] / expected, 1.0, 0.15) << cps[i];
  }
  // Four times the time, twice the error.
  EXPECT_NEAR(st.std_along_m[1] / st.std_along_m[0], 2.0, 0.3);
  EXPECT_NEAR(st.std_along_m[2] / st.std_along_m[1], 2.0, 0.3);
}

TEST(DeadReckoningErrors, GyroWhiteNoiseIsHeadingRandomWalk) {
  // Angle random walk: heading std = sigma_w sqrt(dt t); cross-track std = v sigma_w sqrt(dt t^3 / 3).
  constexpr std::uint64_t kSeed = 7654321;
  constexpr int kRuns = 300;
  const double sigma_w = 2e-3;  // rad/s per 100 Hz sample: ARW 2e-4 rad/sqrt(s) = 0.69 deg/sqrt(h)
  const std::vector<double> cps{25.0, 100.0, 400.0};
  std::printf("[seed] GyroWhiteNoiseIsHeadingRandomWalk seed=%llu runs=%d\n",
              static_cast<unsigned long long>(kSeed), kRuns);
  const NoiseStats st = monte_carlo(0.0, sigma_w, cps, kRuns, kSeed);
  for (std::size_t i = 0; i < cps.size(); ++i) {
    const double t = cps[i];
    const double heading = sigma_w * std::sqrt(kDt * t);
    const double cross = kSpeed * sigma_w * std::sqrt(kDt * t * t * t / 3.0);
    std::printf(
        "[figure] gyro noise: t=%3.0f s heading std %.5f rad (theory %.5f), cross-track std %.3f m "
        "(theory %.3f)\n",
        t, st.std_heading_rad[i], heading, st.std_cross_m[i], cross);
    EXPECT_NEAR(st.std_heading_rad[i] / heading, 1.0, 0.15) << t;
    EXPECT_NEAR(st.std_cross_m[i] / cross, 1.0, 0.15) << t;
  }
  EXPECT_NEAR(st.std_heading_rad[2] / st.std_heading_rad[1], 2.0, 0.3);
  EXPECT_NEAR(st.std_cross_m[2] / st.std_cross_m[1], 8.0, 1.2);
}

// A steady right turn of the rear-axle centre about (N, E) = (0, R), starting at the origin heading north.
struct Circle {
  VehicleGeometry geo{2.8, 1.58, 1.62};
  double radius_m = 25.0;
  double speed_mps = 10.0;
  double omega() const { return speed_mps / radius_m; }
  Vec3 position(double t) const {
    return {radius_m * std::sin(omega() * t), radius_m * (1.0 - std::cos(omega() * t)), 0.0};
  }
  std::array<double, kWheelCount> wheel_speeds() const {
    const double w = omega(), L = geo.wheelbase_m, R = radius_m;
    return {w * std::hypot(L, R + 0.5 * geo.track_front_m), w * std::hypot(L, R - 0.5 * geo.track_front_m),
            w * (R + 0.5 * geo.track_rear_m), w * (R - 0.5 * geo.track_rear_m)};
  }
};

struct CircleResult {
  double max_error_m = 0.0;
  double distance_m = 0.0;
  double t_end_s = 0.0;
};

// Odometry from four wheels + DR on three laps.
CircleResult drive_circle(HeadingSource source, TurnCompensation comp) {
  const Circle c;
  OdometryConfig oc;
  oc.geometry = c.geo;
  oc.speed_wheels = SpeedWheels::kAllFour;
  oc.compensation = comp;
  WheelOdometer odo(oc);
  DeadReckoningConfig dc;
  dc.heading_source = source;
  DeadReckoner dr(dc, {0.0, 0.0, c.speed_mps, {}});
  const double t_end = 3.0 * 2.0 * kPi / c.omega();
  CircleResult result;
  for (long k = 1; static_cast<double>(k) * kDt <= t_end; ++k) {
    const double t = static_cast<double>(k) * kDt;
    OdometryInput oi;
    oi.t_s = t;
    oi.wheel_speed = c.wheel_speeds();
    oi.yaw_rate_radps = c.omega();
    const OdometryOutput o = odo.update(oi);
    DrInput in;
    in.t_s = t;
    in.speed_mps = o.speed_mps;
    in.yaw_rate_radps = c.omega();
    in.odometry_yaw_rate_radps = o.yaw_rate_radps;
    const DrSolution& s = dr.step(in);
    result.max_error_m = std::max(result.max_error_m, (s.r_n_m - c.position(t)).norm());
    result.distance_m = s.distance_m;
    result.t_end_s = t;
  }
  return result;
}

TEST(DeadReckoning, CircleWithTurnCompensatedFourWheelsIsExact) {
  // Mid-point heading + chord length make each constant-rate step exact, and the lever-arm compensation
  // makes all four wheels give the rear-axle speed: three laps close to rounding.
  EXPECT_LT(drive_circle(HeadingSource::kGyro, TurnCompensation::kLeverArm).max_error_m, 1e-8);
  EXPECT_LT(drive_circle(HeadingSource::kDifferentialOdometry, TurnCompensation::kLeverArm).max_error_m,
            1e-8);
  // Plain left/right averaging on the steered axle runs long by ~L^2 / (2 R^2), the four-wheel mean by half
  // that (0.31 % at L = 2.8 m, R = 25 m): DR then flies a circle of radius (1 + eps) R with the exact
  // heading, whose largest distance from the true one is 2 eps R.
  const CircleResult avg = drive_circle(HeadingSource::kGyro, TurnCompensation::kAxleAverage);
  const Circle c;
  const double eps = avg.distance_m / (c.speed_mps * avg.t_end_s) - 1.0;
  const double err = avg.max_error_m;
  std::printf(
      "[figure] 25 m circle, axle averaging without steering angle: distance +%.3f %%, max error %.3f m\n",
      100.0 * eps, err);
  EXPECT_NEAR(eps, c.geo.wheelbase_m * c.geo.wheelbase_m / (4.0 * c.radius_m * c.radius_m), 2e-4);
  EXPECT_NEAR(err, 2.0 * eps * c.radius_m, 1e-4);
}

TEST(DeadReckoning, MagnetometerHeadingAppliesDeclination) {
  DeadReckoningConfig dc;
  dc.heading_source = HeadingSource::kMagnetometer;
  dc.declination_rad = 4.0 * kDegToRad;
  DeadReckoner dr(dc, {0.0, 0.0, 10.0, {}});
  DrInput in;
  in.t_s = 1.0;
  in.speed_mps = 10.0;
  in.magnetic_heading_rad = 86.0 * kDegToRad;
  dr.step(in);  // heading 0 -> 90 deg over the step: the chord is at 45 deg
  in.t_s = 2.0;
  const DrSolution& s = dr.step(in);
  EXPECT_NEAR(s.heading_rad, 90.0 * kDegToRad, 1e-12);
  const double chord = 10.0 * std::sin(kPi / 4.0) / (kPi / 4.0);
  EXPECT_NEAR(s.r_n_m.x(), chord * std::cos(kPi / 4.0), 1e-12);
  EXPECT_NEAR(s.r_n_m.y(), chord * std::sin(kPi / 4.0) + 10.0, 1e-12);
  in.t_s = 3.0;
  in.magnetic_heading_rad.reset();
  EXPECT_TRUE(dr.step(in).has(DrFlag::kHeadingInputMissing));
  EXPECT_NEAR(dr.solution().heading_rad, 90.0 * kDegToRad, 1e-12);
}

TEST(DeadReckoning, GyroSmoothedMagneticHeadingBoundsAGyroBias) {
  // GIVEN an uncalibrated 100 deg/h gyro and a noisy (2 deg) magnetometer on a 600 s straight drive
  constexpr std::uint64_t kSeed = 2718;
  std::printf("[seed] GyroSmoothedMagneticHeadingBoundsAGyroBias seed=%llu\n",
              static_cast<unsigned long long>(kSeed));
  testing::GaussianRng rng(kSeed);
  const double bias = 100.0 * kDegToRad / 3600.0;
  DeadReckoningConfig smoothed;
  smoothed.heading_source = HeadingSource::kGyroSmoothedMagnetic;
  smoothed.mag_filter = {0.01, 2.0 * kDegToRad};
  DeadReckoner with_mag(smoothed, {0.0, kTrackHeading, kSpeed, {}});
  DeadReckoner gyro_only({}, {0.0, kTrackHeading, kSpeed, {}});
  const double t_end = 600.0;
  for (long k = 1; static_cast<double>(k) * kDt <= t_end + 1e-9; ++k) {
    DrInput in;
    in.t_s = static_cast<double>(k) * kDt;
    in.speed_mps = kSpeed;
    in.yaw_rate_radps = bias;
    in.magnetic_heading_rad = kTrackHeading + 2.0 * kDegToRad * rng();
    with_mag.step(in);
    gyro_only.step(in);
  }
  const TrackError e_mag = track_error(with_mag.solution().r_n_m, t_end);
  const TrackError e_gyro = track_error(gyro_only.solution().r_n_m, t_end);
  const double dist = kSpeed * t_end;
  std::printf(
      "[figure] 100 deg/h gyro, 600 s: cross-track gyro only %.2f %% of d, gyro-smoothed mag %.3f %% of d\n",
      100.0 * e_gyro.cross_m / dist, 100.0 * e_mag.cross_m / dist);
  // Steady heading error of the filter: (1 - W) b tau / W = 0.097 deg; the noise averages over ~350 samples.
  const double W = gyro_mag_weight(smoothed.mag_filter, kDt);
  const double steady = (1.0 - W) * bias * kDt / W;
  EXPECT_NEAR(wrap_pi(with_mag.solution().heading_rad - kTrackHeading), steady, 0.3 * kDegToRad);
  // The cross-track fraction is the mean heading error: the steady value less the 3.5 s start-up, with
  // 1.4e-4 rad (1 sigma) of averaged noise.
  EXPECT_NEAR(e_mag.cross_m / dist, steady, 5e-4);
  EXPECT_GT(e_gyro.cross_m / dist, 0.14);
}

TEST(DeadReckoning, PitchResolvesTheIncrementIn3D) {
  // GIVEN a straight 5 deg climb heading east from 45 N, 100 m
  const double pitch = 5.0 * kDegToRad;
  DeadReckoningConfig dc;
  dc.dimension = DrDimension::k3D;
  dc.compensate_earth_rotation = false;  // the gyro input below is the heading rate itself
  const Geodetic origin{45.0 * kDegToRad, 7.0 * kDegToRad, 100.0};
  DeadReckoner dr(dc, {0.0, kPi / 2.0, 15.0, origin});
  for (int k = 1; k <= 10000; ++k) {
    DrInput in;
    in.t_s = k * kDt;
    in.speed_mps = 15.0;
    in.yaw_rate_radps = 0.0;
    in.pitch_rad = pitch;
    dr.step(in);
  }
  const DrSolution& s = dr.solution();
  const double d = 15.0 * 100.0;
  EXPECT_NEAR(s.distance_m, d, 1e-9);
  EXPECT_NEAR(s.r_n_m.y(), d * std::cos(pitch), 1e-6);
  EXPECT_NEAR(s.r_n_m.z(), -d * std::sin(pitch), 1e-9);
  ASSERT_TRUE(s.position.has_value());
  EXPECT_NEAR(s.position->h_m, 100.0 + d * std::sin(pitch), 1e-9);
}

// GIVEN a 3 % climb with exact heights, THEN once one grade baseline (20 m) has been travelled the
// increments split by the exact grade; the first baseline is taken level.
TEST(DeadReckoning, HeightSourceSplitsTheIncrementByTheGradeOverTheBaseline) {
  const double pitch = 3.0 * kDegToRad;
  DeadReckoningConfig dc;
  dc.dimension = DrDimension::k3D;
  dc.vertical_source = VerticalSource::kHeight;
  DeadReckoner dr(dc, {0.0, 0.0, 10.0, {}});
  for (int k = 1; k <= 1000; ++k) {
    DrInput in;
    in.t_s = k * kDt;
    in.speed_mps = 10.0;
    in.yaw_rate_radps = 0.0;
    in.height_m = 50.0 + dr.solution().distance_m * std::sin(pitch);  // the height at the step's start
    in.height_m = *in.height_m + 10.0 * kDt * std::sin(pitch);        // ... plus this step's climb
    dr.step(in);
  }
  // 100 m travelled; the grade is known from the step that completes 20 m, to within one 0.1 m step.
  const double d_climb = 100.0 - dc.grade_baseline_m;
  EXPECT_NEAR(dr.solution().r_n_m.z(), -d_climb * std::sin(pitch), 0.1 * std::sin(pitch) + 1e-9);
  EXPECT_NEAR(dr.solution().r_n_m.x(), d_climb * std::cos(pitch) + dc.grade_baseline_m,
              0.1 * (1.0 - std::cos(pitch)) + 1e-9);
  DrInput jump;
  jump.t_s = 10.01;
  jump.speed_mps = 10.0;
  jump.yaw_rate_radps = 0.0;
  jump.height_m = 80.0;  // 25 m above the road: a baro glitch
  EXPECT_TRUE(dr.step(jump).has(DrFlag::kHeightChangeExceedsDistance));
  jump.t_s = 10.02;
  jump.height_m.reset();
  EXPECT_TRUE(dr.step(jump).has(DrFlag::kVerticalInputMissing));
}

// GIVEN a level road and a barometer with 0.2 m of noise at 25 Hz under a 100 Hz dead reckoner (more
// height noise per sample than travel per step), THEN the horizontal distance is the travelled distance
// to 0.1 % and the vertical error stays within a metre.
TEST(DeadReckoning, BaroNoiseDoesNotShortenTheHorizontalDistance) {
  DeadReckoningConfig dc;
  dc.dimension = DrDimension::k3D;
  dc.vertical_source = VerticalSource::kHeight;
  DeadReckoner dr(dc, {0.0, 0.0, 14.0, {}});
  testing::GaussianRng rng(21);
  double baro_m = 0.0;
  for (int k = 1; k <= 6000; ++k) {
    DrInput in;
    in.t_s = k * kDt;
    in.speed_mps = 14.0;
    in.yaw_rate_radps = 0.0;
    if (k % 4 == 0) baro_m = 0.2 * rng();  // a new baro reading every 40 ms, held in between
    in.height_m = baro_m;
    dr.step(in);
  }
  const double d = 14.0 * 60.0;
  EXPECT_NEAR(dr.solution().r_n_m.x(), d, 1e-3 * d) << "seed " << rng.seed();
  EXPECT_LT(std::abs(dr.solution().r_n_m.z()), 1.0) << "seed " << rng.seed();
}

// Latitude reached by travelling s metres north along a meridian at height h: solves
// integral_{L0}^{L} (R_N(x) + h) dx = s by Newton's method with Simpson quadrature (independent of the DR
// code).
double meridian_latitude(double lat0, double h, double s) {
  auto arc = [&](double lat1) {
    const int n = 2000;
    const double step = (lat1 - lat0) / n;
    double sum = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
      sum += w * (radii_of_curvature(lat0 + i * step).R_N_m + h);
    }
    return sum * step / 3.0;
  };
  double lat = lat0 + s / (radii_of_curvature(lat0).R_N_m + h);
  for (int it = 0; it < 5; ++it)
    lat -= (arc(lat) - s) / (radii_of_curvature(lat).R_N_m + h);
  return lat;
}

TEST(DeadReckoning, CurvilinearPositionOnAMeridianAndAParallel) {
  const Geodetic origin{45.0 * kDegToRad, 10.0 * kDegToRad, 100.0};
  DeadReckoningConfig dc;
  dc.compensate_earth_rotation = false;  // the gyro input below is the heading rate itself
  for (const double heading : {0.0, kPi / 2.0}) {
    DeadReckoner dr(dc, {0.0, heading, 25.0, origin});
    for (int k = 1; k <= 40000; ++k) {  // 10 km
      DrInput in;
      in.t_s = k * kDt;
      in.speed_mps = 25.0;
      in.yaw_rate_radps = 0.0;
      dr.step(in);
    }
    const Geodetic& p = *dr.solution().position;
    if (heading == 0.0) {
      EXPECT_NEAR(p.lat_rad, meridian_latitude(origin.lat_rad, 100.0, 10000.0), 1e-11);  // < 0.1 mm
      EXPECT_NEAR(p.lon_rad, origin.lon_rad, 1e-15);
    } else {
      // A constant heading of 90 deg follows the parallel (a rhumb line).
      EXPECT_NEAR(p.lat_rad, origin.lat_rad, 1e-15);
      const RadiiOfCurvature r = radii_of_curvature(origin.lat_rad);
      // 40000 additions to a longitude of 0.17 rad: rounding stays below 1e-12 rad (6 um).
      EXPECT_NEAR(p.lon_rad - origin.lon_rad, 10000.0 / ((r.R_E_m + 100.0) * std::cos(origin.lat_rad)),
                  1e-12);
    }
    EXPECT_NEAR(p.h_m, 100.0, 1e-12);
  }
}

TEST(DeadReckoning, EarthAndTransportRateAreRemovedFromTheGyro) {
  // GIVEN a perfect gyro triad on a car driving east along the 45 N parallel: the heading w.r.t. north is
  // constant, but the body turns with omega_in = omega_ie + omega_en.
  const Geodetic origin{45.0 * kDegToRad, 0.0, 0.0};
  const double v = 20.0;
  const Mat3 C_b_n = dcm_from_euler({0.0, 0.0, kPi / 2.0});
  const Vec3 omega_in_n = omega_ie_n(origin.lat_rad) + omega_en_n(origin, Vec3(0.0, v, 0.0));
  const Vec3 omega_ib_b = C_b_n.transpose() * omega_in_n;
  for (const bool compensate : {true, false}) {
    for (const bool triad : {true, false}) {
      DeadReckoningConfig dc;
      dc.compensate_earth_rotation = compensate;
      DeadReckoner dr(dc, {0.0, kPi / 2.0, v, origin});
      for (int k = 1; k <= 60000; ++k) {  // 600 s
        DrInput in;
        in.t_s = k * kDt;
        in.speed_mps = v;
        if (triad) {
          in.omega_ib_b_radps = omega_ib_b;
        } else {
          in.yaw_rate_radps = omega_ib_b.z();
        }
        dr.step(in);
      }
      const double err = wrap_pi(dr.solution().heading_rad - kPi / 2.0);
      if (compensate) {
        EXPECT_NEAR(err, 0.0, 1e-12) << triad;
      } else {
        // Uncompensated: -(omega_ie sin L + v tan L / (R_E + h)) t = -1.88 deg in 10 min.
        EXPECT_NEAR(err, omega_in_n.z() * 600.0, 1e-9) << triad;
        EXPECT_NEAR(err * kRadToDeg, -1.88, 0.01);
      }
    }
  }
}

TEST(DeadReckoning, InstantaneousRatesIntegrateByTheTrapezoid) {
  // A yaw rate ramp omega = a t sampled instantaneously: the trapezoid is exact, psi = a t^2 / 2.
  const double a = 0.01;
  for (const RateSampling sampling : {RateSampling::kInstantaneous, RateSampling::kIntervalMean}) {
    DeadReckoningConfig dc;
    dc.rate_sampling = sampling;
    DeadReckoner dr(dc, {0.0, 0.0, 0.0, {}});
    for (int k = 1; k <= 1000; ++k) {
      DrInput in;
      in.t_s = k * kDt;
      in.yaw_rate_radps = a * in.t_s;
      dr.step(in);
    }
    const double exact = 0.5 * a * 10.0 * 10.0;
    if (sampling == RateSampling::kInstantaneous) {
      // The first step has no previous sample and takes omega(t1) dt: a dt^2 / 2 too much.
      EXPECT_NEAR(dr.solution().heading_rad, exact + 0.5 * a * kDt * kDt, 1e-12);
    } else {
      // Treating the samples as interval means leads by a dt / 2 * t.
      EXPECT_NEAR(dr.solution().heading_rad, exact + 0.5 * a * kDt * 10.0, 1e-12);
    }
  }
}

TEST(DeadReckoning, DistanceIncrementsReverseAndOneDimension) {
  DeadReckoningConfig one_d;
  one_d.dimension = DrDimension::k1D;
  DeadReckoner dr1(one_d, {});
  DeadReckoner dr2({}, {0.0, 0.0, 0.0, {}});
  for (int k = 1; k <= 100; ++k) {
    DrInput in;
    in.t_s = k * 0.1;
    in.speed_mps = 99.0;   // ignored: the tick distance is used
    in.distance_m = -0.2;  // reversing at 2 m/s
    in.yaw_rate_radps = 0.0;
    dr1.step(in);
    dr2.step(in);
  }
  EXPECT_NEAR(dr1.solution().distance_m, -20.0, 1e-12);
  EXPECT_EQ(dr1.solution().r_n_m, Vec3::Zero());
  EXPECT_NEAR(dr2.solution().r_n_m.x(), -20.0, 1e-12);
  DrInput stale;
  stale.t_s = 5.0;
  EXPECT_TRUE(dr2.step(stale).has(DrFlag::kTimeNotIncreasing));
  EXPECT_NEAR(dr2.solution().r_n_m.x(), -20.0, 1e-12);
  DrInput no_gyro;
  no_gyro.t_s = 10.1;
  no_gyro.distance_m = 1.0;
  EXPECT_TRUE(dr2.step(no_gyro).has(DrFlag::kHeadingInputMissing));
  EXPECT_NEAR(dr2.solution().r_n_m.x(), -19.0, 1e-12);
}

}  // namespace
}  // namespace navgw::nav
