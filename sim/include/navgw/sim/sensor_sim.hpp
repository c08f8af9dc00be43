#pragma once
// Sensor models for the simulator: exact truth (trajectory.hpp) in, sensor outputs with the error sources
// of Groves (2013) ch. 4 and 6 out. Every model is deterministic from a 64-bit seed.
//
// Randomness. std::mt19937_64's output sequence is fixed by the C++ standard; std::normal_distribution's
// is not (libstdc++ and libc++ differ), so SimRandom does its own Box-Muller transform: a seed gives the
// same outputs bit for bit with any standard library, given the same IEEE arithmetic and the same libm
// results for log, sin and cos (g++ and clang here: x86-64 SSE2, glibc's libm). Each sensor of a
// VehicleSimulator draws from its own stream, derive_seed(seed, stream), so switching one sensor off or
// changing its rate leaves the others' outputs unchanged. Draw order within a model is part of that contract.
//
// IMU (Groves (2013) §4.4): per triad, resolved in the body frame,
//   f~ = b_a(t) + (I + M_a) f + w_a,   omega~ = b_g(t) + (I + M_g) omega + G_g f + w_g,
// with the deterministic part applied by imu_model.hpp's apply_imu_errors. b(t) = turn-on bias (drawn at
// switch-on, constant for the run) + in-run bias: a first-order Gauss-Markov process (sigma, correlation
// time tau; b_k = e^(-dt/tau) b_(k-1) + sigma sqrt(1 - e^(-2 dt/tau)) w, started stationary) plus a random
// walk (b_k = b_(k-1) + q sqrt(dt) w). M: scale factors (diagonal) and cross-coupling (off-diagonal),
// drawn at switch-on. w: white noise of the output mean over dt, sigma = N / sqrt(dt) with N the angle /
// velocity random walk (rad/sqrt(s), m/s/sqrt(s)). Then saturation at the range and quantization to the
// output LSB with the residual carried to the next sample (Groves (2013) §4.4.5), so that quantization
// does not accumulate in integrated outputs.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <string_view>
#include <vector>

#include "navgw/nav/baro.hpp"
#include "navgw/nav/imu_grades.hpp"
#include "navgw/nav/imu_model.hpp"
#include "navgw/nav/kinematics.hpp"
#include "navgw/nav/magnetometer.hpp"
#include "navgw/nav/odometry.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/nav/types.hpp"
#include "navgw/sim/trajectory.hpp"

