#include "navgw/sim/sensor_sim.hpp"

#include <algorithm>
#include <cmath>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double quantize(double x, double quantum) noexcept {
  return quantum > 0.0 ? std::round(x / quantum) * quantum : x;
}

// Saturation, then quantization with the residual carried over (Groves (2013) §4.4.5) or, without
// `carry`, each output rounded on its own.
double finish_axis(double x, const InertialTriadErrors& e, bool carry, double& residual,
                   bool& saturated) noexcept {
  if (e.range > 0.0 && std::abs(x) > e.range) {
    x = std::copysign(e.range, x);
    saturated = true;
  }
  if (e.quantum > 0.0) {
    const double v = carry ? x + residual : x;
    const double q = std::round(v / e.quantum) * e.quantum;
    residual = v - q;
    x = q;
  }
  return x;
}

// One step of a first-order Gauss-Markov process (exact discretisation), the white draw w given.
double markov_step(double b, double sigma, double tau_s, double dt_s, double w) noexcept {
  if (!(sigma > 0.0) || !(tau_s > 0.0)) return 0.0;
  const double phi = std::exp(-dt_s / tau_s);
  return phi * b + sigma * std::sqrt(std::max(0.0, 1.0 - phi * phi)) * w;
}

Mat3 draw_scale_and_coupling(SimRandom& random, double scale_sigma, double coupling_sigma) noexcept {
  Mat3 M;
  for (Eigen::Index r = 0; r < 3; ++r)
    for (Eigen::Index c = 0; c < 3; ++c)
      M(r, c) = (r == c ? scale_sigma : coupling_sigma) * random.normal();
  return M;
}

// Mean of a shock's (+1/2, -1, +1/2) pattern (per unit peak) over (t0_s, t1_s]: the overlap with each
// third weighted by its level.
double shock_mean(const ImuShockEvent& shock, double t0_s, double t1_s) noexcept {
  if (!(shock.duration_s > 0.0) || !(t1_s > t0_s)) return 0.0;
  const double third = shock.duration_s / 3.0;
  constexpr std::array<double, 3> kLevel{0.5, -1.0, 0.5};
  double integral = 0.0;
  for (std::size_t k = 0; k < kLevel.size(); ++k) {
    const double a = shock.start_s + static_cast<double>(k) * third;
    const double overlap = std::min(t1_s, a + third) - std::max(t0_s, a);
    if (overlap > 0.0) integral += kLevel[k] * overlap;
  }
  return integral / (t1_s - t0_s);
}

// a (1 - e^(-t/tau_w)) + s sin(2 pi t / P + phi) per axis (ThermalDrift).
Vec3 thermal(const ThermalDrift& d, const Vec3& warmup, const Vec3& sine, const Vec3& phase_rad,
             double t_s) noexcept {
  const double rise = 1.0 - std::exp(-t_s / d.warmup_time_s);
  Vec3 b;
  for (Eigen::Index i = 0; i < 3; ++i)
    b(i) = warmup(i) * rise + sine(i) * std::sin(2.0 * kPi * t_s / d.sine_period_s + phase_rad(i));
  return b;
}

bool is_left(std::size_t wheel) noexcept {
  const auto w = static_cast<WheelPosition>(wheel);
  return w == WheelPosition::kFrontLeft || w == WheelPosition::kRearLeft;
}

bool inside(double t_s, double start_s, double duration_s) noexcept {
  return t_s >= start_s && t_s < start_s + duration_s;
}

}  // namespace

// ---- Random numbers -----------------------------------------------------------------------------------

double SimRandom::normal() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = (static_cast<double>(engine_() >> 11U) + 1.0) * 0x1.0p-53;  // (0, 1]
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return r * std::cos(2.0 * kPi * u2);
}

Vec3 SimRandom::normal3() noexcept {
  const double x = normal();
  const double y = normal();
  const double z = normal();
  return {x, y, z};
}

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1U);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

// ---- IMU ----------------------------------------------------------------------------------------------

