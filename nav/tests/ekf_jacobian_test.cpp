// The EKF's linearisations against finite differences: every measurement Jacobian (one shared battery),
// the error dynamics F against the precision mechanization itself, the sparse covariance propagation
// against the dense product, and the feedback algebra.
#include "navgw/nav/ekf.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/ins.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

using namespace ekf;

// A state away from every special case: moving, tilted, with biases, scale and mounting errors.
EkfState nominal_state() {
  EkfState x;
  x.nav.t_s = 100.0;
  x.nav.pos = {48.1 * kDegToRad, 11.6 * kDegToRad, 520.0};
  x.nav.v_eb_n_mps = Vec3(12.0, -5.0, 0.3);
  x.nav.C_b_n = dcm_from_euler({0.08, -0.05, 2.0});
  x.gyro_bias_radps = Vec3(2e-4, -1e-4, 3e-4);
  x.accel_bias_mps2 = Vec3(0.02, -0.01, 0.03);
  x.odo_scale_error = 0.02;
  x.mount_pitch_rad = 0.01;
  x.mount_yaw_rad = -0.03;
  x.baro_bias_m = 3.0;
  return x;
}

EkfContext nominal_context() {
  EkfContext c;
  c.omega_ib_b_radps = Vec3(0.05, -0.02, 0.3);
  c.mount_roll_rad = 0.02;
  c.imu_lever_arm_v_m = Vec3(1.2, -0.3, -0.5);
  c.gnss_lever_arm_b_m = Vec3(0.8, 0.2, -1.4);
  return c;
}

// Finite-difference step per state: small against the state's natural scale, large against rounding.
double fd_step(int i) {
  if (i < kVel) return 1e-3;        // m
  if (i < kAtt) return 1e-4;        // m/s
  if (i < kGyroBias) return 1e-6;   // rad
  if (i < kAccelBias) return 1e-7;  // rad/s
  if (i < kOdoScale) return 1e-6;   // m/s^2
  if (i == kBaroBias) return 1e-3;  // m
  return 1e-6;                      // scale, mounting angles
}

// The shared battery: central differences of h(correct(x, dx)) against the analytic J, column by column.
template <int M>
void expect_jacobian_matches(
    const std::string& name, const EkfState& x,
    const std::function<Eigen::Matrix<double, M, 1>(const EkfState&, EkfJacobian<M>*)>& model,
    bool wrap_angle = false) {
  EkfJacobian<M> J;
  model(x, &J);
  for (int j = 0; j < kStateCount; ++j) {
    const double e = fd_step(j);
    EkfVector dx = EkfVector::Zero();
    dx(j) = e;
    Eigen::Matrix<double, M, 1> diff = model(correct(x, dx), nullptr) - model(correct(x, -dx), nullptr);
    if (wrap_angle) diff = diff.unaryExpr([](double a) { return wrap_pi(a); });
    const Eigen::Matrix<double, M, 1> fd = diff / (2.0 * e);
    for (int i = 0; i < M; ++i) {
      const double tol = 1e-6 * (1.0 + std::abs(J(i, j)));
      EXPECT_NEAR(J(i, j), fd(i), tol) << name << ": row " << i << ", state " << j;
    }
  }
}

TEST(EkfJacobian, EveryMeasurementModelMatchesFiniteDifferences) {
  // GIVEN a generic state and context
  const EkfState x = nominal_state();
  const EkfContext c = nominal_context();
  // WHEN each model is linearised THEN its Jacobian equals the central differences
  expect_jacobian_matches<3>(
      "odometer+nhc", x, [&](const EkfState& s, EkfJacobian<3>* J) { return odometer_nhc_model(s, c, J); });
  expect_jacobian_matches<3>("zero velocity", x,
                             [](const EkfState& s, EkfJacobian<3>* J) { return zero_velocity_model(s, J); });
  expect_jacobian_matches<3>("zero rate", x,
                             [&](const EkfState& s, EkfJacobian<3>* J) { return zero_rate_model(s, c, J); });
  expect_jacobian_matches<1>("baro", x, [](const EkfState& s, EkfJacobian<1>* J) {
    return Eigen::Matrix<double, 1, 1>(baro_model(s, J));
  });
  expect_jacobian_matches<1>(
      "heading", x,
      [](const EkfState& s, EkfJacobian<1>* J) { return Eigen::Matrix<double, 1, 1>(heading_model(s, J)); },
      true);
  expect_jacobian_matches<3>("gnss position", x, [&](const EkfState& s, EkfJacobian<3>* J) {
    return gnss_position_model(s, c, x.nav.pos, J);
  });
  expect_jacobian_matches<3>(
      "gnss velocity", x, [&](const EkfState& s, EkfJacobian<3>* J) { return gnss_velocity_model(s, c, J); });
  expect_jacobian_matches<1>("odometry yaw rate", x, [&](const EkfState& s, EkfJacobian<1>* J) {
    return Eigen::Matrix<double, 1, 1>(odometry_yaw_rate_model(s, c, J));
  });
}

