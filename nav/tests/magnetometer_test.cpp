#include "navgw/nav/magnetometer.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/LU>

#include "gaussian_rng.hpp"
#include "navgw/nav/heading.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

constexpr double kB_uT = 50.0;
constexpr double kDip = 60.0 * kDegToRad;

Vec3 earth_field_n() {
  return kB_uT * Vec3(std::cos(kDip), 0.0, std::sin(kDip));
}

// An injected vehicle: soft iron S (symmetric, scale and cross-coupling of a few per cent) and hard iron b.
struct IronModel {
  Mat3 S;
  Vec3 b{12.0, -8.0, 20.0};
  IronModel() { S << 1.05, 0.03, -0.02, 0.03, 0.97, 0.04, -0.02, 0.04, 1.02; }
  Vec3 measure(const Euler& att) const { return S * (dcm_from_euler(att).transpose() * earth_field_n()) + b; }
};

struct SwingSample {
  Euler att;
  Vec3 m;
};

// A full swing: yaw every 15 deg at pitch -60..60 and roll -60..60 deg (840 attitudes).
std::vector<SwingSample> full_swing(const IronModel& iron, double noise_uT, std::uint64_t seed) {
  testing::GaussianRng rng(seed);
  std::vector<SwingSample> out;
  for (int yaw = 0; yaw < 360; yaw += 15) {
    for (int pitch = -60; pitch <= 60; pitch += 20) {
      for (int roll = -60; roll <= 60; roll += 30) {
        const Euler att{roll * kDegToRad, pitch * kDegToRad, yaw * kDegToRad};
        out.push_back({att, iron.measure(att) + noise_uT * rng.vec3()});
      }
    }
  }
  return out;
}

std::vector<Vec3> fields(const std::vector<SwingSample>& s) {
  std::vector<Vec3> m;
  m.reserve(s.size());
  for (const SwingSample& x : s)
    m.push_back(x.m);
  return m;
}

TEST(MagnetometerCalibration, RecoversHardAndSoftIronExactlyWithoutNoise) {
  const IronModel iron;
  const std::vector<Vec3> m = fields(full_swing(iron, 0.0, 1));
  const MagCalibrationResult r = calibrate_magnetometer(m, {kB_uT});
  ASSERT_TRUE(r.ok()) << static_cast<int>(r.status);
  EXPECT_LT((r.calibration.hard_iron - iron.b).norm(), 1e-9);
  EXPECT_LT((r.calibration.soft_iron_inv.inverse() - iron.S).norm(), 1e-10);
  EXPECT_LT(r.residual_rms_rel, 1e-12);
  EXPECT_GT(r.coverage, 0.2);  // this grid: 0.30, well above the 0.05 refusal threshold
  EXPECT_EQ(r.samples, m.size());
  EXPECT_LT(r.hard_iron_sigma.norm(), 1e-9);
}

TEST(MagnetometerCalibration, RecoversIronWithinNoiseAndReportsQuality) {
  // GIVEN sensor noise of 0.25 uT (0.5 % of the field) on every axis
  constexpr std::uint64_t kSeed = 99;
  constexpr double kNoise = 0.25;
  std::printf("[seed] RecoversIronWithinNoiseAndReportsQuality seed=%llu\n",
              static_cast<unsigned long long>(kSeed));
  const IronModel iron;
  const std::vector<SwingSample> swing = full_swing(iron, kNoise, kSeed);
  const MagCalibrationResult r = calibrate_magnetometer(fields(swing), {kB_uT});
  ASSERT_TRUE(r.ok());
  const double hard_err = (r.calibration.hard_iron - iron.b).norm();
  const double soft_err = (r.calibration.soft_iron_inv.inverse() - iron.S).cwiseAbs().maxCoeff();
  // THEN the hard iron is within 4 sigma of its reported uncertainty on every axis
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(r.calibration.hard_iron(i) - iron.b(i)), 4.0 * r.hard_iron_sigma(i)) << i;
    EXPECT_LT(r.hard_iron_sigma(i), 0.1) << i;  // uT, 0.2 % of B (z: 0.07, the least covered axis)
  }
  // AND the heading error that the calibration itself leaves (on noise-free readings) is small everywhere.
  double max_heading_err = 0.0;
  for (const SwingSample& s : swing) {
    const Vec3 m_cal = r.calibration.apply(iron.measure(s.att));
    const double e = wrap_pi(magnetic_heading_rad(m_cal, s.att.roll_rad, s.att.pitch_rad) - s.att.yaw_rad);
    max_heading_err = std::max(max_heading_err, std::abs(e));
  }
  std::printf(
      "[figure] mag calibration (noise %.2f uT, %zu samples): |db| = %.4f uT (sigma %.3f %.3f %.3f), "
      "max|dS| = %.5f, residual %.5f (noise/B %.5f), coverage %.3f, max heading error %.3f deg\n",
      kNoise, swing.size(), hard_err, r.hard_iron_sigma.x(), r.hard_iron_sigma.y(), r.hard_iron_sigma.z(),
      soft_err, r.residual_rms_rel, kNoise / kB_uT, r.coverage, max_heading_err * kRadToDeg);
  EXPECT_LT(soft_err, 3e-3);
  EXPECT_NEAR(r.residual_rms_rel, kNoise / kB_uT, 0.3 * kNoise / kB_uT);
  EXPECT_LT(max_heading_err, 0.3 * kDegToRad);
  // Without calibration the hard iron alone gives tens of degrees.
  double raw_err = 0.0;
  for (const SwingSample& s : swing) {
    raw_err = std::max(raw_err, std::abs(wrap_pi(magnetic_heading_rad(s.m, s.att.roll_rad, s.att.pitch_rad) -
                                                 s.att.yaw_rad)));
  }
  EXPECT_GT(raw_err, 30.0 * kDegToRad);
}

