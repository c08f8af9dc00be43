#include "navgw/nav/alignment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "gaussian_rng.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

constexpr double kG = 9.80665;

// Specific force of a body at rest: f_b = C_n_b (-g_n), g_n = (0, 0, g).
Vec3 resting_specific_force(const Euler& att, double g = kG) {
  return dcm_from_euler(att).transpose() * Vec3(0.0, 0.0, -g);
}

TEST(Levelling, RecoversRollAndPitchAtAnyHeading) {
  for (const double roll_deg : {-40.0, -5.0, 0.0, 3.0, 25.0, 170.0}) {
    for (const double pitch_deg : {-30.0, 0.0, 10.0, 60.0}) {
      for (const double yaw_deg : {0.0, 123.0, -77.0}) {
        const Euler att{roll_deg * kDegToRad, pitch_deg * kDegToRad, yaw_deg * kDegToRad};
        const LevelAttitude lvl = level_from_specific_force(resting_specific_force(att));
        EXPECT_NEAR(lvl.roll_rad, att.roll_rad, 1e-12) << roll_deg << " " << pitch_deg;
        EXPECT_NEAR(lvl.pitch_rad, att.pitch_rad, 1e-12) << roll_deg << " " << pitch_deg;
      }
    }
  }
}

TEST(Levelling, OneMilligeeGivesOneMilliradian) {
  // GIVEN a level body and an accelerometer bias of 1e-3 g on one horizontal axis
  const double b = 1e-3 * kG;
  const Vec3 f = resting_specific_force({0.0, 0.0, 0.4});
  const LevelAttitude pitch_err = level_from_specific_force(f + Vec3(b, 0.0, 0.0));
  const LevelAttitude roll_err = level_from_specific_force(f + Vec3(0.0, b, 0.0));
  std::printf("[figure] levelling: 1e-3 g on x -> pitch error %.6f mrad, on y -> roll error %.6f mrad\n",
              pitch_err.pitch_rad * 1e3, roll_err.roll_rad * 1e3);
  // THEN the tilt error is atan(1e-3) = 0.99999967 mrad (x bias: nose-up; y bias: left-wing-down).
  EXPECT_NEAR(pitch_err.pitch_rad, std::atan(1e-3), 1e-12);
  EXPECT_NEAR(pitch_err.roll_rad, 0.0, 1e-15);
  EXPECT_NEAR(roll_err.roll_rad, -std::atan(1e-3), 1e-12);
  EXPECT_NEAR(roll_err.pitch_rad, 0.0, 1e-15);
  // On a 10 deg slope the sensitivity is still 1 mrad per 1e-3 g to within cos(10 deg).
  const Euler tilted{0.0, 10.0 * kDegToRad, 0.0};
  const LevelAttitude t = level_from_specific_force(resting_specific_force(tilted) + Vec3(b, 0.0, 0.0));
  EXPECT_NEAR((t.pitch_rad - tilted.pitch_rad) / 1e-3, std::cos(tilted.pitch_rad), 1e-3);
}

StationaryDetectorConfig small_window() {
  StationaryDetectorConfig c;
  c.window_samples = 50;
  return c;
}

TEST(StationaryDetector, DeclaresRestAfterAFullQuietWindow) {
  constexpr std::uint64_t kSeed = 7;
  std::printf("[seed] DeclaresRestAfterAFullQuietWindow seed=%llu\n", static_cast<unsigned long long>(kSeed));
  testing::GaussianRng rng(kSeed);
  StationaryDetector det(small_window());
  const Vec3 f0 = resting_specific_force({0.02, -0.01, 1.0});
  StationaryStatus s;
  for (int k = 0; k < 50; ++k) {
    ImuSample imu{0.01 * k, rng.vec3() * 1e-3, f0 + rng.vec3() * 0.01};
    s = det.update(imu, 0.0);
    if (k < 49) {
      EXPECT_FALSE(s.stationary) << k;
      EXPECT_TRUE(s.has(MotionReason::kWindowFilling)) << k;
    }
  }
  EXPECT_TRUE(s.stationary) << s.reasons;
  EXPECT_DOUBLE_EQ(s.stationary_since_s, 0.0);
  EXPECT_NEAR(s.mean_f_ib_b_mps2.norm(), kG, 0.01);
  EXPECT_NEAR(s.std_f_ib_b_mps2.x(), 0.01, 0.005);
}

