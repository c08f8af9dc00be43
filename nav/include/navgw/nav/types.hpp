#pragma once
// Shared value types of the navigation library.
//
// Frames (Groves (2013) §2.1): i = Earth-centred inertial (ECI), e = Earth-centred Earth-fixed (ECEF,
// WGS84), n = local navigation frame North-East-Down at the body, b = body frame (x forward, y right,
// z down). A matrix C_a_b (Groves C_a^b) resolves a vector given in frame a into frame b: x_b = C_a_b x_a.
// omega_ab_c is the angular rate of frame b with respect to frame a, resolved in frame c; v_eb_n the
// velocity of the body with respect to the Earth, resolved in NED.
//
// Time is a plain double in seconds supplied by the caller (a sample timestamp); the library never reads
// a clock.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace navgw::nav {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// Geodetic WGS84 position: latitude and longitude in radians (north and east positive), ellipsoidal
// height in metres.
struct Geodetic {
  double lat_rad = 0.0;
  double lon_rad = 0.0;
  double h_m = 0.0;
};

// Position, velocity and attitude of the body at time t_s.
struct NavState {
  double t_s = 0.0;
  Geodetic pos;
  Vec3 v_eb_n_mps = Vec3::Zero();  // NED velocity w.r.t. the Earth
  Mat3 C_b_n = Mat3::Identity();   // body-to-NED attitude
};

// One IMU output as most devices (and our CSV contract) give it: the mean angular rate of the body with
// respect to inertial space and the mean specific force, both resolved in the body frame, over the
// interval that ends at t_s.
struct ImuSample {
  double t_s = 0.0;
  Vec3 omega_ib_b_radps = Vec3::Zero();
  Vec3 f_ib_b_mps2 = Vec3::Zero();
};

// The same information as integrals over the interval (t_s - dt_s, t_s]: the attitude increment
// (integrated angular rate) and the velocity increment (integrated specific force), body frame. This is
// what the strapdown mechanizations consume.
struct ImuIncrement {
  double t_s = 0.0;
  double dt_s = 0.0;
  Vec3 dtheta_ib_b_rad = Vec3::Zero();
  Vec3 dv_ib_b_mps = Vec3::Zero();
};

// Increments from mean rates over the interval (t_prev_s, sample.t_s].
[[nodiscard]] inline ImuIncrement to_increment(const ImuSample& sample, double t_prev_s) noexcept {
  const double dt_s = sample.t_s - t_prev_s;
  return {sample.t_s, dt_s, sample.omega_ib_b_radps * dt_s, sample.f_ib_b_mps2 * dt_s};
}

// Mean rates from increments (dt_s must be positive).
[[nodiscard]] inline ImuSample to_sample(const ImuIncrement& increment) noexcept {
  return {increment.t_s, increment.dtheta_ib_b_rad / increment.dt_s, increment.dv_ib_b_mps / increment.dt_s};
}

}  // namespace navgw::nav
