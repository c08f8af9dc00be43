#include "navgw/sim/sensor_sim.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/heading.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/sim/scenarios.hpp"

namespace navgw::nav {
namespace {

constexpr std::size_t kFL = wheel_index(WheelPosition::kFrontLeft);
constexpr std::size_t kRL = wheel_index(WheelPosition::kRearLeft);
constexpr std::size_t kRR = wheel_index(WheelPosition::kRearRight);

struct Stats {
  double mean = 0.0;
  double std = 0.0;
};

Stats stats(const std::vector<double>& x) {
  Stats s;
  for (double v : x)
    s.mean += v;
  s.mean /= static_cast<double>(x.size());
  for (double v : x)
    s.std += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(s.std / static_cast<double>(x.size() - 1));
  return s;
}

// A normal sample of n values has a mean within 5 sigma/sqrt(n) and a standard deviation within
// 5 sigma/sqrt(2n) of the truth (probability of a false failure ~1e-6 each).
void expect_normal(const std::vector<double>& x, double mean, double sigma, const char* what) {
  const Stats s = stats(x);
  const double n = static_cast<double>(x.size());
  EXPECT_NEAR(s.mean, mean, 5.0 * sigma / std::sqrt(n)) << what;
  EXPECT_NEAR(s.std, sigma, 5.0 * sigma / std::sqrt(2.0 * n)) << what;
}

ImuSample level_at_rest(double t_s) {
  return {t_s, Vec3(1e-5, -2e-5, -5e-5), Vec3(0.0, 0.0, -9.81)};
}

TEST(SimRandom, IsDeterministicAndStandardNormal) {
  const std::uint64_t seed = 20240601;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  SimRandom a(seed);
  SimRandom b(seed);
  std::vector<double> x(200000);
  for (double& v : x) {
    v = a.normal();
    ASSERT_EQ(v, b.normal());
  }
  expect_normal(x, 0.0, 1.0, "normal()");
  // The first values are fixed by the algorithm (mt19937_64 is specified by the standard, Box-Muller is
  // ours): a change here changes every simulation.
  SimRandom c(1);
  const double first = c.normal();
  SimRandom d(1);
  EXPECT_EQ(first, d.normal());
  EXPECT_NE(derive_seed(7, 1), derive_seed(7, 2));
  EXPECT_NE(derive_seed(7, 1), derive_seed(8, 1));
}

TEST(ImuSensor, WhiteNoiseHasSigmaNoiseDensityOverRootDt) {
  ImuSensorConfig c;
  c.gyro.noise_density = 0.2 * kDegToRad / 60.0;  // 0.2 deg/sqrt(h)
  c.accel.noise_density = 0.2 / 60.0;             // 0.2 m/s/sqrt(h)
  const double dt = 0.01;
  ImuSensor imu(c, 11);
  std::vector<double> wz;
  std::vector<double> fx;
  for (int k = 1; k <= 100000; ++k) {
    const ImuSample ideal = level_at_rest(k * dt);
    const ImuMeasurement m = imu.measure(ideal, dt);
    wz.push_back(m.omega_ib_b_radps.z() - ideal.omega_ib_b_radps.z());
    fx.push_back(m.f_ib_b_mps2.x() - ideal.f_ib_b_mps2.x());
  }
  expect_normal(wz, 0.0, c.gyro.noise_density / std::sqrt(dt), "gyro z");
  expect_normal(fx, 0.0, c.accel.noise_density / std::sqrt(dt), "accel x");
}

TEST(ImuSensor, TurnOnBiasScaleFactorAndCouplingAreDrawnWithTheirSigmas) {
  ImuSensorConfig c;
  c.gyro.turn_on_bias_sigma = 1e-3;
  c.accel.turn_on_bias_sigma = 0.01;
  c.gyro.scale_factor_sigma = 5e-3;
  c.gyro.cross_coupling_sigma = 2e-3;
  std::vector<double> bias_x;
  std::vector<double> accel_bias_z;
  std::vector<double> scale_yy;
  std::vector<double> coupling_xz;
  for (std::uint64_t seed = 1; seed <= 4000; ++seed) {
    const ImuSensor imu(c, seed);
    bias_x.push_back(imu.switch_on_errors().gyro_bias_radps.x());
    accel_bias_z.push_back(imu.switch_on_errors().accel_bias_mps2.z());
    scale_yy.push_back(imu.switch_on_errors().M_g(1, 1));
    coupling_xz.push_back(imu.switch_on_errors().M_g(0, 2));
  }
  expect_normal(bias_x, 0.0, 1e-3, "gyro turn-on bias");
  expect_normal(accel_bias_z, 0.0, 0.01, "accel turn-on bias");
  expect_normal(scale_yy, 0.0, 5e-3, "gyro scale factor");
  expect_normal(coupling_xz, 0.0, 2e-3, "gyro cross-coupling");

  // Without noise, one sensor's output is exactly its drawn model applied to the truth.
  const ImuSensor reference(c, 99);
  ImuSensor imu(c, 99);
  const ImuSample ideal{0.01, Vec3(0.1, -0.2, 0.3), Vec3(1.0, 2.0, -9.0)};
  const ImuMeasurement m = imu.measure(ideal, 0.01);
  const Vec3 expected_omega = reference.switch_on_errors().gyro_bias_radps +
                              (Mat3::Identity() + reference.switch_on_errors().M_g) * ideal.omega_ib_b_radps;
  EXPECT_NEAR((m.omega_ib_b_radps - expected_omega).norm(), 0.0, 1e-15);
  EXPECT_NEAR((m.f_ib_b_mps2 - ideal.f_ib_b_mps2 - reference.switch_on_errors().accel_bias_mps2).norm(), 0.0,
              1e-14);
}

TEST(ImuSensor, GaussMarkovBiasHasItsSigmaAndCorrelationTime) {
  ImuSensorConfig c;
  c.gyro.bias_instability_sigma = 1e-4;
  c.gyro.bias_correlation_time_s = 20.0;
  const double dt = 1.0;
  // Many independent sensors observed at two instants tau apart: stationary sigma and correlation e^-1.
  std::vector<double> b0;
  std::vector<double> b1;
  double product = 0.0;
  for (std::uint64_t seed = 1; seed <= 4000; ++seed) {
    ImuSensor imu(c, seed);
    for (int k = 1; k <= 100; ++k)
      (void)imu.measure(level_at_rest(k * dt), dt);
    const double first = imu.gyro_bias_radps().x();
    for (int k = 1; k <= 20; ++k)
      (void)imu.measure(level_at_rest(k * dt), dt);
    const double second = imu.gyro_bias_radps().x();
    b0.push_back(first);
    b1.push_back(second);
    product += first * second;
  }
  expect_normal(b0, 0.0, 1e-4, "Gauss-Markov bias");
  expect_normal(b1, 0.0, 1e-4, "Gauss-Markov bias later");
  const double correlation = product / 4000.0 / (1e-4 * 1e-4);
  // Standard error of a correlation estimate ~ (1 - r^2) / sqrt(n) = 0.014.
  EXPECT_NEAR(correlation, std::exp(-1.0), 0.07);
}

TEST(ImuSensor, RandomWalkBiasGrowsWithTheSquareRootOfTime) {
  ImuSensorConfig c;
  c.accel.bias_random_walk = 1e-4;  // m/s^2/sqrt(s)
  std::vector<double> b;
  for (std::uint64_t seed = 1; seed <= 3000; ++seed) {
    ImuSensor imu(c, seed);
    for (int k = 1; k <= 400; ++k)
      (void)imu.measure(level_at_rest(0.25 * k), 0.25);
    b.push_back(imu.accel_bias_mps2().y());
  }
  expect_normal(b, 0.0, 1e-4 * std::sqrt(100.0), "random walk after 100 s");
}

TEST(ImuSensor, QuantizationCarriesItsResidualSoSumsStayWithinOneQuantum) {
  ImuSensorConfig c;
  c.gyro.quantum = 1e-3;
  c.accel.quantum = 0.01;
  ImuSensor imu(c, 5);
  double true_sum = 0.0;
  double output_sum = 0.0;
  for (int k = 1; k <= 10000; ++k) {
    ImuSample ideal = level_at_rest(0.01 * k);
    ideal.omega_ib_b_radps.x() = 3.3e-4 * std::sin(0.01 * k);
    const ImuMeasurement m = imu.measure(ideal, 0.01);
    const double q = m.omega_ib_b_radps.x() / 1e-3;
    ASSERT_NEAR(q, std::round(q), 1e-9);
    true_sum += ideal.omega_ib_b_radps.x();
    output_sum += m.omega_ib_b_radps.x();
    ASSERT_LE(std::abs(output_sum - true_sum), 0.5e-3 + 1e-12);
  }
}

TEST(ImuSensor, SaturatesAtTheRange) {
  ImuSensorConfig c;
  c.gyro.range = 1.0;
  ImuSensor imu(c, 5);
  const ImuMeasurement m = imu.measure({0.01, Vec3(2.0, -0.5, -3.0), Vec3::Zero()}, 0.01);
  EXPECT_TRUE(m.saturated);
  EXPECT_EQ(m.omega_ib_b_radps.x(), 1.0);
  EXPECT_EQ(m.omega_ib_b_radps.y(), -0.5);
  EXPECT_EQ(m.omega_ib_b_radps.z(), -1.0);
}

TEST(ImuSensor, EscGradeOutputsOnlyYawRateAndHorizontalAccelerations) {
  ImuSensor esc(imu_grade_config(ImuGrade::kAutomotiveEsc), 3);
  const ImuMeasurement m = esc.measure(level_at_rest(0.01), 0.01);
  EXPECT_TRUE(std::isnan(m.omega_ib_b_radps.x()));
  EXPECT_TRUE(std::isnan(m.omega_ib_b_radps.y()));
  EXPECT_TRUE(std::isfinite(m.omega_ib_b_radps.z()));
  EXPECT_TRUE(std::isfinite(m.f_ib_b_mps2.x()));
  EXPECT_TRUE(std::isfinite(m.f_ib_b_mps2.y()));
  EXPECT_TRUE(std::isnan(m.f_ib_b_mps2.z()));
  // Its LSB is what such clusters put on the bus: 0.01 deg/s and 0.01 m/s^2.
  const double q = m.omega_ib_b_radps.z() / (0.01 * kDegToRad);
  EXPECT_NEAR(q, std::round(q), 1e-9);
}

TEST(ImuSensor, GradeTableFollowsTheNotes) {
  // nav-notes: consumer ARW 0.2 deg/sqrt(h), tuned bias sigma 200 deg/h, accel ~1 mg, VRW 0.2 m/s/sqrt(h);
  // industrial 2 deg/h instability; ESC ~10 mg and 0.1-1 deg/s.
  const ImuSensorConfig consumer = imu_grade_config(ImuGrade::kConsumer);
  EXPECT_NEAR(consumer.gyro.noise_density, 0.2 * kPi / 180.0 / 60.0, 1e-15);
  EXPECT_NEAR(consumer.gyro.turn_on_bias_sigma, 200.0 * kPi / 180.0 / 3600.0, 1e-15);
  EXPECT_NEAR(consumer.accel.turn_on_bias_sigma, 9.80665e-3, 1e-15);
  EXPECT_NEAR(consumer.accel.noise_density, 0.2 / 60.0, 1e-15);
  EXPECT_NEAR(imu_grade_config(ImuGrade::kIndustrial).gyro.bias_instability_sigma, 2.0 * kPi / 180.0 / 3600.0,
              1e-15);
  const ImuSensorConfig esc = imu_grade_config(ImuGrade::kAutomotiveEsc);
  EXPECT_NEAR(esc.accel.turn_on_bias_sigma, 10.0 * 9.80665e-3, 1e-12);
  EXPECT_GE(esc.gyro.turn_on_bias_sigma, 0.1 * kDegToRad);
  EXPECT_LE(esc.gyro.turn_on_bias_sigma, 1.0 * kDegToRad);
  for (ImuGrade g : {ImuGrade::kConsumer, ImuGrade::kIndustrial, ImuGrade::kTactical, ImuGrade::kNavigation,
                     ImuGrade::kAutomotiveEsc}) {
    EXPECT_EQ(parse_imu_grade(imu_grade_name(g)), g);
  }
  EXPECT_FALSE(parse_imu_grade("toy").has_value());
  // Better grades are better in every listed figure.
  EXPECT_LT(imu_grade_config(ImuGrade::kTactical).gyro.turn_on_bias_sigma,
            imu_grade_config(ImuGrade::kIndustrial).gyro.turn_on_bias_sigma);
  EXPECT_LT(imu_grade_config(ImuGrade::kNavigation).gyro.noise_density,
            imu_grade_config(ImuGrade::kTactical).gyro.noise_density);
}

TEST(ImuSensor, ErrorFreeSensorOnTruthGivesTheKinematicIncrements) {
  const std::optional<TrajectorySpec> spec = builtin_scenario("figure8");
  TrajectoryBuildResult r = SegmentTrajectory::build(*spec);
  ASSERT_TRUE(r.ok());
  TrajectorySampler sampler(*r.trajectory);
  ImuSensor imu(ImuSensorConfig{}, 1);
  IdealImu reference;
  VehicleTruth previous;
  VehicleTruth t;
  ASSERT_TRUE(sampler.sample(0.0, previous));
  EXPECT_FALSE(imu.update(previous.nav).has_value());
  for (int k = 1; k <= 3000; ++k) {
    ASSERT_TRUE(sampler.sample(0.01 * k, t));
    const std::optional<ImuMeasurement> m = imu.update(t.nav);
    ASSERT_TRUE(m.has_value());
    const ImuSample ideal = to_sample(reference.next(previous.nav, t.nav));
    ASSERT_EQ(m->omega_ib_b_radps, ideal.omega_ib_b_radps);
    ASSERT_EQ(m->f_ib_b_mps2, ideal.f_ib_b_mps2);
    previous = t;
  }
}

// ---- Wheels -------------------------------------------------------------------------------------------

VehicleTruth rolling(double t_s, double speed_mps, double distance_m) {
  VehicleTruth t;
  t.nav.t_s = t_s;
  t.speed_mps = speed_mps;
  t.wheel_speed_mps.fill(speed_mps);
  t.wheel_distance_m.fill(distance_m);
  return t;
}

TEST(WheelSensor, RadiusErrorScalesSpeedAndPulsesCountRevolutions) {
  WheelSensorConfig c;
  c.nominal_radius_m = 0.3;
  c.radius_error_rel = {0.01, 0.02, -0.01, 0.03};
  c.pulses_per_revolution = 50;
  c.counter_bits = 10;
  WheelSensor wheels(c, 17);
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    EXPECT_DOUBLE_EQ(wheels.rolling_radius_m()[i], 0.3 * (1.0 + c.radius_error_rel[i]));
  }
  const WheelMeasurement first = wheels.update(rolling(0.0, 10.0, 0.0));
  // A 2 % larger tyre turns 2 % slower: the ESC, assuming the nominal radius, reads 1/1.02 of the speed.
  EXPECT_NEAR(first.speed_mps[1], 10.0 / 1.02, 1e-12);
  EXPECT_EQ(first.direction[1], WheelDirection::kForward);
  // 1 km later: 1000 / (2 pi r) revolutions, 50 pulses each, modulo 1024, from the drawn tooth phase.
  const WheelMeasurement later = wheels.update(rolling(100.0, 10.0, 1000.0));
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    const double pulses = 1000.0 / (2.0 * kPi * wheels.rolling_radius_m()[i]) * 50.0;
    const auto delta = static_cast<double>((later.pulse_count[i] - first.pulse_count[i]) & 1023U);
    const double expected = std::fmod(pulses, 1024.0);
    EXPECT_LE(std::abs(delta - expected), 1.0) << i;
  }
}

