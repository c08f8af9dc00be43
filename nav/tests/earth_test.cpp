#include "navgw/nav/earth.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

constexpr double kDeg = kDegToRad;

TEST(Earth, Wgs84DerivedConstants) {
  EXPECT_NEAR(wgs84::kSemiMinorAxis_m, 6356752.3142, 1e-4);
  EXPECT_NEAR(wgs84::kEccentricitySquared, 6.69437999014e-3, 1e-14);
}

TEST(Earth, RadiiOfCurvatureAtEquatorAndPole) {
  const RadiiOfCurvature eq = radii_of_curvature(0.0);
  EXPECT_DOUBLE_EQ(eq.R_E_m, wgs84::kSemiMajorAxis_m);
  EXPECT_NEAR(eq.R_N_m, 6335439.327, 1e-3);  // b^2 / a
  const RadiiOfCurvature pole = radii_of_curvature(kPi / 2);
  EXPECT_NEAR(pole.R_N_m, 6399593.626, 1e-3);  // a^2 / b
  EXPECT_NEAR(pole.R_E_m, pole.R_N_m, 1e-6);
}

TEST(Earth, RadiiAreTheCurvatureOfTheEllipsoid) {
  // Independent check of R_N: the meridian arc length per radian of latitude, by central differences of
  // the ECEF position, and of R_E: the parallel's radius is R_E cos L.
  const double lat = 51 * kDeg, d = 1e-5;
  const Vec3 a = ecef_from_geodetic({lat - d, 0.3, 0}), b = ecef_from_geodetic({lat + d, 0.3, 0});
  EXPECT_NEAR((b - a).norm() / (2 * d), radii_of_curvature(lat).R_N_m, 1e-2);
  const Vec3 r = ecef_from_geodetic({lat, 0.3, 0});
  EXPECT_NEAR(std::hypot(r.x(), r.y()), radii_of_curvature(lat).R_E_m * std::cos(lat), 1e-8);
}

TEST(Earth, EcefFromGeodeticKnownPoints) {
  EXPECT_LT((ecef_from_geodetic({0, 0, 0}) - Vec3(wgs84::kSemiMajorAxis_m, 0, 0)).norm(), 1e-9);
  EXPECT_LT((ecef_from_geodetic({0, kPi / 2, 100}) - Vec3(0, wgs84::kSemiMajorAxis_m + 100, 0)).norm(), 1e-9);
  EXPECT_LT((ecef_from_geodetic({kPi / 2, 0, 0}) - Vec3(0, 0, wgs84::kSemiMinorAxis_m)).norm(), 1e-9);
  EXPECT_LT((ecef_from_geodetic({-kPi / 2, 0, 0}) - Vec3(0, 0, -wgs84::kSemiMinorAxis_m)).norm(), 1e-9);
  // A surface point lies on the ellipsoid and the height is measured along its normal.
  const Geodetic p{37 * kDeg, -122 * kDeg, 0};
  const Vec3 r0 = ecef_from_geodetic(p);
  const double a = wgs84::kSemiMajorAxis_m, b = wgs84::kSemiMinorAxis_m;
  EXPECT_NEAR((r0.x() * r0.x() + r0.y() * r0.y()) / (a * a) + r0.z() * r0.z() / (b * b), 1.0, 1e-15);
  const Vec3 normal(std::cos(p.lat_rad) * std::cos(p.lon_rad), std::cos(p.lat_rad) * std::sin(p.lon_rad),
                    std::sin(p.lat_rad));
  EXPECT_LT((ecef_from_geodetic({p.lat_rad, p.lon_rad, 1234.5}) - (r0 + 1234.5 * normal)).norm(), 1e-8);
}

TEST(Earth, GeodeticFromEcefRoundTripsEverywhere) {
  double worst_lat = 0, worst_h = 0;
  for (double lat = -90; lat <= 90; lat += 7.5) {
    for (double lon = -180; lon < 180; lon += 30) {
      for (const double h : {-1000.0, 0.0, 10.0, 8848.0, 1e5, 2e7}) {
        const Geodetic p{lat * kDeg, lon * kDeg, h};
        const Geodetic back = geodetic_from_ecef(ecef_from_geodetic(p));
        worst_lat = std::max(worst_lat, std::abs(back.lat_rad - p.lat_rad));
        worst_h = std::max(worst_h, std::abs(back.h_m - p.h_m));
        if (std::abs(lat) < 90) {
          EXPECT_NEAR(wrap_pi(back.lon_rad - p.lon_rad), 0.0, 1e-15) << lat << " " << lon << " " << h;
        }
      }
    }
  }
  // 1e-15 rad is 6 nm on the ground.
  EXPECT_LT(worst_lat, 2e-15);
  EXPECT_LT(worst_h, 1e-8);
}

