// The EKF on simulated data (ekf_drive.hpp): fine alignment at rest, a drive with GNSS then without,
// Monte-Carlo consistency (NEES), and fault injection (GNSS jump, wheel slip).
#include "navgw/nav/ekf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "ekf_drive.hpp"

namespace navgw::nav {
namespace {

using namespace ekf;
using test::DriveOptions;
using test::DriveResult;

constexpr double kRestS = 40.0;  // the parked start of test_drive()
constexpr double kDegPerHour = kDegToRad / 3600.0;

TEST(EkfAlignment, StationaryAlignmentLevelsToTheAccelBiasLimitAndObservesGyroBias) {
  // GIVEN an industrial IMU parked for 120 s (seed printed), heading from configuration 1.1 deg off
  const std::uint64_t seed = 7;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const test::RestResult r = test::run_at_rest(ImuGrade::kIndustrial, seed, 120.0, 0.02);
  const Euler est = euler_from_dcm(r.state.nav.C_b_n);
  const Euler truth = euler_from_dcm(r.truth.nav.C_b_n);
  // THEN roll and pitch agree with the truth to the levelling limit: a horizontal accelerometer bias b
  // tilts the solution by b / g, which the filter cannot separate at rest.
  const double g = 9.81;
  const Vec3 ba = r.truth.accel_bias_mps2;
  EXPECT_NEAR(est.roll_rad - truth.roll_rad, -ba.y() / g, 2e-4);
  EXPECT_NEAR(est.pitch_rad - truth.pitch_rad, ba.x() / g, 2e-4);
  // AND the gyro bias is observed (ZARU): residual error within 3 sigma on every axis, and the sigma
  // has shrunk by more than 10 from its initial 25 deg/h
  const Vec3 bias_error = r.state.gyro_bias_radps - r.truth.gyro_bias_radps;
  std::printf("gyro bias error [deg/h] %.3f %.3f %.3f, sigma %.3f %.3f %.3f\n", bias_error.x() / kDegPerHour,
              bias_error.y() / kDegPerHour, bias_error.z() / kDegPerHour, r.sigma(kGyroBias) / kDegPerHour,
              r.sigma(kGyroBias + 1) / kDegPerHour, r.sigma(kGyroBias + 2) / kDegPerHour);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(bias_error(i)), 3.0 * r.sigma(kGyroBias + i)) << i;
    EXPECT_LT(r.sigma(kGyroBias + i), 2.5 * kDegPerHour) << i;
  }
  // AND the velocity stays at zero
  EXPECT_LT(r.state.nav.v_eb_n_mps.norm(), 0.01);
}

void print(const char* name, const DriveResult& r) {
  std::printf(
      "%s: after GNSS %.0f m, max horizontal error %.2f m (%.3f %%), with GNSS %.2f m; final heading error "
      "%.3f deg, height error %.2f m, sigma_h %.2f m; odo scale %.4f (truth %.4f, sigma %.4f); gyro bias z "
      "error %.2f deg/h (sigma %.2f)\n",
      name, r.distance_after_gnss_m, r.max_horizontal_error_after_gnss_m,
      100.0 * r.max_horizontal_error_after_gnss_m / std::max(r.distance_after_gnss_m, 1.0),
      r.max_horizontal_error_with_gnss_m, r.final_heading_error_rad * kRadToDeg, r.final_height_error_m,
      r.final_horizontal_sigma_m, r.odo_scale_estimate, r.odo_scale_truth, r.odo_scale_sigma,
      (r.gyro_bias_estimate_radps.z() - r.gyro_bias_truth_radps.z()) / kDegPerHour,
      r.gyro_bias_sigma_radps.z() / kDegPerHour);
}

TEST(EkfDrive, GnssThenDeadReckoningStaysBoundedAndCalibrates) {
  // GIVEN an industrial IMU, wheels, baro; GNSS for the first 150 s of driving, then 150 s without
  DriveOptions o;
  o.seed = 11;
  o.drive_duration_s = 300.0;
  o.gnss_off_after_s = kRestS + 150.0;
  const DriveResult r = test::run_drive(o);
  print("industrial", r);
  std::printf("flags %u, gnss pos rejected %u\n", r.flags,
              r.health[sensor_index(EkfSensor::kGnssPosition)].rejected);
  // THEN the odometer scale factor and the vertical gyro bias have been estimated
  EXPECT_NEAR(r.odo_scale_estimate, r.odo_scale_truth, 1e-3);
  EXPECT_LT(r.odo_scale_sigma, 1e-3);
  EXPECT_LT(std::abs(r.gyro_bias_estimate_radps.z() - r.gyro_bias_truth_radps.z()),
            3.0 * r.gyro_bias_sigma_radps.z());
  EXPECT_LT(r.gyro_bias_sigma_radps.z(), 5.0 * kDegPerHour);
  // AND without GNSS the horizontal error stays below 0.5 % of the distance, heading within 0.5 deg,
  // height (baro) within 2 m
  EXPECT_GT(r.distance_after_gnss_m, 1000.0);
  EXPECT_LT(r.max_horizontal_error_after_gnss_m, 0.005 * r.distance_after_gnss_m);
  EXPECT_LT(std::abs(r.final_heading_error_rad), 0.5 * kDegToRad);
  EXPECT_LT(std::abs(r.final_height_error_m), 2.0);
  EXPECT_LT(r.max_horizontal_error_with_gnss_m, 3.0);
  // AND the filter knows: the error is inside its 3-sigma, no numerical fault
  EXPECT_LT(r.final_horizontal_error_m, 3.0 * r.final_horizontal_sigma_m);
  EXPECT_EQ(r.flags & kEkfNumericalFaults, 0U);
}