TEST(WheelSensor, SlipEventsSpinAndLockTheWheel) {
  WheelSensorConfig c;
  c.slip_events = {{WheelPosition::kFrontLeft, 1.0, 1.0, 0.2}, {WheelPosition::kRearRight, 1.0, 1.0, -1.0}};
  WheelSensor wheels(c, 3);
  (void)wheels.update(rolling(0.9, 5.0, 0.0));
  const WheelMeasurement m = wheels.update(rolling(1.5, 5.0, 3.0));
  EXPECT_NEAR(m.speed_mps[kFL], 6.0, 1e-12);
  EXPECT_EQ(m.speed_mps[kRR], 0.0);
  EXPECT_EQ(m.direction[kRR], WheelDirection::kStandstill);
  EXPECT_NEAR(m.speed_mps[kRL], 5.0, 1e-12);
  // Pulses over (0.9, 1.5]: the locked wheel turned only in the first 0.1 s of the 0.6 s.
  WheelSensor reference(WheelSensorConfig{}, 3);
  const WheelMeasurement a = reference.update(rolling(0.9, 5.0, 0.0));
  const WheelMeasurement b = reference.update(rolling(1.5, 5.0, 3.0));
  const auto pulses = [](const WheelMeasurement& x, const WheelMeasurement& y, std::size_t i) {
    return static_cast<double>((y.pulse_count[i] - x.pulse_count[i]) & 1023U);
  };
  const WheelMeasurement slip_first = WheelSensor(c, 3).update(rolling(0.9, 5.0, 0.0));
  EXPECT_LE(std::abs(pulses(slip_first, m, kRR) - pulses(a, b, kRR) / 6.0), 1.0);
  EXPECT_LE(std::abs(pulses(slip_first, m, kFL) - pulses(a, b, kFL) * (1.0 + 0.2 * 0.5 / 0.6)), 1.0);
  EXPECT_NEAR(wheels.slip_factor(WheelPosition::kFrontLeft, 1.999), 1.2, 1e-15);
  EXPECT_NEAR(wheels.slip_factor(WheelPosition::kFrontLeft, 2.0), 1.0, 1e-15);
}

