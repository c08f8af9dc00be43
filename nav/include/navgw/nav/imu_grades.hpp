#pragma once
// IMU grades: the error sources of an inertial sensor (Groves (2013) §4.4) as a parameter set, and the
// representative sets of the usual grades. Two users share it: the simulator draws its sensor errors from
// a set (sim/sensor_sim.hpp), and the filters take their process noise and initial bias sigmas from the
// configured grade (ekf.hpp, planar_ekf.hpp).
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "navgw/nav/rotation.hpp"
#include "navgw/nav/types.hpp"

namespace navgw::nav {

// Errors of one triad (gyros or accelerometers), each a per-axis 1-sigma value in SI units: rad/s (gyro)
// or m/s^2 (accelerometer) unless stated.
struct InertialTriadErrors {
  double turn_on_bias_sigma = 0.0;         // constant over a run, drawn at switch-on
  double bias_instability_sigma = 0.0;     // in-run Gauss-Markov bias, stationary sigma
  double bias_correlation_time_s = 300.0;  // its correlation time (> 0)
  double bias_random_walk = 0.0;           // rad/s/sqrt(s) or m/s^2/sqrt(s)
  double scale_factor_sigma = 0.0;         // dimensionless
  double cross_coupling_sigma = 0.0;       // dimensionless, each off-diagonal element
  double noise_density = 0.0;              // ARW rad/sqrt(s) or VRW m/s/sqrt(s)
  double quantum = 0.0;                    // output LSB; 0: not quantized
  double range = 0.0;                      // saturation at +-range; 0: none
};

// Which axes a device has (a car's ESC cluster: yaw rate, longitudinal and lateral acceleration).
struct ImuAxes {
  std::array<bool, 3> gyro{true, true, true};
  std::array<bool, 3> accel{true, true, true};
};

// A mechanical shock at the IMU (pothole, kerb strike): over [start_s, start_s + duration_s) the ideal
// angular rate and specific force get a (+1/2, -1, +1/2) x peak pattern in three equal thirds, applied to
// each output as the pattern's mean over its interval. The pattern integrates to zero and so does its first
// moment: the shock changes neither attitude, velocity nor position over the event, so the truth
// trajectory stays valid, but its peak can exceed the sensor's range and be clipped. With duration_s three
// output periods, aligned to the outputs, the three outputs get exactly +peak/2, -peak, +peak/2.
struct ImuShockEvent {
  double start_s = 0.0;
  double duration_s = 0.0;
  Vec3 peak_omega_ib_b_radps = Vec3::Zero();
  Vec3 peak_f_ib_b_mps2 = Vec3::Zero();
};

struct ImuSensorConfig {
  InertialTriadErrors gyro;
  InertialTriadErrors accel;
  double gyro_g_sensitivity_sigma = 0.0;  // rad/s per m/s^2, each element of G_g
  ImuAxes axes;
  // The device's usual output rate. VehicleSimulator samples at SimulatorConfig::period_ns, which
  // default_simulator_config takes from here.
  double output_rate_hz = 100.0;
  std::vector<ImuShockEvent> shocks;
};

enum class ImuGrade : std::uint8_t { kConsumer, kIndustrial, kTactical, kNavigation, kAutomotiveEsc };
inline constexpr std::array<ImuGrade, 5> kImuGrades{ImuGrade::kConsumer, ImuGrade::kIndustrial,
                                                    ImuGrade::kTactical, ImuGrade::kNavigation,
                                                    ImuGrade::kAutomotiveEsc};

// Representative parameter sets (docs nav-notes table; turn-on sigma = "tuned sigma" where it gives one):
//  consumer MEMS (ICM-20602 class): gyro 200 deg/h turn-on, 10 deg/h instability, ARW 0.2 deg/sqrt(h),
//    SF and cross-coupling 0.5 %, 0.0153 deg/s LSB (+-500 deg/s); accel 1 mg, 0.05 mg, VRW
//    0.2 m/s/sqrt(h), 0.5 %, 1.2e-3 m/s^2 LSB (+-4 g).
//  industrial MEMS (ADIS16465 class): gyro 25 deg/h, 2 deg/h, 0.1 deg/sqrt(h), SF 0.1 %, cross 0.05 %,
//    0.00625 deg/s LSB (+-125 deg/s); accel 0.2 mg, 3.6 ug, 0.1 m/s/sqrt(h), 0.1 %, 0.05 %, 2.45e-3 m/s^2
//    LSB (+-8 g).
//  tactical (HG1700 class): gyro 1 deg/h, 0.1 deg/h, 0.1 deg/sqrt(h), SF 150 ppm, cross 100 ppm;
//    accel 1 mg, 0.05 mg, 0.05 m/s/sqrt(h), 300 ppm, 100 ppm; increments with negligible quantization.
//  navigation grade: gyro 0.03 deg/h, 0.003 deg/h, 0.003 deg/sqrt(h), 5 ppm; accel 0.015 mg, 5 ug,
//    0.03 m/s/sqrt(h), 10 ppm.
//  automotive ESC cluster (yaw rate + ax + ay only): gyro 0.5 deg/s turn-on (0.1-1 deg/s before
//    calibration), 0.05 deg/s instability, 0.1 deg/s rms noise at 100 Hz, SF and cross-coupling 1 %,
//    0.01 deg/s LSB (+-100 deg/s); accel 10 mg turn-on, 1 mg instability, 0.05 m/s^2 rms at 100 Hz, 1 %,
//    0.01 m/s^2 LSB (+-2 g).
// Bias correlation time 300 s throughout; output rate 100 Hz.
[[nodiscard]] ImuSensorConfig imu_grade_config(ImuGrade grade) noexcept;
[[nodiscard]] std::string_view imu_grade_name(ImuGrade grade) noexcept;
// "consumer", "industrial", "tactical", "navigation", "esc".
[[nodiscard]] std::optional<ImuGrade> parse_imu_grade(std::string_view name) noexcept;

}  // namespace navgw::nav
