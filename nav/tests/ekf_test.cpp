// The EKF on simulated data (ekf_drive.hpp): fine alignment at rest, a drive with GNSS then without,
// Monte-Carlo consistency (NEES), and fault injection (GNSS jump, wheel slip).
#include "navgw/nav/ekf.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Cholesky>

#include "ekf_drive.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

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

TEST(EkfAlignment, LevelledStartCorrelatesTiltWithTheAccelerometerBias) {
  // GIVEN a filter levelled from the specific force while heading east (C_b_n = yaw 90 deg), accelerometer
  // bias sigma 2e-3 m/s^2 and a level sigma of 5e-4 rad (more than the bias alone explains, 2e-4 rad)
  EkfConfig config;
  config.initial.accel_bias_mps2 = 2e-3;
  Ekf ekf(config);
  EkfInitialState init;
  init.nav.pos = {48.0 * kDegToRad, 11.0 * kDegToRad, 500.0};
  init.nav.C_b_n = dcm_from_euler({0.0, 0.0, 0.5 * kPi});
  init.sigma_level_rad = 5e-4;
  init.level_from_specific_force = true;
  ekf.initialize(init);
  const EkfMatrix& P = ekf.covariance();
  const double g = gravity_n(init.nav.pos).norm();
  const double pb = 2e-3 * 2e-3;
  // THEN, body x pointing east and body y south, the NED tilt errors follow the bias as levelling makes
  // them: dpsi_N = (C_b_n dba)_E / g = dba_x / g and dpsi_E = -(C_b_n dba)_N / g = dba_y / g
  EXPECT_NEAR(P(kAtt, kAccelBias), pb / g, 1e-15);
  EXPECT_NEAR(P(kAtt + 1, kAccelBias + 1), pb / g, 1e-15);
  EXPECT_NEAR(P(kAtt, kAccelBias + 1), 0.0, 1e-15);
  EXPECT_NEAR(P(kAtt + 1, kAccelBias), 0.0, 1e-15);
  EXPECT_NEAR(P(kAtt, kAccelBias + 2), 0.0, 1e-15);
  // AND the level variance stays the configured one, of which only the noise part is independent of the
  // bias: var(dpsi_N - dba_x / g) = sigma_level^2 - sigma_b^2 / g^2
  EXPECT_NEAR(P(kAtt, kAtt), 5e-4 * 5e-4, 1e-15);
  const double independent =
      P(kAtt, kAtt) - 2.0 * P(kAtt, kAccelBias) / g + P(kAccelBias, kAccelBias) / (g * g);
  EXPECT_NEAR(independent, 5e-4 * 5e-4 - pb / (g * g), 1e-15);
  // AND heading stays independent of the biases
  EXPECT_EQ(P(kAtt + 2, kAccelBias), 0.0);
  EXPECT_EQ(P(kAtt + 2, kAccelBias + 1), 0.0);
}

