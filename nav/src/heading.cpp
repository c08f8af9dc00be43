#include "navgw/nav/heading.hpp"

#include <algorithm>
#include <cmath>

#include "navgw/nav/rotation.hpp"

namespace navgw::nav {

Vec3 level_magnetic_field(const Vec3& m_b, double roll_rad, double pitch_rad) noexcept {
  const double sr = std::sin(roll_rad), cr = std::cos(roll_rad);
  const double sp = std::sin(pitch_rad), cp = std::cos(pitch_rad);
  // Undo roll about x, then pitch about y: C_x(phi)^T then C_y(theta)^T.
  const double y_r = cr * m_b.y() - sr * m_b.z();
  const double z_r = sr * m_b.y() + cr * m_b.z();
  return {cp * m_b.x() + sp * z_r, y_r, -sp * m_b.x() + cp * z_r};
}

double magnetic_heading_level_rad(const Vec3& m_b) noexcept {
  return std::atan2(-m_b.y(), m_b.x());
}

double magnetic_heading_rad(const Vec3& m_b, double roll_rad, double pitch_rad) noexcept {
  return magnetic_heading_level_rad(level_magnetic_field(m_b, roll_rad, pitch_rad));
}

double true_heading_rad(double magnetic_heading_rad, double declination_rad) noexcept {
  return wrap_pi(magnetic_heading_rad + declination_rad);
}

double gyro_mag_weight(const GyroMagHeadingConfig& config, double tau_s) noexcept {
  if (!(config.sigma_mag_rad > 0.0)) return 1.0;  // a perfect magnetometer takes over completely
  return std::clamp(config.sigma_gyro_radps * tau_s / config.sigma_mag_rad, 0.0, 1.0);
}

double GyroMagHeadingFilter::step(double t_s, double heading_rate_radps,
                                  std::optional<double> heading_meas_rad) noexcept {
  if (!(t_s > t_s_)) return heading_rad_;
  const double tau_s = t_s - t_s_;
  t_s_ = t_s;
  const double predicted = wrap_pi(heading_rad_ + heading_rate_radps * tau_s);
  if (!heading_meas_rad) {
    last_weight_ = 0.0;
    heading_rad_ = predicted;
    return heading_rad_;
  }
  last_weight_ = gyro_mag_weight(config_, tau_s);
  heading_rad_ = wrap_pi(predicted + last_weight_ * wrap_pi(*heading_meas_rad - predicted));
  return heading_rad_;
}

void GyroMagHeadingFilter::reset(double t0_s, double heading0_rad) noexcept {
  t_s_ = t0_s;
  heading_rad_ = wrap_pi(heading0_rad);
  last_weight_ = 0.0;
}

}  // namespace navgw::nav