ImuSensor::ImuSensor(const ImuSensorConfig& config, std::uint64_t seed, const ImuUnmodelledErrors& unmodelled)
    : config_(config),
      random_(seed),
      unmodelled_(unmodelled),
      unmodelled_random_(derive_seed(seed, 1)),
      C_imu_v_(dcm_from_euler(unmodelled.mounting)) {
  switch_on_.gyro_bias_radps = config.gyro.turn_on_bias_sigma * random_.normal3();
  switch_on_.accel_bias_mps2 = config.accel.turn_on_bias_sigma * random_.normal3();
  switch_on_.M_g =
      draw_scale_and_coupling(random_, config.gyro.scale_factor_sigma, config.gyro.cross_coupling_sigma);
  switch_on_.M_a =
      draw_scale_and_coupling(random_, config.accel.scale_factor_sigma, config.accel.cross_coupling_sigma);
  switch_on_.G_g_radps_per_mps2 =
      draw_scale_and_coupling(random_, config.gyro_g_sensitivity_sigma, config.gyro_g_sensitivity_sigma);
  gyro_markov_ = config.gyro.bias_instability_sigma * random_.normal3();
  accel_markov_ = config.accel.bias_instability_sigma * random_.normal3();
  const auto draw_thermal = [this](const ThermalDrift& d, ThermalAmplitudes& a) {
    a.warmup = d.warmup_sigma * unmodelled_random_.normal3();
    a.sine = d.sine_sigma * unmodelled_random_.normal3();
    for (Eigen::Index i = 0; i < 3; ++i)
      a.phase_rad(i) = 2.0 * kPi * unmodelled_random_.uniform();
  };
  draw_thermal(unmodelled.gyro_thermal, gyro_thermal_);
  draw_thermal(unmodelled.accel_thermal, accel_thermal_);
  gyro_coloured_ = unmodelled.gyro_coloured.sigma * unmodelled_random_.normal3();
  accel_coloured_ = unmodelled.accel_coloured.sigma * unmodelled_random_.normal3();
}

Vec3 ImuSensor::gyro_thermal_radps(double t_since_on_s) const noexcept {
  return thermal(unmodelled_.gyro_thermal, gyro_thermal_.warmup, gyro_thermal_.sine, gyro_thermal_.phase_rad,
                 t_since_on_s);
}

Vec3 ImuSensor::accel_thermal_mps2(double t_since_on_s) const noexcept {
  return thermal(unmodelled_.accel_thermal, accel_thermal_.warmup, accel_thermal_.sine,
                 accel_thermal_.phase_rad, t_since_on_s);
}

ImuSample ImuSensor::mounted(const ImuSample& ideal, double dt_s) noexcept {
  const Vec3& omega = ideal.omega_ib_b_radps;
  // The mean rates of consecutive intervals differ by alpha dt (to first order).
  const Vec3 alpha =
      previous_omega_v_ && dt_s > 0.0 ? Vec3((omega - *previous_omega_v_) / dt_s) : Vec3::Zero();
  previous_omega_v_ = omega;
  const Vec3& l = unmodelled_.lever_arm_v_m;
  const Euler& m = unmodelled_.mounting;
  if (l.isZero(0.0) && m.roll_rad == 0.0 && m.pitch_rad == 0.0 && m.yaw_rad == 0.0) return ideal;
  ImuSample s = ideal;
  s.omega_ib_b_radps = C_imu_v_.transpose() * omega;
  s.f_ib_b_mps2 = C_imu_v_.transpose() * (ideal.f_ib_b_mps2 + alpha.cross(l) + omega.cross(omega.cross(l)));
  return s;
}

Vec3 ImuSensor::gyro_bias_radps() const noexcept {
  return switch_on_.gyro_bias_radps + gyro_markov_ + gyro_walk_;
}

Vec3 ImuSensor::accel_bias_mps2() const noexcept {
  return switch_on_.accel_bias_mps2 + accel_markov_ + accel_walk_;
}

