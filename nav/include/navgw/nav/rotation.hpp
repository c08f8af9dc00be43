#pragma once
// Attitude representations in Groves' conventions (Groves (2013) §2.2):
//  - C_b_n: coordinate transformation matrix from body to NED, x_n = C_b_n x_b (Groves C_b^n).
//  - Euler angles (roll phi, pitch theta, yaw/heading psi) of the body w.r.t. NED, applied yaw first, then
//    pitch, then roll; yaw is measured clockwise from north seen from above (z down), pitch positive nose
//    up, roll positive right wing down.
//  - Quaternion q_b_n (Hamilton, scalar first) with C_b_n = q_b_n.toRotationMatrix() (Groves (2013) §2.2.3);
//    q_a_c = q_b_c * q_a_b chains like the matrices.
//  - Rotation vector rho: the rotation of frame b(+) with respect to b(-) by |rho| about rho / |rho|,
//    C_{b+}^{b-} = exp([rho x]) (Groves eq. 5.73, Rodrigues' formula).
// All functions are pure, noexcept and allocation-free.
#include <cmath>

#include "navgw/nav/types.hpp"

namespace navgw::nav {

struct Euler {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

// Skew-symmetric (cross-product) matrix: skew(a) * b == a.cross(b).
[[nodiscard]] inline Mat3 skew(const Vec3& a) noexcept {
  Mat3 m;
  m << 0.0, -a.z(), a.y(),  //
      a.z(), 0.0, -a.x(),   //
      -a.y(), a.x(), 0.0;
  return m;
}

// The vector of a skew-symmetric matrix, using the antisymmetric part of m (inverse of skew()).
[[nodiscard]] inline Vec3 unskew(const Mat3& m) noexcept {
  return 0.5 * Vec3(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

// Angle wrapped into [-pi, pi).
[[nodiscard]] double wrap_pi(double angle_rad) noexcept;

// Body-to-NED matrix from Euler angles (Groves eq. 2.22).
[[nodiscard]] Mat3 dcm_from_euler(const Euler& euler) noexcept;
// Euler angles from a body-to-NED matrix (Groves eq. 2.23); yaw in (-pi, pi], pitch in [-pi/2, pi/2].
// At pitch = +-90 deg roll and yaw are not separable; the function then returns the one combination
// atan2 yields, without failing.
[[nodiscard]] Euler euler_from_dcm(const Mat3& C_b_n) noexcept;

[[nodiscard]] Quat quat_from_euler(const Euler& euler) noexcept;
[[nodiscard]] Euler euler_from_quat(const Quat& q_b_n) noexcept;
// Unit quaternion of a rotation matrix (Shepperd's method: numerically safe for every rotation). The
// result has a non-negative scalar part.
[[nodiscard]] Quat quat_from_dcm(const Mat3& C) noexcept;
[[nodiscard]] inline Mat3 dcm_from_quat(const Quat& q) noexcept {
  return q.toRotationMatrix();
}

// Exact rotation matrix of a rotation vector (Rodrigues, Groves eq. 5.73):
//   C = I + sin|a|/|a| [a x] + (1 - cos|a|)/|a|^2 [a x]^2,
// with the Taylor series of both coefficients below |a| = 1e-2 rad (truncation error < 1e-16).
[[nodiscard]] Mat3 dcm_from_rotvec(const Vec3& rotvec_rad) noexcept;
// Rotation vector of a rotation matrix (the inverse of dcm_from_rotvec), |result| in [0, pi]; computed
// through the quaternion so that it stays accurate near 0 and near pi.
[[nodiscard]] Vec3 rotvec_from_dcm(const Mat3& C) noexcept;
// Exact unit quaternion of a rotation vector, q = [cos(|a|/2), sin(|a|/2) a/|a|], with a small-angle series.
[[nodiscard]] Quat quat_from_rotvec(const Vec3& rotvec_rad) noexcept;
// Rotation vector of a quaternion (either sign of q gives the same result, |result| <= pi).
[[nodiscard]] Vec3 rotvec_from_quat(const Quat& q) noexcept;

// The rotation matrix nearest to C in the Frobenius norm (polar decomposition by Newton iteration
// C <- (C + C^-T)/2 until converged). Precondition: C is close to a rotation (det > 0).
[[nodiscard]] Mat3 orthonormalize(const Mat3& C) noexcept;

}  // namespace navgw::nav
