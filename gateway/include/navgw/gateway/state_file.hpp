// The last solution, persisted across restarts ([init] source = "stored"): position and heading, and the
// calibration the filter had learned (odometer scale factor, IMU mounting yaw, gyro biases) when it was
// valid, written atomically (temporary file + rename) as a small TOML file. Read back, the pose must be
// within its bounds (else the file is refused); each calibration value must lie within a sanity bound
// (kCalibrationBounds), else that value alone is ignored with a warning: a corrupted or implausible
// calibration must not steer the next drive, and must not stop it either.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "navgw/fusion/solution.hpp"
#include "navgw/gateway/config.hpp"

namespace navgw::gw {

struct StoredState {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double height_m = 0.0;
  double heading_deg = 0.0;
  StoredCalibration calibration;
  std::vector<std::string> warnings;  // calibration values ignored, with the key and the bound
};

// Sanity bounds of the stored calibration: a tyre scale error beyond 10 %, a mounting yaw beyond 20 deg
// or a gyro bias beyond 3 deg/s (the worst ESC clusters' turn-on offsets are ~1 deg/s) is not a
// calibration but a fault.
struct CalibrationBounds {
  double odo_scale_error = 0.1;
  double mount_yaw_rad = 0.35;
  double gyro_bias_radps = 0.052;
};
inline constexpr CalibrationBounds kCalibrationBounds{};

// nullopt if the file does not exist; throws ConfigError if it exists but is malformed or its pose is out
// of bounds.
[[nodiscard]] std::optional<StoredState> read_state(const std::filesystem::path& file);
// Throws std::system_error on I/O failure.
void write_state(const std::filesystem::path& file, const Solution& solution);
// For source = "stored": replaces the initial pose with the stored one and sets the stored calibration
// when the file exists; without it the configured pose is used. Returns the warnings about ignored
// calibration values.
[[nodiscard]] std::vector<std::string> apply_stored_state(Config& config);

}  // namespace navgw::gw