ImuMeasurement ImuSensor::measure(const ImuSample& ideal, double dt_s) noexcept {
  const InertialTriadErrors& g = config_.gyro;
  const InertialTriadErrors& a = config_.accel;
  // Every draw happens whatever the parameters, so that the stream stays aligned between configurations.
  const Vec3 w_gyro_markov = random_.normal3();
  const Vec3 w_accel_markov = random_.normal3();
  const Vec3 w_gyro_walk = random_.normal3();
  const Vec3 w_accel_walk = random_.normal3();
  const Vec3 w_gyro = random_.normal3();
  const Vec3 w_accel = random_.normal3();
  const Vec3 w_gyro_coloured = unmodelled_random_.normal3();
  const Vec3 w_accel_coloured = unmodelled_random_.normal3();
  const ColouredNoise& cg = unmodelled_.gyro_coloured;
  const ColouredNoise& ca = unmodelled_.accel_coloured;
  for (Eigen::Index i = 0; i < 3; ++i) {
    gyro_coloured_(i) =
        markov_step(gyro_coloured_(i), cg.sigma, cg.correlation_time_s, dt_s, w_gyro_coloured(i));
    accel_coloured_(i) =
        markov_step(accel_coloured_(i), ca.sigma, ca.correlation_time_s, dt_s, w_accel_coloured(i));
  }
  if (!switch_on_t_s_) switch_on_t_s_ = ideal.t_s - dt_s;
  const double t_on_s = ideal.t_s - *switch_on_t_s_;
  for (Eigen::Index i = 0; i < 3; ++i) {
    gyro_markov_(i) = markov_step(gyro_markov_(i), g.bias_instability_sigma, g.bias_correlation_time_s, dt_s,
                                  w_gyro_markov(i));
    accel_markov_(i) = markov_step(accel_markov_(i), a.bias_instability_sigma, a.bias_correlation_time_s,
                                   dt_s, w_accel_markov(i));
  }
  const double root_dt = std::sqrt(dt_s);
  gyro_walk_ += g.bias_random_walk * root_dt * w_gyro_walk;
  accel_walk_ += a.bias_random_walk * root_dt * w_accel_walk;

  ImuErrorModel model = switch_on_;
  model.gyro_bias_radps = gyro_bias_radps();
  model.accel_bias_mps2 = accel_bias_mps2();
  ImuSample shaken = mounted(ideal, dt_s);
  for (const ImuShockEvent& shock : config_.shocks) {
    const double k = shock_mean(shock, ideal.t_s - dt_s, ideal.t_s);
    shaken.omega_ib_b_radps += k * shock.peak_omega_ib_b_radps;
    shaken.f_ib_b_mps2 += k * shock.peak_f_ib_b_mps2;
  }
  const ImuSample erred = apply_imu_errors(model, shaken);

  ImuMeasurement m;
  m.t_s = ideal.t_s;
  m.dt_s = dt_s;
  const Vec3 omega = erred.omega_ib_b_radps + (g.noise_density / root_dt) * w_gyro + gyro_coloured_ +
                     gyro_thermal_radps(t_on_s);
  const Vec3 f = erred.f_ib_b_mps2 + (a.noise_density / root_dt) * w_accel + accel_coloured_ +
                 accel_thermal_mps2(t_on_s);
  const bool carry = unmodelled_.quantization_carry;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const double wx = finish_axis(omega(k), g, carry, gyro_residual_(k), m.saturated);
    const double fx = finish_axis(f(k), a, carry, accel_residual_(k), m.saturated);
    m.omega_ib_b_radps(k) = config_.axes.gyro[i] ? wx : kNaN;
    m.f_ib_b_mps2(k) = config_.axes.accel[i] ? fx : kNaN;
  }
  return m;
}

std::optional<ImuMeasurement> ImuSensor::update(const NavState& truth) noexcept {
  if (!has_previous_ || !(truth.t_s > previous_.t_s)) {
    if (!has_previous_) {
      previous_ = truth;
      has_previous_ = true;
    }
    return std::nullopt;
  }
  const ImuIncrement increment = ideal_.next(previous_, truth);
  previous_ = truth;
  return measure(to_sample(increment), increment.dt_s);
}

