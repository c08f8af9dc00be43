#pragma once
// Gyro yaw-rate bias observed against differential odometry while driving.
//
// Differential odometry is a poor heading source but an honest observer of the gyro bias: on the rear
// (unsteered) axle omega_odo = (s_left - s_right) / track (odometry.hpp). Its dominant error is a
// left/right scale mismatch d (tyre radii, pressure, load), which makes omega_odo err by d v / track — a
// term proportional to speed, ~1900 deg/h for d = 0.1 % at 15 m/s on a 1.6 m track (nav-notes). The gyro
// bias b is constant. So the difference
//     z = omega_gyro - omega_odo = b + k v,   k = d / track  (rad/m),
// is a linear regression in the speed v with two unknowns, separable once the speed has varied. This
// estimator solves it by recursive least squares with exponential forgetting (time constant tau_s, in
// seconds of accepted samples, so that slowly changing tyre states are tracked), using only samples at
// speed (|v| >= min_speed_mps) on near-straight roads (|omega_odo| <= max_turn_rate_radps, where lateral
// tyre slip and the steering geometry would add errors). The covariance reports how separable b and k are:
// at constant speed the bias alone is unobservable and sigma_bias stays large.
#include <cstddef>

#include <Eigen/Core>

namespace navgw::nav {

struct OdometryGyroBiasConfig {
  double min_speed_mps = 3.0;
  double max_turn_rate_radps = 0.15;  // ~8.6 deg/s: above it lateral slip and steering geometry add errors
  double noise_radps = 0.005;         // 1 sigma of z per sample: ESC yaw-rate quantum (0.24 deg/s) and
                                      // wheel-speed quantization over the track
  double tau_s = 300.0;               // forgetting time constant
  double initial_sigma_bias_radps = 0.02;  // prior on b (~1.1 deg/s)
  double initial_sigma_k_radpm = 0.002;    // prior on k (d = 0.3 % on a 1.6 m track)
};

struct OdometryGyroBias {
  double bias_radps = 0.0;
  double k_radpm = 0.0;  // speed coefficient of the odometry yaw-rate error
  double sigma_bias_radps = 0.0;
  double sigma_k_radpm = 0.0;
  std::size_t samples = 0;
};

class OdometryGyroBiasEstimator {
 public:
  explicit OdometryGyroBiasEstimator(const OdometryGyroBiasConfig& config = {}) noexcept;

  // One pair of simultaneous rates (both about vehicle z, down) at speed v over dt_s. Returns whether the
  // sample was used.
  bool add(double gyro_yaw_rate_radps, double odometry_yaw_rate_radps, double speed_mps,
           double dt_s) noexcept;
  [[nodiscard]] OdometryGyroBias estimate() const noexcept;
  void reset() noexcept;

 private:
  OdometryGyroBiasConfig config_;
  Eigen::Vector2d x_;  // [b, k]
  Eigen::Matrix2d P_;
  std::size_t samples_ = 0;
};

}  // namespace navgw::nav
