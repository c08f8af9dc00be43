#include "trajectories.hpp"

#include <cmath>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav::test {

NavState Stationary::at(double t_s) const {
  NavState s;
  s.t_s = t_s;
  s.pos = pos;
  s.C_b_n = C_b_n;
  return s;
}

ImuSample Stationary::imu(double t_s) const {
  return {t_s, C_b_n.transpose() * omega_ie_n(pos.lat_rad), -(C_b_n.transpose() * gravity_n(pos))};
}

namespace {
double axis_distance_m(const Geodetic& pos) {
  return (radii_of_curvature(pos.lat_rad).R_E_m + pos.h_m) * std::cos(pos.lat_rad);
}
}  // namespace

NavState EastAlongParallel::at(double t_s) const {
  NavState s;
  s.t_s = t_s;
  s.pos = start;
  s.pos.lon_rad += speed_mps / axis_distance_m(start) * t_s;
  s.v_eb_n_mps = Vec3(0.0, speed_mps, 0.0);
  s.C_b_n = dcm_from_euler({0.0, 0.0, kPi / 2.0});
  return s;
}

ImuSample EastAlongParallel::imu(double t_s) const {
  const double p = axis_distance_m(start);
  const double w = wgs84::kEarthRate_radps;
  const double Omega = w + speed_mps / p;
  const double sL = std::sin(start.lat_rad), cL = std::cos(start.lat_rad);
  const Vec3 u_n(-sL, 0.0, -cL);
  const Vec3 f_n = -gravity_n(start) - (Omega * Omega - w * w) * p * u_n;
  const Vec3 omega_n = Omega * Vec3(cL, 0.0, -sL);
  const Mat3 C_n_b = dcm_from_euler({0.0, 0.0, kPi / 2.0}).transpose();
  return {t_s, C_n_b * omega_n, C_n_b * f_n};
}

NavState TangentPlaneCircle::at(double t_s) const {
  const double w = speed_mps / radius_m;
  const Vec3 p_tp(radius_m * std::sin(w * t_s), radius_m * (1.0 - std::cos(w * t_s)), 0.0);
  const Vec3 v_tp(speed_mps * std::cos(w * t_s), speed_mps * std::sin(w * t_s), 0.0);
  NavState s;
  s.t_s = t_s;
  s.pos = geodetic_from_ned(p_tp, reference);
  const Vec3 v_e = C_e_n(reference.lat_rad, reference.lon_rad).transpose() * v_tp;
  s.v_eb_n_mps = C_e_n(s.pos.lat_rad, s.pos.lon_rad) * v_e;
  const Vec3& v = s.v_eb_n_mps;
  const double yaw = std::atan2(v.y(), v.x());
  const double pitch = std::atan2(-v.z(), std::hypot(v.x(), v.y()));
  s.C_b_n = dcm_from_euler({0.0, pitch, yaw});
  return s;
}

}  // namespace navgw::nav::test
