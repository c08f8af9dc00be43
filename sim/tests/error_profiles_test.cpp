#include "navgw/sim/error_profiles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "navgw/nav/rotation.hpp"
#include "navgw/sim/sensor_sim.hpp"

namespace navgw::nav {
namespace {

// An error-free sensor (every grade error 0) at the given ideal rates and specific force.
ImuSample ideal_at(double t_s, const Vec3& omega, const Vec3& f) {
  return {t_s, omega, f};
}

ImuSample level(double t_s) {
  return ideal_at(t_s, Vec3::Zero(), Vec3(0.0, 0.0, -9.81));
}

double mean_of(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x)
    s += v;
  return s / static_cast<double>(x.size());
}

double variance_of(const std::vector<double>& x) {
  const double m = mean_of(x);
  double s = 0.0;
  for (double v : x)
    s += (v - m) * (v - m);
  return s / static_cast<double>(x.size() - 1);
}

TEST(ImuUnmodelledErrors, ColouredNoiseIsGaussMarkovWithItsSigmaAndCorrelationTime) {
  // GIVEN coloured gyro noise of 1e-3 rad/s over 2 s on an otherwise perfect sensor, sampled at 100 Hz
  ImuUnmodelledErrors u;
  u.gyro_coloured = {1e-3, 2.0};
  ImuSensor imu(ImuSensorConfig{}, 11, u);
  const double dt = 0.01;
  std::vector<double> x;
  for (int k = 1; k <= 400000; ++k)
    x.push_back(imu.measure(level(k * dt), dt).omega_ib_b_radps.y());
  // THEN its variance is sigma^2 and its autocorrelation one correlation time apart is e^-1 (4000 s =
  // 2000 tau: the estimates' relative standard errors are ~sqrt(2 tau / T) = 3 %)
  EXPECT_NEAR(std::sqrt(variance_of(x)), 1e-3, 0.1e-3);
  const std::size_t lag = 200;
  double c0 = 0.0;
  double c1 = 0.0;
  for (std::size_t i = 0; i + lag < x.size(); ++i) {
    c0 += x[i] * x[i];
    c1 += x[i] * x[i + lag];
  }
  EXPECT_NEAR(c1 / c0, std::exp(-1.0), 0.06);
  // AND consecutive samples are nearly equal (coloured, unlike white noise): correlation e^(-dt/tau)
  double c_next = 0.0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i)
    c_next += x[i] * x[i + 1];
  EXPECT_NEAR(c_next / c0, std::exp(-dt / 2.0), 2e-3);
}

TEST(ImuUnmodelledErrors, ThermalWarmUpRisesExponentiallyWithADrawnAmplitude) {
  // GIVEN a gyro warm-up of sigma 1e-3 rad/s over 100 s (no cycle)
  ImuUnmodelledErrors u;
  u.gyro_thermal = {1e-3, 100.0, 0.0, 1200.0};
  std::vector<double> amplitude;
  for (std::uint64_t seed = 1; seed <= 3000; ++seed) {
    ImuSensor imu(ImuSensorConfig{}, seed, u);
    // WHEN the sensor runs for 300 s at rest (outputs at 1 s)
    double at_100 = 0.0;
    double at_300 = 0.0;
    for (int k = 1; k <= 300; ++k) {
      const double w = imu.measure(level(k), 1.0).omega_ib_b_radps.z();
      if (k == 100) at_100 = w;
      if (k == 300) at_300 = w;
    }
    // THEN the drift follows a (1 - e^(-t/tau)) exactly, t from the start of the first interval
    ASSERT_NEAR(at_100 * (1.0 - std::exp(-3.0)), at_300 * (1.0 - std::exp(-1.0)), 1e-15);
    EXPECT_NEAR(imu.gyro_thermal_radps(300.0).z(), at_300, 1e-18);
    amplitude.push_back(at_300 / (1.0 - std::exp(-3.0)));
  }
  // AND the amplitude a is N(0, sigma) over the seeds
  EXPECT_NEAR(mean_of(amplitude), 0.0, 5.0 * 1e-3 / std::sqrt(3000.0));
  EXPECT_NEAR(std::sqrt(variance_of(amplitude)), 1e-3, 5.0 * 1e-3 / std::sqrt(6000.0));
}

