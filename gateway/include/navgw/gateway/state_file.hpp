// The last solution, persisted across restarts ([init] source = "stored"): position, heading and the
// learned gyro bias, written atomically (temporary file + rename) as a small TOML table.
#pragma once

#include <filesystem>
#include <optional>

#include "navgw/gateway/config.hpp"
#include "navgw/gateway/solution.hpp"

namespace navgw::gw {

struct StoredState {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double height_m = 0.0;
  double heading_deg = 0.0;
};

// nullopt if the file does not exist; throws ConfigError if it exists but is malformed or out of bounds.
[[nodiscard]] std::optional<StoredState> read_state(const std::filesystem::path& file);
// Throws std::system_error on I/O failure.
void write_state(const std::filesystem::path& file, const Solution& solution);
// For source = "stored": replaces the initial pose with the stored one when the file exists; without it
// the configured pose is used if it was given, else ConfigError.
void apply_stored_state(Config& config);

}  // namespace navgw::gw