TEST(EkfAlignment, BaroBiasCalibratedAtTheInitialHeightSharesTheHeightError) {
  // GIVEN a filter started at a height of 3 m sigma (horizontal 10 m), its baro bias set from that height
  // (baro noise 0.5 m), and a second one with the bias as an independent prior of 3 m
  EkfConfig config;
  config.initial.position_m = 10.0;
  config.initial.baro_bias_m = 3.0;
  config.noise.baro_height_m = 0.5;
  EkfInitialState init;
  init.nav.pos = {48.0 * kDegToRad, 11.0 * kDegToRad, 500.0};
  init.baro_bias_m = 70.0;
  init.sigma_height_m = 3.0;
  init.baro_bias_from_height = true;
  Ekf ekf(config);
  ekf.initialize(init);
  EkfInitialState independent_init = init;
  independent_init.baro_bias_from_height = false;
  Ekf independent(config);
  independent.initialize(independent_init);
  // THEN the bias error is the height error plus the reading's noise: db = dr_D + n
  const EkfMatrix& P = ekf.covariance();
  const int kDown = kPos + 2;
  EXPECT_NEAR(P(kDown, kDown), 9.0, 1e-12);
  EXPECT_NEAR(P(kBaroBias, kBaroBias), 9.25, 1e-12);
  EXPECT_NEAR(P(kDown, kBaroBias), 9.0, 1e-12);
  EXPECT_NEAR(P(kPos, kPos), 100.0, 1e-12);
  EXPECT_EQ(P(kPos, kBaroBias), 0.0);
  // AND the baro reading it was calibrated with is predicted to its noise alone (H P H^T = 0.25 m^2)
  EkfJacobian<1> H;
  (void)baro_model(ekf.state(), &H);
  EXPECT_NEAR((H * P * H.transpose())(0, 0), 0.25, 1e-12);
  // WHEN each fuses one GNSS fix 2 m above the initial height (vertical sigma 3 m)
  const Geodetic fix{init.nav.pos.lat_rad, init.nav.pos.lon_rad, init.nav.pos.h_m + 2.0};
  ASSERT_EQ(ekf.update_gnss_position(fix, Vec3(10.0, 10.0, 3.0)).fused, 3U);
  ASSERT_EQ(independent.update_gnss_position(fix, Vec3(10.0, 10.0, 3.0)).fused, 3U);
  // THEN the correlated filter moves height and bias together, gain 9 / (9 + 9): the height up 1 m, the
  // bias down 1 m, so the baro reading is still explained, and the two variances fall alike
  EXPECT_NEAR(ekf.state().nav.pos.h_m - init.nav.pos.h_m, 1.0, 1e-9);
  EXPECT_NEAR(ekf.state().baro_bias_m - init.baro_bias_m, -1.0, 1e-9);
  EXPECT_NEAR(ekf.covariance()(kDown, kDown), 4.5, 1e-9);
  EXPECT_NEAR(ekf.covariance()(kBaroBias, kBaroBias), 4.75, 1e-9);
  // AND the independent one moves the height alone: its next baro reading would disagree by 1 m
  EXPECT_NEAR(independent.state().nav.pos.h_m - init.nav.pos.h_m, 1.0, 1e-9);
  EXPECT_EQ(independent.state().baro_bias_m, init.baro_bias_m);
}

TEST(EkfAlignment, ZeroRateNoiseBelowTheGyroWhiteNoiseKeepsTheCovariancePositive) {
  // GIVEN industrial process noise (ARW 0.1 deg/sqrt(h): 2.9e-4 rad/s per 10 ms output) and the default
  // ZARU noise of 2e-4 rad/s, below that white noise, which the ZARU shares with the attitude
  EkfConfig config;
  config.process = process_noise_from_imu(imu_grade_config(ImuGrade::kIndustrial), 3.0);
  ASSERT_LT(config.noise.zero_rate_radps, config.process.gyro_arw_rad_per_rts / std::sqrt(0.01));
  Ekf ekf(config);
  EkfInitialState init;
  init.nav.pos = {48.0 * kDegToRad, 11.0 * kDegToRad, 500.0};
  ekf.initialize(init);
  const Vec3 w_ie_b = omega_ie_n(init.nav.pos.lat_rad);  // level, heading north: C_b_n = I
  const Vec3 f_b = -gravity_n(init.nav.pos);
  // WHEN it sits at rest for 60 s with ZUPT and ZARU at every 100 Hz step
  for (int k = 1; k <= 6000; ++k) {
    const double t = 0.01 * k;
    (void)ekf.predict({t, 0.01, w_ie_b * 0.01, f_b * 0.01});
    (void)ekf.update_zero_velocity();
    (void)ekf.update_zero_rate();
  }
  // THEN no variance went non-positive (the correlation is limited to what R allows) and the gyro biases
  // are observed
  EXPECT_EQ(ekf.flags() & kEkfNumericalFaults, 0U);
  for (int i = 0; i < 3; ++i)
    EXPECT_LT(ekf.sigmas()(kGyroBias + i), 2.0 * kDegPerHour) << i;
}