namespace navgw::nav {

// ---- Random numbers -----------------------------------------------------------------------------------

class SimRandom {
 public:
  explicit SimRandom(std::uint64_t seed) noexcept : engine_(seed) {}
  // Uniform in [0, 1) from the top 53 bits of one engine output.
  [[nodiscard]] double uniform() noexcept { return static_cast<double>(engine_() >> 11U) * 0x1.0p-53; }
  // Standard normal (Box-Muller; the second value of each pair is returned by the next call).
  [[nodiscard]] double normal() noexcept;
  [[nodiscard]] Vec3 normal3() noexcept;

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// A seed for stream `stream` of a simulation seeded with `seed` (SplitMix64 of both; Steele et al. 2014).
[[nodiscard]] std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) noexcept;

// ---- IMU ----------------------------------------------------------------------------------------------

// The error sources and the grade table are nav/imu_grades.hpp's, shared with the filters' tuning.
// ImuUnmodelledErrors adds what the filters' process model does not have (error_profiles.hpp combines
// them into the "mismatched" profile).

// A temperature-like slow drift of one triad's bias, per axis i, t the time since switch-on:
//   b_T,i(t) = a_i (1 - e^(-t / warmup_time_s)) + s_i sin(2 pi t / sine_period_s + phi_i),
// with a_i ~ N(0, warmup_sigma), s_i ~ N(0, sine_sigma), phi_i ~ U[0, 2 pi) drawn at switch-on: the die
// warming by 10-20 K after power-on, then the slow cycle of the cabin's climate control. Units of the
// triad (rad/s, m/s^2).
struct ThermalDrift {
  double warmup_sigma = 0.0;
  double warmup_time_s = 120.0;  // > 0
  double sine_sigma = 0.0;
  double sine_period_s = 1200.0;  // > 0
};

// Coloured output noise: a first-order Gauss-Markov process per axis, stationary sigma (rad/s, m/s^2),
// correlation time of seconds (vibration of the body and the mount), added to every output; the same
// exact discretisation as the in-run bias, x_k = e^(-dt/tau) x_(k-1) + sigma sqrt(1 - e^(-2 dt/tau)) w.
struct ColouredNoise {
  double sigma = 0.0;
  double correlation_time_s = 1.0;  // > 0
};

struct ImuUnmodelledErrors {
  // The IMU's axes in the vehicle frame (roll, pitch, yaw; the gateway's [vehicle] imu_mounting_deg
  // convention): C_imu_v = dcm_from_euler(mounting) (Groves (2013) eq. 2.22) takes IMU axes to vehicle
  // axes, so the IMU measures omega_imu = C_imu_v^T omega_v and f_imu = C_imu_v^T f_v.
  Euler mounting{0.0, 0.0, 0.0};
  // Position of the IMU from the truth's reference point (rear-axle centre), vehicle axes, metres: the
  // IMU feels f_v + alpha x l + omega x (omega x l) (the acceleration of a point fixed on a rigid body;
  // gravitation is the same at both points), alpha the rate's change between consecutive outputs.
  Vec3 lever_arm_v_m = Vec3::Zero();
  ThermalDrift gyro_thermal;
  ThermalDrift accel_thermal;
  ColouredNoise gyro_coloured;
  ColouredNoise accel_coloured;
  // true: quantization carries its residual (the grade's model, delta-integrating outputs); false: each
  // output is rounded on its own (a register sampled), an error of up to LSB/2 that a slowly varying input
  // turns into a bias.
  bool quantization_carry = true;
};

// One IMU output: mean angular rate and specific force over (t_s - dt_s, t_s]. Axes the device does not
// have are quiet NaN.
struct ImuMeasurement {
  double t_s = 0.0;
  double dt_s = 0.0;
  Vec3 omega_ib_b_radps = Vec3::Zero();
  Vec3 f_ib_b_mps2 = Vec3::Zero();
  bool saturated = false;  // an axis was clipped at the range this sample
};

class ImuSensor {
 public:
  // Draws the switch-on errors: turn-on biases (gyro x y z, accel x y z), then scale factors and
  // cross-coupling (gyro M row by row, accel M row by row), G_g row by row, and the initial Gauss-Markov
  // states (gyro, accel). The unmodelled errors draw from a stream of their own, derive_seed(seed, 1):
  // thermal amplitudes (gyro warm-up, sine, phase; accel the same), then the coloured-noise states (gyro,
  // accel), so that switching them on leaves every other error of the seed as it was.
  ImuSensor(const ImuSensorConfig& config, std::uint64_t seed, const ImuUnmodelledErrors& unmodelled = {});

  [[nodiscard]] const ImuSensorConfig& config() const noexcept { return config_; }
  // The switch-on errors in imu_model.hpp's form (biases: turn-on part only).
  [[nodiscard]] const ImuErrorModel& switch_on_errors() const noexcept { return switch_on_; }
  // Total biases of the last output: turn-on + Gauss-Markov + random walk.
  [[nodiscard]] Vec3 gyro_bias_radps() const noexcept;
  [[nodiscard]] Vec3 accel_bias_mps2() const noexcept;
  // The thermal drift at t_since_on_s after switch-on (ThermalDrift's equation).
  [[nodiscard]] Vec3 gyro_thermal_radps(double t_since_on_s) const noexcept;
  [[nodiscard]] Vec3 accel_thermal_mps2(double t_since_on_s) const noexcept;

  // The output over an interval of dt_s (> 0) ending at ideal.t_s, from the error-free mean rates (plus
  // the configured shocks).
  [[nodiscard]] ImuMeasurement measure(const ImuSample& ideal, double dt_s) noexcept;
  // From consecutive truth states: the ideal increment since the previous call's state (kinematics.hpp,
  // IdealImu), then measure(). The first call only primes and returns nothing.
  [[nodiscard]] std::optional<ImuMeasurement> update(const NavState& truth) noexcept;

