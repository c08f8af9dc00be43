#include "navgw/nav/ins.hpp"

#include <cmath>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {

std::string_view describe(StepStatus status) noexcept {
  switch (status) {
    case StepStatus::kOk:
      return "ok";
    case StepStatus::kBadInterval:
      return "IMU interval is not a positive finite number of seconds";
    case StepStatus::kBadIncrement:
      return "IMU increment is not finite";
  }
  return "unknown step status";
}

namespace {

StepStatus check(const ImuIncrement& imu) noexcept {
  if (!std::isfinite(imu.dt_s) || !(imu.dt_s > 0.0)) return StepStatus::kBadInterval;
  if (!imu.dtheta_ib_b_rad.allFinite() || !imu.dv_ib_b_mps.allFinite()) return StepStatus::kBadIncrement;
  return StepStatus::kOk;
}

}  // namespace

// With omega(t) = a + b t and f(t) = c + d t, t in [-dt_prev, dt], the second-order coning integral over
// the current interval is 1/2 int alpha x omega = (a x b) dt^3 / 12 and the sculling integral
// 1/2 int (alpha x f + upsilon x omega) = (a x d + c x b) dt^3 / 12, while the increments give
// dtheta_prev x dtheta = (a x b) dt dt_prev (dt + dt_prev) / 2 and
// dtheta_prev x dv + dv_prev x dtheta = (a x d + c x b) dt dt_prev (dt + dt_prev) / 2.
double two_sample_weight(double dt_prev_s, double dt_s) noexcept {
  return dt_s * dt_s / (6.0 * dt_prev_s * (dt_s + dt_prev_s));
}

PrecisionNedIns::PrecisionNedIns(const NavState& initial) noexcept
    : state_(initial), q_b_n_(quat_from_dcm(initial.C_b_n)) {
  state_.C_b_n = q_b_n_.toRotationMatrix();
}

StepStatus PrecisionNedIns::step(const ImuIncrement& imu) noexcept {
  if (const StepStatus status = check(imu); status != StepStatus::kOk) return status;
  const double dt = imu.dt_s;
  const Vec3& dtheta = imu.dtheta_ib_b_rad;
  const Vec3& dv = imu.dv_ib_b_mps;

  // Two-sample coning and sculling corrections (see two_sample_weight).
  Vec3 phi_b = dtheta;
  Vec3 dv_sf_b = dv + 0.5 * dtheta.cross(dv);
  if (has_previous_) {
    const double k = two_sample_weight(previous_.dt_s, dt);
    phi_b += k * previous_.dtheta_ib_b_rad.cross(dtheta);
    dv_sf_b += k * (previous_.dtheta_ib_b_rad.cross(dv) + previous_.dv_ib_b_mps.cross(dtheta));
  }

  // Earth terms at the mid-interval position, extrapolated with the velocity at the start of the interval
  // (an O(dt^2) error in the mid position changes the terms by far less than the round-off of the step).
  const Geodetic p0 = state_.pos;
  const Vec3 v0 = state_.v_eb_n_mps;
  const RadiiOfCurvature radii0 = radii_of_curvature(p0.lat_rad);
  const double lat_mid = p0.lat_rad + 0.5 * dt * v0.x() / (radii0.R_N_m + p0.h_m);
  const double h_mid = p0.h_m - 0.5 * dt * v0.z();
  const double sin_lat = std::sin(lat_mid);
  const double cos_lat = std::cos(lat_mid);
  const double tan_lat = sin_lat / cos_lat;
  const RadiiOfCurvature radii = radii_from_sin_lat(sin_lat);
  const Vec3 g_n = gravity_from_sin_cos_lat(sin_lat, cos_lat, h_mid);
  const Vec3 w_ie_n = omega_ie_n(sin_lat, cos_lat);

  // Velocity (Groves (2013) §5.4.3 and §5.5.3 in increment form): the specific-force increment resolved with
  // the attitude at the start and rotated to the mid-interval NED frame (I - 1/2 [zeta x]), plus gravity and
  // Coriolis, g - (2 omega_ie + omega_en) x v, evaluated with the mid-interval velocity. The mid-interval
  // velocity comes from a first pass with the start-of-interval Coriolis term.
  const Vec3 dv_f_b_n = state_.C_b_n * dv_sf_b;
  const Vec3 w_en_n0 = omega_en_n(radii, tan_lat, h_mid, v0);
  const Vec3 v_mid = v0 + 0.5 * (dv_f_b_n + (g_n - (2.0 * w_ie_n + w_en_n0).cross(v0)) * dt);
  const Vec3 w_en_n_mid = omega_en_n(radii, tan_lat, h_mid, v_mid);
  const Vec3 zeta_v = (w_ie_n + w_en_n_mid) * dt;
  const Vec3 dv_f_n = dv_f_b_n - 0.5 * zeta_v.cross(dv_f_b_n);
  const Vec3 dv_g_n = (g_n - (2.0 * w_ie_n + w_en_n_mid).cross(v_mid)) * dt;
  const Vec3 v1 = v0 + dv_f_n + dv_g_n;

  // Position: the NED frame turns by zeta = omega_in_n dt w.r.t. inertial space over the interval and the
  // ECEF frame by omega_ie dt about its z axis, so q_n_e(+) = q_e(+)_e(-) * q_n_e(-) * q_n(+)_n(-) holds
  // exactly for the mean rates; the height follows the mean down velocity.
  const Vec3 v_avg = 0.5 * (v0 + v1);
  const Vec3 zeta = (w_ie_n + omega_en_n(radii, tan_lat, h_mid, v_avg)) * dt;
  const Quat q_nn = quat_from_rotvec(zeta);
  const Quat q_ee = quat_from_rotvec(Vec3(0.0, 0.0, -wgs84::kEarthRate_radps * dt));
  const Quat q_n_e = q_ee * q_n_e_from_lat_lon(p0.lat_rad, p0.lon_rad) * q_nn;
  const Geodetic lat_lon = lat_lon_from_q_n_e(q_n_e.normalized());

  // Attitude (Groves (2013) §5.4.1 and §5.5.1 in quaternion form): C_b_n(+) = C_n(-)_n(+) C_b_n(-)
  // C_b(+)_b(-), the body rotation from the coning-corrected rotation vector, the NED rotation the inverse of
  // q_nn.
  q_b_n_ = (q_nn.conjugate() * q_b_n_ * quat_from_rotvec(phi_b)).normalized();

  state_.t_s = imu.t_s;
  state_.pos = {lat_lon.lat_rad, lat_lon.lon_rad, p0.h_m - v_avg.z() * dt};
  state_.v_eb_n_mps = v1;
  state_.C_b_n = q_b_n_.toRotationMatrix();
  previous_ = imu;
  has_previous_ = true;
  return StepStatus::kOk;
}