// ---- Wheels -------------------------------------------------------------------------------------------

WheelSensor::WheelSensor(const WheelSensorConfig& config, std::uint64_t seed)
    : config_(config), random_(seed) {
  const double common = config.radius_error_common_sigma_rel * random_.normal();
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    const double individual = config.radius_error_individual_sigma_rel * random_.normal();
    radius_m_[i] = config.nominal_radius_m * (1.0 + config.radius_error_rel[i] + common + individual);
  }
  const double teeth = std::max(1.0, static_cast<double>(config.pulses_per_revolution));
  for (double& r : revolutions_)
    r = random_.uniform() / teeth;
}

double WheelSensor::slip_factor(WheelPosition wheel, double t_s) const noexcept {
  double f = 1.0;
  for (const WheelSlipEvent& e : config_.slip_events) {
    if (e.wheel == wheel && inside(t_s, e.start_s, e.duration_s)) f += e.slip_ratio;
  }
  return f;
}

double WheelSensor::mean_slip_factor(std::size_t wheel, double t0_s, double t1_s) const noexcept {
  const auto w = static_cast<WheelPosition>(wheel);
  if (!(t1_s > t0_s)) return slip_factor(w, t1_s);
  double f = 1.0;
  for (const WheelSlipEvent& e : config_.slip_events) {
    if (e.wheel != w) continue;
    const double overlap = std::min(t1_s, e.start_s + e.duration_s) - std::max(t0_s, e.start_s);
    if (overlap > 0.0) f += e.slip_ratio * overlap / (t1_s - t0_s);
  }
  return f;
}

double WheelSensor::dynamic_radius_m(std::size_t wheel, const VehicleTruth& truth) const noexcept {
  const double v = truth.wheel_speed_mps[wheel];
  const double a_y = truth.speed_mps * truth.yaw_rate_radps;  // centripetal, right positive
  const double side = is_left(wheel) ? 1.0 : -1.0;
  return radius_m_[wheel] *
         (1.0 + config_.radius_speed_coeff_s2pm2 * v * v - config_.radius_load_coeff_s2pm * a_y * side);
}

WheelMeasurement WheelSensor::update(const VehicleTruth& truth) noexcept {
  WheelMeasurement m;
  const double t = truth.nav.t_s;
  m.t_s = t;
  const unsigned bits = std::clamp(config_.counter_bits, 1U, 32U);
  const std::uint64_t mask = (std::uint64_t{1} << bits) - 1U;
  const double teeth = static_cast<double>(std::max<std::uint32_t>(1U, config_.pulses_per_revolution));
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    const double w_noise = random_.normal();
    // The wheel turns at s (1 + slip) / r; the ESC multiplies the rate by its nominal radius.
    const double rolling = truth.wheel_speed_mps[i] * slip_factor(static_cast<WheelPosition>(i), t);
    const double radius_m = dynamic_radius_m(i, truth);
    double speed = rolling * config_.nominal_radius_m / radius_m;
    if (rolling != 0.0) speed += config_.speed_noise_sigma_mps * w_noise;
    if (std::abs(speed) < config_.min_speed_mps) speed = 0.0;
    speed = quantize(speed, config_.speed_quantum_mps);
    m.speed_mps[i] = speed;
    m.direction[i] = speed > 0.0 ? WheelDirection::kForward
                                 : (speed < 0.0 ? WheelDirection::kBackward : WheelDirection::kStandstill);
    if (has_previous_) {
      const double rolled_m = std::abs(truth.wheel_distance_m[i] - previous_distance_m_[i]);
      revolutions_[i] += rolled_m * mean_slip_factor(i, previous_t_s_, t) / (2.0 * kPi * radius_m);
    }
    previous_distance_m_[i] = truth.wheel_distance_m[i];
    m.pulse_count[i] = static_cast<std::uint32_t>(static_cast<std::uint64_t>(revolutions_[i] * teeth) & mask);
  }
  previous_t_s_ = t;
  has_previous_ = true;
  return m;
}

