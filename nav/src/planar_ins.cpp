#include "navgw/nav/planar_ins.hpp"

#include <algorithm>
#include <cmath>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {

NavState to_nav_state(const PlanarState& state) noexcept {
  NavState s;
  s.t_s = state.t_s;
  s.pos = state.pos;
  s.C_b_n = dcm_from_euler({state.roll_rad, state.pitch_rad, state.yaw_rad});
  s.v_eb_n_mps = state.speed_mps * s.C_b_n.col(0);
  return s;
}

PlanarIns::PlanarIns(const PlanarState& initial, const PlanarInsConfig& config) noexcept
    : state_(initial), config_(config) {}

StepStatus PlanarIns::step(const PlanarImuSample& imu) noexcept {
  return propagate(imu, std::nullopt);
}

StepStatus PlanarIns::step(const PlanarImuSample& imu, double speed_mps) noexcept {
  if (!std::isfinite(speed_mps)) return StepStatus::kBadIncrement;
  return propagate(imu, speed_mps);
}

void PlanarIns::level_at_rest(double f_x_mps2, double f_y_mps2) noexcept {
  const double g = gravity_n(state_.pos).z();
  state_.pitch_rad = std::asin(std::clamp(f_x_mps2 / g, -1.0, 1.0));
  state_.roll_rad = std::asin(std::clamp(-f_y_mps2 / (g * std::cos(state_.pitch_rad)), -1.0, 1.0));
  state_.speed_mps = 0.0;
}

StepStatus PlanarIns::propagate(const PlanarImuSample& imu, std::optional<double> speed_aid_mps) noexcept {
  const double dt = imu.t_s - state_.t_s;
  if (!std::isfinite(dt) || !(dt > 0.0)) return StepStatus::kBadInterval;
  if (!std::isfinite(imu.omega_z_radps) || !std::isfinite(imu.f_x_mps2) || !std::isfinite(imu.f_y_mps2)) {
    return StepStatus::kBadIncrement;
  }
  const PlanarState s0 = state_;
  const double sin_lat = std::sin(s0.pos.lat_rad), cos_lat = std::cos(s0.pos.lat_rad);
  const RadiiOfCurvature radii = radii_from_sin_lat(sin_lat);
  const double g = gravity_from_sin_cos_lat(sin_lat, cos_lat, s0.pos.h_m).z();

  // Yaw rate w.r.t. NED: remove the z-body component of omega_in (Earth rate and transport rate).
  const Mat3 C_b_n = dcm_from_euler({s0.roll_rad, s0.pitch_rad, s0.yaw_rad});
  const Vec3 v0_n = s0.speed_mps * C_b_n.col(0);
  const Vec3 w_in_n = omega_ie_n(sin_lat, cos_lat) + omega_en_n(radii, sin_lat / cos_lat, s0.pos.h_m, v0_n);
  const double omega_nb_z = imu.omega_z_radps - C_b_n.col(2).dot(w_in_n);
  const double yaw_rate = omega_nb_z / (std::cos(s0.roll_rad) * std::cos(s0.pitch_rad));

  // Longitudinal: speed from the aid (pitch then observable) or from f_x - g sin(pitch).
  const double alpha = dt / (config_.tilt_time_constant_s + dt);
  double pitch1 = s0.pitch_rad;
  double speed1 = 0.0;
  if (speed_aid_mps) {
    speed1 = *speed_aid_mps;
    const double accel = (speed1 - s0.speed_mps) / dt;
    const double pitch_meas = std::asin(std::clamp((imu.f_x_mps2 - accel) / g, -1.0, 1.0));
    pitch1 += alpha * (pitch_meas - pitch1);
  } else {
    speed1 = s0.speed_mps + (imu.f_x_mps2 - g * std::sin(s0.pitch_rad)) * dt;
  }
  const double speed_mid = 0.5 * (s0.speed_mps + speed1);

  // Lateral: A cos(roll) - B sin(roll) = f_y with A = v dpsi/dt, B = g cos(pitch), solved as
  // roll = atan2(A, B) - asin(f_y / hypot(A, B)) (the branch through roll = 0 for f_y = A).
  const double A = speed_mid * yaw_rate;
  const double B = g * std::cos(pitch1);
  const double roll_meas =
      std::atan2(A, B) - std::asin(std::clamp(imu.f_y_mps2 / std::hypot(A, B), -1.0, 1.0));
  const double roll1 = s0.roll_rad + alpha * (roll_meas - s0.roll_rad);

  // Position with the mid-interval heading and pitch.
  const double yaw_mid = s0.yaw_rad + 0.5 * yaw_rate * dt;
  const double pitch_mid = 0.5 * (s0.pitch_rad + pitch1);
  const double v_h = speed_mid * std::cos(pitch_mid);
  const Vec3 v_mid_n(v_h * std::cos(yaw_mid), v_h * std::sin(yaw_mid), -speed_mid * std::sin(pitch_mid));
  const double lat_mid = s0.pos.lat_rad + 0.5 * dt * v_mid_n.x() / (radii.R_N_m + s0.pos.h_m);
  const double h_mid = s0.pos.h_m - 0.5 * dt * v_mid_n.z();
  const RadiiOfCurvature radii_mid = radii_of_curvature(lat_mid);

  state_.t_s = imu.t_s;
  state_.pos.lat_rad = s0.pos.lat_rad + dt * v_mid_n.x() / (radii_mid.R_N_m + h_mid);
  state_.pos.lon_rad = s0.pos.lon_rad + dt * v_mid_n.y() / ((radii_mid.R_E_m + h_mid) * std::cos(lat_mid));
  state_.pos.h_m = s0.pos.h_m - dt * v_mid_n.z();
  state_.speed_mps = speed1;
  state_.roll_rad = roll1;
  state_.pitch_rad = pitch1;
  state_.yaw_rad = wrap_pi(s0.yaw_rad + yaw_rate * dt);
  return StepStatus::kOk;
}

}  // namespace navgw::nav