TEST(WheelSensor, ReportsReverseAndStandstill) {
  WheelSensorConfig c;
  c.min_speed_mps = 0.1;
  c.speed_noise_sigma_mps = 0.05;
  WheelSensor wheels(c, 8);
  const WheelMeasurement back = wheels.update(rolling(0.0, -2.0, 0.0));
  for (WheelDirection d : back.direction)
    EXPECT_EQ(d, WheelDirection::kBackward);
  const WheelMeasurement crawl = wheels.update(rolling(0.1, 0.0, -0.1));
  for (double s : crawl.speed_mps)
    EXPECT_EQ(s, 0.0);
  for (WheelDirection d : crawl.direction)
    EXPECT_EQ(d, WheelDirection::kStandstill);
}

TEST(WheelSensor, TurnDifferencesReachTheBusUnchangedByTheModel) {
  // Error-free wheels in a steady turn read the truth's per-wheel speeds: differential odometry
  // (s_left - s_right) / track returns the yaw rate.
  TrajectorySpec spec;
  spec.start.speed_mps = 8.0;
  spec.segments.emplace_back(TurnSegment{TurnDirection::kLeft, 25.0, 1.0, 0.0});
  TrajectoryBuildResult r = SegmentTrajectory::build(spec);
  ASSERT_TRUE(r.ok());
  TrajectorySampler sampler(*r.trajectory);
  VehicleTruth t;
  ASSERT_TRUE(sampler.sample(1.0, t));
  WheelSensor wheels(WheelSensorConfig{}, 1);
  const WheelMeasurement m = wheels.update(t);
  EXPECT_NEAR((m.speed_mps[kRL] - m.speed_mps[kRR]) / spec.vehicle.geometry.track_rear_m, t.yaw_rate_radps,
              1e-12);
  EXPECT_NEAR(t.yaw_rate_radps, -8.0 / 25.0, 1e-5);
}