 private:
  ImuSensorConfig config_;
  SimRandom random_;
  ImuErrorModel switch_on_;
  Vec3 gyro_markov_ = Vec3::Zero();
  Vec3 accel_markov_ = Vec3::Zero();
  Vec3 gyro_walk_ = Vec3::Zero();
  Vec3 accel_walk_ = Vec3::Zero();
  Vec3 gyro_residual_ = Vec3::Zero();  // quantization residuals carried over
  Vec3 accel_residual_ = Vec3::Zero();
  // The unmodelled errors (ImuUnmodelledErrors) and their stream.
  struct ThermalAmplitudes {
    Vec3 warmup = Vec3::Zero();
    Vec3 sine = Vec3::Zero();
    Vec3 phase_rad = Vec3::Zero();
  };
  [[nodiscard]] ImuSample mounted(const ImuSample& ideal, double dt_s) noexcept;
  ImuUnmodelledErrors unmodelled_;
  SimRandom unmodelled_random_;
  Mat3 C_imu_v_ = Mat3::Identity();
  ThermalAmplitudes gyro_thermal_;
  ThermalAmplitudes accel_thermal_;
  Vec3 gyro_coloured_ = Vec3::Zero();
  Vec3 accel_coloured_ = Vec3::Zero();
  std::optional<double> switch_on_t_s_;   // start of the first output interval
  std::optional<Vec3> previous_omega_v_;  // for the lever arm's angular acceleration
  IdealImu ideal_;
  NavState previous_;
  bool has_previous_ = false;
};

// ---- Wheels -------------------------------------------------------------------------------------------

// During [start_s, start_s + duration_s) the wheel turns at (1 + slip_ratio) times its free-rolling rate:
// > 0 spins (traction), -1 is locked (braking).
struct WheelSlipEvent {
  WheelPosition wheel = WheelPosition::kRearLeft;
  double start_s = 0.0;
  double duration_s = 0.0;
  double slip_ratio = 0.0;
};

struct WheelSensorConfig {
  double nominal_radius_m = 0.31;  // the rolling radius the ESC assumes when it computes wheel speeds
  // Actual rolling radius = nominal (1 + e_fixed + e_common + e_individual): fixed per-wheel errors, plus a
  // common error (tyre wear, pressure, load; drawn once) and individual ones (drawn per wheel). Typical
  // tyres are 1-3 % off their nominal radius, with left-right differences of a few 0.1 %.
  std::array<double, kWheelCount> radius_error_rel{};
  double radius_error_common_sigma_rel = 0.0;
  double radius_error_individual_sigma_rel = 0.0;
  // The rolling radius changes with speed (centrifugal growth of the tread) and lateral load transfer
  // (the outer wheels of a turn carry more load and roll on a smaller radius), per wheel:
  //   r = r_static (1 + k_v v^2 - k_load a_y side),  side = +1 left, -1 right,
  // v that wheel's rolling speed (m/s), a_y = v_ref yaw_rate the lateral acceleration (m/s^2, right
  // positive: a right turn loads the left wheels). Typical k_v ~ 1e-6..3e-6 s^2/m^2 (0.1-0.3 % at
  // 30 m/s), k_load ~ 1e-3 s^2/m (0.1 % per m/s^2).
  double radius_speed_coeff_s2pm2 = 0.0;
  double radius_load_coeff_s2pm = 0.0;
  std::uint32_t pulses_per_revolution = 48;  // tone-wheel teeth
  unsigned counter_bits = 10;                // pulse counters wrap modulo 2^counter_bits (1..32)
  double speed_noise_sigma_mps = 0.0;
  double speed_quantum_mps = 0.0;  // 0: not quantized
  double min_speed_mps = 0.0;      // slower wheels read 0 (and standstill), as pulse timing runs out
  std::vector<WheelSlipEvent> slip_events;
};

enum class WheelDirection : std::uint8_t { kStandstill, kForward, kBackward };

struct WheelMeasurement {
  double t_s = 0.0;
  std::array<double, kWheelCount> speed_mps{};  // signed, wheel rate times the nominal radius
  // Pulses since switch-on modulo 2^counter_bits; they count up whichever way the wheel turns (the
  // direction is separate), from a random tooth phase.
  std::array<std::uint32_t, kWheelCount> pulse_count{};
  std::array<WheelDirection, kWheelCount> direction{};
};

class WheelSensor {
 public:
  // Draws the common radius error, then the four individual ones (FL FR RL RR), then the four tooth
  // phases.
  WheelSensor(const WheelSensorConfig& config, std::uint64_t seed);

