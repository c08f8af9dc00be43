// The planar ESC-cluster filter: measurement Jacobians against finite differences, the mechanization
// against a closed-form drive, and the gates and reset policy.
#include "navgw/nav/planar_ekf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/ekf.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

using namespace planar_ekf;

constexpr double kLat = 37.72 * std::numbers::pi / 180.0;

PlanarEkfState sample_state() {
  PlanarEkfState x;
  x.pos = {kLat, -2.1376, 30.0};
  x.heading_rad = 0.7;
  x.yaw_rate_bias_radps = -0.007;
  x.odo_scale_error = 0.012;
  x.yaw_rate_scale_error = 0.01;
  x.diff_odometry_radpm = 2.3e-4;
  return x;
}

// The state moved by dx along the filter's own feedback (NED metres for the position).
PlanarEkfState perturbed(const PlanarEkfState& x, int i, double step) {
  PlanarEkfState p = x;
  const RadiiOfCurvature radii = radii_of_curvature(x.pos.lat_rad);
  switch (i) {
    case kNorth:
      p.pos.lat_rad += step / (radii.R_N_m + x.pos.h_m);
      break;
    case kEast:
      p.pos.lon_rad += step / ((radii.R_E_m + x.pos.h_m) * std::cos(x.pos.lat_rad));
      break;
    case kHeading:
      p.heading_rad += step;
      break;
    case kYawRateBias:
      p.yaw_rate_bias_radps += step;
      break;
    case kOdoScale:
      p.odo_scale_error += step;
      break;
    case kYawRateScale:
      p.yaw_rate_scale_error += step;
      break;
    default:
      p.diff_odometry_radpm += step;
      break;
  }
  return p;
}

// h(x + dx) relative to x's position for the position model, so that the finite difference sees the
// position states through curvilinear_ned.
template <typename Model>
void expect_jacobian(const PlanarEkfState& x, Model model, const Eigen::MatrixXd& J, double tol) {
  for (int i = 0; i < kStateCount; ++i) {
    // Position steps of 1 cm: a 10 um step is ~1e-12 rad of latitude, whose rounding (~1e-16) would be a
    // relative error of 1e-4.
    const double step = i == kDiffOdometry ? 1e-7 : i <= kEast ? 1e-2 : 1e-5;
    const Eigen::VectorXd fd = (model(perturbed(x, i, step)) - model(perturbed(x, i, -step))) / (2 * step);
    for (Eigen::Index r = 0; r < fd.size(); ++r)
      EXPECT_NEAR(J(r, i), fd(r), tol) << "row " << r << " state " << i;
  }
}

TEST(PlanarEkfJacobian, GnssPositionWithLeverArmAndDelayMatchesFiniteDifferences) {
  const PlanarEkfState x = sample_state();
  const PlanarInputs u{0.05, 17.0};
  const Eigen::Vector2d lever(1.6, -0.4);
  Eigen::Matrix<double, 2, kStateCount> J;
  (void)planar_gnss_position_model(x, u, lever, 0.12, &J);
  expect_jacobian(
      x,
      [&](const PlanarEkfState& p) {
        // The antenna in NED metres relative to the unperturbed position.
        const Vec3 r = curvilinear_ned(p.pos, x.pos);
        const Eigen::Vector2d h = planar_gnss_position_model(p, u, lever, 0.12, nullptr);
        return Eigen::VectorXd(Eigen::Vector2d(r.x() + h.x(), r.y() + h.y()));
      },
      J, 1e-6);
}

TEST(PlanarEkfJacobian, GnssVelocityAndYawRateMatchFiniteDifferences) {
  const PlanarEkfState x = sample_state();
  const PlanarInputs u{-0.12, 11.0};
  Eigen::Matrix<double, 2, kStateCount> Jv;
  (void)planar_gnss_velocity_model(x, u, &Jv);
  expect_jacobian(
      x, [&](const PlanarEkfState& p) { return Eigen::VectorXd(planar_gnss_velocity_model(p, u, nullptr)); },
      Jv, 1e-6);
  for (bool diff : {false, true}) {
    PlanarEkfRow Jr;
    (void)planar_yaw_rate_model(x, u, diff, &Jr);
    expect_jacobian(
        x,
        [&](const PlanarEkfState& p) {
          return Eigen::VectorXd(Eigen::Matrix<double, 1, 1>(planar_yaw_rate_model(p, u, diff, nullptr)));
        },
        Jr, 1e-9);
  }
}