// ---- Barometer, magnetometer, GNSS, steering ------------------------------------------------------------

TEST(BaroSensor, IsaPressureThroughTheQnhWithDriftAndNoise) {
  BaroSensorConfig c;
  c.sea_level_pressure_pa = 100000.0;
  c.weather_drift_pa_per_s = 100.0 / 3600.0;  // 1 hPa/h
  c.geoid_height_m = 48.0;
  BaroSensor baro(c, 2);
  NavState s;
  s.pos.h_m = 48.0;  // on mean sea level
  EXPECT_NEAR(baro.update(s).pressure_pa, 100000.0, 1e-9);
  s.t_s = 3600.0;
  s.pos.h_m = 548.0;  // 500 m above mean sea level an hour later
  const BaroMeasurement m = baro.update(s);
  const double H = isa::kEarthRadius_m * 500.0 / (isa::kEarthRadius_m + 500.0);
  EXPECT_NEAR(m.pressure_pa, isa_pressure_pa(H) * 100100.0 / isa::kSeaLevelPressure_Pa, 1e-6);
  EXPECT_NEAR(m.temperature_k, isa::kSeaLevelTemperature_K - isa::kLapseRate_Kpm * H, 1e-9);
  // The standard altimeter formula through the current QNH gives the height back (geopotential).
  EXPECT_NEAR(baro_height_m(m.pressure_pa, {baro.sea_level_pressure_pa(), 0.0, isa::kSeaLevelTemperature_K}),
              H, 1e-6);

  BaroSensorConfig noisy;
  noisy.noise_sigma_pa = 3.0;
  BaroSensor b2(noisy, 9);
  std::vector<double> e;
  NavState rest;
  for (int k = 0; k < 20000; ++k) {
    rest.t_s = 0.04 * k;
    e.push_back(b2.update(rest).pressure_pa - isa::kSeaLevelPressure_Pa);
  }
  expect_normal(e, 0.0, 3.0, "baro noise");
}

