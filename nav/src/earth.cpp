#include "navgw/nav/earth.hpp"

#include <cmath>

#include "navgw/nav/rotation.hpp"

namespace navgw::nav {

Vec3 ecef_from_geodetic(const Geodetic& pos) noexcept {
  const double sL = std::sin(pos.lat_rad), cL = std::cos(pos.lat_rad);
  const double sl = std::sin(pos.lon_rad), cl = std::cos(pos.lon_rad);
  const double R_E_m = radii_from_sin_lat(sL).R_E_m;
  return {(R_E_m + pos.h_m) * cL * cl, (R_E_m + pos.h_m) * cL * sl,
          ((1.0 - wgs84::kEccentricitySquared) * R_E_m + pos.h_m) * sL};
}

Geodetic geodetic_from_ecef(const Vec3& r_eb_e_m) noexcept {
  constexpr double a = wgs84::kSemiMajorAxis_m;
  constexpr double b = wgs84::kSemiMinorAxis_m;
  constexpr double e2 = wgs84::kEccentricitySquared;
  constexpr double ep2 = e2 / (1.0 - e2);  // second eccentricity squared
  const double x = r_eb_e_m.x(), y = r_eb_e_m.y(), z = r_eb_e_m.z();
  const double p = std::hypot(x, y);
  // Bowring: reduced (parametric) latitude u from the current latitude, then
  // tan L = (z + e'^2 b sin^3 u) / (p - e^2 a cos^3 u). Start from the spherical guess of u.
  double su = a * z, cu = b * p;
  double n = std::hypot(su, cu);
  su /= n;
  cu /= n;
  double lat_rad = 0.0;
  for (int i = 0; i < 5; ++i) {
    const double next = std::atan2(z + ep2 * b * su * su * su, p - e2 * a * cu * cu * cu);
    const bool converged = i > 0 && std::abs(next - lat_rad) < 1e-15;
    lat_rad = next;
    if (converged) break;
    // tan u = (1 - f) tan L
    su = (1.0 - wgs84::kFlattening) * std::sin(lat_rad);
    cu = std::cos(lat_rad);
    n = std::hypot(su, cu);
    su /= n;
    cu /= n;
  }
  const double sL = std::sin(lat_rad), cL = std::cos(lat_rad);
  // h = p cos L + z sin L - R_0 sqrt(1 - e^2 sin^2 L): valid at every latitude, including the poles.
  const double h_m = p * cL + z * sL - a * std::sqrt(1.0 - e2 * sL * sL);
  return {lat_rad, std::atan2(y, x), h_m};
}

Mat3 C_e_n(double lat_rad, double lon_rad) noexcept {
  const double sL = std::sin(lat_rad), cL = std::cos(lat_rad);
  const double sl = std::sin(lon_rad), cl = std::cos(lon_rad);
  Mat3 C;
  C << -sL * cl, -sL * sl, cL,  //
      -sl, cl, 0.0,             //
      -cL * cl, -cL * sl, -sL;
  return C;
}

Vec3 ned_from_ecef(const Vec3& r_eb_e_m, const Geodetic& reference) noexcept {
  return C_e_n(reference.lat_rad, reference.lon_rad) * (r_eb_e_m - ecef_from_geodetic(reference));
}

Vec3 ecef_from_ned(const Vec3& r_ned_m, const Geodetic& reference) noexcept {
  return ecef_from_geodetic(reference) + C_e_n(reference.lat_rad, reference.lon_rad).transpose() * r_ned_m;
}

Vec3 ned_from_geodetic(const Geodetic& pos, const Geodetic& reference) noexcept {
  return ned_from_ecef(ecef_from_geodetic(pos), reference);
}

Geodetic geodetic_from_ned(const Vec3& r_ned_m, const Geodetic& reference) noexcept {
  return geodetic_from_ecef(ecef_from_ned(r_ned_m, reference));
}

Quat q_n_e_from_lat_lon(double lat_rad, double lon_rad) noexcept {
  // C_n_e = R_z(lon) R_y(-pi/2 - lat): q = q_z(lon) * q_y(-pi/2 - lat).
  const double half_lon = 0.5 * lon_rad;
  const double half_tilt = -0.25 * kPi - 0.5 * lat_rad;
  const double cl = std::cos(half_lon), sl = std::sin(half_lon);
  const double ct = std::cos(half_tilt), st = std::sin(half_tilt);
  return {ct * cl, -st * sl, st * cl, ct * sl};
}

Geodetic lat_lon_from_q_n_e(const Quat& q_n_e) noexcept {
  // The down axis of NED in ECEF is the third column of C_n_e: [-cos L cos lon, -cos L sin lon, -sin L].
  // Reading both angles from it keeps the result independent of any rotation about the down axis.
  const double w = q_n_e.w(), x = q_n_e.x(), y = q_n_e.y(), z = q_n_e.z();
  const double d_x = 2.0 * (x * z + w * y);
  const double d_y = 2.0 * (y * z - w * x);
  const double d_z = 1.0 - 2.0 * (x * x + y * y);
  return {std::atan2(-d_z, std::hypot(d_x, d_y)), std::atan2(-d_y, -d_x), 0.0};
}

Vec3 gravitation_e(const Geodetic& pos) noexcept {
  const Vec3 r_eb_e_m = ecef_from_geodetic(pos);
  const Vec3 g_e = C_e_n(pos.lat_rad, pos.lon_rad).transpose() * gravity_n(pos);
  // omega_ie x (omega_ie x r) = -omega_ie^2 [x, y, 0] for omega_ie along the z axis.
  constexpr double w2 = wgs84::kEarthRate_radps * wgs84::kEarthRate_radps;
  return g_e - w2 * Vec3(r_eb_e_m.x(), r_eb_e_m.y(), 0.0);
}

Vec3 gravitation_e(const Vec3& r_eb_e_m) noexcept {
  return gravitation_e(geodetic_from_ecef(r_eb_e_m));
}

}  // namespace navgw::nav
