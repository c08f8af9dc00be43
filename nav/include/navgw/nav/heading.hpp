#pragma once
// Magnetic heading: levelled and tilt-compensated heading from a (calibrated) magnetometer, declination,
// and the gyro-smoothed magnetic heading filter (Groves (2013) §6.1.1).
// Equations are written out at each function so they can be checked without the book.
//
// Conventions: body x forward, y right, z down; heading psi clockwise from north, wrapped to [-pi, pi).
// The Earth's field in NED is m_n = B [cos(I) cos(D), cos(I) sin(D), sin(I)] with inclination (dip) I
// positive downwards and declination D positive east. Magnetometer outputs may be in any unit (uT, nT,
// Gauss): only directions and ratios are used here.
#include <optional>

#include "navgw/nav/types.hpp"

namespace navgw::nav {

// The field resolved in the level "heading" frame (x along the body's forward direction projected on the
// horizontal plane, y to its right, z down): m_h = C_y(theta)^T C_x(phi)^T m_b, which removes roll phi
// and pitch theta (the transpose of Groves eq. 2.22 without the yaw rotation).
[[nodiscard]] Vec3 level_magnetic_field(const Vec3& m_b, double roll_rad, double pitch_rad) noexcept;

// Magnetic heading of a level body, psi_mb = atan2(-m_y, m_x).
[[nodiscard]] double magnetic_heading_level_rad(const Vec3& m_b) noexcept;

// Tilt-compensated magnetic heading (Groves (2013) §6.1.1), atan2(-m_h.y, m_h.x) of level_magnetic_field:
//   psi_mb = atan2(-m_y cos(phi) + m_z sin(phi),
//                   m_x cos(theta) + m_y sin(phi) sin(theta) + m_z cos(phi) sin(theta)).
// Roll and pitch come from levelling (alignment.hpp) or an INS. Undefined when the body x axis is vertical.
[[nodiscard]] double magnetic_heading_rad(const Vec3& m_b, double roll_rad, double pitch_rad) noexcept;

// True heading from magnetic heading, psi_nb = psi_mb + declination, wrapped to [-pi, pi).
[[nodiscard]] double true_heading_rad(double magnetic_heading_rad, double declination_rad) noexcept;

// Gyro-smoothed magnetic heading (the course's weighting, see docs nav-notes): each step predicts
// psi^- = psi + omega tau from the gyro and blends in the magnetic heading with the weight
//   W_M = sigma_g tau / sigma_m, clamped to [0, 1],
// sigma_g the gyro heading-rate noise (1 sigma, rad/s), sigma_m the magnetic heading noise (1 sigma, rad)
// and tau the step interval: psi = psi^- + W_M wrap(psi_M - psi^-). The gyro carries the short-term
// heading, the magnetometer bounds its long-term drift; a small W_M low-passes the magnetic noise.
struct GyroMagHeadingConfig {
  double sigma_gyro_radps = 0.01;
  double sigma_mag_rad = 0.05;
};

[[nodiscard]] double gyro_mag_weight(const GyroMagHeadingConfig& config, double tau_s) noexcept;

class GyroMagHeadingFilter {
 public:
  GyroMagHeadingFilter(const GyroMagHeadingConfig& config, double t0_s, double heading0_rad) noexcept
      : config_(config), t_s_(t0_s), heading_rad_(heading0_rad) {}

  // Advances to t_s with the mean heading rate over (t_prev, t_s] (gyro, bias-corrected, rad/s) and blends
  // in a true heading measurement at t_s when given. Returns the filtered heading. A non-increasing t_s
  // leaves the filter unchanged (tau would be zero, so would W_M).
  double step(double t_s, double heading_rate_radps, std::optional<double> heading_meas_rad) noexcept;

  double heading_rad() const noexcept { return heading_rad_; }
  double t_s() const noexcept { return t_s_; }
  double last_weight() const noexcept { return last_weight_; }
  void reset(double t0_s, double heading0_rad) noexcept;

 private:
  GyroMagHeadingConfig config_;
  double t_s_;
  double heading_rad_;
  double last_weight_ = 0.0;
};

}  // namespace navgw::nav