TEST(StationaryDetector, RunningStatisticsMatchATwoPassOverTheWindowForAnHour) {
  // GIVEN an hour at 100 Hz (window 50) of alternating driving (specific force noise 3 m/s^2, turns of
  // 0.5 rad/s) and rest (noise 0.01 m/s^2, 1e-3 rad/s): the running sums see large values leave the window
  // and tiny deviations remain
  constexpr std::uint64_t kSeed = 11;
  std::printf("[seed] RunningStatisticsMatchATwoPass seed=%llu\n", static_cast<unsigned long long>(kSeed));
  testing::GaussianRng rng(kSeed);
  const StationaryDetectorConfig config = small_window();
  StationaryDetector det(config);
  const Vec3 f0 = resting_specific_force({0.02, -0.01, 1.0});
  std::vector<ImuSample> window;
  double worst_std_error = 0.0, worst_mean_error = 0.0;
  int agreements = 0, rests = 0;
  for (int k = 0; k < 360000; ++k) {
    const bool driving = (k / 3000) % 2 == 0;
    const double sf = driving ? 3.0 : 0.01, sw = driving ? 0.5 : 1e-3;
    const ImuSample imu{0.01 * k, rng.vec3() * sw, f0 + rng.vec3() * sf};
    const StationaryStatus s = det.update(imu, std::nullopt);
    window.push_back(imu);
    if (window.size() > config.window_samples) window.erase(window.begin());
    if (k % 97 != 0 && !(k % 3000 >= 40 && k % 3000 <= 60)) continue;  // sampled, plus every transition
    // The direct two-pass statistics of the same window
    Vec3 mean = Vec3::Zero();
    for (const ImuSample& w : window)
      mean += w.f_ib_b_mps2;
    mean /= static_cast<double>(window.size());
    Vec3 ss = Vec3::Zero();
    for (const ImuSample& w : window)
      ss += (w.f_ib_b_mps2 - mean).cwiseAbs2();
    const Vec3 sd = (ss / (static_cast<double>(window.size()) - 1.0)).cwiseSqrt();
    worst_mean_error = std::max(worst_mean_error, (s.mean_f_ib_b_mps2 - mean).cwiseAbs().maxCoeff());
    worst_std_error =
        std::max(worst_std_error, ((s.std_f_ib_b_mps2 - sd).cwiseAbs().array() / sd.array()).maxCoeff());
    const bool quiet = sd.maxCoeff() <= config.accel_std_max_mps2;
    if (window.size() == config.window_samples) {
      agreements += quiet == !s.has(MotionReason::kAccelVariance) ? 1 : 0;
      rests += s.stationary ? 1 : 0;
    }
  }
  // THEN means agree to 1e-12 m/s^2, standard deviations to 1e-9 relative, and the variance test decides
  // alike at every compared sample; rest was declared in the quiet hours
  std::printf("[figure] running window statistics: worst mean error %.2e m/s^2, std %.2e relative\n",
              worst_mean_error, worst_std_error);
  EXPECT_LT(worst_mean_error, 1e-12);
  EXPECT_LT(worst_std_error, 1e-9);
  EXPECT_GT(agreements, 5000);
  EXPECT_GT(rests, 1000);
}

TEST(StationaryDetector, MotionCuesEachBreakRest) {
  const Vec3 f0 = resting_specific_force({0.0, 0.0, 0.0});
  auto run = [&](auto make_sample, std::optional<double> wheel) {
    StationaryDetector det(small_window());
    StationaryStatus s;
    for (int k = 0; k < 60; ++k)
      s = det.update(make_sample(k), wheel);
    return s;
  };
  const StationaryStatus rest = run([&](int k) { return ImuSample{0.01 * k, Vec3::Zero(), f0}; }, 0.0);
  EXPECT_TRUE(rest.stationary);
  // Engine vibration / people moving: accelerometer variance.
  const StationaryStatus shaking = run(
      [&](int k) {
        return ImuSample{0.01 * k, Vec3::Zero(), f0 + Vec3(0.3 * ((k % 2) ? 1.0 : -1.0), 0.0, 0.0)};
      },
      0.0);
  EXPECT_TRUE(shaking.has(MotionReason::kAccelVariance));
  // A slow steady turn: low variance but a mean rate.
  const StationaryStatus turning = run(
      [&](int k) {
        return ImuSample{0.01 * k, Vec3(0.0, 0.0, 0.05), f0};
      },
      std::nullopt);
  EXPECT_TRUE(turning.has(MotionReason::kGyroRate));
  EXPECT_FALSE(turning.has(MotionReason::kGyroVariance));
  // Smooth constant acceleration: |f| != g.
  const StationaryStatus accelerating = run(
      [&](int k) {
        return ImuSample{0.01 * k, Vec3::Zero(), f0 + Vec3(2.0, 0.0, 0.0)};
      },
      std::nullopt);
  EXPECT_TRUE(accelerating.has(MotionReason::kGravityMagnitude));
  // Creeping at 0.1 m/s: only the wheels notice.
  const StationaryStatus creeping = run([&](int k) { return ImuSample{0.01 * k, Vec3::Zero(), f0}; }, 0.1);
  EXPECT_FALSE(creeping.stationary);
  EXPECT_EQ(creeping.reasons, static_cast<std::uint32_t>(MotionReason::kWheelsMoving));
}

