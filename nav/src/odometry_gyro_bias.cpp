#include "navgw/nav/odometry_gyro_bias.hpp"

#include <cmath>

namespace navgw::nav {

OdometryGyroBiasEstimator::OdometryGyroBiasEstimator(const OdometryGyroBiasConfig& config) noexcept
    : config_(config) {
  reset();
}

void OdometryGyroBiasEstimator::reset() noexcept {
  x_.setZero();
  P_.setZero();
  P_(0, 0) = config_.initial_sigma_bias_radps * config_.initial_sigma_bias_radps;
  P_(1, 1) = config_.initial_sigma_k_radpm * config_.initial_sigma_k_radpm;
  samples_ = 0;
}

bool OdometryGyroBiasEstimator::add(double gyro_yaw_rate_radps, double odometry_yaw_rate_radps,
                                    double speed_mps, double dt_s) noexcept {
  if (!(dt_s > 0) || std::abs(speed_mps) < config_.min_speed_mps ||
      std::abs(odometry_yaw_rate_radps) > config_.max_turn_rate_radps ||
      !std::isfinite(gyro_yaw_rate_radps) || !std::isfinite(odometry_yaw_rate_radps)) {
    return false;
  }
  // Forgetting as a random walk of the state: P grows by the fraction dt/tau of itself, the information
  // form of exponential forgetting with factor lambda = exp(-dt/tau) ~ 1 - dt/tau.
  P_ *= 1.0 + dt_s / config_.tau_s;
  // Scalar Kalman measurement update (Groves (2013) §3.2.2) with H = [1, v] and R = noise^2.
  const Eigen::RowVector2d H(1.0, speed_mps);
  const double z = gyro_yaw_rate_radps - odometry_yaw_rate_radps;
  const double r = config_.noise_radps * config_.noise_radps;
  const double s = (H * P_ * H.transpose())(0, 0) + r;
  const Eigen::Vector2d K = P_ * H.transpose() / s;
  x_ += K * (z - (H * x_)(0, 0));
  // Joseph form keeps P symmetric and positive definite.
  const Eigen::Matrix2d I_KH = Eigen::Matrix2d::Identity() - K * H;
  P_ = I_KH * P_ * I_KH.transpose() + K * r * K.transpose();
  ++samples_;
  return true;
}

OdometryGyroBias OdometryGyroBiasEstimator::estimate() const noexcept {
  return {x_(0), x_(1), std::sqrt(P_(0, 0)), std::sqrt(P_(1, 1)), samples_};
}

}  // namespace navgw::nav
