#include "navgw/nav/sample_interval.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "navgw/nav/ekf.hpp"
#include "navgw/nav/planar_ekf.hpp"

namespace navgw::nav {
namespace {

// A 100 Hz sensor that has run for a second: its cycle is learned.
SampleInterval learned_100hz(double& t_s) {
  SampleInterval s;
  EXPECT_EQ(s.next(t_s), IntervalKind::kFirst);
  for (int i = 0; i < 100; ++i) {
    t_s += 0.01;
    EXPECT_EQ(s.next(t_s), IntervalKind::kNormal);
  }
  return s;
}

TEST(SampleInterval, LearnsTheCycleAndBoundsTheStepByItsCyclesWithinItsLimits) {
  double t = 5.0;
  const SampleInterval s = learned_100hz(t);
  EXPECT_NEAR(s.cycle_s(), 0.01, 1e-12);
  EXPECT_NEAR(s.bound_s(), 0.1, 1e-12);  // 2 cycles (20 ms) are below the 0.1 s floor
  SampleInterval ten_hz;
  for (int i = 0; i <= 20; ++i)
    (void)ten_hz.next(i * 0.1);
  EXPECT_NEAR(ten_hz.bound_s(), 0.2, 1e-12);  // 2 cycles

  // A 1 kHz sensor's 2 cycles (2 ms) are below the receive jitter floor; a 1 Hz one's above the ceiling.
  SampleInterval fast;
  SampleInterval slow;
  for (int i = 0; i <= 20; ++i) {
    (void)fast.next(i * 0.001);
    (void)slow.next(i * 1.0);
  }
  EXPECT_DOUBLE_EQ(fast.bound_s(), 0.1);
  EXPECT_DOUBLE_EQ(slow.bound_s(), 1.0);
}

TEST(SampleInterval, BeforeTheCycleIsLearnedTheCeilingIsTheBound) {
  SampleInterval s;
  (void)s.next(0.0);
  EXPECT_EQ(s.next(0.9), IntervalKind::kNormal);
  EXPECT_EQ(s.next(2.0), IntervalKind::kGap);
}

class SampleIntervalGap : public ::testing::TestWithParam<double> {};

// GIVEN a learned 100 Hz sensor WHEN the next sample comes gap_s later THEN it is a gap of that length,
// the cycle does not learn it, and the samples after it are normal again.
TEST_P(SampleIntervalGap, AGapIsReportedWithItsLengthAndDoesNotEnterTheCycle) {
  const double gap_s = GetParam();
  double t = 100.0;
  SampleInterval s = learned_100hz(t);
  t += gap_s;
  EXPECT_EQ(s.next(t), IntervalKind::kGap);
  EXPECT_NEAR(s.dt_s(), gap_s, 1e-9 * gap_s);
  EXPECT_NEAR(s.cycle_s(), 0.01, 1e-12);
  t += 0.01;
  EXPECT_EQ(s.next(t), IntervalKind::kNormal);
}
INSTANTIATE_TEST_SUITE_P(Gaps, SampleIntervalGap, ::testing::Values(0.5, 30.0, 3600.0, 86400.0, 1e6));

TEST(SampleInterval, BackwardsDuplicateAndNonFiniteTimesAreDroppedWithoutChangingTheState) {
  double t = 10.0;
  SampleInterval s = learned_100hz(t);
  EXPECT_EQ(s.next(t), IntervalKind::kNotIncreasing);         // duplicate
  EXPECT_EQ(s.next(t - 0.5), IntervalKind::kNotIncreasing);   // backwards (negative dt)
  EXPECT_EQ(s.next(t - 3600), IntervalKind::kNotIncreasing);  // an hour back
  EXPECT_EQ(s.next(std::numeric_limits<double>::quiet_NaN()), IntervalKind::kNotIncreasing);
  EXPECT_EQ(s.next(std::numeric_limits<double>::infinity()), IntervalKind::kNotIncreasing);
  EXPECT_EQ(s.next(t + 0.01), IntervalKind::kNormal);  // the previous time is still t
  // ... and the step counts the five dropped samples' time: 0.01 + 5 x 0.01
  EXPECT_NEAR(s.dt_s(), 0.06, 1e-12);
}

TEST(SampleInterval, ARunOfDroppedSamplesIsAGapOfTheirTime) {
  // GIVEN a 100 Hz sensor whose clock steps back by 5 s: the next 500 samples are not after the latest
  double t = 40.0;
  SampleInterval s = learned_100hz(t);
  const double stepped = t - 5.0;
  for (int i = 1; i <= 500; ++i)
    EXPECT_EQ(s.next(stepped + i * 0.01), IntervalKind::kNotIncreasing);
  // WHEN the stamps pass the latest accepted time again THEN that step is a gap of the 5 s the dropped
  // samples measured
  EXPECT_EQ(s.next(t + 0.01), IntervalKind::kGap);
  EXPECT_NEAR(s.dt_s(), 5.01, 1e-9);
}

TEST(GapGrowth, IsTheDocumentedWorstCaseAsThreeSigma) {
  // At rest for 2 s: d = a T^2 / 2 = 8 m; a turn needs motion: d / R = 1.6 rad, w T = 1 rad.
  const GapGrowth rest = gap_growth(2.0, 0.0);
  EXPECT_NEAR(rest.position_m, 8.0 / 3.0, 1e-12);
  EXPECT_NEAR(rest.velocity_mps, 8.0 / 3.0, 1e-12);
  EXPECT_NEAR(rest.heading_rad, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(rest.level_rad, 0.1 / 3.0, 1e-12);
  // At 20 m/s for 0.5 s: d = 10 + 0.5 m; heading min(pi, 0.25, 2.1) = 0.25 rad.
  const GapGrowth moving = gap_growth(0.5, -20.0);
  EXPECT_NEAR(moving.position_m, 10.5 / 3.0, 1e-12);
  EXPECT_NEAR(moving.heading_rad, 0.25 / 3.0, 1e-12);
  // A day: the heading is unknown (pi), nothing is infinite.
  const GapGrowth day = gap_growth(86400.0, 0.0);
  EXPECT_NEAR(day.heading_rad, std::numbers::pi / 3.0, 1e-12);
  EXPECT_TRUE(std::isfinite(day.position_m));
  EXPECT_EQ(gap_growth(-1.0, 5.0).position_m, 0.0);
}

TEST(EkfBridgeGap, HoldsTheStateAndGrowsTheCovarianceByTheGapModel) {
  Ekf ekf{EkfConfig{}};
  EkfInitialState init;
  init.nav.t_s = 10.0;
  init.nav.pos = {0.8, 0.2, 500.0};
  ekf.initialize(init);
  const EkfState before = ekf.state();
  const EkfVector sigma_before = ekf.sigmas();
  const GapGrowth g = gap_growth(30.0, 0.0);
  ekf.bridge_gap(40.0, 30.0);
  EXPECT_DOUBLE_EQ(ekf.state().nav.t_s, 40.0);
  EXPECT_EQ(ekf.state().nav.pos.lat_rad, before.nav.pos.lat_rad);
  EXPECT_EQ(ekf.state().nav.v_eb_n_mps, before.nav.v_eb_n_mps);
  const EkfVector sigma = ekf.sigmas();
  using namespace ekf;
  const double ceiling = EkfConfig::default_sigma_ceiling()(kPos);
  EXPECT_NEAR(sigma(kPos), std::min(std::hypot(sigma_before(kPos), g.position_m), ceiling), 1e-6);
  EXPECT_GT(sigma(kAtt + 2), sigma_before(kAtt + 2));
  EXPECT_GE(sigma(kGyroBias), sigma_before(kGyroBias));
  EXPECT_TRUE(ekf.covariance().allFinite());
  // The IMU after the gap integrates from the bridged time.
  ImuIncrement imu;
  imu.t_s = 40.01;
  imu.dt_s = 0.01;
  imu.dv_ib_b_mps = Vec3(0.0, 0.0, -9.8 * 0.01);
  EXPECT_EQ(ekf.predict(imu), StepStatus::kOk);
  EXPECT_TRUE(ekf.state().nav.v_eb_n_mps.allFinite());
  EXPECT_LT(ekf.state().nav.v_eb_n_mps.norm(), 0.1);
}

TEST(PlanarEkfBridgeGap, HoldsTheStateAndGrowsPositionAndHeading) {
  PlanarEkf ekf{PlanarEkfConfig{}};
  PlanarEkfInitialState init;
  init.state.t_s = 1.0;
  init.state.pos = {0.8, 0.2, 0.0};
  ekf.initialize(init);
  ekf.set_speed(15.0);
  const PlanarEkfState before = ekf.state();
  const PlanarEkfVector sigma_before = ekf.sigmas();
  const GapGrowth g = gap_growth(2.0, 15.0);
  ekf.bridge_gap(3.0, 2.0);
  EXPECT_DOUBLE_EQ(ekf.state().t_s, 3.0);
  EXPECT_EQ(ekf.state().pos.lat_rad, before.pos.lat_rad);  // not moved on at the held 15 m/s
  EXPECT_NEAR(ekf.sigmas()(planar_ekf::kNorth), std::hypot(sigma_before(planar_ekf::kNorth), g.position_m),
              1e-9);
  EXPECT_NEAR(ekf.sigmas()(planar_ekf::kHeading),
              std::hypot(sigma_before(planar_ekf::kHeading), g.heading_rad), 1e-9);
}

}  // namespace
}  // namespace navgw::nav
