// EKF total-state algebra (feedback and its inverse), configuration defaults, coarse alignment.
#include <algorithm>
#include <cmath>

#include "navgw/nav/alignment.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/ekf.hpp"

namespace navgw::nav {

using namespace ekf;

Vec3 curvilinear_ned(const Geodetic& pos, const Geodetic& reference) noexcept {
  const RadiiOfCurvature r = radii_of_curvature(reference.lat_rad);
  return {(pos.lat_rad - reference.lat_rad) * (r.R_N_m + reference.h_m),
          wrap_pi(pos.lon_rad - reference.lon_rad) * (r.R_E_m + reference.h_m) * std::cos(reference.lat_rad),
          reference.h_m - pos.h_m};
}

EkfState correct(const EkfState& estimate, const EkfVector& dx) noexcept {
  EkfState x = estimate;
  const Geodetic& p = estimate.nav.pos;
  const RadiiOfCurvature r = radii_of_curvature(p.lat_rad);
  // The inverse of curvilinear_ned about the estimate: pos = p - dr.
  x.nav.pos.lat_rad = p.lat_rad - dx(kPos) / (r.R_N_m + p.h_m);
  x.nav.pos.lon_rad = p.lon_rad - dx(kPos + 1) / ((r.R_E_m + p.h_m) * std::cos(p.lat_rad));
  x.nav.pos.h_m = p.h_m + dx(kPos + 2);
  x.nav.v_eb_n_mps -= dx.segment<3>(kVel);
  // C^ = (I + [dpsi x]) C, exactly C = exp(-[dpsi x]) C^ (then re-orthonormal by construction).
  x.nav.C_b_n = dcm_from_rotvec(-dx.segment<3>(kAtt)) * estimate.nav.C_b_n;
  x.gyro_bias_radps -= dx.segment<3>(kGyroBias);
  x.accel_bias_mps2 -= dx.segment<3>(kAccelBias);
  x.odo_scale_error -= dx(kOdoScale);
  x.mount_pitch_rad -= dx(kMountPitch);
  x.mount_yaw_rad -= dx(kMountYaw);
  x.baro_bias_m -= dx(kBaroBias);
  return x;
}

EkfVector error_between(const EkfState& estimate, const EkfState& truth) noexcept {
  EkfVector dx;
  dx.segment<3>(kPos) = -curvilinear_ned(truth.nav.pos, estimate.nav.pos);
  dx.segment<3>(kVel) = estimate.nav.v_eb_n_mps - truth.nav.v_eb_n_mps;
  dx.segment<3>(kAtt) = rotvec_from_dcm(estimate.nav.C_b_n * truth.nav.C_b_n.transpose());
  dx.segment<3>(kGyroBias) = estimate.gyro_bias_radps - truth.gyro_bias_radps;
  dx.segment<3>(kAccelBias) = estimate.accel_bias_mps2 - truth.accel_bias_mps2;
  dx(kOdoScale) = estimate.odo_scale_error - truth.odo_scale_error;
  dx(kMountPitch) = estimate.mount_pitch_rad - truth.mount_pitch_rad;
  dx(kMountYaw) = estimate.mount_yaw_rad - truth.mount_yaw_rad;
  dx(kBaroBias) = estimate.baro_bias_m - truth.baro_bias_m;
  return dx;
}

Mat3 mounting_C_b_v(double roll_rad, double pitch_rad, double yaw_rad) noexcept {
  return dcm_from_euler({roll_rad, pitch_rad, yaw_rad});
}

std::string_view ekf_sensor_name(EkfSensor s) noexcept {
  switch (s) {
    case EkfSensor::kOdometer:
      return "odometer";
    case EkfSensor::kNonHolonomic:
      return "non_holonomic";
    case EkfSensor::kZeroVelocity:
      return "zero_velocity";
    case EkfSensor::kZeroRate:
      return "zero_rate";
    case EkfSensor::kBaro:
      return "baro";
    case EkfSensor::kMagHeading:
      return "mag_heading";
    case EkfSensor::kGnssPosition:
      return "gnss_position";
    case EkfSensor::kGnssVelocity:
      return "gnss_velocity";
    case EkfSensor::kOdometryYawRate:
      return "odometry_yaw_rate";
  }
  return "unknown";
}

EkfVector EkfConfig::default_sigma_floor() noexcept {
  EkfVector s;
  s.segment<3>(kPos).setConstant(1e-3);
  s.segment<3>(kVel).setConstant(1e-4);
  s.segment<3>(kAtt).setConstant(1e-6);
  s.segment<3>(kGyroBias).setConstant(1e-8);
  s.segment<3>(kAccelBias).setConstant(1e-6);
  s(kOdoScale) = 1e-5;
  s(kMountPitch) = s(kMountYaw) = 1e-6;
  s(kBaroBias) = 1e-3;
  return s;
}

EkfVector EkfConfig::default_sigma_ceiling() noexcept {
  EkfVector s;
  s.segment<3>(kPos).setConstant(1e5);
  s.segment<3>(kVel).setConstant(100.0);
  s.segment<3>(kAtt).setConstant(kPi);
  s.segment<3>(kGyroBias).setConstant(0.1);  // ~6 deg/s: beyond any IMU the filter could navigate with
  s.segment<3>(kAccelBias).setConstant(1.0);
  s(kOdoScale) = 0.2;
  s(kMountPitch) = s(kMountYaw) = 0.3;
  s(kBaroBias) = 1e3;
  return s;
}

EkfProcessNoise process_noise_from_imu(const ImuSensorConfig& imu, double bias_inflation) noexcept {
  const double k = std::max(bias_inflation, 1.0);
  EkfProcessNoise n;
  n.gyro_arw_rad_per_rts = imu.gyro.noise_density;
  n.accel_vrw_mps_per_rts = imu.accel.noise_density;
  n.gyro_bias_sigma_radps = k * imu.gyro.bias_instability_sigma;
  n.gyro_bias_tau_s = imu.gyro.bias_correlation_time_s;
  n.gyro_bias_rw_radps_per_rts = k * imu.gyro.bias_random_walk;
  n.accel_bias_sigma_mps2 = k * imu.accel.bias_instability_sigma;
  n.accel_bias_tau_s = imu.accel.bias_correlation_time_s;
  n.accel_bias_rw_mps2_per_rts = k * imu.accel.bias_random_walk;
  n.gyro_scale_factor_sigma = imu.gyro.scale_factor_sigma;
  n.gyro_cross_coupling_sigma = imu.gyro.cross_coupling_sigma;
  n.gyro_g_sensitivity_sigma = imu.gyro_g_sensitivity_sigma;
  n.accel_scale_factor_sigma = imu.accel.scale_factor_sigma;
  n.accel_cross_coupling_sigma = imu.accel.cross_coupling_sigma;
  return n;
}

EkfInitialSigma initial_sigma_from_imu(const ImuSensorConfig& imu) noexcept {
  EkfInitialSigma s;
  s.gyro_bias_radps = std::hypot(imu.gyro.turn_on_bias_sigma, imu.gyro.bias_instability_sigma);
  s.accel_bias_mps2 = std::hypot(imu.accel.turn_on_bias_sigma, imu.accel.bias_instability_sigma);
  return s;
}

CoarseAlignment coarse_alignment(const Vec3& mean_f_ib_b_mps2, double heading_rad, double sigma_heading_rad,
                                 double accel_bias_sigma_mps2, double mean_f_noise_sigma_mps2) noexcept {
  const LevelAttitude level = level_from_specific_force(mean_f_ib_b_mps2);
  const double g = std::max(mean_f_ib_b_mps2.norm(), 1.0);
  CoarseAlignment a;
  a.attitude = {level.roll_rad, level.pitch_rad, wrap_pi(heading_rad)};
  a.sigma_level_rad = std::hypot(accel_bias_sigma_mps2, mean_f_noise_sigma_mps2) / g;
  a.sigma_heading_rad = sigma_heading_rad;
  return a;
}

}  // namespace navgw::nav
