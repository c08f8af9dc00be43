// One navigation solution as the gateway publishes it: what the output frames carry, what replay writes
// to trajectory files, and what is compared with truth. Units and frames are in the names; angles of the
// output are in radians, positions geodetic WGS84.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace navgw::gw {

// Which navigator produced the solution (NAV_INTEGRITY FILTER_KIND).
enum class FilterKind : std::uint8_t { kDeadReckoning = 0, kStrapdown = 1, kPlanar = 2 };

// The solution mode of the status frame (dbc/nav_output.dbc NAV_MODE).
enum class NavMode : std::uint8_t {
  kInitialising = 0,  // no position/heading yet
  kAligning = 1,      // levelling / bias learning at rest
  kNavigating = 2,    // aided solution (filter with absolute aiding, or dead reckoning from a known start)
  kDeadReckoning =
      3,         // the dead-reckoning navigator (wheels and gyro) carries the solution, accuracy growing
  kInvalid = 4,  // outputs must not be used
  // The Kalman filter without absolute aiding (no GNSS used in the last 3 s): its calibrated sensors and
  // constraints carry it, accuracy growing. Distinct from kDeadReckoning, the fallback navigator.
  kCoasting = 5,
};
inline constexpr std::size_t kNavModeCount = 6;

// The VAL_ label of nav_output.dbc's NAV_MODE for `mode` ("initialising", "aligning", "navigating",
// "dead_reckoning", "invalid", "coasting"): the one spelling of a mode in the health log line, GeoJSON and
// summary.json, so that what a person reads matches what `navgw dbc decode` shows for the status frame.
[[nodiscard]] constexpr std::string_view mode_name(NavMode mode) noexcept {
  switch (mode) {
    case NavMode::kInitialising:
      return "initialising";
    case NavMode::kAligning:
      return "aligning";
    case NavMode::kNavigating:
      return "navigating";
    case NavMode::kDeadReckoning:
      return "dead_reckoning";
    case NavMode::kInvalid:
      return "invalid";
    case NavMode::kCoasting:
      return "coasting";
  }
  return "invalid";
}

// Validity bits (NAV_STATUS byte 2, and VALID_FLAGS of NAV_SOLUTION_FD).
enum ValidBit : std::uint8_t {
  kAttitudeValid = 1U << 0,
  kHeadingValid = 1U << 1,
  kVelocityValid = 1U << 2,
  kPositionValid = 1U << 3,
  kAltitudeValid = 1U << 4,
  kCalibrationValid = 1U << 5,
  kAlignmentConverged = 1U << 6,
  kNumericalFault = 1U << 7,
};

// Sensor bits, in the order of NAV_STATUS bytes 3 (used) and 4 (timed out).
enum SensorBit : std::uint8_t {
  kSensorWheels = 1U << 0,
  kSensorImu = 1U << 1,
  kSensorEsc = 1U << 2,
  kSensorBaro = 1U << 3,
  kSensorMag = 1U << 4,
  kSensorGnss = 1U << 5,
  kSensorGear = 1U << 6,
  kSensorSteering = 1U << 7,
};

// Event bits (NAV_STATUS byte 5).
enum EventBit : std::uint8_t {
  kZuptActive = 1U << 0,
  kZaruActive = 1U << 1,
  kWheelSlip = 1U << 2,
  kMagDisturbed = 1U << 3,
  kOdometerRejected = 1U << 4,
  kBaroRejected = 1U << 5,
  kMagRejected = 1U << 6,
  kGnssRejected = 1U << 7,
};

// The time rule's counts (nav/sample_interval.hpp; NAV_EVENTS).
struct TimeFaults {
  std::uint32_t gaps = 0;          // sensor steps longer than their bound: not integrated
  std::uint32_t out_of_order = 0;  // samples at or before their sensor's previous time: dropped
  std::uint32_t bridged = 0;       // gaps the solution was held through, its uncertainty grown
  double last_gap_s = 0.0;         // the latest one's length (with the time of dropped samples)
};

struct Solution {
  // The time the solution is for: seconds of the absolute sensor time base (kernel receive clock or log
  // time). Its publisher, the pipeline, sets it; navigators, whose time base is the pipeline's relative
  // one, leave it as it is.
  double t_s = 0.0;
  NavMode mode = NavMode::kInitialising;
  std::uint8_t valid = 0;         // ValidBit
  std::uint8_t used = 0;          // SensorBit: used in the last 3 s
  std::uint8_t timed_out = 0;     // SensorBit
  std::uint8_t events = 0;        // EventBit
  double dead_reckoning_s = 0.0;  // since the last absolute position aiding

  double lat_rad = 0.0;
  double lon_rad = 0.0;
  double h_m = 0.0;
  double vn_mps = 0.0, ve_mps = 0.0, vd_mps = 0.0;
  double roll_rad = 0.0, pitch_rad = 0.0, heading_rad = 0.0;  // heading in [0, 2π), clockwise from north
  double rate_x_radps = 0.0, rate_y_radps = 0.0, rate_z_radps = 0.0;  // vehicle frame, bias-corrected
  double accel_x_mps2 = 0.0, accel_y_mps2 = 0.0, accel_z_mps2 = 0.0;  // vehicle frame specific force

  // 1σ accuracies.
  double sigma_north_m = 0.0, sigma_east_m = 0.0, sigma_down_m = 0.0;
  double sigma_vn_mps = 0.0, sigma_ve_mps = 0.0, sigma_vd_mps = 0.0;
  double sigma_roll_rad = 0.0, sigma_pitch_rad = 0.0, sigma_heading_rad = 0.0;

  double distance_m = 0.0;  // odometer: signed path length (reverse subtracts)
  double speed_mps = 0.0;   // signed speed at the vehicle reference point

  // Calibration state.
  double odo_scale_error = 0.0;  // wheel speed is multiplied by (1 + odo_scale_error)
  double mount_yaw_rad = 0.0;
  double baro_bias_m = 0.0;
  double gyro_bias_x_radps = 0.0, gyro_bias_y_radps = 0.0, gyro_bias_z_radps = 0.0;
  double accel_bias_x_mps2 = 0.0, accel_bias_y_mps2 = 0.0, accel_bias_z_mps2 = 0.0;

  // Filter integrity (NAV_INTEGRITY, NAV_FILTER_REJECTS; zero in dead reckoning): the last epoch's
  // largest normalised innovation over the gate per aiding sensor (> 1: rejected), resets, rejections.
  FilterKind filter = FilterKind::kDeadReckoning;
  double pos_test_ratio = 0.0, vel_test_ratio = 0.0, odo_test_ratio = 0.0, hgt_test_ratio = 0.0,
         mag_test_ratio = 0.0;
  std::uint32_t filter_resets = 0;
  std::uint32_t gnss_rejects = 0, odo_rejects = 0, baro_rejects = 0, mag_rejects = 0;
  bool imu_clipped = false;

  TimeFaults time_faults;
  // The solution was held through a gap within the last 3 s (kUsedHoldS; NAV_EVENTS TIME_DISCONTINUITY).
  bool time_discontinuity = false;
};

}  // namespace navgw::gw