TEST(EkfJacobian, HeadingJacobianNearNorthWraps) {
  // GIVEN a heading just west of north, where atan2 wraps WHEN linearised THEN the battery still passes
  EkfState x = nominal_state();
  x.nav.C_b_n = dcm_from_euler({0.1, 0.2, -1e-7});
  expect_jacobian_matches<1>(
      "heading at north", x,
      [](const EkfState& s, EkfJacobian<1>* J) { return Eigen::Matrix<double, 1, 1>(heading_model(s, J)); },
      true);
}

TEST(EkfState, CorrectAndErrorBetweenAreInverse) {
  const EkfState x = nominal_state();
  EkfVector dx;
  for (int i = 0; i < kStateCount; ++i)
    dx(i) = 10.0 * fd_step(i) * (i % 3 == 0 ? 1.0 : -0.7) * (1.0 + i);
  const EkfState truth = correct(x, dx);
  const EkfVector back = error_between(x, truth);
  for (int i = 0; i < kStateCount; ++i)
    EXPECT_NEAR(back(i), dx(i), 1e-9 * (1.0 + std::abs(dx(i)))) << i;
  // The attitude stays a rotation.
  EXPECT_NEAR((truth.nav.C_b_n * truth.nav.C_b_n.transpose() - Mat3::Identity()).norm(), 0.0, 1e-14);
}

// Phi = I + F dt against the mechanization: the same raw IMU increment drives the estimate and a state
// displaced by +-eps along each error state; the central difference of the propagated error
// (error_between) is the true transition matrix, which must match I + F dt + F^2 dt^2 / 2.
TEST(EkfProcessModel, TransitionMatchesMechanizationFiniteDifferences) {
  const EkfState x0 = nominal_state();
  const double dt = 0.01;
  ImuIncrement imu;
  imu.t_s = x0.nav.t_s + dt;
  imu.dt_s = dt;
  imu.dtheta_ib_b_rad = Vec3(0.05, -0.02, 0.3) * dt;
  imu.dv_ib_b_mps = Vec3(0.8, 0.4, -9.7) * dt;

  auto propagate = [&](const EkfState& x) {
    ImuIncrement corrected = imu;
    corrected.dtheta_ib_b_rad -= x.gyro_bias_radps * dt;
    corrected.dv_ib_b_mps -= x.accel_bias_mps2 * dt;
    PrecisionNedIns ins(x.nav);
    EXPECT_EQ(ins.step(corrected), StepStatus::kOk);
    EkfState out = x;
    out.nav = ins.state();
    return out;
  };
  const EkfState x1 = propagate(x0);
  const EkfMatrix F = error_dynamics(x0, imu.dv_ib_b_mps / dt - x0.accel_bias_mps2);
  const EkfMatrix Phi = EkfMatrix::Identity() + F * dt + 0.5 * F * F * dt * dt;
  // Block-wise scale of the first-order part: the mid-interval attitude the mechanization resolves the
  // increments with differs from F's start-of-interval attitude by omega dt / 2 (~1e-3 of the block).
  auto block_scale = [&](int i, int j) {
    const int bi = std::min(i / 3, 5) * 3, bj = std::min(j / 3, 5) * 3;
    const int ni = std::min(3, kStateCount - bi), nj = std::min(3, kStateCount - bj);
    return (Phi - EkfMatrix::Identity()).block(bi, bj, ni, nj).cwiseAbs().maxCoeff();
  };
  for (int j = 0; j < kStateCount; ++j) {
    // Steps 100 x the battery's: the latitude/longitude of the propagated states are resolved to ~1e-9 m,
    // which divided by the step is the rounding floor of the position rows.
    const double e = 100.0 * fd_step(j);
    EkfVector dx = EkfVector::Zero();
    dx(j) = e;
    const EkfVector plus = error_between(x1, propagate(correct(x0, dx)));
    const EkfVector minus = error_between(x1, propagate(correct(x0, -dx)));
    const EkfVector fd = (plus - minus) / (2.0 * e);
    for (int i = 0; i < kStateCount; ++i) {
      const double rounding = (i < kVel ? 2e-9 : 1e-13) / e;
      const double tol = 2e-9 + rounding + 2e-3 * block_scale(i, j);
      EXPECT_NEAR(fd(i), Phi(i, j), tol) << "row " << i << ", column " << j;
    }
  }
}

TEST(EkfProcessModel, SparseCovariancePropagationEqualsDenseProduct) {
  // GIVEN a random symmetric positive definite P (fixed seed) and F at the nominal state
  std::srand(12345);
  const EkfMatrix A = EkfMatrix::Random();
  const EkfMatrix P = A * A.transpose() + EkfMatrix::Identity();
  const EkfMatrix F = error_dynamics(nominal_state(), Vec3(0.8, 0.4, -9.7));
  const double dt = 0.01;
  const EkfMatrix Phi = EkfMatrix::Identity() + F * dt;
  // WHEN propagated with the block-sparse product THEN it equals Phi P Phi^T
  const EkfMatrix dense = Phi * P * Phi.transpose();
  EXPECT_LT((propagate_covariance(P, F, dt) - dense).cwiseAbs().maxCoeff(),
            1e-12 * dense.cwiseAbs().maxCoeff());
  // AND F has no entries outside the nine navigation rows the sparse product uses
  EXPECT_EQ(F.bottomRows<kStateCount - 9>().cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace navgw::nav