TEST(MagnetometerSensor, HardAndSoftIronAndAnomalies) {
  MagnetometerSensorConfig c;
  c.earth = {50.0, 60.0 * kDegToRad, 10.0 * kDegToRad};
  c.hard_iron = Vec3(5.0, -3.0, 2.0);
  c.soft_iron << 1.1, 0.05, 0.0, 0.05, 0.9, 0.0, 0.0, 0.0, 1.0;
  c.anomalies = {{10.0, 4.0, Vec3(0.0, 0.0, 20.0)}};
  MagnetometerSensor mag(c, 4);
  NavState s;
  s.C_b_n = dcm_from_euler({0.0, 0.0, 30.0 * kDegToRad});
  const Vec3 m_n = earth_field_n(c.earth);
  EXPECT_NEAR(m_n.norm(), 50.0, 1e-12);
  EXPECT_NEAR(std::atan2(m_n.z(), std::hypot(m_n.x(), m_n.y())), 60.0 * kDegToRad, 1e-12);
  const Vec3 expected = c.soft_iron * (s.C_b_n.transpose() * m_n) + c.hard_iron;
  EXPECT_NEAR((mag.update(s).field_b - expected).norm(), 0.0, 1e-12);
  // Once calibrated, the heading follows (heading.hpp): true heading = magnetic + declination.
  const MagnetometerCalibration cal{c.hard_iron, c.soft_iron.inverse()};
  EXPECT_NEAR(
      true_heading_rad(magnetic_heading_level_rad(cal.apply(mag.update(s).field_b)), c.earth.declination_rad),
      30.0 * kDegToRad, 1e-9);
  // Anomaly: raised cosine, peak 20 uT down at its middle, none outside.
  EXPECT_NEAR(mag.anomaly_n(12.0).z(), 20.0, 1e-12);
  EXPECT_NEAR(mag.anomaly_n(11.0).z(), 10.0, 1e-9);
  EXPECT_EQ(mag.anomaly_n(14.0).z(), 0.0);
  s.t_s = 12.0;
  const MagAnomalyResult flag =
      check_magnetic_anomaly(cal.apply(mag.update(s).field_b), LevelAttitude{}, c.earth);
  EXPECT_TRUE(flag.anomalous());
}