TEST(EkfPropagation, CovarianceOverAccumulatedIntervalsMatchesPropagationPerIncrement) {
  // GIVEN consumer-grade filters fed the same 400 Hz increments of a car circling at 15 m/s and 0.3 rad/s:
  // `a` propagates its covariance every increment, `b` over 10 ms (four increments), and `c` like `b` but
  // receives the last three increments of the run as one 7.5 ms increment
  EkfConfig every;
  every.process = process_noise_from_imu(imu_grade_config(ImuGrade::kConsumer), 3.0);
  every.covariance_interval_s = 0.0;
  EkfConfig grouped = every;
  grouped.covariance_interval_s = 0.01;
  Ekf a(every), b(grouped), c(grouped);
  EkfInitialState init;
  init.nav.pos = {48.0 * kDegToRad, 11.0 * kDegToRad, 500.0};
  init.nav.v_eb_n_mps = Vec3(15.0, 0.0, 0.0);
  for (Ekf* f : {&a, &b, &c})
    f->initialize(init);
  const double dt = 0.0025, w = 0.3;
  // Constant body rate about z and the specific force of the turn (centripetal, to the right) against
  // gravity: all three integrate the same motion.
  const Vec3 omega_b(0.0, 0.0, w), f_b(0.0, 15.0 * w, -9.81);
  // WHEN they run 60 s plus 7.5 ms, less than an interval, and then fuse a baro height
  EkfMatrix P_b_at_60s;
  for (int k = 1; k <= 24003; ++k) {
    const ImuIncrement imu{k * dt, dt, omega_b * dt, f_b * dt};
    ASSERT_EQ(a.predict(imu), StepStatus::kOk);
    ASSERT_EQ(b.predict(imu), StepStatus::kOk);
    if (k <= 24000) {
      ASSERT_EQ(c.predict(imu), StepStatus::kOk);
    }
    if (k == 24000) P_b_at_60s = b.covariance();
  }
  ASSERT_EQ(c.predict({24003 * dt, 3 * dt, omega_b * 3 * dt, f_b * 3 * dt}), StepStatus::kOk);
  // (b's covariance is still that of 60 s: its three increments are pending; c's one was not)
  EXPECT_EQ(b.covariance(), P_b_at_60s);
  const double stale_gap = (P_b_at_60s - c.covariance()).norm() / c.covariance().norm();
  for (Ekf* f : {&a, &b, &c})
    (void)f->update_baro(init.nav.pos.h_m);
  // THEN b's update first propagated the pending 7.5 ms, exactly as c did at once ...
  const double b_vs_c = (b.covariance() - c.covariance()).norm() / c.covariance().norm();
  // ... and every sigma agrees with propagation at every increment to 0.5 % (the first-order Phi over
  // 10 ms against four of 2.5 ms)
  const EkfVector sa = a.sigmas(), sb = b.sigmas();
  double worst = 0.0;
  for (int i = 0; i < kStateCount; ++i)
    worst = std::max(worst, std::abs(sb(i) / sa(i) - 1.0));
  std::printf(
      "[figure] covariance over 10 ms intervals vs every 2.5 ms increment: worst sigma ratio %.2e; "
      "pending 7.5 ms propagated at the update: relative difference %.2e (%.2e before)\n",
      worst, b_vs_c, stale_gap);
  EXPECT_LT(b_vs_c, 1e-3 * stale_gap);
  EXPECT_LT(worst, 5e-3);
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

TEST(EkfDrive, ConsumerImuCalibratedForFiveMinutesHoldsTheGoalForFiveMoreWithoutGnss) {
  // GIVEN a consumer IMU with its full error model (0.5 % scale factors and cross-coupling, 0.1 deg/s per
  // g), 300 s of urban driving with GNSS, then 300 s without (seed 4: 2.0 % and 3.4 deg before the filter
  // modelled the unestimated IMU errors; nav_ekf_accuracy measures 20 seeds)
  DriveOptions o;
  o.grade = ImuGrade::kConsumer;
  o.seed = 4;
  o.drive_duration_s = 600.0;
  o.gnss_off_after_s = kRestS + 300.0;
  const DriveResult r = test::run_drive(o);
  print("consumer", r);
  // THEN the fusion issue's consumer goal holds: at most 1.5 % of the distance driven without GNSS, with
  // the heading within 3 deg, the baro height within 3 m, and the odometer scale inside its 3 sigma
  EXPECT_GT(r.distance_after_gnss_m, 2500.0);
  EXPECT_LT(r.max_horizontal_error_after_gnss_m, 0.015 * r.distance_after_gnss_m);
  EXPECT_LT(r.max_heading_error_after_gnss_rad, 3.0 * kDegToRad);
  EXPECT_LT(r.max_height_error_after_gnss_m, 3.0);
  EXPECT_LT(std::abs(r.odo_scale_estimate - r.odo_scale_truth), 3.0 * r.odo_scale_sigma);
  EXPECT_EQ(r.flags & kEkfNumericalFaults, 0U);
}

TEST(EkfConsistency, MonteCarloNeesInsideTheChiSquareBand) {
  // GIVEN 50 runs (seeds 100..149) of a drive whose sensor errors the filter models (matched_models: no
  // scale factors, cross-coupling or g-sensitivity, white GNSS, every measurement noise from the simulated
  // sensor), GNSS for the first 60 s of driving, then 100 s without (two stops, four turns, a hill)
  constexpr int kRuns = 50;
  DriveOptions o;
  o.matched_models = true;
  o.drive_duration_s = 160.0;
  o.gnss_off_after_s = kRestS + 60.0;
  o.bias_inflation = 1.0;
  // Evaluation times while driving: at a stop the simulated ZUPT is exact (no engine vibration), and an
  // exact measurement fused with any variance > 0 leaves the true velocity error below P.
  o.nees_times_s = {kRestS + 10.0,  kRestS + 30.0,  kRestS + 55.0,  kRestS + 65.0, kRestS + 90.0,
                    kRestS + 110.0, kRestS + 125.0, kRestS + 150.0, kRestS + 159.0};
  struct Block {
    const char* name;
    int first;
    int count;
  };
  // Navigation states, and the calibration states as blocks of their own: the odometer scale factor
  // (observed through GNSS, then fixed by nothing) and the gyro biases (observed at every stop by ZARU).
  const std::vector<Block> blocks{{"position, velocity, attitude", kPos, 9},
                                  {"odometer scale", kOdoScale, 1},
                                  {"gyro bias", kGyroBias, 3}};
  std::vector<std::vector<double>> mean(blocks.size(), std::vector<double>(o.nees_times_s.size(), 0.0));
  for (int run = 0; run < kRuns; ++run) {
    o.seed = 100 + static_cast<std::uint64_t>(run);
    const DriveResult r = test::run_drive(o);
    for (std::size_t k = 0; k < o.nees_times_s.size(); ++k) {
      ASSERT_GT(r.nees_speed_mps[k], 1.0) << "evaluation time " << o.nees_times_s[k] << " s is at a stop";
      for (std::size_t b = 0; b < blocks.size(); ++b)
        mean[b][k] +=
            test::nees(r.nees_error[k], r.nees_covariance[k], blocks[b].first, blocks[b].count) / kRuns;
    }
  }
  // THEN every block's mean NEES lies inside the two-sided 95 % band of its degrees of freedom at every
  // evaluation time, with GNSS and without
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const test::NeesBand band = test::nees_band_95(blocks[b].count, kRuns);
    for (std::size_t k = 0; k < o.nees_times_s.size(); ++k) {
      const bool aided = o.nees_times_s[k] < o.gnss_off_after_s;
      std::printf("%s, t = %.0f s (%s): mean NEES %.2f (band %.2f .. %.2f)\n", blocks[b].name,
                  o.nees_times_s[k], aided ? "GNSS" : "no GNSS", mean[b][k], band.lower, band.upper);
      EXPECT_GT(mean[b][k], band.lower) << blocks[b].name << " at " << o.nees_times_s[k] << " s";
      EXPECT_LT(mean[b][k], band.upper) << blocks[b].name << " at " << o.nees_times_s[k] << " s";
    }
  }
}