  [[nodiscard]] const WheelSensorConfig& config() const noexcept { return config_; }
  // The actual rolling radii at rest and straight ahead.
  [[nodiscard]] const std::array<double, kWheelCount>& rolling_radius_m() const noexcept { return radius_m_; }
  // The rolling radius of `wheel` in the motion of `truth` (WheelSensorConfig's speed and load model).
  [[nodiscard]] double dynamic_radius_m(std::size_t wheel, const VehicleTruth& truth) const noexcept;
  // Slip factor 1 + sum of the active events' slip ratios at t_s.
  [[nodiscard]] double slip_factor(WheelPosition wheel, double t_s) const noexcept;

  [[nodiscard]] WheelMeasurement update(const VehicleTruth& truth) noexcept;

 private:
  [[nodiscard]] double mean_slip_factor(std::size_t wheel, double t0_s, double t1_s) const noexcept;

  WheelSensorConfig config_;
  SimRandom random_;
  std::array<double, kWheelCount> radius_m_{};
  std::array<double, kWheelCount> revolutions_{};  // unsigned revolutions since switch-on, from the phase
  std::array<double, kWheelCount> previous_distance_m_{};
  double previous_t_s_ = 0.0;
  bool has_previous_ = false;
};

// ---- Steering -----------------------------------------------------------------------------------------

struct SteeringSensorConfig {
  double steering_ratio = 15.0;  // steering-wheel angle / road-wheel angle
  double offset_rad = 0.0;       // steering-wheel angle reading when driving straight
  double noise_sigma_rad = 0.0;
  double quantum_rad = 0.0;
};

// Steering-wheel angle and rate, positive steering right (odometry.hpp's sign; the DBC's is opposite).
struct SteeringMeasurement {
  double t_s = 0.0;
  double angle_rad = 0.0;
  double rate_radps = 0.0;
};

class SteeringSensor {
 public:
  SteeringSensor(const SteeringSensorConfig& config, std::uint64_t seed) noexcept
      : config_(config), random_(seed) {}
  [[nodiscard]] SteeringMeasurement update(const VehicleTruth& truth) noexcept;

 private:
  SteeringSensorConfig config_;
  SimRandom random_;
};

// ---- Barometer ----------------------------------------------------------------------------------------

struct BaroSensorConfig {
  double sea_level_pressure_pa = isa::kSeaLevelPressure_Pa;  // the weather's QNH at the start
  double weather_drift_pa_per_s = 0.0;                       // trend of the QNH (~0.1-1 hPa per hour)
  double weather_random_walk_pa_per_sqrt_s = 0.0;
  double bias_pa = 0.0;
  double noise_sigma_pa = 0.0;
  double quantum_pa = 0.0;
  double geoid_height_m = 0.0;        // N: ellipsoidal height of mean sea level at the site
  double temperature_offset_k = 0.0;  // sensor temperature above the ISA air temperature (self-heating)
  double temperature_noise_sigma_k = 0.0;
};

struct BaroMeasurement {
  double t_s = 0.0;
  double pressure_pa = 0.0;
  double temperature_k = 0.0;
};

// Static pressure of the ISA troposphere through the current QNH: p = isa_pressure_pa(H) QNH / p0 with H
// the geopotential height of the orthometric height h - N (baro.hpp: a QNH other than p0 scales the whole
// profile); temperature = ISA temperature at H + offset.
class BaroSensor {
 public:
  BaroSensor(const BaroSensorConfig& config, std::uint64_t seed) noexcept;
  [[nodiscard]] double sea_level_pressure_pa() const noexcept { return qnh_pa_; }
  [[nodiscard]] BaroMeasurement update(const NavState& truth) noexcept;