TEST(StationaryDetector, RestPeriodStartsAtTheOldestSampleOfTheFirstQuietWindow) {
  StationaryDetector det(small_window());
  const Vec3 f0 = resting_specific_force({0.0, 0.0, 0.0});
  StationaryStatus s;
  for (int k = 0; k < 100; ++k)
    s = det.update({0.01 * k, Vec3::Zero(), f0}, 1.0);  // driving
  EXPECT_FALSE(s.stationary);
  for (int k = 100; k < 200; ++k)
    s = det.update({0.01 * k, Vec3::Zero(), f0}, 0.0);  // stopped at k = 100
  EXPECT_TRUE(s.stationary);
  EXPECT_NEAR(s.stationary_since_s, 1.0 - 0.49, 1e-12);  // window at the first pass: k = 51..100
  const StationaryStatus stale = det.update({1.5, Vec3::Zero(), f0}, 0.0);
  EXPECT_TRUE(stale.has(MotionReason::kTimeNotIncreasing));
}

TEST(GyroBiasAtRest, RecoversInjectedBiasWithFullAttitude) {
  // GIVEN a car parked at 45 deg N, slightly tilted, heading 30 deg, with a consumer gyro: bias
  // (0.01, -0.02, 0.005) rad/s and white noise 1e-3 rad/s per sample, 100 s at 100 Hz.
  constexpr std::uint64_t kSeed = 4242;
  std::printf("[seed] RecoversInjectedBiasWithFullAttitude seed=%llu\n",
              static_cast<unsigned long long>(kSeed));
  testing::GaussianRng rng(kSeed);
  const double lat = 45.0 * kDegToRad;
  const Euler att{2.0 * kDegToRad, -1.0 * kDegToRad, 30.0 * kDegToRad};
  const Mat3 C_b_n = dcm_from_euler(att);
  const Vec3 bias(0.01, -0.02, 0.005);
  const Vec3 earth_b = C_b_n.transpose() * omega_ie_n(lat);
  GyroBiasAtRest est;
  const int n = 10000;
  for (int k = 0; k < n; ++k) {
    est.add({0.01 * k, earth_b + bias + 1e-3 * rng.vec3(), resting_specific_force(att)});
  }
  const GyroBiasEstimate e = est.estimate(lat, C_b_n);
  const double sigma_mean = 1e-3 / std::sqrt(static_cast<double>(n));
  std::printf(
      "[figure] gyro bias at rest: error (%.2e, %.2e, %.2e) rad/s, reported sigma %.2e (theory %.2e)\n",
      e.bias_radps.x() - bias.x(), e.bias_radps.y() - bias.y(), e.bias_radps.z() - bias.z(),
      e.sigma_radps.x(), sigma_mean);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(e.bias_radps(i), bias(i), 4.0 * sigma_mean) << i;
    EXPECT_NEAR(e.sigma_radps(i), sigma_mean, 0.1 * sigma_mean) << i;
  }
  EXPECT_EQ(e.samples, static_cast<std::size_t>(n));
  EXPECT_NEAR(e.duration_s, 99.99, 1e-9);
  EXPECT_EQ(e.unremoved_earth_rate_radps, 0.0);

  // With levelling only, the vertical Earth rate is removed and the horizontal one remains in the estimate.
  const GyroBiasEstimate l = est.estimate_levelled(lat);
  const Vec3 down_b = C_b_n.transpose() * Vec3::UnitZ();
  EXPECT_NEAR((l.bias_radps - bias).dot(down_b), 0.0, 4.0 * sigma_mean);
  const Vec3 horizontal_earth_b = earth_b - down_b * earth_b.dot(down_b);
  EXPECT_NEAR((l.bias_radps - bias - horizontal_earth_b).norm(), 0.0, 8.0 * sigma_mean);
  EXPECT_NEAR(l.unremoved_earth_rate_radps, wgs84::kEarthRate_radps * std::cos(lat), 1e-15);
  EXPECT_NEAR(horizontal_earth_b.norm(), l.unremoved_earth_rate_radps, 1e-12);
}

TEST(GyroBiasAtRest, EmptyAndReset) {
  GyroBiasAtRest est;
  EXPECT_EQ(est.estimate_levelled(0.5).samples, 0U);
  est.add({0.0, Vec3(1.0, 2.0, 3.0), Vec3(0.0, 0.0, -kG)});
  EXPECT_EQ(est.samples(), 1U);
  est.reset();
  EXPECT_EQ(est.samples(), 0U);
}

}  // namespace
}  // namespace navgw::nav