TEST(GnssSensor, NoiseSigmasAndOutages) {
  GnssSensorConfig c;
  c.horizontal_sigma_m = 1.5;
  c.vertical_sigma_m = 3.0;
  c.velocity_sigma_mps = 0.1;
  c.outages = {{100.0, 20.0}};
  GnssSensor gnss(c, 6);
  NavState s;
  s.pos = {45.0 * kDegToRad, 7.0 * kDegToRad, 300.0};
  s.v_eb_n_mps = Vec3(10.0, 0.0, 0.0);
  std::vector<double> north;
  std::vector<double> down;
  std::vector<double> ve;
  for (int k = 0; k < 20000; ++k) {
    s.t_s = 0.1 * k + (k >= 1000 ? 1000.0 : 0.0);  // skip past the outage after 100 s
    const GnssMeasurement m = gnss.update(s);
    ASSERT_TRUE(m.fix);
    const Vec3 e = ned_from_geodetic(m.pos, s.pos);
    north.push_back(e.x());
    down.push_back(e.z());
    ve.push_back(m.v_eb_n_mps.y());
  }
  expect_normal(north, 0.0, 1.5, "north");
  expect_normal(down, 0.0, 3.0, "down");
  expect_normal(ve, 0.0, 0.1, "east velocity");
  GnssSensor g2(c, 6);
  s.t_s = 110.0;
  const GnssMeasurement out = g2.update(s);
  EXPECT_FALSE(out.fix);
  EXPECT_TRUE(std::isnan(out.pos.lat_rad));
  EXPECT_EQ(out.satellites, 0);
}