TEST(ImuUnmodelledErrors, ThermalCycleRepeatsWithItsPeriod) {
  ImuUnmodelledErrors u;
  u.accel_thermal = {0.0, 100.0, 2e-3, 600.0};
  ImuSensor imu(ImuSensorConfig{}, 5, u);
  const Vec3 a = imu.accel_thermal_mps2(123.0);
  EXPECT_NEAR((imu.accel_thermal_mps2(723.0) - a).norm(), 0.0, 1e-15);
  EXPECT_NEAR((imu.accel_thermal_mps2(423.0) + a).norm(), 0.0, 1e-15);  // half a period: the opposite
  EXPECT_GT(a.norm(), 0.0);
}

TEST(ImuUnmodelledErrors, QuantizationWithoutCarryRoundsEachSampleIntoABias) {
  // GIVEN a 1e-3 rad/s LSB and a constant rate of 0.3 LSB
  ImuSensorConfig c;
  c.gyro.quantum = 1e-3;
  ImuUnmodelledErrors plain;
  plain.quantization_carry = false;
  ImuSensor rounded(c, 3, plain);
  ImuSensor carried(c, 3);
  double rounded_sum = 0.0;
  double carried_sum = 0.0;
  const Vec3 omega(0.3e-3, 2.7e-3, -1.45e-3);
  for (int k = 1; k <= 1000; ++k) {
    const ImuMeasurement r = rounded.measure(ideal_at(0.01 * k, omega, Vec3::Zero()), 0.01);
    const ImuMeasurement m = carried.measure(ideal_at(0.01 * k, omega, Vec3::Zero()), 0.01);
    // THEN every output is a whole number of LSBs within half an LSB of the input
    for (Eigen::Index i = 0; i < 3; ++i) {
      const double q = r.omega_ib_b_radps(i) / 1e-3;
      ASSERT_NEAR(q, std::round(q), 1e-9);
      ASSERT_LE(std::abs(r.omega_ib_b_radps(i) - omega(i)), 0.5e-3 + 1e-15);
    }
    rounded_sum += r.omega_ib_b_radps.x();
    carried_sum += m.omega_ib_b_radps.x();
  }
  // AND plain rounding makes a bias of -0.3 LSB (every sample reads 0), the carried residual none
  EXPECT_NEAR(rounded_sum / 1000.0 - omega.x(), -0.3e-3, 1e-12);
  EXPECT_NEAR(carried_sum / 1000.0 - omega.x(), 0.0, 1e-6);
}