Mat3 C_i_e(double elapsed_s) noexcept {
  const double angle = wgs84::kEarthRate_radps * elapsed_s;
  const double s = std::sin(angle), c = std::cos(angle);
  Mat3 C;
  C << c, s, 0.0,  //
      -s, c, 0.0,  //
      0.0, 0.0, 1.0;
  return C;
}

FirstOrderEciIns::FirstOrderEciIns(const NavState& initial) noexcept
    : t0_s_(initial.t_s), t_s_(initial.t_s), r_ib_i_m_(ecef_from_geodetic(initial.pos)) {
  // At t0 the ECI and ECEF axes coincide: v_ib_i = v_eb_e + omega_ie x r (Groves (2013) §2.5.1).
  const Mat3 C_n_e = C_e_n(initial.pos.lat_rad, initial.pos.lon_rad).transpose();
  v_ib_i_mps_ = C_n_e * initial.v_eb_n_mps + Vec3(0.0, 0.0, wgs84::kEarthRate_radps).cross(r_ib_i_m_);
  C_b_i_ = C_n_e * initial.C_b_n;
}

StepStatus FirstOrderEciIns::step(const ImuIncrement& imu) noexcept {
  if (const StepStatus status = check(imu); status != StepStatus::kOk) return status;
  const double dt = imu.dt_s;
  // Attitude, first order: C_b_i(+) = C_b_i(-) (I + [dtheta x]).
  const Mat3 C_b_i_plus = C_b_i_ + C_b_i_ * skew(imu.dtheta_ib_b_rad);
  // Specific force resolved with the mean of the two attitudes; gravitation at the start of the interval.
  const Mat3 C_e_i_now = C_i_e(t_s_ - t0_s_).transpose();
  const Vec3 gamma_i = C_e_i_now * gravitation_e(Vec3(C_e_i_now.transpose() * r_ib_i_m_));
  const Vec3 v_plus = v_ib_i_mps_ + 0.5 * (C_b_i_ + C_b_i_plus) * imu.dv_ib_b_mps + gamma_i * dt;
  // Trapezoidal position.
  r_ib_i_m_ += 0.5 * (v_ib_i_mps_ + v_plus) * dt;
  v_ib_i_mps_ = v_plus;
  C_b_i_ = C_b_i_plus;
  t_s_ = imu.t_s;
  return StepStatus::kOk;
}

NavState FirstOrderEciIns::state() const noexcept {
  const Mat3 C_ie = C_i_e(t_s_ - t0_s_);
  const Vec3 r_eb_e = C_ie * r_ib_i_m_;
  NavState s;
  s.t_s = t_s_;
  s.pos = geodetic_from_ecef(r_eb_e);
  const Mat3 C_en = C_e_n(s.pos.lat_rad, s.pos.lon_rad);
  // v_eb_e = C_i_e (v_ib_i - omega_ie x r_ib_i).
  const Vec3 v_eb_e = C_ie * (v_ib_i_mps_ - Vec3(0.0, 0.0, wgs84::kEarthRate_radps).cross(r_ib_i_m_));
  s.v_eb_n_mps = C_en * v_eb_e;
  s.C_b_n = orthonormalize(C_en * C_ie * C_b_i_);
  return s;
}

}  // namespace navgw::nav
