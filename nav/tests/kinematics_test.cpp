#include "navgw/nav/kinematics.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/ins.hpp"
#include "navgw/nav/rotation.hpp"
#include "trajectories.hpp"

namespace navgw::nav {
namespace {

constexpr double kDeg = kDegToRad;

template <class Trajectory>
std::vector<NavState> sample(const Trajectory& trajectory, double dt_s, int count) {
  std::vector<NavState> states;
  for (int i = 0; i <= count; ++i)
    states.push_back(trajectory.at(i * dt_s));
  return states;
}

TEST(Kinematics, StationaryGivesEarthRateAndMinusGravity) {
  // GIVEN a body at rest with a tilted attitude WHEN the ideal IMU is derived from its (constant) states
  // THEN it is the closed-form output, in the first interval and in later ones.
  const test::Stationary truth{{45 * kDeg, 7 * kDeg, 120.0}, dcm_from_euler({0.1, -0.05, 2.0})};
  const std::vector<ImuIncrement> imu = ideal_imu(sample(truth, 0.01, 5));
  ASSERT_EQ(imu.size(), 5U);
  const ImuSample expected = truth.imu(0.0);
  for (const ImuIncrement& inc : imu) {
    const ImuSample s = to_sample(inc);
    EXPECT_NEAR(inc.dt_s, 0.01, 1e-16);
    EXPECT_LT((s.omega_ib_b_radps - expected.omega_ib_b_radps).norm(), 1e-13);
    EXPECT_LT((s.f_ib_b_mps2 - expected.f_ib_b_mps2).norm(), 1e-12);
  }
}

TEST(Kinematics, EastAlongParallelMatchesTheInertialCircularMotion) {
  // The closed form comes from the inertial circular motion about the polar axis (see trajectories.hpp),
  // not from the NED velocity equation the kinematics inverts, so this checks Coriolis, transport rate and
  // gravity signs independently.
  for (const double speed : {30.0, -250.0}) {
    const test::EastAlongParallel truth{{51 * kDeg, -1 * kDeg, 50.0}, speed};
    const std::vector<ImuIncrement> imu = ideal_imu(sample(truth, 0.01, 10));
    const ImuSample expected = truth.imu(0.0);
    for (const ImuIncrement& inc : imu) {
      const ImuSample s = to_sample(inc);
      EXPECT_LT((s.omega_ib_b_radps - expected.omega_ib_b_radps).norm(), 1e-13) << speed;
      EXPECT_LT((s.f_ib_b_mps2 - expected.f_ib_b_mps2).norm(), 1e-9) << speed;
    }
    // By hand: the horizontal part of -(Omega^2 - omega_ie^2) p u is (2 omega_ie v + v^2 / p) sin L to
    // the north (Coriolis and centripetal terms together), -g adds -g_N, and body y points south at yaw
    // 90 deg.
    const double p = (radii_of_curvature(truth.start.lat_rad).R_E_m + 50.0) * std::cos(truth.start.lat_rad);
    const double f_north =
        (2.0 * wgs84::kEarthRate_radps * speed + speed * speed / p) * std::sin(truth.start.lat_rad) -
        gravity_n(truth.start).x();
    EXPECT_NEAR(expected.f_ib_b_mps2.y(), -f_north, 1e-12) << speed;
  }
}

TEST(Kinematics, IncrementsInvertTheTwoSampleRelations) {
  // GIVEN a turning trajectory with varying rates WHEN increments are derived THEN the coning-corrected
  // rotation vector of each interval rebuilds the exact body rotation w.r.t. inertial space.
  const test::TangentPlaneCircle circle{{45 * kDeg, 0.0, 10.0}, 20.0, 15.0};
  const std::vector<NavState> truth = sample(circle, 0.01, 50);
  const std::vector<ImuIncrement> imu = ideal_imu(truth);
  for (std::size_t i = 1; i < imu.size(); ++i) {
    const double k = two_sample_weight(imu[i - 1].dt_s, imu[i].dt_s);
    const Vec3 phi = imu[i].dtheta_ib_b_rad + k * imu[i - 1].dtheta_ib_b_rad.cross(imu[i].dtheta_ib_b_rad);
    const IntervalKinematics exact = interval_kinematics(truth[i], truth[i + 1]);
    EXPECT_LT((phi - exact.phi_b_rad).norm(), 1e-17);
    EXPECT_GT((imu[i].dtheta_ib_b_rad - exact.phi_b_rad).norm(), 0.0);  // the correction is applied
  }
}

TEST(Kinematics, LevelTurnHasTheExpectedYawRateAndCentripetalForce) {
  // A 15 m/s right turn of radius 20 m: yaw rate v/r, -g on z, and lateral specific force v^2/r to the
  // right less the Coriolis term 2 omega_ie v sin L (the body's velocity is always along body x). Earth
  // rate, the tangent plane's tilt and the third-order term (omega h)^2 / 6 of the second-order
  // increments change these by less than 2e-4.
  const test::TangentPlaneCircle circle{{45 * kDeg, 0.0, 10.0}, 20.0, 15.0};
  const std::vector<ImuIncrement> imu = ideal_imu(sample(circle, 0.01, 200));
  const double g = gravity_n(circle.reference).z();
  const double coriolis = 2.0 * wgs84::kEarthRate_radps * 15.0 * std::sin(circle.reference.lat_rad);
  for (const ImuIncrement& inc : imu) {
    const ImuSample s = to_sample(inc);
    EXPECT_NEAR(s.omega_ib_b_radps.z(), 15.0 / 20.0, 1e-4);
    EXPECT_NEAR(s.omega_ib_b_radps.head<2>().norm(), 0.0, 1e-4);
    EXPECT_NEAR(s.f_ib_b_mps2.x(), 0.0, 1e-4);
    EXPECT_NEAR(s.f_ib_b_mps2.y(), 15.0 * 15.0 / 20.0 - coriolis, 2e-4);
    EXPECT_NEAR(s.f_ib_b_mps2.z(), -g, 3e-3);
  }
}

TEST(Kinematics, VariableIntervals) {
  // Unequal intervals use the generalised two-sample weight; a stationary body still gives the closed form.
  const test::Stationary truth{{-33 * kDeg, 151 * kDeg, 5.0}, dcm_from_euler({0.0, 0.0, -1.0})};
  const std::vector<NavState> states{truth.at(0.0), truth.at(0.004), truth.at(0.01), truth.at(0.011)};
  const ImuSample expected = truth.imu(0.0);
  for (const ImuIncrement& inc : ideal_imu(states)) {
    EXPECT_LT((to_sample(inc).omega_ib_b_radps - expected.omega_ib_b_radps).norm(), 2e-13);
    EXPECT_LT((to_sample(inc).f_ib_b_mps2 - expected.f_ib_b_mps2).norm(), 2e-12);
  }
  EXPECT_NEAR(two_sample_weight(0.01, 0.01), 1.0 / 12.0, 1e-16);
}

TEST(Kinematics, FewerThanTwoStatesGiveNoIncrements) {
  EXPECT_TRUE(ideal_imu({}).empty());
  const NavState one;
  EXPECT_TRUE(ideal_imu(std::span<const NavState>(&one, 1)).empty());
}

}  // namespace
}  // namespace navgw::nav