 private:
  BaroSensorConfig config_;
  SimRandom random_;
  double qnh_pa_;
  double previous_t_s_ = 0.0;
  bool has_previous_ = false;
};

// ---- Magnetometer -------------------------------------------------------------------------------------

// A local disturbance (bridge, tunnel, passing lorry): field_n (NED, sensor units) added with a
// raised-cosine envelope over [start_s, start_s + duration_s), peak at the middle.
struct MagneticAnomalyEvent {
  double start_s = 0.0;
  double duration_s = 0.0;
  Vec3 field_n = Vec3::Zero();
};

struct MagnetometerSensorConfig {
  MagneticReference earth;        // intensity (sensor units, e.g. uT), inclination, declination
  Vec3 hard_iron = Vec3::Zero();  // body frame, sensor units
  Mat3 soft_iron = Mat3::Identity();
  double noise_sigma = 0.0;
  double quantum = 0.0;
  std::vector<MagneticAnomalyEvent> anomalies;
};

// The Earth's field in NED: B [cos I cos D, cos I sin D, sin I] (heading.hpp's convention).
[[nodiscard]] Vec3 earth_field_n(const MagneticReference& earth) noexcept;

struct MagMeasurement {
  double t_s = 0.0;
  Vec3 field_b = Vec3::Zero();
};

// m = S (C_n_b (m_earth + m_anomaly)) + b + w, quantized (magnetometer.hpp's error model).
class MagnetometerSensor {
 public:
  MagnetometerSensor(const MagnetometerSensorConfig& config, std::uint64_t seed);
  [[nodiscard]] Vec3 anomaly_n(double t_s) const noexcept;
  [[nodiscard]] MagMeasurement update(const NavState& truth) noexcept;

 private:
  MagnetometerSensorConfig config_;
  SimRandom random_;
  Vec3 earth_n_;
};

// ---- GNSS ---------------------------------------------------------------------------------------------

struct GnssOutage {
  double start_s = 0.0;
  double duration_s = 0.0;
};

struct GnssSensorConfig {
  double horizontal_sigma_m = 1.0;  // per axis (north, east)
  double vertical_sigma_m = 2.0;
  double correlation_time_s = 0.0;   // Gauss-Markov position error (multipath, atmosphere); 0: white
  double velocity_sigma_mps = 0.05;  // per axis, white
  std::uint8_t satellites = 12;
  std::vector<GnssOutage> outages;  // no fix inside these intervals
};

struct GnssMeasurement {
  double t_s = 0.0;
  bool fix = false;
  Geodetic pos;
  Vec3 v_eb_n_mps = Vec3::Zero();
  std::uint8_t satellites = 0;
  double horizontal_accuracy_m = 0.0;  // reported 1-sigma, per axis
  double vertical_accuracy_m = 0.0;
  double speed_accuracy_mps = 0.0;
};

class GnssSensor {
 public:
  GnssSensor(const GnssSensorConfig& config, std::uint64_t seed);
  [[nodiscard]] bool in_outage(double t_s) const noexcept;
  [[nodiscard]] GnssMeasurement update(const NavState& truth) noexcept;

