// The calibration a navigator starts from: learned on a previous drive and kept in the state file's
// [calibration] table (gateway state_file.hpp), each value within its sanity bound.
#pragma once

#include <array>
#include <optional>

namespace navgw::gw {

// Calibration learned on a previous drive (the state file's [calibration] table), each within its sanity
// bound; the filters start from it instead of zero.
struct StoredCalibration {
  std::optional<double> odo_scale_error;
  std::optional<double> mount_yaw_rad;
  std::optional<std::array<double, 3>> gyro_bias_radps;  // IMU body frame (the ESC: z only)
};

}  // namespace navgw::gw