TEST(SteeringSensor, SteeringWheelAngleIsTheRatioTimesTheRoadWheelAngle) {
  SteeringSensorConfig c;
  c.steering_ratio = 16.0;
  c.offset_rad = 0.01;
  c.quantum_rad = 0.1 * kDegToRad;
  SteeringSensor steering(c, 1);
  VehicleTruth t;
  t.steering_angle_rad = 0.05;
  t.steering_rate_radps = -0.02;
  const SteeringMeasurement m = steering.update(t);
  EXPECT_NEAR(m.angle_rad, 16.0 * 0.05 + 0.01, 0.05 * kDegToRad + 1e-15);
  EXPECT_NEAR(m.rate_radps, -0.32, 1e-15);
}

// ---- The simulator ------------------------------------------------------------------------------------

struct Counts {
  std::array<int, kSimStreamCount> n{};
  std::vector<ImuMeasurement> imu;
};

Counts run(TruthSource& truth, const SimulatorConfig& config, std::uint64_t seed) {
  VehicleSimulator sim(truth, config, seed);
  Counts c;
  SimEpoch e;
  SimStatus status;
  while ((status = sim.next(e)) == SimStatus::kOk) {
    for (std::size_t s = 0; s < kSimStreamCount; ++s)
      c.n[s] += e.has(static_cast<SimStream>(s)) ? 1 : 0;
    if (e.has(SimStream::kImu)) c.imu.push_back(e.imu);
  }
  EXPECT_EQ(status, SimStatus::kEnd);
  return c;
}