 private:
  GnssSensorConfig config_;
  SimRandom random_;
  Vec3 error_ned_m_;
  double previous_t_s_ = 0.0;
  bool has_previous_ = false;
};

// ---- The vehicle's sensor suite on one time base ----------------------------------------------------

enum class SimStream : std::uint8_t {
  kTruth,
  kImu,
  kEsc,
  kWheels,
  kSteering,
  kGear,
  kBaro,
  kMagnetometer,
  kGnss,
};
inline constexpr std::size_t kSimStreamCount = 9;
constexpr std::size_t stream_index(SimStream s) noexcept {
  return static_cast<std::size_t>(s);
}

struct SimulatorConfig {
  // Sample period of each stream in nanoseconds (kTruth: the truth output rate); 0 switches it off.
  std::array<std::int64_t, kSimStreamCount> period_ns{};
  // The simulation ends at the truth source's end or after this long, whichever comes first.
  double max_duration_s = std::numeric_limits<double>::infinity();
  ImuSensorConfig imu;                 // the navigation IMU
  ImuUnmodelledErrors imu_unmodelled;  // its errors outside the grade's model
  ImuSensorConfig esc;                 // the ESC's reduced cluster
  WheelSensorConfig wheels;
  SteeringSensorConfig steering;
  BaroSensorConfig baro;
  MagnetometerSensorConfig magnetometer;
  GnssSensorConfig gnss;
};

// A passenger car's sensors: the IMU of `imu_grade` at its output rate, the ESC cluster, wheels (0.31 m
// nominal radius, 1.5 % common and 0.2 % individual radius sigma, 48 teeth, 10-bit counters, 0.02 m/s
// noise, silent below 0.1 m/s), steering ratio 15 (0.1 deg noise), a MEMS barometer (2 Pa noise, a
// 1005 hPa low rising 0.5 hPa/h), a magnetometer in a mid-European field (48 uT, 64 deg dip, 3 deg E)
// with hard and soft iron, GNSS off. Periods: truth 10 ms, ESC 10, wheels 20, steering 10, gear 100,
// baro 40, magnetometer 40, GNSS 100 ms (when switched on).
[[nodiscard]] SimulatorConfig default_simulator_config(ImuGrade imu_grade);

// Every output due at one instant of the simulation's time base.
struct SimEpoch {
  std::int64_t t_ns = 0;  // since the truth source's start
  double t_s = 0.0;       // source time
  std::uint32_t due = 0;  // bit stream_index(s) set for each stream with an output here
  VehicleTruth truth;
  ImuMeasurement imu;
  ImuMeasurement esc;
  WheelMeasurement wheels;
  SteeringMeasurement steering;
  BaroMeasurement baro;
  MagMeasurement magnetometer;
  GnssMeasurement gnss;
  [[nodiscard]] bool has(SimStream s) const noexcept { return (due >> stream_index(s) & 1U) != 0U; }
};

enum class SimStatus : std::uint8_t {
  kOk,
  kEnd,      // past the end: nothing written
  kNoTruth,  // the truth source has no state at `epoch.t_s` (a profile sampled between its rows)
};

// Runs the sensors over a truth source on an integer-nanosecond time base: stream s is sampled at
// start + k period_ns[s]. The IMU and ESC outputs are means over their period, so their first output
// comes one period after the start.
class VehicleSimulator {
 public:
  // `truth` must outlive the simulator and must not be sampled by anyone else meanwhile.
  VehicleSimulator(TruthSource& truth, const SimulatorConfig& config, std::uint64_t seed);

  [[nodiscard]] SimStatus next(SimEpoch& epoch) noexcept;
  [[nodiscard]] double end_time_s() const noexcept { return start_s_ + static_cast<double>(end_ns_) * 1e-9; }
  [[nodiscard]] const SimulatorConfig& config() const noexcept { return config_; }
  [[nodiscard]] const ImuSensor& imu() const noexcept { return imu_; }
  [[nodiscard]] const ImuSensor& esc() const noexcept { return esc_; }
  [[nodiscard]] const WheelSensor& wheels() const noexcept { return wheels_; }
  [[nodiscard]] const BaroSensor& baro() const noexcept { return baro_; }
  [[nodiscard]] const MagnetometerSensor& magnetometer() const noexcept { return magnetometer_; }
  [[nodiscard]] const GnssSensor& gnss() const noexcept { return gnss_; }

 private:
  TruthSource* truth_;
  SimulatorConfig config_;
  ImuSensor imu_;
  ImuSensor esc_;
  WheelSensor wheels_;
  SteeringSensor steering_;
  BaroSensor baro_;
  MagnetometerSensor magnetometer_;
  GnssSensor gnss_;
  double start_s_;
  std::int64_t end_ns_;
  std::array<std::int64_t, kSimStreamCount> next_ns_{};
};

}  // namespace navgw::nav