TEST(EkfDriveHarness, Ar1ConstantEstimateIsTheGeneralisedLeastSquaresEstimate) {
  // The estimate by hand: y = {1, 2, 4} with phi = 0.5 weighs the ends by 1 / 1.5 and the middle by
  // 0.5 / 1.5, (2/3 + 2/3 + 8/3) / (5/3) = 2.4; with phi = 0 (white) it is the mean
  EXPECT_NEAR(test::ar1_constant_estimate({1.0, 2.0, 4.0}, 0.5), 2.4, 1e-12);
  EXPECT_NEAR(test::ar1_constant_estimate({1.0, 2.0, 4.0}, 0.0), 7.0 / 3.0, 1e-12);  // white: the mean
  // GIVEN 40 samples 3 + e_i of an AR(1) error, phi = 0.9 (seed printed)
  const std::uint64_t seed = 5;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  SimRandom random(seed);
  constexpr int kN = 40;
  constexpr double kPhi = 0.9;
  std::vector<double> y(kN);
  double e = random.normal();
  for (int i = 0; i < kN; ++i) {
    y[static_cast<std::size_t>(i)] = 3.0 + e;
    e = kPhi * e + std::sqrt(1.0 - kPhi * kPhi) * random.normal();
  }
  // THEN it equals 1^T S^-1 y / 1^T S^-1 1 with the full covariance S_ij = phi^|i - j|
  Eigen::MatrixXd S(kN, kN);
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j)
      S(i, j) = std::pow(kPhi, std::abs(i - j));
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(kN);
  const Eigen::VectorXd yv = Eigen::Map<const Eigen::VectorXd>(y.data(), kN);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
  const double gls = ones.dot(ldlt.solve(yv)) / ones.dot(ldlt.solve(ones));
  EXPECT_NEAR(test::ar1_constant_estimate(y, kPhi), gls, 1e-9);
}