// ---- Steering -----------------------------------------------------------------------------------------

SteeringMeasurement SteeringSensor::update(const VehicleTruth& truth) noexcept {
  SteeringMeasurement m;
  m.t_s = truth.nav.t_s;
  const double angle = config_.steering_ratio * truth.steering_angle_rad + config_.offset_rad +
                       config_.noise_sigma_rad * random_.normal();
  m.angle_rad = quantize(angle, config_.quantum_rad);
  m.rate_radps = config_.steering_ratio * truth.steering_rate_radps;
  return m;
}

// ---- Barometer ----------------------------------------------------------------------------------------

BaroSensor::BaroSensor(const BaroSensorConfig& config, std::uint64_t seed) noexcept
    : config_(config), random_(seed), qnh_pa_(config.sea_level_pressure_pa) {}

BaroMeasurement BaroSensor::update(const NavState& truth) noexcept {
  const double dt = has_previous_ ? std::max(0.0, truth.t_s - previous_t_s_) : 0.0;
  previous_t_s_ = truth.t_s;
  has_previous_ = true;
  const double w_weather = random_.normal();
  const double w_pressure = random_.normal();
  const double w_temperature = random_.normal();
  qnh_pa_ += config_.weather_drift_pa_per_s * dt +
             config_.weather_random_walk_pa_per_sqrt_s * std::sqrt(dt) * w_weather;
  // Geopotential height of the orthometric height z: H = R z / (R + z) (inverse of baro.hpp's conversion).
  const double z = truth.pos.h_m - config_.geoid_height_m;
  const double H = isa::kEarthRadius_m * z / (isa::kEarthRadius_m + z);
  const double p = isa_pressure_pa(H) * qnh_pa_ / isa::kSeaLevelPressure_Pa;
  BaroMeasurement m;
  m.t_s = truth.t_s;
  m.pressure_pa = quantize(p + config_.bias_pa + config_.noise_sigma_pa * w_pressure, config_.quantum_pa);
  const double air_k =
      std::max(isa::kSeaLevelTemperature_K - isa::kLapseRate_Kpm * H, isa::kTropopauseTemperature_K);
  m.temperature_k = air_k + config_.temperature_offset_k + config_.temperature_noise_sigma_k * w_temperature;
  return m;
}

// ---- Magnetometer -------------------------------------------------------------------------------------

Vec3 earth_field_n(const MagneticReference& earth) noexcept {
  const double horizontal = earth.field_strength * std::cos(earth.inclination_rad);
  return {horizontal * std::cos(earth.declination_rad), horizontal * std::sin(earth.declination_rad),
          earth.field_strength * std::sin(earth.inclination_rad)};
}

MagnetometerSensor::MagnetometerSensor(const MagnetometerSensorConfig& config, std::uint64_t seed)
    : config_(config), random_(seed), earth_n_(earth_field_n(config.earth)) {}

Vec3 MagnetometerSensor::anomaly_n(double t_s) const noexcept {
  Vec3 field = Vec3::Zero();
  for (const MagneticAnomalyEvent& e : config_.anomalies) {
    if (inside(t_s, e.start_s, e.duration_s)) {
      field += e.field_n * 0.5 * (1.0 - std::cos(2.0 * kPi * (t_s - e.start_s) / e.duration_s));
    }
  }
  return field;
}

MagMeasurement MagnetometerSensor::update(const NavState& truth) noexcept {
  const Vec3 w = random_.normal3();
  const Vec3 m_b = truth.C_b_n.transpose() * (earth_n_ + anomaly_n(truth.t_s));
  const Vec3 meas = config_.soft_iron * m_b + config_.hard_iron + config_.noise_sigma * w;
  MagMeasurement m;
  m.t_s = truth.t_s;
  for (Eigen::Index i = 0; i < 3; ++i)
    m.field_b(i) = quantize(meas(i), config_.quantum);
  return m;
}