TEST(ImuUnmodelledErrors, MountingRotatesRatesAndSpecificForceIntoTheImuAxes) {
  // GIVEN an IMU yawed 90 degrees in the vehicle (its x axis along the vehicle's y)
  ImuUnmodelledErrors u;
  u.mounting = {0.0, 0.0, kPi / 2.0};
  ImuSensor imu(ImuSensorConfig{}, 1, u);
  // WHEN the vehicle rolls about its x axis and accelerates forward
  const ImuMeasurement m = imu.measure(ideal_at(0.01, Vec3(0.1, 0.0, 0.0), Vec3(2.0, 0.0, -9.81)), 0.01);
  // THEN the IMU sees the rate and the acceleration on its -y axis
  EXPECT_NEAR((m.omega_ib_b_radps - Vec3(0.0, -0.1, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((m.f_ib_b_mps2 - Vec3(0.0, -2.0, -9.81)).norm(), 0.0, 1e-14);

  // AND any mounting is the rotation C_imu_v^T: lengths kept, the same matrix for both triads
  ImuUnmodelledErrors tilted;
  tilted.mounting = {0.5 * kDegToRad, 1.0 * kDegToRad, 1.5 * kDegToRad};
  ImuSensor tilted_imu(ImuSensorConfig{}, 1, tilted);
  const Vec3 omega(0.02, -0.01, 0.3);
  const Vec3 f(1.0, 0.5, -9.81);
  const ImuMeasurement t = tilted_imu.measure(ideal_at(0.01, omega, f), 0.01);
  const Mat3 C_imu_v = dcm_from_euler(tilted.mounting);
  EXPECT_NEAR((t.omega_ib_b_radps - C_imu_v.transpose() * omega).norm(), 0.0, 1e-15);
  EXPECT_NEAR((t.f_ib_b_mps2 - C_imu_v.transpose() * f).norm(), 0.0, 1e-14);
  EXPECT_NEAR(t.f_ib_b_mps2.norm(), f.norm(), 1e-12);
  // pitching the IMU nose-up by 1 deg puts g sin(1 deg) on its x axis at rest
  ImuUnmodelledErrors pitched;
  pitched.mounting = {0.0, 1.0 * kDegToRad, 0.0};
  ImuSensor pitched_imu(ImuSensorConfig{}, 1, pitched);
  EXPECT_NEAR(pitched_imu.measure(level(0.01), 0.01).f_ib_b_mps2.x(), 9.81 * std::sin(1.0 * kDegToRad),
              1e-12);
}

TEST(ImuUnmodelledErrors, LeverArmAddsCentripetalAndTangentialAcceleration) {
  // GIVEN an IMU 1 m ahead of the reference point
  ImuUnmodelledErrors u;
  u.lever_arm_v_m = Vec3(1.0, 0.0, 0.0);
  ImuSensor imu(ImuSensorConfig{}, 1, u);
  const double dt = 0.01;
  // WHEN the vehicle turns at a constant 0.5 rad/s
  (void)imu.measure(ideal_at(dt, Vec3(0.0, 0.0, 0.5), Vec3::Zero()), dt);
  const ImuMeasurement steady = imu.measure(ideal_at(2 * dt, Vec3(0.0, 0.0, 0.5), Vec3::Zero()), dt);
  // THEN it feels omega x (omega x l) = -omega^2 l: 0.25 m/s^2 towards the centre of rotation
  EXPECT_NEAR((steady.f_ib_b_mps2 - Vec3(-0.25, 0.0, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_EQ(steady.omega_ib_b_radps, Vec3(0.0, 0.0, 0.5));
  // AND when the yaw rate grows by 0.2 rad/s^2, alpha x l = 0.2 m/s^2 to the right as well
  const ImuMeasurement speeding =
      imu.measure(ideal_at(3 * dt, Vec3(0.0, 0.0, 0.5 + 0.2 * dt), Vec3::Zero()), dt);
  const double w = 0.5 + 0.2 * dt;
  EXPECT_NEAR((speeding.f_ib_b_mps2 - Vec3(-w * w, 0.2, 0.0)).norm(), 0.0, 1e-12);
}

TEST(ImuUnmodelledErrors, LeaveTheGradesErrorsOfTheSeedAsTheyWere) {
  // GIVEN the consumer grade with and without the unmodelled errors of the mismatched profile
  SimulatorConfig c = default_simulator_config(ImuGrade::kConsumer);
  SimulatorConfig m = c;
  ASSERT_TRUE(apply_error_profile(m, ImuGrade::kConsumer, ErrorProfile::kMismatched));
  ImuSensor plain(c.imu, 42);
  ImuSensor unmodelled(c.imu, 42, m.imu_unmodelled);
  // THEN the switch-on errors drawn from the seed are the same, and so are the in-run biases over time
  EXPECT_EQ(plain.switch_on_errors().gyro_bias_radps, unmodelled.switch_on_errors().gyro_bias_radps);
  EXPECT_EQ(plain.switch_on_errors().M_a, unmodelled.switch_on_errors().M_a);
  for (int k = 1; k <= 100; ++k) {
    (void)plain.measure(level(0.01 * k), 0.01);
    (void)unmodelled.measure(level(0.01 * k), 0.01);
  }
  EXPECT_EQ(plain.gyro_bias_radps(), unmodelled.gyro_bias_radps());
  // AND default unmodelled errors give the same outputs bit for bit (the matched profile's contract)
  ImuSensor defaulted(c.imu, 42, ImuUnmodelledErrors{});
  ImuSensor reference(c.imu, 42);
  for (int k = 1; k <= 100; ++k) {
    const ImuSample s = ideal_at(0.01 * k, Vec3(0.01, 0.2, -0.3) * std::sin(k), Vec3(1.0, -2.0, -9.8));
    const ImuMeasurement a = defaulted.measure(s, 0.01);
    const ImuMeasurement b = reference.measure(s, 0.01);
    ASSERT_EQ(a.omega_ib_b_radps, b.omega_ib_b_radps);
    ASSERT_EQ(a.f_ib_b_mps2, b.f_ib_b_mps2);
  }
}

VehicleTruth turning(double speed_mps, double yaw_rate_radps) {
  VehicleTruth t;
  t.speed_mps = speed_mps;
  t.yaw_rate_radps = yaw_rate_radps;
  t.wheel_speed_mps.fill(speed_mps);
  return t;
}

TEST(WheelSensor, TyreRadiusGrowsWithSpeedAndShrinksUnderTheTurnsLoad) {
  // GIVEN tyres of 0.3 m with k_v = 2e-6 s^2/m^2 and k_load = 1.5e-3 s^2/m
  WheelSensorConfig c;
  c.nominal_radius_m = 0.3;
  c.radius_speed_coeff_s2pm2 = 2e-6;
  c.radius_load_coeff_s2pm = 1.5e-3;
  WheelSensor wheels(c, 1);
  // THEN at 30 m/s straight ahead each radius is 0.18 % larger and the ESC reads 0.18 % slow
  const VehicleTruth fast = turning(30.0, 0.0);
  for (std::size_t i = 0; i < kWheelCount; ++i)
    EXPECT_NEAR(wheels.dynamic_radius_m(i, fast), 0.3 * (1.0 + 2e-6 * 900.0), 1e-15);
  EXPECT_NEAR(wheels.update(fast).speed_mps[0], 30.0 / (1.0 + 1.8e-3), 1e-12);
  // AND in a right turn at 3 m/s^2 (10 m/s, 0.3 rad/s) the loaded left tyres roll 0.45 % smaller, the
  // right ones 0.45 % larger (plus the speed term)
  const VehicleTruth right_turn = turning(10.0, 0.3);
  const double speed_term = 2e-6 * 100.0;
  for (WheelPosition w : {WheelPosition::kFrontLeft, WheelPosition::kRearLeft})
    EXPECT_NEAR(wheels.dynamic_radius_m(wheel_index(w), right_turn), 0.3 * (1.0 + speed_term - 4.5e-3),
                1e-15);
  for (WheelPosition w : {WheelPosition::kFrontRight, WheelPosition::kRearRight})
    EXPECT_NEAR(wheels.dynamic_radius_m(wheel_index(w), right_turn), 0.3 * (1.0 + speed_term + 4.5e-3),
                1e-15);
  // AND without coefficients the radius stays the static one exactly
  WheelSensor plain(WheelSensorConfig{}, 1);
  EXPECT_EQ(plain.dynamic_radius_m(0, right_turn), plain.rolling_radius_m()[0]);
}

TEST(ErrorProfiles, MismatchedDiffersFromTheGradeAndExistsForConsumerAndIndustrial) {
  for (ImuGrade g : {ImuGrade::kConsumer, ImuGrade::kIndustrial}) {
    const SimulatorConfig matched = default_simulator_config(g);
    SimulatorConfig m = matched;
    ASSERT_TRUE(apply_error_profile(m, g, ErrorProfile::kMismatched)) << imu_grade_name(g);
    // in-run bias unlike the grade's: shorter correlation, twice the instability, a random walk
    EXPECT_LT(m.imu.gyro.bias_correlation_time_s, matched.imu.gyro.bias_correlation_time_s);
    EXPECT_DOUBLE_EQ(m.imu.gyro.bias_instability_sigma, 2.0 * matched.imu.gyro.bias_instability_sigma);
    EXPECT_GT(m.imu.gyro.bias_random_walk, 0.0);
    EXPECT_GT(m.imu.accel.bias_random_walk, 0.0);
    EXPECT_GE(m.imu.gyro.scale_factor_sigma, matched.imu.gyro.scale_factor_sigma);
    EXPECT_GT(m.imu.gyro_g_sensitivity_sigma, 0.0);
    const ImuUnmodelledErrors& u = m.imu_unmodelled;
    EXPECT_GT(u.gyro_thermal.warmup_sigma, 0.0);
    EXPECT_GT(u.accel_coloured.sigma, 0.0);
    EXPECT_FALSE(u.quantization_carry);
    EXPECT_GT(std::abs(u.mounting.yaw_rad), 0.0);
    EXPECT_EQ(u.lever_arm_v_m, Vec3::Zero());  // the gateway cannot be told one
    EXPECT_GT(m.wheels.radius_load_coeff_s2pm, 0.0);
    // the turn-on bias, noise and LSB stay the grade's
    EXPECT_EQ(m.imu.gyro.turn_on_bias_sigma, matched.imu.gyro.turn_on_bias_sigma);
    EXPECT_EQ(m.imu.gyro.noise_density, matched.imu.gyro.noise_density);
    EXPECT_EQ(m.imu.gyro.quantum, matched.imu.gyro.quantum);
  }
  // The consumer part is worse than the industrial one in every figure of the profile.
  SimulatorConfig consumer = default_simulator_config(ImuGrade::kConsumer);
  SimulatorConfig industrial = default_simulator_config(ImuGrade::kIndustrial);
  ASSERT_TRUE(apply_error_profile(consumer, ImuGrade::kConsumer, ErrorProfile::kMismatched));
  ASSERT_TRUE(apply_error_profile(industrial, ImuGrade::kIndustrial, ErrorProfile::kMismatched));
  EXPECT_GT(consumer.imu_unmodelled.gyro_thermal.warmup_sigma,
            industrial.imu_unmodelled.gyro_thermal.warmup_sigma);
  EXPECT_GT(consumer.imu.gyro.bias_random_walk, industrial.imu.gyro.bias_random_walk);
  // No magnitudes for the other grades: nothing changes.
  SimulatorConfig tactical = default_simulator_config(ImuGrade::kTactical);
  EXPECT_FALSE(apply_error_profile(tactical, ImuGrade::kTactical, ErrorProfile::kMismatched));
  EXPECT_EQ(tactical.imu.gyro.bias_correlation_time_s, 300.0);
  EXPECT_TRUE(tactical.imu_unmodelled.quantization_carry);
  for (ErrorProfile p : kErrorProfiles)
    EXPECT_EQ(parse_error_profile(error_profile_name(p)), p);
  EXPECT_FALSE(parse_error_profile("typical").has_value());
}

TEST(ErrorProfiles, TrueGradeFactorScalesEveryStochasticErrorButNotTheLsb) {
  SimulatorConfig c = default_simulator_config(ImuGrade::kIndustrial);
  ASSERT_TRUE(apply_error_profile(c, ImuGrade::kIndustrial, ErrorProfile::kMismatched));
  SimulatorConfig twice = c;
  scale_imu_errors(twice, 2.0);
  for (const auto& [a, b] :
       {std::pair{&c.imu.gyro, &twice.imu.gyro}, std::pair{&c.imu.accel, &twice.imu.accel}}) {
    EXPECT_DOUBLE_EQ(b->turn_on_bias_sigma, 2.0 * a->turn_on_bias_sigma);
    EXPECT_DOUBLE_EQ(b->bias_instability_sigma, 2.0 * a->bias_instability_sigma);
    EXPECT_DOUBLE_EQ(b->bias_random_walk, 2.0 * a->bias_random_walk);
    EXPECT_DOUBLE_EQ(b->scale_factor_sigma, 2.0 * a->scale_factor_sigma);
    EXPECT_DOUBLE_EQ(b->cross_coupling_sigma, 2.0 * a->cross_coupling_sigma);
    EXPECT_DOUBLE_EQ(b->noise_density, 2.0 * a->noise_density);
    EXPECT_EQ(b->quantum, a->quantum);
    EXPECT_EQ(b->range, a->range);
    EXPECT_EQ(b->bias_correlation_time_s, a->bias_correlation_time_s);
  }
  EXPECT_DOUBLE_EQ(twice.imu.gyro_g_sensitivity_sigma, 2.0 * c.imu.gyro_g_sensitivity_sigma);
  EXPECT_DOUBLE_EQ(twice.imu_unmodelled.gyro_thermal.warmup_sigma,
                   2.0 * c.imu_unmodelled.gyro_thermal.warmup_sigma);
  EXPECT_DOUBLE_EQ(twice.imu_unmodelled.accel_coloured.sigma, 2.0 * c.imu_unmodelled.accel_coloured.sigma);
  // The simulated white noise follows: a factor 0.5 halves its standard deviation.
  ImuSensorConfig white;
  white.gyro.noise_density = 1e-3;
  SimulatorConfig w;
  w.imu = white;
  scale_imu_errors(w, 0.5);
  ImuSensor half(w.imu, 9);
  std::vector<double> x;
  for (int k = 1; k <= 20000; ++k)
    x.push_back(half.measure(level(0.01 * k), 0.01).omega_ib_b_radps.x());
  EXPECT_NEAR(std::sqrt(variance_of(x)), 0.5e-3 / 0.1, 5.0 * 5e-3 / std::sqrt(40000.0));
}

}  // namespace
}  // namespace navgw::nav