TEST(PlanarEkf, StraightDriveMovesAlongTheHeadingAndTheHeadingSigmaGrowsWithTheBiasSigma) {
  // GIVEN a filter heading 60 deg at 20 m/s, a gyro that reads exactly the Earth rate's vertical
  // component (-Omega sin L about z down: no turn w.r.t. the Earth), odometer scale error 0
  PlanarEkfConfig config;
  config.process.yaw_rate_noise_radps_per_rts = 0.0;
  config.process.yaw_rate_bias_rw_radps_per_rts = 0.0;
  PlanarEkf ekf(config);
  PlanarEkfInitialState init;
  init.state.pos = {kLat, -2.1376, 30.0};
  init.state.heading_rad = 60.0 * std::numbers::pi / 180.0;
  init.sigma_position_m = 1.0;
  init.sigma_heading_rad = 0.0;
  ekf.initialize(init);
  ekf.set_yaw_rate(-wgs84::kEarthRate_radps * std::sin(kLat));
  ekf.set_speed(20.0);
  // WHEN it propagates 10 s in 100 Hz steps
  for (int k = 1; k <= 1000; ++k)
    ekf.predict(0.01 * k);
  // THEN it has moved 200 m along 60 deg (the transport rate turns it by ~3e-5 rad meanwhile)
  const Vec3 d = curvilinear_ned(ekf.state().pos, init.state.pos);
  EXPECT_NEAR(d.x(), 200.0 * std::cos(init.state.heading_rad), 0.02);
  EXPECT_NEAR(d.y(), 200.0 * std::sin(init.state.heading_rad), 0.02);
  EXPECT_NEAR(ekf.state().heading_rad, init.state.heading_rad, 1e-4);
  // AND the heading variance is the bias variance times t^2 (Phi = I + F dt, no process noise)
  const double sigma_b = config.initial.yaw_rate_bias_radps;
  EXPECT_NEAR(ekf.sigmas()(kHeading), sigma_b * 10.0, 1e-3 * sigma_b * 10.0);
  // AND the cross-track position sigma grows with the heading error's integral, v sigma_b t^2 / 2
  const double c = std::cos(init.state.heading_rad), s = std::sin(init.state.heading_rad);
  const Eigen::Vector2d across(-s, c);
  const double var_across = across.transpose() * ekf.covariance().topLeftCorner<2, 2>() * across;
  EXPECT_NEAR(std::sqrt(var_across - 1.0), 20.0 * sigma_b * 100.0 / 2.0, 0.02 * 20.0 * sigma_b * 100.0 / 2.0);
}

TEST(PlanarEkf, GnssJumpIsRejectedAndAPersistentOffsetResetsThePosition) {
  // GIVEN a filter at rest with a 1 m position sigma, GNSS fixes with 1 m accuracy
  PlanarEkf ekf(PlanarEkfConfig{});
  PlanarEkfInitialState init;
  init.state.pos = {kLat, -2.1376, 30.0};
  init.sigma_position_m = 1.0;
  ekf.initialize(init);
  const RadiiOfCurvature radii = radii_of_curvature(kLat);
  const Geodetic jumped{kLat + 30.0 / (radii.R_N_m + 30.0), -2.1376, 30.0};
  double t = 0.0;
  // WHEN a fix 30 m north arrives
  ekf.predict(t += 0.1);
  const UpdateResult first = ekf.update_gnss_position(jumped, 1.0, 0.0);
  // THEN it is rejected by the 5-sigma gate (30 m against sqrt(1 + 1) m) and counted
  EXPECT_EQ(first.rejected, 1);  // north rejected; east (0 m) fused
  EXPECT_EQ(first.fused, 1);
  EXPECT_NEAR(curvilinear_ned(ekf.state().pos, init.state.pos).x(), 0.0, 1e-6);
  // AND after 10 consecutive rejected epochs the position takes the GNSS value
  UpdateResult r;
  for (int k = 0; k < 9; ++k) {
    ekf.predict(t += 0.1);
    r = ekf.update_gnss_position(jumped, 1.0, 0.0);
  }
  EXPECT_TRUE(r.reset);
  EXPECT_EQ(ekf.health(PlanarSensor::kGnssPosition).resets, 1U);
  EXPECT_NEAR(curvilinear_ned(ekf.state().pos, init.state.pos).x(), 30.0, 1e-6);
  EXPECT_NEAR(ekf.sigmas()(kNorth), 1.0, 1e-9);
  ekf.predict(t += 0.1);
  EXPECT_TRUE(ekf.update_gnss_position(jumped, 1.0, 0.0).accepted());
  EXPECT_EQ(ekf.flags() & kPlanarEkfNumericalFaults, 0U);
}

TEST(PlanarEkf, ZeroRateAtRestObservesTheYawRateBias) {
  // GIVEN a parked car whose gyro reads 0.4 deg/s plus the Earth rate (bias +0.4 deg/s), 83 Hz
  PlanarEkf ekf(PlanarEkfConfig{});
  PlanarEkfInitialState init;
  init.state.pos = {kLat, -2.1376, 30.0};
  ekf.initialize(init);
  const double bias = 0.4 * std::numbers::pi / 180.0;
  ekf.set_yaw_rate(bias - wgs84::kEarthRate_radps * std::sin(kLat));
  ekf.set_speed(0.0);
  // WHEN 5 s of zero-rate updates are fused
  for (int k = 1; k <= 415; ++k) {
    ekf.predict(k / 83.0);
    EXPECT_TRUE(ekf.update_zero_rate().accepted());
  }
  // THEN the bias is found within its sigma, which has shrunk to ~ 0.005 / sqrt(415) rad/s, and the
  // position has not moved
  EXPECT_NEAR(ekf.state().yaw_rate_bias_radps, bias, 3.0 * ekf.sigmas()(kYawRateBias));
  EXPECT_LT(ekf.sigmas()(kYawRateBias), 3.0e-4);
  EXPECT_NEAR(curvilinear_ned(ekf.state().pos, init.state.pos).norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace navgw::nav
