// The last solution, persisted across restarts ([init] source = "stored"): position and heading, and the
// calibration the filter had learned (odometer scale factor, IMU mounting yaw, gyro biases) when it was
// valid, as a small TOML file. `navgw run` writes it every init.state_write_interval_s and at shutdown,
// each time only from a solution worth storing (storable()), through AtomicFile (temporary file, fsync,
// rename, fsync of the directory): killed or powered off at any instant, the file is the previous state or
// the new one, whole; its last line marks it complete. Read back, the pose must lie within kPoseBounds; each
// calibration value within its sanity bound (kCalibrationBounds), else that value alone is ignored with a
// warning. A state file that cannot be used at all (missing values, empty, truncated, not TOML, implausible,
// unreadable) never stops the gateway: apply_stored_state() reports why and the configured [init] pose is
// used.
#pragma once

#include <cstdint>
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

// The pose a state file may hold: a latitude of +-90 deg (the poles, where heading is undefined) or
// beyond, a height outside the inhabited -1 km .. 20 km, or a heading beyond +-360 deg is a fault.
struct PoseBounds {
  double latitude_deg = 90.0;    // exclusive
  double longitude_deg = 180.0;  // inclusive
  double height_min_m = -1000.0;
  double height_max_m = 20000.0;
  double heading_deg = 360.0;  // inclusive
};
inline constexpr PoseBounds kPoseBounds{};

// A state file is a few hundred bytes; anything larger than this is not one (and is not read into memory).
inline constexpr std::uintmax_t kMaxStateFileBytes = 64 * 1024;

// nullopt if the file does not exist; throws ConfigError "FILE: reason" if it exists but cannot be read,
// is not a regular file, is larger than kMaxStateFileBytes, is empty, lacks the end line write_state()
// ends it with (truncated), is not TOML (FILE:LINE:COLUMN), or a pose value is missing, not finite or
// outside kPoseBounds.
[[nodiscard]] std::optional<StoredState> read_state(const std::filesystem::path& file);

// Whether `solution` may become the next start: a navigating or dead-reckoning mode, position and heading
// valid, no numerical fault, and a pose read_state() accepts. Never an invalid, initialising or aligning
// solution: a run that ends invalid leaves the last good state in place.
[[nodiscard]] bool storable(const Solution& solution) noexcept;

// Writes the state atomically (AtomicFile). Throws std::system_error naming the file on I/O failure.
void write_state(const std::filesystem::path& file, const Solution& solution);

// At start, before anything is written: removes the temporaries a killed writer left beside the state file
// (AtomicFile), and throws ConfigError "init.state_file = \"FILE\": reason" if the state file cannot be
// written (its directory missing or not writable, the path a directory).
void check_state_file_writable(const std::filesystem::path& file);

// For source = "stored": replaces the initial pose with the stored one and sets the stored calibration
// when the file exists and is usable; without it the configured pose is used. Returns the warnings: each
// calibration value ignored, and a file that could not be used at all (its name, the reason, and that the
// configured [init] pose is used instead). Never throws for the file's content or readability.
[[nodiscard]] std::vector<std::string> apply_stored_state(Config& config);

}  // namespace navgw::gw
