#include "navgw/nav/heading.hpp"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "gaussian_rng.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {
namespace {

// Earth field in NED for intensity B, inclination I (down +) and declination D (east +).
Vec3 field_n(double B, double inclination_rad, double declination_rad) {
  return B * Vec3(std::cos(inclination_rad) * std::cos(declination_rad),
                  std::cos(inclination_rad) * std::sin(declination_rad), std::sin(inclination_rad));
}

// What a body with the given attitude measures: m_b = C_n_b m_n.
Vec3 field_b(const Vec3& m_n, const Euler& att) {
  return dcm_from_euler(att).transpose() * m_n;
}

TEST(Heading, LevelHeadingIsAtan2OfMinusYAndX) {
  const Vec3 m_n = field_n(48.0, 65.0 * kDegToRad, 0.0);
  for (const double yaw_deg : {0.0, 30.0, 90.0, 135.0, 179.9, -179.9, -90.0, -45.0}) {
    const Vec3 m_b = field_b(m_n, {0.0, 0.0, yaw_deg * kDegToRad});
    EXPECT_NEAR(wrap_pi(magnetic_heading_level_rad(m_b) - yaw_deg * kDegToRad), 0.0, 1e-12) << yaw_deg;
  }
}

TEST(Heading, TiltCompensationIsExactAtNonZeroRollAndPitch) {
  // GIVEN a steep dip (65 deg) where tilt errors are large
  const Vec3 m_n = field_n(48.0, 65.0 * kDegToRad, 0.0);
  for (const double roll_deg : {-25.0, 0.0, 12.0, 30.0}) {
    for (const double pitch_deg : {-20.0, 5.0, 15.0}) {
      for (const double yaw_deg : {-150.0, -10.0, 60.0, 170.0}) {
        const Euler att{roll_deg * kDegToRad, pitch_deg * kDegToRad, yaw_deg * kDegToRad};
        const Vec3 m_b = field_b(m_n, att);
        // THEN the tilt-compensated heading is the yaw
        EXPECT_NEAR(wrap_pi(magnetic_heading_rad(m_b, att.roll_rad, att.pitch_rad) - att.yaw_rad), 0.0, 1e-12)
            << roll_deg << " " << pitch_deg << " " << yaw_deg;
        // and the levelled field is the NED field rotated by the heading only.
        const Vec3 m_h = level_magnetic_field(m_b, att.roll_rad, att.pitch_rad);
        EXPECT_NEAR(m_h.z(), m_n.z(), 1e-12);
      }
    }
  }
  // The uncompensated formula is far off at 12 deg roll: tilt matters at high dip.
  const Euler att{12.0 * kDegToRad, 0.0, 60.0 * kDegToRad};
  EXPECT_GT(std::abs(wrap_pi(magnetic_heading_level_rad(field_b(m_n, att)) - att.yaw_rad)), 20.0 * kDegToRad);
}

TEST(Heading, DeclinationAddsAndWraps) {
  EXPECT_NEAR(true_heading_rad(10.0 * kDegToRad, 3.0 * kDegToRad), 13.0 * kDegToRad, 1e-15);
  EXPECT_NEAR(true_heading_rad(179.0 * kDegToRad, 3.0 * kDegToRad), -178.0 * kDegToRad, 1e-12);
  // A field with declination D read at true heading psi gives magnetic heading psi - D.
  const double D = -7.5 * kDegToRad;
  const Vec3 m_b = field_b(field_n(50.0, 1.0, D), {0.1, -0.05, 1.2});
  EXPECT_NEAR(true_heading_rad(magnetic_heading_rad(m_b, 0.1, -0.05), D), 1.2, 1e-12);
}

TEST(Heading, WeightIsSigmaGyroTauOverSigmaMagClamped) {
  const GyroMagHeadingConfig c{0.01, 0.05};
  EXPECT_DOUBLE_EQ(gyro_mag_weight(c, 0.01), 0.01 * 0.01 / 0.05);
  EXPECT_DOUBLE_EQ(gyro_mag_weight(c, 10.0), 1.0);
  EXPECT_DOUBLE_EQ(gyro_mag_weight(c, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(gyro_mag_weight({0.01, 0.0}, 0.01), 1.0);
}

TEST(Heading, FilterBlendsAcrossTheDateLineOfHeadings) {
  // Heading 179 deg, magnetometer says -179 deg: the blend must move through 180, not through 0.
  GyroMagHeadingFilter f({1.0, 1.0}, 0.0, 179.0 * kDegToRad);
  const double psi = f.step(0.5, 0.0, -179.0 * kDegToRad);  // W = 0.5
  EXPECT_NEAR(std::abs(psi), kPi, 1e-12);
  EXPECT_DOUBLE_EQ(f.last_weight(), 0.5);
}

TEST(Heading, FilterNoiseMatchesItsSteadyStateVariance) {
  // GIVEN white gyro-rate noise sigma_g and magnetic heading noise sigma_m at a fixed step tau, the error
  // e_k = (1 - W)(e_{k-1} + n_g tau) + W n_m has the steady-state variance
  //   var = ((1 - W)^2 sigma_g^2 tau^2 + W^2 sigma_m^2) / (1 - (1 - W)^2).
  const GyroMagHeadingConfig c{0.02, 0.05};
  const double tau = 0.02;
  const double W = gyro_mag_weight(c, tau);
  const double expected_var = ((1 - W) * (1 - W) * c.sigma_gyro_radps * c.sigma_gyro_radps * tau * tau +
                               W * W * c.sigma_mag_rad * c.sigma_mag_rad) /
                              (1.0 - (1 - W) * (1 - W));
  constexpr std::uint64_t kSeed = 20240401;
  std::printf("[seed] FilterNoiseMatchesItsSteadyStateVariance seed=%llu\n",
              static_cast<unsigned long long>(kSeed));
  testing::GaussianRng rng(kSeed);
  const double true_rate = 0.1;  // rad/s, a steady turn
  GyroMagHeadingFilter f(c, 0.0, 0.0);
  double sum_sq = 0.0;
  int n = 0;
  const int kSteps = 1000000;
  for (int k = 1; k <= kSteps; ++k) {
    const double t = k * tau;
    const double truth = wrap_pi(true_rate * t);
    const double gyro = true_rate + c.sigma_gyro_radps * rng();
    const double mag = wrap_pi(truth + c.sigma_mag_rad * rng());
    const double psi = f.step(t, gyro, mag);
    if (k > 20000) {  // after ~20 time constants (1 / W = 125 steps)
      const double e = wrap_pi(psi - truth);
      sum_sq += e * e;
      ++n;
    }
  }
  const double var = sum_sq / n;
  std::printf("[figure] gyro-smoothed heading: std %.5f rad (expected %.5f), magnetometer alone %.3f rad\n",
              std::sqrt(var), std::sqrt(expected_var), c.sigma_mag_rad);
  EXPECT_NEAR(var / expected_var, 1.0, 0.10);        // ~4000 independent samples: 2.2 % standard error
  EXPECT_LT(std::sqrt(var), 0.2 * c.sigma_mag_rad);  // the point of the filter
}

TEST(Heading, FilterBoundsAGyroBias) {
  // A gyro bias b gives the steady error e = (1 - W) b tau / W instead of an unbounded b t.
  const GyroMagHeadingConfig c{0.01, 0.05};
  const double tau = 0.01;
  const double b = 0.002;  // rad/s, 412 deg/h
  const double W = gyro_mag_weight(c, tau);
  GyroMagHeadingFilter f(c, 0.0, 0.0);
  double psi = 0.0;
  for (int k = 1; k <= 20000; ++k)
    psi = f.step(k * tau, b, 0.0);
  EXPECT_NEAR(psi, (1 - W) * b * tau / W, 1e-9);
}

TEST(Heading, FilterWithoutMeasurementsFollowsTheGyroAndIgnoresStaleTime) {
  GyroMagHeadingFilter f({0.01, 0.05}, 1.0, 0.2);
  EXPECT_NEAR(f.step(2.0, 0.1, std::nullopt), 0.3, 1e-15);
  EXPECT_EQ(f.last_weight(), 0.0);
  EXPECT_NEAR(f.step(2.0, 5.0, 1.0), 0.3, 1e-15);  // same time: unchanged
  EXPECT_DOUBLE_EQ(f.t_s(), 2.0);
}

}  // namespace
}  // namespace navgw::nav