TEST(VehicleSimulator, StreamsRunAtTheirPeriodsAndAreDeterministicFromTheSeed) {
  const std::uint64_t seed = 424242;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  TrajectoryBuildResult r = SegmentTrajectory::build(*builtin_scenario("parking"));
  ASSERT_TRUE(r.ok());
  const double duration = r.trajectory->end_time_s();
  SimulatorConfig config = default_simulator_config(ImuGrade::kIndustrial);
  TrajectorySampler s1(*r.trajectory);
  const Counts a = run(s1, config, seed);
  const auto expected = [&](std::int64_t period_ns) {
    return static_cast<int>(std::floor(duration * 1e9 / static_cast<double>(period_ns))) + 1;
  };
  EXPECT_EQ(a.n[stream_index(SimStream::kTruth)], expected(10'000'000));
  EXPECT_EQ(a.n[stream_index(SimStream::kWheels)], expected(20'000'000));
  EXPECT_EQ(a.n[stream_index(SimStream::kBaro)], expected(40'000'000));
  // The IMU's first output is the mean over its first period.
  EXPECT_EQ(a.n[stream_index(SimStream::kImu)], expected(10'000'000) - 1);
  EXPECT_NEAR(a.imu.front().t_s, 0.01, 1e-12);
  EXPECT_EQ(a.n[stream_index(SimStream::kGnss)], 0);

  // Same seed: identical outputs. Switching GNSS on changes nothing else.
  config.period_ns[stream_index(SimStream::kGnss)] = 100'000'000;
  TrajectorySampler s2(*r.trajectory);
  const Counts b = run(s2, config, seed);
  ASSERT_EQ(a.imu.size(), b.imu.size());
  for (std::size_t i = 0; i < a.imu.size(); ++i) {
    ASSERT_EQ(a.imu[i].omega_ib_b_radps, b.imu[i].omega_ib_b_radps);
    ASSERT_EQ(a.imu[i].f_ib_b_mps2, b.imu[i].f_ib_b_mps2);
  }
  EXPECT_EQ(b.n[stream_index(SimStream::kGnss)], expected(100'000'000));
  // Another seed: other errors.
  TrajectorySampler s3(*r.trajectory);
  const Counts c = run(s3, config, seed + 1);
  EXPECT_NE(a.imu[100].omega_ib_b_radps, c.imu[100].omega_ib_b_radps);
}

TEST(VehicleSimulator, StationaryIndustrialImuShowsItsBiasAndNoise) {
  // GIVEN 10 min parked: the gyro mean is Earth rate + bias, its scatter the white noise at 100 Hz.
  TrajectorySpec spec;
  spec.start.pos = {45.0 * kDegToRad, 7.0 * kDegToRad, 300.0};
  spec.segments.emplace_back(StopSegment{600.0, true});
  TrajectoryBuildResult r = SegmentTrajectory::build(spec);
  ASSERT_TRUE(r.ok());
  TrajectorySampler sampler(*r.trajectory);
  SimulatorConfig config = default_simulator_config(ImuGrade::kIndustrial);
  config.imu.gyro.bias_instability_sigma = 0.0;  // keep the bias constant for the check
  config.imu.gyro.quantum = 0.0;
  VehicleSimulator sim(sampler, config, 77);
  std::vector<double> wz;
  SimEpoch e;
  while (sim.next(e) == SimStatus::kOk) {
    if (e.has(SimStream::kImu)) wz.push_back(e.imu.omega_ib_b_radps.z());
  }
  const ImuErrorModel& m = sim.imu().switch_on_errors();
  // Through (I + M_g): the gyro z output of the Earth-rate vector plus bias and g-sensitivity.
  const Vec3 omega_true = omega_ie_n(45.0 * kDegToRad);
  const double expected_z = (m.gyro_bias_radps + (Mat3::Identity() + m.M_g) * omega_true +
                             m.G_g_radps_per_mps2 * -gravity_n(spec.start.pos))
                                .z();
  expect_normal(wz, expected_z, config.imu.gyro.noise_density / std::sqrt(0.01), "stationary gyro z");
}

TEST(VehicleSimulator, ProfileSampledOffItsGridReportsNoTruth) {
  std::vector<GrovesRow> rows(101);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].t_s = 0.01 * static_cast<double>(i);
    rows[i].lat_deg = 51.0;
    rows[i].h_m = 10.0;
  }
  ProfileBuildResult p = ProfileTrajectory::build(rows, {});
  ASSERT_TRUE(p.ok());
  SimulatorConfig config = default_simulator_config(ImuGrade::kConsumer);
  config.period_ns[stream_index(SimStream::kImu)] = 2'500'000;  // 400 Hz on a 100 Hz profile
  VehicleSimulator sim(*p.trajectory, config, 1);
  SimEpoch e;
  EXPECT_EQ(sim.next(e), SimStatus::kOk);
  EXPECT_EQ(sim.next(e), SimStatus::kNoTruth);
  EXPECT_NEAR(e.t_s, 0.0025, 1e-12);
}

}  // namespace
}  // namespace navgw::nav
