// The scenarios of `navgw sim`: a built-in one (sim/scenarios.hpp), a TOML scenario file, or a Groves motion
// profile, each with the sensors' configuration it implies.
//
// Scenario files (TOML; every key is checked, errors name the file, line and key path):
//   name = "my drive"
//   [start]    lat_deg, lon_deg (required), h_m, heading_deg, speed_mps, grade_percent
//   [vehicle]  wheelbase_m, track_front_m, track_rear_m, roll_deg_per_g, wheel_radius_m, steering_ratio
//   [[segment]] type = "straight" (distance_m | duration_s), "speed" (speed_kmh | speed_mps, accel_mps2),
//               "turn" (direction = "left" | "right", radius_m, angle_deg, transition_s), "stop"
//               (duration_s, park), "grade" (grade_percent, distance_m), "hill" (grade_percent,
//               length_m, transition_m)
//   [sensors]  grade = "industrial", gnss = true (or a [sensors.gnss] table), errors = "matched" |
//              "mismatched" (sim/error_profiles.hpp; mismatched: consumer and industrial only),
//              true_grade_factor (> 0, default 1: the IMU's stochastic errors times this)
//   [sensors.imu]     mounting_deg = [roll, pitch, yaw] (the IMU's axes in the vehicle frame),
//                     lever_arm_m = [x, y, z] (IMU from the rear-axle centre, vehicle axes),
//                     quantization_carry (true: the residual is carried); over the error profile's
//   [sensors.wheels]  radius_error_percent = [FL, FR, RL, RR], radius_common_sigma_percent,
//                     radius_individual_sigma_percent, radius_speed_coeff_s2pm2, radius_load_coeff_s2pm
//                     (sensor_sim.hpp's tyre model), pulses_per_revolution, speed_noise_mps,
//                     min_speed_mps; [[sensors.wheels.slip]] wheel = "FL", start_s, duration_s, slip_ratio
//   [sensors.baro]    qnh_hpa, drift_hpa_per_h, random_walk_pa_per_sqrt_s, noise_pa, bias_pa,
//                     geoid_height_m
//   [sensors.magnetometer] intensity_ut, inclination_deg, declination_deg, hard_iron_ut = [x, y, z],
//                     soft_iron = [[..], [..], [..]], noise_ut; [[sensors.magnetometer.anomaly]] start_s,
//                     duration_s, field_ned_ut = [n, e, d]
//   [sensors.gnss]    horizontal_sigma_m, vertical_sigma_m, velocity_sigma_mps, correlation_time_s,
//                     satellites; [[sensors.gnss.outage]] start_s, duration_s
//   [sensors.latency_ms] imu, esc, wheels, steering, gear, baro, magnetometer, gnss: each sensor's own
//                     delay from measurement to transmission (0..1000 ms, default 0), added to the bus
//                     latency: the frames carry the values of that much earlier
//
// Errors: ConfigError for a scenario file's syntax or keys ("file:line: key.path: reason"), InputError for
// the rest (a trajectory that cannot be built, an unreadable profile, an unknown built-in name).
#pragma once

#include <optional>
#include <string>

#include "navgw/nav/imu_grades.hpp"
#include "navgw/sim/error_profiles.hpp"
#include "navgw/sim/sensor_sim.hpp"
#include "navgw/sim/trajectory.hpp"

namespace navgw::gw {

// Each sensor's delay from measurement to transmission (scenario [sensors.latency_ms]).
struct SensorLatencies {
  double imu_s = 0.0, esc_s = 0.0, wheels_s = 0.0, steering_s = 0.0, gear_s = 0.0, baro_s = 0.0,
         magnetometer_s = 0.0, gnss_s = 0.0;
};

// The `navgw sim` options that take precedence over a scenario file's [sensors] keys.
struct ScenarioOverrides {
  std::optional<nav::ImuGrade> grade;
  std::optional<nav::ErrorProfile> errors;
  std::optional<double> true_grade_factor;  // > 0
};

struct Scenario {
  std::string name;
  SensorLatencies latency;
  std::optional<nav::SegmentTrajectory> segments;  // exactly one of segments and profile
  std::optional<nav::ProfileTrajectory> profile;
  nav::ImuGrade grade = nav::ImuGrade::kIndustrial;
  nav::ErrorProfile errors = nav::ErrorProfile::kMatched;
  double true_grade_factor = 1.0;
  // nav::default_simulator_config(grade), the error profile, the true-grade factor (error_profiles.hpp),
  // then the file's settings
  nav::SimulatorConfig sensors;
  bool gnss = false;  // the file switches the GNSS receiver on
};

// Each of grade, errors and true-grade factor is the override's when given, else the file's [sensors]
// key, else industrial, matched, 1. InputError for the mismatched profile of a grade without one.
[[nodiscard]] Scenario load_scenario_file(const std::string& path, const ScenarioOverrides& overrides);
// A Groves motion profile CSV (tools/trajectory_io.hpp), named by its file name.
[[nodiscard]] Scenario load_profile(const std::string& path, const ScenarioOverrides& overrides);
// nav::builtin_scenario(name).
[[nodiscard]] Scenario load_builtin(const std::string& name, const ScenarioOverrides& overrides);

}  // namespace navgw::gw
