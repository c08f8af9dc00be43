#include "navgw/nav/imu_model.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "gaussian_rng.hpp"

namespace navgw::nav {
namespace {

// An industrial-grade error set with every term populated (units in the names of the fields).
ImuErrorModel sample_model() {
  ImuErrorModel m;
  m.accel_bias_mps2 = Vec3(0.02, -0.015, 0.03);
  m.gyro_bias_radps = Vec3(1e-3, -2e-3, 5e-4);
  m.M_a << 3e-3, 1e-3, -2e-3,  //
      5e-4, -2e-3, 1.5e-3,     //
      -1e-3, 8e-4, 1e-3;
  m.M_g << -1e-3, 2e-3, 1e-3,  //
      -5e-4, 2e-3, -1e-3,      //
      1.2e-3, 3e-4, -4e-3;
  m.G_g_radps_per_mps2 << 1e-5, -2e-5, 0.0,  //
      3e-5, 1e-5, -1e-5,                     //
      0.0, 2e-5, 5e-6;
  return m;
}

TEST(ImuModel, CompensationInvertsTheInjectedErrors) {
  constexpr std::uint64_t kSeed = 31337;
  testing::GaussianRng rng(kSeed);
  const ImuErrorModel model = sample_model();
  const ImuCompensator comp(model);
  for (int k = 0; k < 100; ++k) {
    const ImuSample truth{0.01 * k, rng.vec3(), rng.vec3() * 5.0 + Vec3(0.0, 0.0, -9.8)};
    const ImuSample measured = apply_imu_errors(model, truth);
    // The injected errors are well above rounding ...
    EXPECT_GT((measured.f_ib_b_mps2 - truth.f_ib_b_mps2).norm(), 1e-3) << "seed " << kSeed;
    const ImuSample back = comp.compensate(measured);
    // ... and compensation removes them to rounding.
    EXPECT_LT((back.f_ib_b_mps2 - truth.f_ib_b_mps2).norm(), 1e-13) << "seed " << kSeed << " k " << k;
    EXPECT_LT((back.omega_ib_b_radps - truth.omega_ib_b_radps).norm(), 1e-14)
        << "seed " << kSeed << " k " << k;
    EXPECT_EQ(back.t_s, truth.t_s);
  }
}

TEST(ImuModel, IncrementCompensationIntegratesBiasOverTheInterval) {
  const ImuErrorModel model = sample_model();
  const ImuCompensator comp(model);
  const ImuSample truth{1.0, Vec3(0.1, -0.2, 0.3), Vec3(1.0, 0.5, -9.7)};
  const ImuIncrement measured = to_increment(apply_imu_errors(model, truth), 0.995);  // dt = 5 ms
  const ImuIncrement back = comp.compensate(measured);
  const ImuIncrement expected = to_increment(truth, 0.995);
  EXPECT_NEAR(back.dt_s, 0.005, 1e-15);
  EXPECT_LT((back.dv_ib_b_mps - expected.dv_ib_b_mps).norm(), 1e-15);
  EXPECT_LT((back.dtheta_ib_b_rad - expected.dtheta_ib_b_rad).norm(), 1e-16);
}

TEST(ImuModel, MountingRotatesRatesIntoTheVehicleFrame) {
  // IMU mounted with its x axis pointing to the vehicle's right (yaw +90 deg).
  const ImuMounting m = ImuMounting::from_euler({0.0, 0.0, kPi / 2.0}, Vec3::Zero());
  const VehicleImuSample v =
      imu_to_vehicle({0.0, Vec3(1.0, 0.0, 0.0), Vec3(0.0, 2.0, -9.8)}, m, Vec3::Zero());
  EXPECT_NEAR((v.omega_iv_v_radps - Vec3(0.0, 1.0, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((v.f_iv_v_mps2 - Vec3(-2.0, 0.0, -9.8)).norm(), 0.0, 1e-15);
}

TEST(ImuModel, LeverArmRemovesCentripetalAndTangentialTerms) {
  // GIVEN a vehicle spinning about its reference point (which stays put) with rate w(t) = w0 + a t about z,
  // and an IMU 1.2 m ahead and 0.4 m to the right, tilted in its mount.
  const Vec3 l_v(1.2, 0.4, -0.3);
  const ImuMounting m = ImuMounting::from_euler({0.05, -0.03, 0.2}, l_v);
  const Vec3 g_v(0.0, 0.0, 9.81);  // vehicle level
  const double w0 = 0.5, a = 0.8;
  ImuToVehicle to_v(m);
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.1 * k;
    const Vec3 omega_v(0.0, 0.0, w0 + a * t);
    const Vec3 alpha_v(0.0, 0.0, a);
    // The IMU point accelerates by alpha x l + omega x (omega x l); it senses f = accel - g.
    const Vec3 accel_imu_v = alpha_v.cross(l_v) + omega_v.cross(omega_v.cross(l_v));
    const ImuSample imu{t, m.C_b_v.transpose() * omega_v, m.C_b_v.transpose() * (accel_imu_v - g_v)};
    // THEN at the reference point only gravity remains.
    const VehicleImuSample exact = imu_to_vehicle(imu, m, alpha_v);
    EXPECT_LT((exact.f_iv_v_mps2 + g_v).norm(), 1e-13) << k;
    EXPECT_LT((exact.omega_iv_v_radps - omega_v).norm(), 1e-15) << k;
    // The differencing class gets alpha exactly for a linear rate, after its first sample.
    const VehicleImuSample diffed = to_v.update(imu);
    if (k > 0) {
      EXPECT_LT((diffed.f_iv_v_mps2 + g_v).norm(), 1e-12) << k;
    } else {
      EXPECT_NEAR((diffed.f_iv_v_mps2 + g_v).norm(), a * std::hypot(l_v.x(), l_v.y()), 1e-12);  // alpha = 0
    }
  }
}

TEST(ImuModel, VelocityLeverArm) {
  // Spinning at 1 rad/s about z, a point 1 m ahead moves 1 m/s to the right relative to the reference.
  const Vec3 v_ref =
      reference_velocity_from_imu(Vec3(10.0, 1.0, 0.0), Vec3(0.0, 0.0, 1.0), Vec3(1.0, 0.0, 0.0));
  EXPECT_NEAR((v_ref - Vec3(10.0, 0.0, 0.0)).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace navgw::nav
