#include "navgw/nav/rotation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace navgw::nav {
namespace {

Vec3 unit(double x, double y, double z) {
  return Vec3(x, y, z).normalized();
}

// Independent reference: Eigen's angle-axis rotation.
Mat3 angle_axis(double angle, const Vec3& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

TEST(Rotation, SkewIsTheCrossProductAndUnskewInvertsIt) {
  const Vec3 a(0.3, -1.2, 2.5), b(-0.7, 0.4, 1.1);
  EXPECT_LT((skew(a) * b - a.cross(b)).norm(), 1e-15);
  EXPECT_LT((skew(a) + skew(a).transpose()).norm(), 1e-15);
  EXPECT_EQ(unskew(skew(a)), a);
}

TEST(Rotation, EulerFollowsGrovesConventions) {
  // GIVEN yaw 90 deg (clockwise from north, z down) THEN body x points east.
  EXPECT_LT((dcm_from_euler({0, 0, kPi / 2}) * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
  // GIVEN pitch +30 deg (nose up) THEN body x has an upward (negative down) component.
  EXPECT_LT(
      (dcm_from_euler({0, 30 * kDegToRad, 0}) * Vec3::UnitX() - Vec3(std::cos(kPi / 6), 0, -0.5)).norm(),
      1e-15);
  // GIVEN roll +90 deg (right wing down) THEN body y points down.
  EXPECT_LT((dcm_from_euler({kPi / 2, 0, 0}) * Vec3::UnitY() - Vec3::UnitZ()).norm(), 1e-15);
  // AND the sequence is yaw, then pitch, then roll: C_b_n = Rz(yaw) Ry(pitch) Rx(roll).
  const Euler e{0.3, -0.4, 2.0};
  const Mat3 expected = angle_axis(e.yaw_rad, Vec3::UnitZ()) * angle_axis(e.pitch_rad, Vec3::UnitY()) *
                        angle_axis(e.roll_rad, Vec3::UnitX());
  EXPECT_LT((dcm_from_euler(e) - expected).norm(), 1e-15);
}

TEST(Rotation, EulerDcmQuaternionRoundTrips) {
  for (double roll = -170; roll <= 170; roll += 34) {
    for (double pitch = -85; pitch <= 85; pitch += 17) {
      for (double yaw = -175; yaw <= 180; yaw += 35) {
        const Euler e{roll * kDegToRad, pitch * kDegToRad, yaw * kDegToRad};
        const Mat3 C = dcm_from_euler(e);
        const Euler back = euler_from_dcm(C);
        EXPECT_NEAR(back.roll_rad, e.roll_rad, 1e-13);
        EXPECT_NEAR(back.pitch_rad, e.pitch_rad, 1e-13);
        EXPECT_NEAR(wrap_pi(back.yaw_rad - e.yaw_rad), 0.0, 1e-13);
        const Quat q = quat_from_euler(e);
        EXPECT_NEAR(q.norm(), 1.0, 1e-15);
        EXPECT_LT((dcm_from_quat(q) - C).norm(), 1e-14);
        EXPECT_LT((dcm_from_quat(quat_from_dcm(C)) - C).norm(), 1e-14);
        const Euler from_q = euler_from_quat(q);
        EXPECT_NEAR(from_q.pitch_rad, e.pitch_rad, 1e-13);
      }
    }
  }
}

TEST(Rotation, QuaternionFromDcmIsAccurateNearHalfTurns) {
  // Rotations by ~pi exercise the three non-trace branches of Shepperd's method.
  for (const Vec3& axis : {unit(1, 0, 0), unit(0, 1, 0), unit(0, 0, 1), unit(1, -2, 0.5)}) {
    for (const double angle : {kPi, kPi - 1e-7, 3.0, 0.0, 1e-9}) {
      const Mat3 C = angle_axis(angle, axis);
      const Quat q = quat_from_dcm(C);
      EXPECT_GE(q.w(), 0.0);
      EXPECT_LT((dcm_from_quat(q) - C).norm(), 1e-14) << "angle " << angle;
    }
  }
}

TEST(Rotation, RotationVectorMatchesAngleAxisAcrossTheSmallAngleBranch) {
  const unsigned seed = 20240601;
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  for (const double angle : {0.0, 1e-12, 1e-8, 1e-5, 1e-3, 9.999e-3, 1.0001e-2, 0.1, 1.0, 3.0, kPi - 1e-6}) {
    for (int i = 0; i < 20; ++i) {
      const Vec3 axis = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
      const Vec3 rotvec = angle * axis;
      const Mat3 expected = angle_axis(angle, axis);
      EXPECT_LT((dcm_from_rotvec(rotvec) - expected).cwiseAbs().maxCoeff(), 2e-16 * (1 + 4 * angle))
          << "angle " << angle;
      const Quat q = quat_from_rotvec(rotvec);
      EXPECT_NEAR(q.norm(), 1.0, 4.5e-16);
      EXPECT_LT((dcm_from_quat(q) - expected).cwiseAbs().maxCoeff(), 1e-15);
      // Inverse maps, including both signs of the quaternion. Just below a half turn the matrix holds the
      // angle only to ~sqrt(eps) through its (nearly zero) antisymmetric part.
      const double tol = angle > 3.14 ? 1e-8 : 1e-14 * (1.0 + angle);
      EXPECT_LT((rotvec_from_quat(q) - rotvec).norm(), tol);
      EXPECT_LT((rotvec_from_quat(Quat(-q.coeffs())) - rotvec).norm(), tol);
      EXPECT_LT((rotvec_from_dcm(expected) - rotvec).norm(), tol);
    }
  }
}

TEST(Rotation, OrthonormalizeReturnsTheNearestRotation) {
  const Mat3 R = dcm_from_euler({0.4, -0.2, 1.3});
  EXPECT_LT((orthonormalize(R) - R).norm(), 1e-15);
  // GIVEN a rotation scaled by 1.01 and slightly sheared THEN the result is orthonormal and, for a pure
  // scale, exactly the rotation.
  EXPECT_LT((orthonormalize(1.01 * R) - R).norm(), 1e-14);
  Mat3 sheared = R;
  sheared(0, 1) += 1e-3;
  const Mat3 O = orthonormalize(sheared);
  EXPECT_LT((O.transpose() * O - Mat3::Identity()).norm(), 1e-14);
  EXPECT_NEAR(O.determinant(), 1.0, 1e-14);
  EXPECT_LT((O - R).norm(), 1e-3);
}

TEST(Rotation, WrapPi) {
  EXPECT_DOUBLE_EQ(wrap_pi(0.5), 0.5);
  EXPECT_NEAR(wrap_pi(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_pi(-3 * kPi / 2), kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_pi(kPi), -kPi, 1e-15);
  EXPECT_NEAR(wrap_pi(20 * kPi + 0.1), 0.1, 1e-13);
}

}  // namespace
}  // namespace navgw::nav