TEST(MagnetometerCalibration, WithoutFieldStrengthKeepsUnitDeterminant) {
  const IronModel iron;
  const MagCalibrationResult r = calibrate_magnetometer(fields(full_swing(iron, 0.0, 1)));
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.calibration.soft_iron_inv.determinant(), 1.0, 1e-12);
  EXPECT_LT((r.calibration.hard_iron - iron.b).norm(), 1e-9);
  // The soft iron is known up to the overall scale: S^-1_est S = (B_est / B) I.
  const Mat3 P = r.calibration.soft_iron_inv * iron.S;
  EXPECT_LT((P - (r.field_strength / kB_uT) * Mat3::Identity()).norm(), 1e-10);
  EXPECT_NEAR(r.field_strength, kB_uT * std::cbrt(iron.S.determinant()), 1e-9);
}

TEST(MagnetometerCalibration, LevelSwingNeedsThePlanarFit) {
  // GIVEN a car turning full circles on level ground: every sample has the same vertical component
  const IronModel iron;
  std::vector<Vec3> m;
  std::vector<double> yaw;
  for (int k = 0; k < 72; ++k) {
    yaw.push_back(k * 5.0 * kDegToRad);
    m.push_back(iron.measure({0.0, 0.0, yaw.back()}));
  }
  // THEN the 3-D fit refuses it (a ring does not determine an ellipsoid)
  EXPECT_EQ(calibrate_magnetometer(m).status, MagCalStatus::kPoorCoverage);
  // AND the planar fit calibrates the horizontal field to the horizontal intensity.
  const double B_h = kB_uT * std::cos(kDip);
  const MagCalibrationResult r = calibrate_magnetometer_planar(m, {B_h});
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r.coverage, 0.5);
  // The constant vertical field, coupled through S_xz and S_yz, is part of the effective x/y offset.
  const Vec3 coupled = iron.S.col(2) * earth_field_n().z();
  EXPECT_NEAR(r.calibration.hard_iron.x(), iron.b.x() + coupled.x(), 1e-9);
  EXPECT_NEAR(r.calibration.hard_iron.y(), iron.b.y() + coupled.y(), 1e-9);
  EXPECT_EQ(r.calibration.hard_iron.z(), 0.0);
  EXPECT_EQ(r.calibration.soft_iron_inv(2, 2), 1.0);
  for (std::size_t k = 0; k < m.size(); ++k) {
    EXPECT_NEAR(wrap_pi(magnetic_heading_level_rad(r.calibration.apply(m[k])) - yaw[k]), 0.0, 1e-9) << k;
  }
}

TEST(MagnetometerCalibration, TooFewSamplesAndDegenerateInput) {
  std::vector<Vec3> few(10, Vec3(1.0, 2.0, 3.0));
  EXPECT_EQ(calibrate_magnetometer(few).status, MagCalStatus::kTooFewSamples);
  std::vector<Vec3> constant(100, Vec3(1.0, 2.0, 3.0));  // the sensor never moved
  EXPECT_EQ(calibrate_magnetometer(constant).status, MagCalStatus::kPoorCoverage);
}

TEST(MagneticAnomaly, FlagsMagnitudeAndInclinationSeparately) {
  const MagneticReference ref{kB_uT, kDip, 0.0};
  const Euler att{0.1, -0.05, 0.7};
  const LevelAttitude lvl{att.roll_rad, att.pitch_rad};
  const Mat3 C_n_b = dcm_from_euler(att).transpose();
  // Undisturbed.
  const MagAnomalyResult clean = check_magnetic_anomaly(C_n_b * earth_field_n(), lvl, ref);
  EXPECT_FALSE(clean.anomalous());
  ASSERT_TRUE(clean.inclination_rad.has_value());
  EXPECT_NEAR(*clean.inclination_rad, kDip, 1e-12);
  EXPECT_NEAR(clean.strength_error_rel, 0.0, 1e-12);
  // A steel bridge deck adds 15 uT downwards: both the magnitude and the dip move.
  const MagAnomalyResult bridge =
      check_magnetic_anomaly(C_n_b * (earth_field_n() + Vec3(0.0, 0.0, 15.0)), lvl, ref);
  EXPECT_TRUE(bridge.has(MagAnomaly::kStrength));
  EXPECT_TRUE(bridge.has(MagAnomaly::kInclination));
  // Same magnitude, dip 10 deg shallower: only the inclination check can see it.
  const double dip2 = kDip - 10.0 * kDegToRad;
  const Vec3 tilted_n = kB_uT * Vec3(std::cos(dip2), 0.0, std::sin(dip2));
  const MagAnomalyResult dip_only = check_magnetic_anomaly(C_n_b * tilted_n, lvl, ref);
  EXPECT_FALSE(dip_only.has(MagAnomaly::kStrength));
  EXPECT_TRUE(dip_only.has(MagAnomaly::kInclination));
  // Without attitude only the magnitude is checked.
  const MagAnomalyResult no_att = check_magnetic_anomaly(C_n_b * tilted_n * 1.2, std::nullopt, ref);
  EXPECT_TRUE(no_att.has(MagAnomaly::kStrength));
  EXPECT_FALSE(no_att.inclination_rad.has_value());
  EXPECT_NEAR(no_att.strength_error_rel, 0.2, 1e-12);
}

}  // namespace
}  // namespace navgw::nav
