#pragma once
// WGS84 Earth model (Groves (2013) ch. 2): radii of curvature, geodetic <-> ECEF <-> local NED/ENU,
// ECEF-to-NED rotation, normal gravity with latitude and height, gravitation, Earth rate and transport
// rate. Latitudes/longitudes in radians, heights and lengths in metres, rates in rad/s.
// Gravity g is what a plumb line feels: gravitation gamma plus the centrifugal term of the Earth's
// rotation, g = gamma - omega_ie x (omega_ie x r) (Groves (2013) §2.4.7). An accelerometer at rest on the
// Earth measures the specific force f = -g.
// All functions are pure, noexcept and allocation-free.
#include <cmath>

#include "navgw/nav/types.hpp"

namespace navgw::nav {

// WGS84 defining and derived parameters (NIMA TR8350.2, as used throughout Groves (2013) §2.4).
namespace wgs84 {
inline constexpr double kSemiMajorAxis_m = 6378137.0;                               // R_0
inline constexpr double kFlattening = 1.0 / 298.257223563;                          // f
inline constexpr double kSemiMinorAxis_m = kSemiMajorAxis_m * (1.0 - kFlattening);  // R_P = 6356752.3142
inline constexpr double kEccentricitySquared = kFlattening * (2.0 - kFlattening);   // e^2 = 6.69437999e-3
inline constexpr double kEarthRate_radps = 7.292115e-5;                             // omega_ie
inline constexpr double kGravitationalConstant_m3ps2 = 3.986004418e14;              // mu
inline constexpr double kEquatorialGravity_mps2 = 9.7803253359;                     // g_0 at the equator
inline constexpr double kSomiglianaK = 0.001931853;  // k of Somigliana's formula
}  // namespace wgs84

struct RadiiOfCurvature {
  double R_N_m;  // meridian (north-south) radius of curvature
  double R_E_m;  // transverse (east-west, prime vertical) radius of curvature
};

// R_N = R_0 (1 - e^2) / (1 - e^2 sin^2 L)^1.5, R_E = R_0 / sqrt(1 - e^2 sin^2 L) (Groves eqs. 2.105, 2.106).
[[nodiscard]] inline RadiiOfCurvature radii_from_sin_lat(double sin_lat) noexcept {
  const double w2 = 1.0 - wgs84::kEccentricitySquared * sin_lat * sin_lat;
  const double R_E_m = wgs84::kSemiMajorAxis_m / std::sqrt(w2);
  return {R_E_m * (1.0 - wgs84::kEccentricitySquared) / w2, R_E_m};
}
[[nodiscard]] inline RadiiOfCurvature radii_of_curvature(double lat_rad) noexcept {
  return radii_from_sin_lat(std::sin(lat_rad));
}

// Geodetic -> ECEF position (Groves eq. 2.112).
[[nodiscard]] Vec3 ecef_from_geodetic(const Geodetic& pos) noexcept;
// ECEF -> geodetic position: Bowring's (1976) formula iterated to convergence (at most 5 iterations,
// sub-nanometre for any point above the Earth's centre region). At the poles the longitude is 0.
[[nodiscard]] Geodetic geodetic_from_ecef(const Vec3& r_eb_e_m) noexcept;

// ECEF -> NED coordinate transformation matrix at a latitude and longitude (Groves eq. 2.150).
[[nodiscard]] Mat3 C_e_n(double lat_rad, double lon_rad) noexcept;
// NED -> ENU (a fixed axis permutation, its own inverse): x_enu = C_n_enu() x_ned.
[[nodiscard]] inline Mat3 C_n_enu() noexcept {
  Mat3 m;
  m << 0.0, 1.0, 0.0,  //
      1.0, 0.0, 0.0,   //
      0.0, 0.0, -1.0;
  return m;
}

// Local tangent-plane (NED) position of a point relative to a reference position, and its inverse.
[[nodiscard]] Vec3 ned_from_ecef(const Vec3& r_eb_e_m, const Geodetic& reference) noexcept;
[[nodiscard]] Vec3 ecef_from_ned(const Vec3& r_ned_m, const Geodetic& reference) noexcept;
[[nodiscard]] Vec3 ned_from_geodetic(const Geodetic& pos, const Geodetic& reference) noexcept;
[[nodiscard]] Geodetic geodetic_from_ned(const Vec3& r_ned_m, const Geodetic& reference) noexcept;
[[nodiscard]] inline Vec3 enu_from_ned(const Vec3& x_ned) noexcept {
  return {x_ned.y(), x_ned.x(), -x_ned.z()};
}
[[nodiscard]] inline Vec3 ned_from_enu(const Vec3& x_enu) noexcept {
  return {x_enu.y(), x_enu.x(), -x_enu.z()};
}

// The NED-to-ECEF attitude as a quaternion (C_n_e = C_e_n^T) and back; used by the exact position update
// of the precision mechanization. lat_lon_from_q_n_e returns {lat, lon, 0}.
[[nodiscard]] Quat q_n_e_from_lat_lon(double lat_rad, double lon_rad) noexcept;
[[nodiscard]] Geodetic lat_lon_from_q_n_e(const Quat& q_n_e) noexcept;

// Normal gravity at the ellipsoid surface, Somigliana's formula (Groves eq. 2.134):
//   g_0(L) = 9.7803253359 (1 + 0.001931853 sin^2 L) / sqrt(1 - e^2 sin^2 L).
[[nodiscard]] inline double surface_gravity_mps2(double sin_lat) noexcept {
  const double s2 = sin_lat * sin_lat;
  return wgs84::kEquatorialGravity_mps2 * (1.0 + wgs84::kSomiglianaK * s2) /
         std::sqrt(1.0 - wgs84::kEccentricitySquared * s2);
}

// Normal gravity g^n (NED, m/s^2) at latitude and height (Groves eqs. 2.139, 2.140):
//   g_N = -8.08e-9 h sin 2L,  g_E = 0,
//   g_D = g_0(L) [1 - (2/R_0)(1 + f (1 - 2 sin^2 L) + omega_ie^2 R_0^2 R_P / mu) h + 3 h^2 / R_0^2].
[[nodiscard]] inline Vec3 gravity_from_sin_cos_lat(double sin_lat, double cos_lat, double h_m) noexcept {
  constexpr double R0 = wgs84::kSemiMajorAxis_m;
  constexpr double m = wgs84::kEarthRate_radps * wgs84::kEarthRate_radps * R0 * R0 * wgs84::kSemiMinorAxis_m /
                       wgs84::kGravitationalConstant_m3ps2;
  const double s2 = sin_lat * sin_lat;
  const double g_D = surface_gravity_mps2(sin_lat) *
                     (1.0 - (2.0 / R0) * (1.0 + wgs84::kFlattening * (1.0 - 2.0 * s2) + m) * h_m +
                      3.0 * h_m * h_m / (R0 * R0));
  return {-8.08e-9 * h_m * 2.0 * sin_lat * cos_lat, 0.0, g_D};
}
[[nodiscard]] inline Vec3 gravity_n(const Geodetic& pos) noexcept {
  return gravity_from_sin_cos_lat(std::sin(pos.lat_rad), std::cos(pos.lat_rad), pos.h_m);
}
// Gravitation gamma^e (ECEF, m/s^2) consistent with gravity_n: gamma = g + omega_ie x (omega_ie x r)
// (Groves (2013) §2.4.7), so that the ECI and NED mechanizations share one gravity model.
[[nodiscard]] Vec3 gravitation_e(const Vec3& r_eb_e_m) noexcept;
[[nodiscard]] Vec3 gravitation_e(const Geodetic& pos) noexcept;

// Earth rate resolved in NED: omega_ie_n = omega_ie [cos L, 0, -sin L] (Groves eq. 2.123).
[[nodiscard]] inline Vec3 omega_ie_n(double sin_lat, double cos_lat) noexcept {
  return {wgs84::kEarthRate_radps * cos_lat, 0.0, -wgs84::kEarthRate_radps * sin_lat};
}
[[nodiscard]] inline Vec3 omega_ie_n(double lat_rad) noexcept {
  return omega_ie_n(std::sin(lat_rad), std::cos(lat_rad));
}

// Transport rate, the rotation of NED w.r.t. ECEF as the body moves (Groves eq. 5.44):
//   omega_en_n = [v_E/(R_E+h), -v_N/(R_N+h), -v_E tan L/(R_E+h)].
[[nodiscard]] inline Vec3 omega_en_n(const RadiiOfCurvature& radii, double tan_lat, double h_m,
                                     const Vec3& v_eb_n_mps) noexcept {
  const double inv_e = 1.0 / (radii.R_E_m + h_m);
  return {v_eb_n_mps.y() * inv_e, -v_eb_n_mps.x() / (radii.R_N_m + h_m), -v_eb_n_mps.y() * tan_lat * inv_e};
}
[[nodiscard]] inline Vec3 omega_en_n(const Geodetic& pos, const Vec3& v_eb_n_mps) noexcept {
  return omega_en_n(radii_of_curvature(pos.lat_rad), std::tan(pos.lat_rad), pos.h_m, v_eb_n_mps);
}

// Rate of change of the curvilinear position (Groves eq. 2.111): {dL/dt, dlambda/dt, dh/dt}.
[[nodiscard]] inline Vec3 geodetic_rate(const Geodetic& pos, const Vec3& v_eb_n_mps) noexcept {
  const RadiiOfCurvature r = radii_of_curvature(pos.lat_rad);
  return {v_eb_n_mps.x() / (r.R_N_m + pos.h_m),
          v_eb_n_mps.y() / ((r.R_E_m + pos.h_m) * std::cos(pos.lat_rad)), -v_eb_n_mps.z()};
}

}  // namespace navgw::nav