// ---- GNSS ---------------------------------------------------------------------------------------------

GnssSensor::GnssSensor(const GnssSensorConfig& config, std::uint64_t seed) : config_(config), random_(seed) {
  const Vec3 sigma(config.horizontal_sigma_m, config.horizontal_sigma_m, config.vertical_sigma_m);
  error_ned_m_ = sigma.cwiseProduct(random_.normal3());
}

bool GnssSensor::in_outage(double t_s) const noexcept {
  return std::any_of(config_.outages.begin(), config_.outages.end(),
                     [t_s](const GnssOutage& o) { return inside(t_s, o.start_s, o.duration_s); });
}

GnssMeasurement GnssSensor::update(const NavState& truth) noexcept {
  const double dt = has_previous_ ? std::max(0.0, truth.t_s - previous_t_s_) : 0.0;
  const bool first = !has_previous_;
  previous_t_s_ = truth.t_s;
  has_previous_ = true;
  const Vec3 sigma(config_.horizontal_sigma_m, config_.horizontal_sigma_m, config_.vertical_sigma_m);
  const Vec3 w_position = random_.normal3();
  const Vec3 w_velocity = random_.normal3();
  if (!first) {
    if (config_.correlation_time_s > 0.0) {
      for (Eigen::Index i = 0; i < 3; ++i) {
        error_ned_m_(i) =
            markov_step(error_ned_m_(i), sigma(i), config_.correlation_time_s, dt, w_position(i));
      }
    } else {
      error_ned_m_ = sigma.cwiseProduct(w_position);
    }
  }
  GnssMeasurement m;
  m.t_s = truth.t_s;
  m.fix = !in_outage(truth.t_s);
  if (!m.fix) {
    m.pos = {kNaN, kNaN, kNaN};
    m.v_eb_n_mps = Vec3::Constant(kNaN);
    m.horizontal_accuracy_m = m.vertical_accuracy_m = m.speed_accuracy_mps = kNaN;
    return m;
  }
  m.pos = geodetic_from_ned(error_ned_m_, truth.pos);
  m.v_eb_n_mps = truth.v_eb_n_mps + config_.velocity_sigma_mps * w_velocity;
  m.satellites = config_.satellites;
  m.horizontal_accuracy_m = config_.horizontal_sigma_m;
  m.vertical_accuracy_m = config_.vertical_sigma_m;
  m.speed_accuracy_mps = config_.velocity_sigma_mps;
  return m;
}

// ---- Simulator ----------------------------------------------------------------------------------------

SimulatorConfig default_simulator_config(ImuGrade imu_grade) {
  SimulatorConfig c;
  c.imu = imu_grade_config(imu_grade);
  c.esc = imu_grade_config(ImuGrade::kAutomotiveEsc);
  const auto ms = [](std::int64_t v) { return v * 1'000'000; };
  c.period_ns[stream_index(SimStream::kTruth)] = ms(10);
  c.period_ns[stream_index(SimStream::kImu)] = std::llround(1e9 / c.imu.output_rate_hz);
  c.period_ns[stream_index(SimStream::kEsc)] = ms(10);
  c.period_ns[stream_index(SimStream::kWheels)] = ms(20);
  c.period_ns[stream_index(SimStream::kSteering)] = ms(10);
  c.period_ns[stream_index(SimStream::kGear)] = ms(100);
  c.period_ns[stream_index(SimStream::kBaro)] = ms(40);
  c.period_ns[stream_index(SimStream::kMagnetometer)] = ms(40);
  c.period_ns[stream_index(SimStream::kGnss)] = 0;

  c.wheels.radius_error_common_sigma_rel = 0.015;
  c.wheels.radius_error_individual_sigma_rel = 0.002;
  c.wheels.speed_noise_sigma_mps = 0.02;
  c.wheels.min_speed_mps = 0.1;

  c.steering.noise_sigma_rad = 0.1 * kDegToRad;

  c.baro.sea_level_pressure_pa = 100500.0;
  c.baro.weather_drift_pa_per_s = 50.0 / 3600.0;
  c.baro.weather_random_walk_pa_per_sqrt_s = 0.2;
  c.baro.noise_sigma_pa = 2.0;
  c.baro.temperature_offset_k = 5.0;
  c.baro.temperature_noise_sigma_k = 0.05;

  c.magnetometer.earth = {48.0, 64.0 * kDegToRad, 3.0 * kDegToRad};
  c.magnetometer.hard_iron = Vec3(8.0, -4.0, 15.0);
  c.magnetometer.soft_iron << 1.04, 0.02, -0.01,  //
      0.02, 0.97, 0.015,                          //
      -0.01, 0.015, 1.01;
  c.magnetometer.noise_sigma = 0.1;

  c.gnss.correlation_time_s = 30.0;
  return c;
}