TEST(EkfConsistency, HeightNeesWithCorrelatedGnssInsideTheChiSquareBand) {
  // GIVEN 20 runs (seeds 300..319) with the simulator's full error models, among them GNSS heights with a
  // 2 m error correlated over 30 s, which the harness fuses as white with the equivalent sigma and from
  // whose first fix it starts, the baro bias calibrated at that height; GNSS for 150 s of driving, then
  // 60 s without
  constexpr int kRuns = 20;
  DriveOptions o;
  o.drive_duration_s = 210.0;
  o.gnss_off_after_s = kRestS + 150.0;
  o.nees_times_s = {kRestS + 30.0, kRestS + 90.0, kRestS + 145.0, kRestS + 205.0};
  std::vector<double> mean(o.nees_times_s.size(), 0.0);
  for (int run = 0; run < kRuns; ++run) {
    o.seed = 300 + static_cast<std::uint64_t>(run);
    const DriveResult r = test::run_drive(o);
    for (std::size_t k = 0; k < o.nees_times_s.size(); ++k)
      mean[k] += test::nees(r.nees_error[k], r.nees_covariance[k], kPos + 2, 1) / kRuns;
  }
  // THEN the height's mean NEES lies inside the two-sided 95 % band of 1 dof at every evaluation time
  // (1.74-1.83, above it, when the start took the height sigma of 1.5 m from the configuration and the
  // bias as an independent prior: the filter counted the starting fix twice)
  const test::NeesBand band = test::nees_band_95(1, kRuns);
  for (std::size_t k = 0; k < o.nees_times_s.size(); ++k) {
    std::printf("height, t = %.0f s: mean NEES %.2f (band %.2f .. %.2f)\n", o.nees_times_s[k], mean[k],
                band.lower, band.upper);
    EXPECT_GT(mean[k], band.lower) << "at " << o.nees_times_s[k] << " s";
    EXPECT_LT(mean[k], band.upper) << "at " << o.nees_times_s[k] << " s";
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

TEST(EkfConfig, InitialBiasSigmasAreTheGradesTurnOnBiasAndInstability) {
  // GIVEN the consumer grade: gyro turn-on 200 deg/h and instability 10 deg/h, accelerometer 1 mg and
  // 0.05 mg (sensor_sim.cpp)
  const ImuSensorConfig imu = imu_grade_config(ImuGrade::kConsumer);
  // WHEN the filter's initial sigmas are derived from it
  const EkfInitialSigma s = initial_sigma_from_imu(imu);
  // THEN the bias sigmas are the root sum of squares: sqrt(200^2 + 10^2) = 200.25 deg/h and
  // sqrt(1^2 + 0.05^2) = 1.0012492 mg
  EXPECT_NEAR(s.gyro_bias_radps, 200.2498 * kDegPerHour, 1e-4 * kDegPerHour);
  EXPECT_NEAR(s.accel_bias_mps2, 1.0012492e-3 * 9.80665, 1e-9);  // standard gravity per g
  // AND the sigmas that describe the installation keep their defaults
  const EkfInitialSigma defaults;
  EXPECT_EQ(s.position_m, defaults.position_m);
  EXPECT_EQ(s.level_rad, defaults.level_rad);
  EXPECT_EQ(s.odo_scale, defaults.odo_scale);
  EXPECT_EQ(s.mount_rad, defaults.mount_rad);
  EXPECT_EQ(s.baro_bias_m, defaults.baro_bias_m);
}
}  // namespace
}  // namespace navgw::nav