TEST(EkfConsistency, MonteCarloNeesInsideTheChiSquareBand) {
  // GIVEN 20 runs (seeds 100..119) of a drive whose sensor errors the filter models (matched_models), GNSS
  // for 60 s of driving then off
  constexpr int kRuns = 20;
  DriveOptions o;
  o.matched_models = true;
  o.drive_duration_s = 120.0;
  o.gnss_off_after_s = kRestS + 60.0;
  o.bias_inflation = 1.0;
  o.nees_times_s = {kRestS + 5.0, kRestS + 30.0, kRestS + 59.0, kRestS + 90.0, kRestS + 119.0};
  std::vector<double> mean(o.nees_times_s.size(), 0.0);
  for (int run = 0; run < kRuns; ++run) {
    o.seed = 100 + static_cast<std::uint64_t>(run);
    const DriveResult r = test::run_drive(o);
    for (std::size_t k = 0; k < mean.size(); ++k)
      mean[k] += r.nees[k] / kRuns;
  }
  // THEN the mean NEES of position, velocity and attitude (9 states) lies in the 95 % band while GNSS aids
  // the filter; without GNSS the filter is conservative (NEES ~6, below the band: the random-walk bias
  // model grows the heading variance faster than the simulated biases drift) but never overconfident.
  const test::NeesBand band = test::nees_band_95(9, kRuns);
  for (std::size_t k = 0; k < mean.size(); ++k) {
    const bool aided = o.nees_times_s[k] < o.gnss_off_after_s;
    std::printf("t = %.0f s (%s): mean NEES %.2f (band %.2f .. %.2f)\n", o.nees_times_s[k],
                aided ? "GNSS" : "no GNSS", mean[k], band.lower, band.upper);
    if (aided) {
      EXPECT_GT(mean[k], band.lower) << k;
    }
    EXPECT_LT(mean[k], band.upper) << k;
  }
}

TEST(EkfFaults, GnssJumpIsRejectedByTheGateAndCounted) {
  // GIVEN a drive with GNSS whose position jumps 30 m east for 0.5 s (5 fixes)
  DriveOptions o;
  o.seed = 21;
  o.matched_models = true;  // white GNSS errors: the filter fuses them at their reported accuracy
  o.drive_duration_s = 120.0;
  o.gnss_jumps = {{kRestS + 70.0, 0.5, Vec3(0.0, 30.0, 0.0)}};
  const DriveResult r = test::run_drive(o);
  const SensorHealth& h = r.health[sensor_index(EkfSensor::kGnssPosition)];
  // THEN the five east components are rejected, no reset, and the solution does not follow the jump
  EXPECT_GE(h.rejected, 5U);
  EXPECT_LE(h.rejected, 7U);
  EXPECT_EQ(h.resets, 0U);
  EXPECT_LT(r.max_horizontal_error_with_gnss_m, 3.0);
}

TEST(EkfFaults, PersistentGnssOffsetResetsThePositionAfterTenRejects) {
  // GIVEN a GNSS position that moves by 30 m for good (a re-acquired fix on another solution)
  DriveOptions o;
  o.seed = 22;
  o.matched_models = true;
  o.drive_duration_s = 100.0;
  o.gnss_jumps = {{kRestS + 60.0, 1e9, Vec3(30.0, 0.0, 0.0)}};
  const DriveResult r = test::run_drive(o);
  const SensorHealth& h = r.health[sensor_index(EkfSensor::kGnssPosition)];
  // THEN after 10 consecutive rejected epochs the position is reset to GNSS, which is then accepted
  EXPECT_EQ(h.resets, 1U);
  EXPECT_EQ(h.consecutive_rejects, 0U);
  EXPECT_NEAR(r.final_horizontal_error_m, 30.0, 3.0);
}

TEST(EkfFaults, WheelSlipSpikeOnTheOdometerIsRejected) {
  // GIVEN both rear wheels spinning 30 % fast for 1 s while GNSS is off, and the odometer speed fused
  // regardless of the odometer's own slip flags, so that only the filter's gate protects it
  DriveOptions o;
  o.seed = 23;
  o.drive_duration_s = 110.0;
  o.gnss_off_after_s = kRestS + 50.0;
  o.trust_odometer_flags = false;
  o.slip_events = {{WheelPosition::kRearLeft, kRestS + 60.0, 1.0, 0.3},
                   {WheelPosition::kRearRight, kRestS + 60.0, 1.0, 0.3}};
  const DriveResult slipping = test::run_drive(o);
  o.slip_events.clear();
  const DriveResult clean = test::run_drive(o);
  const SensorHealth& h = slipping.health[sensor_index(EkfSensor::kOdometer)];
  // THEN the slipping samples (50 Hz for 1 s) are rejected and the error stays that of the clean run
  EXPECT_GE(h.rejected, 40U);
  EXPECT_EQ(clean.health[sensor_index(EkfSensor::kOdometer)].rejected, 0U);
  EXPECT_LT(slipping.max_horizontal_error_after_gnss_m, clean.max_horizontal_error_after_gnss_m + 0.5);
}
}  // namespace
}  // namespace navgw::nav
