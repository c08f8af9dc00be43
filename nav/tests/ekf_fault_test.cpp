// Fault injection on simulated drives through the EKF (ekf_drive.hpp): wheel-speed dropout, IMU saturation
// (a shock beyond the sensor's range), a barometric step, a magnetic disturbance; each with the flags and
// counters it must raise and a bound on the error it may cause. Wheel slip and GNSS jumps: ekf_test.cpp.
// Plus the unit checks of what the scenarios rely on: the simulator's shock and the filter's clipping
// detection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "ekf_drive.hpp"
#include "navgw/nav/ekf.hpp"
#include "navgw/sim/sensor_sim.hpp"

namespace navgw::nav {
namespace {

using namespace ekf;
using test::DriveOptions;
using test::DriveResult;
using test::DriveSample;

constexpr double kRestS = 40.0;  // the parked start of test_drive()
constexpr double kG = 9.80665;

const SensorHealth& health(const DriveResult& r, EkfSensor s) {
  return r.health[sensor_index(s)];
}

// Largest |error| of the 1 Hz samples inside [t0, t1].
template <typename F>
double max_in(const DriveResult& r, double t0_s, double t1_s, F error) {
  double m = 0.0;
  for (const DriveSample& s : r.faults.samples) {
    if (s.t_s >= t0_s && s.t_s <= t1_s) m = std::max(m, std::abs(error(s)));
  }
  return m;
}
double max_horizontal(const DriveResult& r, double t0_s, double t1_s) {
  return max_in(r, t0_s, t1_s, [](const DriveSample& s) { return s.horizontal_error_m; });
}
double max_height(const DriveResult& r, double t0_s, double t1_s) {
  return max_in(r, t0_s, t1_s, [](const DriveSample& s) { return s.height_error_m; });
}
double max_heading_deg(const DriveResult& r, double t0_s, double t1_s) {
  return max_in(r, t0_s, t1_s, [](const DriveSample& s) { return s.heading_error_rad; }) * kRadToDeg;
}
const DriveSample& sample_at(const DriveResult& r, double t_s) {
  const auto it = std::find_if(r.faults.samples.begin(), r.faults.samples.end(),
                               [t_s](const DriveSample& s) { return std::abs(s.t_s - t_s) < 1e-6; });
  EXPECT_NE(it, r.faults.samples.end()) << t_s;
  return it == r.faults.samples.end() ? r.faults.samples.back() : *it;
}

// An industrial IMU on the test drive with GNSS for the first 30 s of driving, 1 Hz samples.
DriveOptions fault_drive(std::uint64_t seed, double drive_s) {
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  DriveOptions o;
  o.seed = seed;
  o.drive_duration_s = drive_s;
  o.gnss_off_after_s = kRestS + 30.0;
  o.faults.sample_period_s = 1.0;
  return o;
}

void print_errors(const char* name, const DriveResult& r, double t0_s, double t1_s) {
  std::printf("%s, %.0f..%.0f s: max horizontal %.3f m, height %.3f m, heading %.3f deg\n", name, t0_s, t1_s,
              max_horizontal(r, t0_s, t1_s), max_height(r, t0_s, t1_s), max_heading_deg(r, t0_s, t1_s));
}

// ---- The simulator's shock ---------------------------------------------------------------------------

TEST(ImuShock, AddsTheTripletToThreeAlignedOutputsAndIntegratesToZero) {
  // GIVEN an error-free IMU at 100 Hz and a shock of three output periods aligned to the outputs
  ImuSensorConfig c;
  ImuShockEvent shock;
  shock.start_s = 1.0;
  shock.duration_s = 0.03;
  shock.peak_omega_ib_b_radps = Vec3(2.0, 0.0, -1.0);
  shock.peak_f_ib_b_mps2 = Vec3(0.0, 0.0, -100.0);
  c.shocks = {shock};
  ImuSensor imu(c, 1);
  // WHEN the level vehicle at rest is measured over 0.95..1.05 s
  Vec3 sum_f = Vec3::Zero();
  std::vector<double> f_z;
  for (int k = 96; k <= 105; ++k) {
    const ImuSample ideal{k * 0.01, Vec3::Zero(), Vec3(0.0, 0.0, -kG)};
    const ImuMeasurement m = imu.measure(ideal, 0.01);
    f_z.push_back(m.f_ib_b_mps2.z() + kG);
    sum_f += m.f_ib_b_mps2 - ideal.f_ib_b_mps2;
  }
  // THEN the outputs ending at 1.01, 1.02, 1.03 s carry +peak/2, -peak, +peak/2 and the others nothing
  const std::vector<double> expected{0, 0, 0, 0, 0, -50.0, 100.0, -50.0, 0, 0};
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_NEAR(f_z[i], expected[i], 1e-9) << i;
  // AND the velocity change over the shock is zero
  EXPECT_LT(sum_f.norm(), 1e-9);
}

TEST(ImuShock, BeyondTheRangeIsClippedAndFlagged) {
  // GIVEN an accelerometer with an 8 g range and a shock whose middle third reaches 12 g down
  ImuSensorConfig c;
  c.accel.range = 8.0 * kG;
  c.shocks = {{0.0, 0.03, Vec3::Zero(), Vec3(0.0, 0.0, -12.0 * kG)}};
  ImuSensor imu(c, 1);
  std::vector<ImuMeasurement> m;
  for (int k = 1; k <= 3; ++k)
    m.push_back(imu.measure({k * 0.01, Vec3::Zero(), Vec3::Zero()}, 0.01));
  // THEN only the middle output is clipped, at the range
  EXPECT_FALSE(m[0].saturated);
  EXPECT_TRUE(m[1].saturated);
  EXPECT_DOUBLE_EQ(m[1].f_ib_b_mps2.z(), 8.0 * kG);
  EXPECT_FALSE(m[2].saturated);
}

// ---- The filter's clipping detection --------------------------------------------------------------------

struct ClipFixture {
  Ekf ekf;
  explicit ClipFixture(const EkfConfig& c) : ekf(c) {
    EkfInitialState init;
    init.nav.pos = {0.8, 0.2, 300.0};
    ekf.initialize(init);
  }
  // One 10 ms increment of a level IMU at rest with `f_z` and `omega_x`.
  StepStatus step(double t_s, double omega_x_radps, double f_z_mps2) {
    return ekf.predict({t_s, 0.01, Vec3(omega_x_radps, 0.0, 0.0) * 0.01, Vec3(0.0, 0.0, f_z_mps2) * 0.01});
  }
};

EkfConfig ranged_config() {
  EkfConfig c;
  c.imu_range.gyro_radps = 2.0;
  c.imu_range.accel_mps2 = 80.0;
  return c;
}

TEST(EkfImuClipping, AnAxisAtItsRangeIsCountedFlaggedAndInflatesThatAxisOnly) {
  // GIVEN a filter told the IMU's range (2 rad/s, 80 m/s^2), and one that is not
  ClipFixture ranged(ranged_config());
  ClipFixture unranged{EkfConfig{}};
  // WHEN one increment reads -80 m/s^2 on z (at the range) after a normal one
  for (ClipFixture* f : {&ranged, &unranged}) {
    ASSERT_EQ(f->step(0.01, 0.0, -kG), StepStatus::kOk);
  }
  const EkfMatrix P_before = ranged.ekf.covariance();
  ASSERT_EQ(ranged.step(0.02, 0.0, -80.0), StepStatus::kOk);
  ASSERT_EQ(unranged.step(0.02, 0.0, -80.0), StepStatus::kOk);
  // THEN the ranged filter counts and flags it, the other does not
  EXPECT_EQ(ranged.ekf.clipped_imu_increments(), 1U);
  EXPECT_TRUE(ranged.ekf.has(EkfFlag::kImuClipped));
  EXPECT_EQ(unranged.ekf.clipped_imu_increments(), 0U);
  EXPECT_FALSE(unranged.ekf.has(EkfFlag::kImuClipped));
  // AND the down velocity variance (body z is down, level) grows by (range dt)^2 = 0.64 (m/s)^2 more than
  // without the range, the horizontal ones and the attitude only by the ordinary process noise
  const EkfMatrix& Pr = ranged.ekf.covariance();
  const EkfMatrix& Pu = unranged.ekf.covariance();
  EXPECT_NEAR(Pr(kVel + 2, kVel + 2) - Pu(kVel + 2, kVel + 2), 0.64, 1e-9);
  EXPECT_NEAR(Pr(kVel, kVel), Pu(kVel, kVel), 1e-12);
  EXPECT_NEAR(Pr(kAtt, kAtt), Pu(kAtt, kAtt), 1e-15);
  EXPECT_GT(Pr(kVel + 2, kVel + 2), P_before(kVel + 2, kVel + 2) + 0.6);
}

TEST(EkfImuClipping, TheGyroRangeInflatesTheAttitudeAndTheFlagClearsAfterTheHoldTime) {
  ClipFixture f(ranged_config());
  ClipFixture unranged{EkfConfig{}};
  // GIVEN a roll rate at 0.9995 of the range for one increment (a quantized clipped output)
  ASSERT_EQ(f.step(0.01, 0.9995 * 2.0, -kG), StepStatus::kOk);
  ASSERT_EQ(unranged.step(0.01, 0.9995 * 2.0, -kG), StepStatus::kOk);
  // THEN the north (roll axis, heading 0) attitude variance grows by (2 rad/s * 0.01 s)^2
  EXPECT_EQ(f.ekf.clipped_imu_increments(), 1U);
  EXPECT_NEAR(f.ekf.covariance()(kAtt, kAtt) - unranged.ekf.covariance()(kAtt, kAtt), 4e-4, 1e-7);
  // AND 0.99 of the range is not clipped
  ASSERT_EQ(f.step(0.02, 0.99 * 2.0, -kG), StepStatus::kOk);
  EXPECT_EQ(f.ekf.clipped_imu_increments(), 1U);
  // AND the flag holds for flag_hold_s (1 s) after the clipped increment, then clears
  double t = 0.02;
  while (t < 1.0) {
    t += 0.01;
    ASSERT_EQ(f.step(t, 0.0, -kG), StepStatus::kOk);
  }
  EXPECT_TRUE(f.ekf.has(EkfFlag::kImuClipped));
  for (int k = 0; k < 3; ++k) {
    t += 0.01;
    ASSERT_EQ(f.step(t, 0.0, -kG), StepStatus::kOk);
  }
  EXPECT_FALSE(f.ekf.has(EkfFlag::kImuClipped));
}

TEST(EkfImuClipping, TheConstraintsAreHeldOffBrieflyAfterAClippedIncrement) {
  // GIVEN a filter that has just seen a clipped vertical increment (a shock)
  ClipFixture f(ranged_config());
  ASSERT_EQ(f.step(0.01, 0.0, -80.0), StepStatus::kOk);
  // WHEN the odometer and constraints arrive within constraint_holdoff_s (0.2 s) of it
  double t = 0.01;
  for (int k = 0; k < 19; ++k) {
    t += 0.01;
    ASSERT_EQ(f.step(t, 0.0, -kG), StepStatus::kOk);
    const UpdateResult r = f.ekf.update_odometer(0.0, true);
    // THEN nothing is fused: the body bounces on its suspension, the constraints do not hold
    EXPECT_EQ(r.fused, 0U) << t;
    EXPECT_EQ(r.rejected, 0U) << t;
  }
  // AND afterwards speed and both constraints are fused again
  for (int k = 0; k < 2; ++k) {
    t += 0.01;
    ASSERT_EQ(f.step(t, 0.0, -kG), StepStatus::kOk);
  }
  EXPECT_EQ(f.ekf.update_odometer(0.0, true).fused, 3U);
}

// ---- Scenarios ------------------------------------------------------------------------------------------

// Scalar updates of `sensor` accepted between the 1 Hz samples at t0 and t1.
std::uint32_t accepted_between(const DriveResult& r, EkfSensor sensor, double t0_s, double t1_s) {
  return sample_at(r, t1_s).health[sensor_index(sensor)].accepted -
         sample_at(r, t0_s).health[sensor_index(sensor)].accepted;
}

TEST(EkfFaults, WheelSpeedDropoutCoastsOnTheInsAndConstraintsAndRecovers) {
  // GIVEN no wheel frames for 8 s at 60 km/h into a left turn, GNSS off
  DriveOptions o = fault_drive(31, 70.0);
  const DriveResult clean = test::run_drive(o);
  const test::TimeWindow dropout{kRestS + 48.0, 8.0};
  o.faults.wheel_dropouts = {dropout};
  const DriveResult r = test::run_drive(o);
  const double t0 = dropout.start_s, t1 = t0 + dropout.duration_s, t_end = kRestS + 70.0;
  print_errors("clean", clean, t0, t_end);
  print_errors("dropout", r, t0, t_end);
  const auto odo = [](const DriveResult& d, double a, double b) {
    return accepted_between(d, EkfSensor::kOdometer, a, b);
  };
  const auto nhc = [](const DriveResult& d, double a, double b) {
    return accepted_between(d, EkfSensor::kNonHolonomic, a, b);
  };
  std::printf("odometer accepted during %u (clean %u), after %u (clean %u); nhc during %u (clean %u)\n",
              odo(r, t0, t1 - 1.0), odo(clean, t0, t1 - 1.0), odo(r, t1, t_end), odo(clean, t1, t_end),
              nhc(r, t0, t1), nhc(clean, t0, t1));
  // THEN no odometer speed is fused during the dropout (the sample at t1 already counts the first frame
  // after it, so check up to t1 - 1 s), but the constraints are, at the wheel rate (2 x 50 Hz)
  EXPECT_EQ(odo(r, t0, t1 - 1.0), 0U);
  EXPECT_GT(odo(clean, t0, t1 - 1.0), 200U);
  EXPECT_EQ(nhc(r, t0, t1 - 1.0), 700U);
  EXPECT_EQ(nhc(r, t0, t1), nhc(clean, t0, t1));
  // AND afterwards the odometer is fused again as in the clean run, without a single rejection
  EXPECT_NEAR(odo(r, t1, t_end), odo(clean, t1, t_end), 10.0);
  EXPECT_EQ(health(r, EkfSensor::kOdometer).rejected, 0U);
  // AND the coasting error stays bounded
  EXPECT_LT(max_horizontal(r, t0, t_end), max_horizontal(clean, t0, t_end) + 1.0);
  EXPECT_LT(std::abs(r.final_horizontal_error_m - clean.final_horizontal_error_m), 0.5);
  // AND the filter knows it: at the end of the dropout the error is inside its 3-sigma
  const DriveSample& end = sample_at(r, t1);
  const double sigma_h = std::hypot(end.sigma(kPos), end.sigma(kPos + 1));
  std::printf("end of dropout: horizontal error %.3f m, sigma %.3f m\n", end.horizontal_error_m, sigma_h);
  EXPECT_LT(end.horizontal_error_m, 3.0 * sigma_h);
}

TEST(EkfFaults, ImuSaturationIsDetectedAndItsErrorAbsorbedByTheConstraints) {
  // GIVEN a pothole at 60 km/h: a 30 ms shock of 12 g down and 240 deg/s roll at its peak, beyond the
  // industrial IMU's 8 g and 125 deg/s
  DriveOptions o = fault_drive(32, 70.0);
  const DriveResult clean = test::run_drive(o);
  const double t_shock = kRestS + 48.0;
  o.faults.imu_shocks = {{t_shock, 0.03, Vec3(240.0 * kDegToRad, 0.0, 0.0), Vec3(0.0, 0.0, -12.0 * kG)}};
  const DriveResult known = test::run_drive(o);
  o.faults.imu_range_known = false;
  const DriveResult unknown = test::run_drive(o);
  const double t_end = kRestS + 70.0;
  for (const auto& [name, r] : {std::pair<const char*, const DriveResult&>{"clean", clean},
                                {"range known", known},
                                {"range unknown", unknown}}) {
    print_errors(name, r, t_shock, t_end);
    std::printf("  saturated outputs %u, clipped increments %u, nhc rejected %u, baro rejected %u\n",
                r.faults.imu_saturated_outputs, r.faults.clipped_imu_increments,
                health(r, EkfSensor::kNonHolonomic).rejected, health(r, EkfSensor::kBaro).rejected);
  }
  // THEN the filter detects exactly the output the simulator clipped (one, the shock's middle third)
  EXPECT_EQ(known.faults.imu_saturated_outputs, 1U);
  EXPECT_EQ(known.faults.clipped_imu_increments, 1U);
  EXPECT_EQ(clean.faults.clipped_imu_increments, 0U);
  // AND flags it for the hold time
  EXPECT_NE(sample_at(known, t_shock + 1.0).flags & flag_bit(EkfFlag::kImuClipped), 0U);
  EXPECT_EQ(sample_at(known, t_shock + 2.0).flags & flag_bit(EkfFlag::kImuClipped), 0U);
  EXPECT_EQ(known.flags & kEkfNumericalFaults, 0U);
  // AND the constraints absorb the lost increment: none of them is rejected, the errors stay those of the
  // clean run
  EXPECT_EQ(health(known, EkfSensor::kNonHolonomic).rejected, 0U);
  EXPECT_LT(max_height(known, t_shock, t_end), max_height(clean, t_shock, t_end) + 0.3);
  EXPECT_LT(max_horizontal(known, t_shock, t_end), max_horizontal(clean, t_shock, t_end) + 0.3);
  EXPECT_LT(max_heading_deg(known, t_shock, t_end), max_heading_deg(clean, t_shock, t_end) + 0.05);
  // AND without the range the filter trusts the clipped increment and the bouncing constraints: the
  // constraints are rejected as outliers for seconds (measured 193 epochs) and the height error grows
  // (measured 1.28 m against 0.82 m); the manoeuvre noise of the unestimated IMU errors keeps the
  // horizontal position
  EXPECT_EQ(unknown.faults.clipped_imu_increments, 0U);
  EXPECT_GT(health(unknown, EkfSensor::kNonHolonomic).rejected, 100U);
  EXPECT_GT(max_height(unknown, t_shock, t_end), max_height(known, t_shock, t_end) + 0.3);
}

TEST(EkfFaults, BaroStepIsGatedCountedAndResetIntoTheBias) {
  // GIVEN a 0.4 s 15 m pressure spike (door slam) and later a lasting 15 m step (tunnel), GNSS on until
  // 30 s after the step
  DriveOptions o = fault_drive(33, 80.0);
  const double t_slam = kRestS + 20.0, t_step = kRestS + 30.0;
  o.gnss_off_after_s = t_step + 30.0;
  const DriveResult clean = test::run_drive(o);
  o.faults.baro_steps = {{{t_slam, 0.4}, 15.0}, {{t_step, 1e9}, 15.0}};
  const DriveResult r = test::run_drive(o);
  const SensorHealth& baro = health(r, EkfSensor::kBaro);
  const double t_end = kRestS + 80.0;
  print_errors("clean", clean, t_slam, t_end);
  print_errors("baro step", r, t_slam, t_end);
  std::printf("baro rejected %u resets %u; bias %.3f m (clean %.3f, sigma %.3f)\n", baro.rejected,
              baro.resets, r.faults.baro_bias_m, clean.faults.baro_bias_m, r.faults.baro_bias_sigma_m);
  // THEN the slam's 10 samples (25 Hz) are rejected without a reset, the step's 20 until the reset
  EXPECT_EQ(health(clean, EkfSensor::kBaro).rejected, 0U);
  EXPECT_EQ(baro.rejected, 30U);
  EXPECT_EQ(baro.resets, 1U);
  EXPECT_EQ(baro.consecutive_rejects, 0U);
  // AND the bias has absorbed the step
  EXPECT_NEAR(r.faults.baro_bias_m - clean.faults.baro_bias_m, 15.0, 3.0 * r.faults.baro_bias_sigma_m);
  // AND the height never followed it
  EXPECT_LT(max_height(r, t_slam, t_end), max_height(clean, t_slam, t_end) + 0.5);
}

// The magnetic heading fused, GNSS off, and a disturbance `field_n` (NED, uT, raised cosine over 8 s).
struct MagRuns {
  DriveResult clean, detected, gated;
};
MagRuns mag_runs(std::uint64_t seed, double t0_s, const Vec3& field_n) {
  DriveOptions o = fault_drive(seed, 70.0);
  o.faults.magnetometer = true;
  MagRuns m;
  m.clean = test::run_drive(o);
  o.faults.mag_anomalies = {{t0_s, 8.0, field_n}};
  m.detected = test::run_drive(o);
  o.faults.mag_anomaly_check = false;
  m.gated = test::run_drive(o);
  for (const auto& [name, r] : {std::pair<const char*, const DriveResult&>{"clean", m.clean},
                                {"detector", m.detected},
                                {"gate only", m.gated}}) {
    print_errors(name, r, t0_s, kRestS + 70.0);
    std::printf("  anomalies %u, mag gate rejected %u accepted %u\n", r.faults.mag_anomalies_detected,
                health(r, EkfSensor::kMagHeading).rejected, health(r, EkfSensor::kMagHeading).accepted);
  }
  EXPECT_EQ(m.clean.faults.mag_anomalies_detected, 0U);
  EXPECT_EQ(health(m.clean, EkfSensor::kMagHeading).rejected, 0U);
  return m;
}

TEST(EkfFaults, MagneticDisturbanceBelowTheGateIsCaughtByTheFieldCheck) {
  // GIVEN a mostly vertical disturbance (reinforced concrete overhead) of up to (3, 3, 15) uT: the heading
  // moves by less than the 3-sigma gate, the field strength by up to 25 %
  const double t0 = kRestS + 40.0, t_end = kRestS + 70.0;
  const MagRuns m = mag_runs(34, t0, Vec3(3.0, 3.0, 15.0));
  // THEN the strength / inclination check rejects the disturbed samples (most of the 200 at 25 Hz) and the
  // heading stays within 0.05 deg of the undisturbed run (the ramp's first samples pass the check;
  // measured +0.04 deg, against +0.52 deg with the gate alone)
  EXPECT_GT(m.detected.faults.mag_anomalies_detected, 100U);
  EXPECT_LT(max_heading_deg(m.detected, t0, t_end), max_heading_deg(m.clean, t0, t_end) + 0.05);
  // AND the gate alone lets them through (this is why the check exists): the heading error doubles
  EXPECT_EQ(health(m.gated, EkfSensor::kMagHeading).rejected, 0U);
  EXPECT_GT(max_heading_deg(m.gated, t0, t_end), 2.0 * max_heading_deg(m.clean, t0, t_end));
}

TEST(EkfFaults, MagneticDisturbanceAboveTheGateIsRejectedByItEvenWithoutTheFieldCheck) {
  // GIVEN a horizontal disturbance of up to 15 uT east (a parked lorry): strength and inclination change
  // little (< 10 %, < 5 deg, so the field check misses it), the heading by up to 35 deg
  const double t0 = kRestS + 40.0, t_end = kRestS + 70.0;
  const MagRuns m = mag_runs(35, t0, Vec3(0.0, 15.0, 0.0));
  // THEN the 3-sigma gate rejects the samples the field check lets through, and the heading stays within
  // a quarter degree of the undisturbed run: while the disturbance ramps up its samples still pass the
  // gate (up to 3 sigma = 8.6 deg off) and pull the heading (measured +0.16 deg; 35 deg unrejected)
  EXPECT_GT(health(m.gated, EkfSensor::kMagHeading).rejected, 100U);
  EXPECT_LT(max_heading_deg(m.gated, t0, t_end), max_heading_deg(m.clean, t0, t_end) + 0.25);
  EXPECT_LT(max_heading_deg(m.detected, t0, t_end), max_heading_deg(m.clean, t0, t_end) + 0.25);
}

}  // namespace
}  // namespace navgw::nav