TEST(Earth, EcefToNedRotation) {
  const double lat = 45 * kDeg, lon = 10 * kDeg;
  const Mat3 C = C_e_n(lat, lon);
  EXPECT_LT((C * C.transpose() - Mat3::Identity()).norm(), 1e-15);
  EXPECT_NEAR(C.determinant(), 1.0, 1e-15);
  // Down is minus the ellipsoid normal; north is the direction of increasing latitude, east of longitude.
  const Vec3 normal(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  EXPECT_LT((C * normal - Vec3(0, 0, -1)).norm(), 1e-15);
  const double d = 1e-7;
  const Vec3 north = ecef_from_geodetic({lat + d, lon, 0}) - ecef_from_geodetic({lat - d, lon, 0});
  const Vec3 east = ecef_from_geodetic({lat, lon + d, 0}) - ecef_from_geodetic({lat, lon - d, 0});
  EXPECT_LT((C * north.normalized() - Vec3::UnitX()).norm(), 1e-8);
  EXPECT_LT((C * east.normalized() - Vec3::UnitY()).norm(), 1e-8);
  EXPECT_EQ(enu_from_ned(Vec3(1, 2, 3)), Vec3(2, 1, -3));
  EXPECT_EQ(ned_from_enu(enu_from_ned(Vec3(1, 2, 3))), Vec3(1, 2, 3));
  EXPECT_EQ(C_n_enu() * Vec3(1, 2, 3), enu_from_ned(Vec3(1, 2, 3)));
}

TEST(Earth, NedQuaternionMatchesTheMatrixAndInvertsEverywhere) {
  for (double lat = -89.999; lat <= 89.999; lat += 12.8570) {
    for (const double lon : {-179.9999, -120.0, -0.5, 0.0, 33.0, 179.9999}) {
      const Quat q = q_n_e_from_lat_lon(lat * kDeg, lon * kDeg);
      EXPECT_LT((dcm_from_quat(q) - C_e_n(lat * kDeg, lon * kDeg).transpose()).norm(), 1e-15);
      const Geodetic back = lat_lon_from_q_n_e(q);
      EXPECT_NEAR(back.lat_rad, lat * kDeg, 1e-15);
      EXPECT_NEAR(wrap_pi(back.lon_rad - lon * kDeg), 0.0, 1e-12);
      // A rotation of NED about its down axis (a wander angle) leaves latitude and longitude unchanged.
      const Geodetic wandered = lat_lon_from_q_n_e(q * quat_from_rotvec(Vec3(0, 0, 0.3)));
      EXPECT_NEAR(wandered.lat_rad, back.lat_rad, 1e-15);
      EXPECT_NEAR(wrap_pi(wandered.lon_rad - back.lon_rad), 0.0, 1e-12);
    }
  }
}

TEST(Earth, LocalNedRoundTrip) {
  const Geodetic ref{51 * kDeg, -1 * kDeg, 80};
  const Vec3 offset(1200.0, -350.0, 12.0);
  const Geodetic p = geodetic_from_ned(offset, ref);
  EXPECT_LT((ned_from_geodetic(p, ref) - offset).norm(), 1e-8);
  // Over 1 m the tangent plane and the curvilinear coordinates agree (Groves eq. 2.111 at small scale).
  const Geodetic north = geodetic_from_ned(Vec3(1, 0, 0), ref);
  EXPECT_NEAR((north.lat_rad - ref.lat_rad) * (radii_of_curvature(ref.lat_rad).R_N_m + ref.h_m), 1.0, 1e-6);
  EXPECT_NEAR(north.h_m - ref.h_m, 0.0, 1e-6);
}

TEST(Earth, NormalGravityKnownValues) {
  // Somigliana at the equator and the pole (WGS84 normal gravity 9.7803253359 and 9.8321849378 m/s^2).
  EXPECT_NEAR(gravity_n({0, 0, 0}).z(), 9.7803253359, 1e-10);
  EXPECT_NEAR(gravity_n({kPi / 2, 0, 0}).z(), 9.8321849378, 1e-8);
  // At 45 deg, eq. 2.134 by hand: 9.7803253359 (1 + 0.001931853 / 2) / sqrt(1 - e^2 / 2) = 9.8061977711.
  EXPECT_NEAR(gravity_n({45 * kDeg, 0, 0}).z(), 9.8061977711, 1e-10);
  // The free-air gradient is about -3.086e-6 s^-2; g has no east component and a small north component.
  const Vec3 g1000 = gravity_n({45 * kDeg, 0, 1000});
  EXPECT_NEAR((g1000.z() - gravity_n({45 * kDeg, 0, 0}).z()) / 1000.0, -3.086e-6, 0.01e-6);
  EXPECT_NEAR(g1000.x(), -8.08e-6, 1e-12);
  EXPECT_EQ(g1000.y(), 0.0);
}

TEST(Earth, GravitationAgreesWithTheJ2Model) {
  // Independent model: the J2 gravitation of Groves eq. 2.142,
  // gamma = -mu/r^3 [r + 1.5 J2 (a/r)^2 ((1 - 5 z^2/r^2) x, (1 - 5 z^2/r^2) y, (3 - 5 z^2/r^2) z)].
  constexpr double J2 = 1.082627e-3;
  for (const double lat : {0.0, 30.0, 51.0, 80.0}) {
    for (const double h : {0.0, 10000.0}) {
      const Vec3 r = ecef_from_geodetic({lat * kDeg, 0.4, h});
      const double rn = r.norm();
      const double z2 = r.z() * r.z() / (rn * rn);
      const double c = 1.5 * J2 * std::pow(wgs84::kSemiMajorAxis_m / rn, 2);
      const Vec3 j2 = -wgs84::kGravitationalConstant_m3ps2 / (rn * rn * rn) *
                      Vec3(r.x() * (1 + c * (1 - 5 * z2)), r.y() * (1 + c * (1 - 5 * z2)),
                           r.z() * (1 + c * (3 - 5 * z2)));
      // The two models differ by the J4 and higher zonal terms (~1e-5 g).
      EXPECT_LT((gravitation_e(r) - j2).norm(), 1.5e-4) << lat << " " << h;
      EXPECT_LT((gravitation_e(geodetic_from_ecef(r)) - gravitation_e(r)).norm(), 1e-12);
    }
  }
}

TEST(Earth, EarthRateAndTransportRate) {
  const double lat = 45 * kDeg;
  const Vec3 w = omega_ie_n(lat);
  EXPECT_NEAR(w.norm(), wgs84::kEarthRate_radps, 1e-20);
  EXPECT_NEAR(w.x(), wgs84::kEarthRate_radps * std::sqrt(0.5), 1e-19);
  EXPECT_NEAR(w.z(), -wgs84::kEarthRate_radps * std::sqrt(0.5), 1e-19);
  // The ECEF z axis resolved in NED is the Earth-rate direction.
  EXPECT_LT((C_e_n(lat, 0.7) * Vec3::UnitZ() * wgs84::kEarthRate_radps - w).norm(), 1e-19);

  // Transport rate against the finite-difference rotation of NED along the path (Groves eq. 2.111 for the
  // position change): C_n(t+dt)^n(t) = C_e_n(t) C_e_n(t+dt)^T ~ I + [omega_en dt x].
  const Geodetic pos{lat, 0.2, 300};
  const Vec3 v(12.0, -25.0, 1.5);
  const double dt = 1.0;
  const Vec3 rate = geodetic_rate(pos, v);
  const Geodetic a{pos.lat_rad - 0.5 * dt * rate.x(), pos.lon_rad - 0.5 * dt * rate.y(), pos.h_m};
  const Geodetic b{pos.lat_rad + 0.5 * dt * rate.x(), pos.lon_rad + 0.5 * dt * rate.y(), pos.h_m};
  const Vec3 w_en = unskew(C_e_n(a.lat_rad, a.lon_rad) * C_e_n(b.lat_rad, b.lon_rad).transpose()) / dt;
  EXPECT_LT((w_en - omega_en_n(pos, v)).norm(), 1e-15);
  EXPECT_NEAR(omega_en_n(pos, v).y(), -v.x() / (radii_of_curvature(lat).R_N_m + pos.h_m), 1e-20);
}

}  // namespace
}  // namespace navgw::nav
