#include "navgw/fusion/fallback_navigator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <utility>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;

const nav::Geodetic kStart{48.0 * kDegToRad, 11.0 * kDegToRad, 500.0};
constexpr double kSpeedMps = 10.0;

// A filter that drives north at 10 m/s from kStart, usable inside [usable_from_s, usable_until_s) and
// invalid (numerical fault) outside, initialising before usable_from_s.
class ScriptedFilter final : public Navigator {
 public:
  ScriptedFilter(double usable_from_s, double usable_until_s, double resumes_s)
      : from_s_(usable_from_s), until_s_(usable_until_s), resumes_s_(resumes_s) {}
  void update(const Measurement&) override {}
  void fill(double t_s, Solution& out) const override {
    out = Solution{};
    out.filter = FilterKind::kStrapdown;
    if (t_s < from_s_) {
      out.mode = NavMode::kInitialising;
      return;
    }
    const double R_N = nav::radii_of_curvature(kStart.lat_rad).R_N_m;
    out.lat_rad = kStart.lat_rad + kSpeedMps * t_s / (R_N + kStart.h_m);
    out.lon_rad = kStart.lon_rad;
    out.h_m = kStart.h_m;
    out.vn_mps = kSpeedMps;
    out.speed_mps = kSpeedMps;
    out.accel_z_mps2 = -nav::gravity_n(kStart).z();
    out.distance_m = kSpeedMps * t_s;
    out.sigma_north_m = out.sigma_east_m = 0.5;
    out.sigma_heading_rad = 0.002;
    const bool broken = t_s >= until_s_ && t_s < resumes_s_;
    out.mode = broken ? NavMode::kInvalid : NavMode::kNavigating;
    out.valid = broken ? kNumericalFault : (kPositionValid | kHeadingValid | kVelocityValid | kAttitudeValid);
  }

 private:
  double from_s_, until_s_, resumes_s_;
};

DrNavigatorConfig dead_reckoning_config(bool with_start) {
  DrNavigatorConfig c;
  c.rate_source = RateSource::kImu;
  c.standstill_bias = false;
  if (with_start) c.common.initial_position = kStart;
  return c;
}

// Drives the navigator north at 10 m/s (IMU 100 Hz, wheels 50 Hz) until t_end_s, handing `at` the
// solution at each whole second.
template <class F>
void drive(FallbackNavigator& n, double t_end_s, F&& at) {
  for (int k = 1; k <= static_cast<int>(std::lround(t_end_s * 100.0)); ++k) {
    const double t = 0.01 * k;
    n.update(nav::ImuSample{t, nav::Vec3::Zero(), nav::Vec3(0.0, 0.0, -nav::gravity_n(kStart).z())});
    if (k % 2 == 0) {
      WheelSample w;
      w.t_s = t;
      w.speed = {kSpeedMps, kSpeedMps, kSpeedMps, kSpeedMps};
      w.valid = {true, true, true, true};
      n.update(w);
    }
    if (k % 100 == 0) {
      Solution s;
      n.fill(t, s);
      at(t, s);
    }
  }
}

TEST(FallbackNavigator, DeadReckoningTakesOverFromTheLastUsableFilterSolutionAndHandsBack) {
  // GIVEN a filter usable from 1 s, failing at 5 s and usable again at 9 s, with dead reckoning behind it
  FallbackNavigator n(std::make_unique<ScriptedFilter>(1.0, 5.0, 9.0),
                      std::make_unique<DeadReckoningNavigator>(dead_reckoning_config(false)));
  const double R_N = nav::radii_of_curvature(kStart.lat_rad).R_N_m;
  // WHEN driving north for 12 s
  drive(n, 12.0, [&](double t, const Solution& s) {
    const double north_m = (s.lat_rad - kStart.lat_rad) * (R_N + kStart.h_m);
    if (t > 1.5 && t < 4.5) {
      // THEN the filter's solution is published while usable
      EXPECT_EQ(s.filter, FilterKind::kStrapdown) << t;
      EXPECT_FALSE(n.falling_back()) << t;
    } else if (t > 5.5 && t < 8.5) {
      // AND dead reckoning carries on from where the filter last was (10 m/s north): continuous position
      // and distance, its accuracy starting from the filter's
      EXPECT_EQ(s.filter, FilterKind::kDeadReckoning) << t;
      EXPECT_TRUE(n.falling_back()) << t;
      EXPECT_NEAR(north_m, kSpeedMps * t, 0.3) << t;
      EXPECT_NEAR(s.distance_m, kSpeedMps * t, 0.3) << t;
      EXPECT_NE(s.valid & kPositionValid, 0) << t;
      EXPECT_GE(std::hypot(s.sigma_north_m, s.sigma_east_m), std::hypot(0.5, 0.5)) << t;
    } else if (t > 9.5) {
      // AND the filter's solution returns once it is usable again
      EXPECT_EQ(s.filter, FilterKind::kStrapdown) << t;
      EXPECT_NEAR(north_m, kSpeedMps * t, 1e-6) << t;
    }
  });
  EXPECT_EQ(n.fallbacks(), 1U);
}

TEST(FallbackNavigator, DeadReckoningNavigatesWhileTheFilterHasNotStarted) {
  // GIVEN a filter that never starts (no standstill, no GNSS fix) and dead reckoning from a configured pose
  FallbackNavigator n(std::make_unique<ScriptedFilter>(1e9, 1e9, 1e9),
                      std::make_unique<DeadReckoningNavigator>(dead_reckoning_config(true)));
  const double R_N = nav::radii_of_curvature(kStart.lat_rad).R_N_m;
  // THEN the published solution is dead reckoning's, navigating from the configured start
  drive(n, 5.0, [&](double t, const Solution& s) {
    if (t < 1.5) return;
    EXPECT_EQ(s.filter, FilterKind::kDeadReckoning) << t;
    EXPECT_NEAR((s.lat_rad - kStart.lat_rad) * (R_N + kStart.h_m), kSpeedMps * t, 0.3) << t;
  });
  EXPECT_EQ(n.fallbacks(), 0U);
}

}  // namespace
}  // namespace navgw::gw
