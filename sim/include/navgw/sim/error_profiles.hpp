#pragma once
// Error profiles of `navgw sim`: which sensor errors a simulated drive carries relative to what the
// navigation filters assume. The filters take their process noise and starting bias sigmas from the
// configured grade (nav/imu_grades.hpp), the table the simulator draws from by default, so a simulated
// drive with the default ("matched") profile tests the filter on its own model. The "mismatched" profile
// adds, at the magnitudes of real parts of the grade (the datasheets named below), what the filters do not
// model or model differently:
//   - in-run bias: a correlation time of 60 s instead of the grade's 300 s, twice the instability, and a
//     bias random walk (the grade has none);
//   - scale factor and cross-axis coupling at the datasheets' limits, g-sensitivity of the gyro;
//   - a thermal drift (ThermalDrift: warm-up after switch-on plus a slow cycle), coloured noise
//     (ColouredNoise: vibration), quantization without a carried residual (register sampling);
//   - an IMU mounted off the vehicle's axes (roll, pitch, yaw) that the configuration does not state;
//   - tyre radii that change with speed and load (WheelSensorConfig's k_v and k_load).
// Consumer (ICM-20602 class): gyro 20 deg/h instability over 60 s, random walk 0.3 deg/h/sqrt(s), SF 1 %,
//   cross-axis 1 %, g-sensitivity 0.1 deg/s/g, warm-up 0.05 deg/s over 120 s, thermal cycle 10 deg/h over
//   20 min, coloured noise 0.01 deg/s over 1 s; accel 0.1 mg over 60 s, random walk 0.01 mg/sqrt(s), SF
//   and cross-axis 1 %, warm-up 2 mg, cycle 0.3 mg, coloured 0.01 m/s^2 over 0.5 s; mounting 0.5 / 1.0 /
//   1.5 deg (roll / pitch / yaw).
// Industrial (ADIS16465 class): gyro 4 deg/h over 60 s, random walk 0.05 deg/h/sqrt(s), SF 0.2 %,
//   cross-axis 0.1 %, g-sensitivity 0.01 deg/s/g, warm-up 0.005 deg/s, cycle 2 deg/h, coloured 0.002
//   deg/s; accel 7.2 ug over 60 s, random walk 2 ug/sqrt(s), SF 0.2 %, cross-axis 0.1 %, warm-up 0.3 mg,
//   cycle 0.05 mg, coloured 0.003 m/s^2; mounting 0.3 / 0.5 / 0.8 deg.
// Tyres for both: k_v = 2e-6 s^2/m^2 (0.18 % at 30 m/s), k_load = 1.5e-3 s^2/m (0.45 % at 3 m/s^2).
// The IMU stays at the rear-axle centre (ImuUnmodelledErrors::lever_arm_v_m = 0): the gateway has no
// setting for an IMU lever arm, so a drive with one (a scenario's [sensors.imu] lever_arm_m) measures a
// missing feature rather than robustness; docs/accuracy.md gives its effect.
//
// The true-grade factor scales every stochastic IMU error of the drive (turn-on bias, in-run bias,
// random walk, scale factor, cross-coupling, g-sensitivity, noise density, and the thermal and coloured
// errors) by one factor relative to the grade the replay configuration states: 2 simulates a unit twice
// as bad as its label, 0.5 one twice as good. Quantum and range stay the part's.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "navgw/nav/imu_grades.hpp"
#include "navgw/sim/sensor_sim.hpp"

namespace navgw::nav {

enum class ErrorProfile : std::uint8_t { kMatched, kMismatched };
inline constexpr std::array<ErrorProfile, 2> kErrorProfiles{ErrorProfile::kMatched,
                                                            ErrorProfile::kMismatched};

// "matched", "mismatched".
[[nodiscard]] std::string_view error_profile_name(ErrorProfile profile) noexcept;
[[nodiscard]] std::optional<ErrorProfile> parse_error_profile(std::string_view name) noexcept;
// The grades the mismatched profile has magnitudes for (consumer, industrial).
[[nodiscard]] bool has_mismatched_profile(ImuGrade grade) noexcept;

// Applies `profile` to a default_simulator_config(grade) (matched: no change). Returns false, changing
// nothing, for the mismatched profile of a grade without one (has_mismatched_profile).
[[nodiscard]] bool apply_error_profile(SimulatorConfig& config, ImuGrade grade,
                                       ErrorProfile profile) noexcept;

// Multiplies the navigation IMU's stochastic errors by factor (> 0): the true-grade factor above.
void scale_imu_errors(SimulatorConfig& config, double factor) noexcept;

}  // namespace navgw::nav
