#include "navgw/nav/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace navgw::nav {

double wrap_pi(double angle_rad) noexcept {
  const double two_pi = 2.0 * kPi;
  double wrapped = std::fmod(angle_rad + kPi, two_pi);
  if (wrapped < 0.0) wrapped += two_pi;
  return wrapped - kPi;
}

Mat3 dcm_from_euler(const Euler& euler) noexcept {
  const double sr = std::sin(euler.roll_rad), cr = std::cos(euler.roll_rad);
  const double sp = std::sin(euler.pitch_rad), cp = std::cos(euler.pitch_rad);
  const double sy = std::sin(euler.yaw_rad), cy = std::cos(euler.yaw_rad);
  Mat3 C_b_n;
  C_b_n << cp * cy, -cr * sy + sr * sp * cy, sr * sy + cr * sp * cy,  //
      cp * sy, cr * cy + sr * sp * sy, -sr * cy + cr * sp * sy,       //
      -sp, sr * cp, cr * cp;
  return C_b_n;
}

Euler euler_from_dcm(const Mat3& C_b_n) noexcept {
  return {std::atan2(C_b_n(2, 1), C_b_n(2, 2)), -std::asin(std::clamp(C_b_n(2, 0), -1.0, 1.0)),
          std::atan2(C_b_n(1, 0), C_b_n(0, 0))};
}

Quat quat_from_euler(const Euler& euler) noexcept {
  // q_b_n = q_yaw(z) * q_pitch(y) * q_roll(x): the same sequence as eq. 2.22 (Groves eq. 2.40).
  const double hr = 0.5 * euler.roll_rad, hp = 0.5 * euler.pitch_rad, hy = 0.5 * euler.yaw_rad;
  const double sr = std::sin(hr), cr = std::cos(hr);
  const double sp = std::sin(hp), cp = std::cos(hp);
  const double sy = std::sin(hy), cy = std::cos(hy);
  return {cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
          cr * cp * sy - sr * sp * cy};
}

Euler euler_from_quat(const Quat& q_b_n) noexcept {
  return euler_from_dcm(q_b_n.toRotationMatrix());
}

Quat quat_from_dcm(const Mat3& C) noexcept {
  // Shepperd (1978): take the square root of the largest of 1+trace and the 1+2C_ii-trace terms.
  const double trace = C.trace();
  const double d0 = C(0, 0), d1 = C(1, 1), d2 = C(2, 2);
  double w = 0.0, x = 0.0, y = 0.0, z = 0.0;
  if (trace >= d0 && trace >= d1 && trace >= d2) {
    const double s = 2.0 * std::sqrt(1.0 + trace);
    w = 0.25 * s;
    x = (C(2, 1) - C(1, 2)) / s;
    y = (C(0, 2) - C(2, 0)) / s;
    z = (C(1, 0) - C(0, 1)) / s;
  } else if (d0 >= d1 && d0 >= d2) {
    const double s = 2.0 * std::sqrt(1.0 + 2.0 * d0 - trace);
    w = (C(2, 1) - C(1, 2)) / s;
    x = 0.25 * s;
    y = (C(0, 1) + C(1, 0)) / s;
    z = (C(0, 2) + C(2, 0)) / s;
  } else if (d1 >= d2) {
    const double s = 2.0 * std::sqrt(1.0 + 2.0 * d1 - trace);
    w = (C(0, 2) - C(2, 0)) / s;
    x = (C(0, 1) + C(1, 0)) / s;
    y = 0.25 * s;
    z = (C(1, 2) + C(2, 1)) / s;
  } else {
    const double s = 2.0 * std::sqrt(1.0 + 2.0 * d2 - trace);
    w = (C(1, 0) - C(0, 1)) / s;
    x = (C(0, 2) + C(2, 0)) / s;
    y = (C(1, 2) + C(2, 1)) / s;
    z = 0.25 * s;
  }
  Quat q(w, x, y, z);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  q.normalize();
  return q;
}

namespace {
// Below this angle the Taylor series replace the trigonometric coefficients.
constexpr double kSmallAngle_rad = 1e-2;
}  // namespace

Mat3 dcm_from_rotvec(const Vec3& rotvec_rad) noexcept {
  const double a2 = rotvec_rad.squaredNorm();
  double sin_term = 0.0;  // sin|a| / |a|
  double cos_term = 0.0;  // (1 - cos|a|) / |a|^2
  if (a2 < kSmallAngle_rad * kSmallAngle_rad) {
    sin_term = 1.0 - a2 / 6.0 * (1.0 - a2 / 20.0);
    cos_term = 0.5 - a2 / 24.0 * (1.0 - a2 / 30.0);
  } else {
    const double a = std::sqrt(a2);
    sin_term = std::sin(a) / a;
    cos_term = (1.0 - std::cos(a)) / a2;
  }
  const Mat3 A = skew(rotvec_rad);
  return Mat3::Identity() + sin_term * A + cos_term * (A * A);
}

Quat quat_from_rotvec(const Vec3& rotvec_rad) noexcept {
  const double a2 = rotvec_rad.squaredNorm();
  double w = 0.0;
  double k = 0.0;  // sin(|a|/2) / |a|
  if (a2 < kSmallAngle_rad * kSmallAngle_rad) {
    w = 1.0 - a2 / 8.0 * (1.0 - a2 / 48.0);
    k = 0.5 - a2 / 48.0 * (1.0 - a2 / 80.0);
  } else {
    const double a = std::sqrt(a2);
    w = std::cos(0.5 * a);
    k = std::sin(0.5 * a) / a;
  }
  return {w, k * rotvec_rad.x(), k * rotvec_rad.y(), k * rotvec_rad.z()};
}

Vec3 rotvec_from_quat(const Quat& q) noexcept {
  // q and -q are the same rotation: use the representative with w >= 0, so the angle is <= pi.
  const double sign = q.w() < 0.0 ? -1.0 : 1.0;
  const double w = sign * q.w();
  const Vec3 v = sign * q.vec();
  const double n = v.norm();
  // angle = 2 atan2(n, w); rotvec = angle * v / n. For small n, angle/n = (2/w)(1 - n^2/(3 w^2) + ...).
  if (n < kSmallAngle_rad * w) {
    const double r2 = (n * n) / (w * w);
    return (2.0 / w) * (1.0 - r2 / 3.0 * (1.0 - 0.6 * r2)) * v;
  }
  return (2.0 * std::atan2(n, w) / n) * v;
}

Vec3 rotvec_from_dcm(const Mat3& C) noexcept {
  return rotvec_from_quat(quat_from_dcm(C));
}

Mat3 orthonormalize(const Mat3& C) noexcept {
  Mat3 R = C;
  for (int i = 0; i < 20; ++i) {
    const Mat3 next = 0.5 * (R + R.transpose().inverse());
    const double change = (next - R).cwiseAbs().maxCoeff();
    R = next;
    if (change < 1e-15) break;
  }
  return R;
}

}  // namespace navgw::nav
