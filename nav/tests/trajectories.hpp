#pragma once
// Closed-form truth trajectories for the tests (test-only helpers, exact at any instant).
#include "navgw/nav/types.hpp"

namespace navgw::nav::test {

// At rest at `pos` with a fixed attitude; the ideal IMU output in closed form:
// omega_ib_b = C_n_b omega_ie_n, f_ib_b = -C_n_b g_n.
struct Stationary {
  Geodetic pos;
  Mat3 C_b_n = Mat3::Identity();
  [[nodiscard]] NavState at(double t_s) const;
  [[nodiscard]] ImuSample imu(double t_s) const;
};

// Heading due east along the parallel of `start` at constant speed and height, body level (yaw 90 deg).
// The IMU output follows independently of the NED mechanization equations, from the inertial circular
// motion about the polar axis at rate Omega = omega_ie + v / p with p = (R_E + h) cos L:
//   f = -g - (Omega^2 - omega_ie^2) p u,  u = outward unit vector from the axis = [-sin L, 0, -cos L]_n,
//   omega_ib = Omega [cos L, 0, -sin L]_n (the body turns with the NED frame).
struct EastAlongParallel {
  Geodetic start;
  double speed_mps = 0.0;
  [[nodiscard]] NavState at(double t_s) const;
  [[nodiscard]] ImuSample imu(double t_s) const;
};

// A constant-speed right turn on the tangent plane at `centre_ref`: starting at the reference point heading
// north, position p(t) = r [sin(w t), 1 - cos(w t), 0] in the tangent plane's NED axes, w = v / r. The body
// x axis follows the velocity, roll is zero (the road is the tangent plane).
struct TangentPlaneCircle {
  Geodetic reference;
  double radius_m = 50.0;
  double speed_mps = 10.0;
  [[nodiscard]] NavState at(double t_s) const;
};

}  // namespace navgw::nav::test