VehicleSimulator::VehicleSimulator(TruthSource& truth, const SimulatorConfig& config, std::uint64_t seed)
    : truth_(&truth),
      config_(config),
      imu_(config.imu, derive_seed(seed, stream_index(SimStream::kImu)), config.imu_unmodelled),
      esc_(config.esc, derive_seed(seed, stream_index(SimStream::kEsc))),
      wheels_(config.wheels, derive_seed(seed, stream_index(SimStream::kWheels))),
      steering_(config.steering, derive_seed(seed, stream_index(SimStream::kSteering))),
      baro_(config.baro, derive_seed(seed, stream_index(SimStream::kBaro))),
      magnetometer_(config.magnetometer, derive_seed(seed, stream_index(SimStream::kMagnetometer))),
      gnss_(config.gnss, derive_seed(seed, stream_index(SimStream::kGnss))),
      start_s_(truth.start_time_s()) {
  const double duration_s = std::min(truth.end_time_s() - start_s_, config.max_duration_s);
  end_ns_ = std::llround(std::max(0.0, duration_s) * 1e9);
  for (std::size_t s = 0; s < kSimStreamCount; ++s) {
    next_ns_[s] = config.period_ns[s] > 0 ? 0 : std::numeric_limits<std::int64_t>::max();
  }
}

SimStatus VehicleSimulator::next(SimEpoch& epoch) noexcept {
  const std::int64_t t_ns = *std::min_element(next_ns_.begin(), next_ns_.end());
  if (t_ns > end_ns_) return SimStatus::kEnd;
  epoch.t_ns = t_ns;
  epoch.t_s = start_s_ + static_cast<double>(t_ns) * 1e-9;
  if (!truth_->sample(epoch.t_s, epoch.truth)) return SimStatus::kNoTruth;
  epoch.due = 0;
  const VehicleTruth& truth = epoch.truth;
  for (std::size_t s = 0; s < kSimStreamCount; ++s) {
    if (next_ns_[s] != t_ns) continue;
    next_ns_[s] += config_.period_ns[s];
    bool produced = true;
    switch (static_cast<SimStream>(s)) {
      case SimStream::kTruth:
      case SimStream::kGear:
        break;
      case SimStream::kImu:
        if (auto m = imu_.update(truth.nav)) {
          epoch.imu = *m;
        } else {
          produced = false;
        }
        break;
      case SimStream::kEsc:
        if (auto m = esc_.update(truth.nav)) {
          epoch.esc = *m;
        } else {
          produced = false;
        }
        break;
      case SimStream::kWheels:
        epoch.wheels = wheels_.update(truth);
        break;
      case SimStream::kSteering:
        epoch.steering = steering_.update(truth);
        break;
      case SimStream::kBaro:
        epoch.baro = baro_.update(truth.nav);
        break;
      case SimStream::kMagnetometer:
        epoch.magnetometer = magnetometer_.update(truth.nav);
        break;
      case SimStream::kGnss:
        epoch.gnss = gnss_.update(truth.nav);
        break;
    }
    if (produced) epoch.due |= 1U << s;
  }
  return SimStatus::kOk;
}

}  // namespace navgw::nav
