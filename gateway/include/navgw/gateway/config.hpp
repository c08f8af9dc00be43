// The gateway configuration: a TOML file (docs: README "Configuration reference"), validated once at
// start-up into these structs. Every error names the file, line and column and the key path
// ("vehicle.toml:14:13: inputs.imu.gyro_unit: expected one of "deg/s", "rad/s", found "dps""); unknown keys
// are errors, so a typo never silently falls back to a default. Relative paths are relative to the file.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "navgw/can/codec.hpp"
#include "navgw/can/e2e_dbc.hpp"
#include "navgw/fusion/calibration.hpp"
#include "navgw/gateway/toml_reader.hpp"
#include "navgw/nav/imu_grades.hpp"
#include "navgw/nav/odometry.hpp"

namespace navgw::gw {

// A DBC signal named in the configuration: "MESSAGE.SIGNAL", optionally "-MESSAGE.SIGNAL" to flip its sign
// (axis remapping: e.g. gyro_z = "-KINEMATICS.YAW_RATE" for a yaw rate positive to the left).
struct SignalRef {
  std::string message;
  std::string signal;
  double sign = 1.0;
  std::string key;    // the configuration key path, for messages
  std::string where;  // "file:line:col" of the value
};

struct BusConfig {
  std::string name;
  std::string interface;      // live SocketCAN interface (e.g. can0)
  std::string log_interface;  // interface name in candump logs (replay); defaults to `interface`
  std::vector<std::filesystem::path> dbc;
  bool fd = false;
  // The checksum algorithm of messages without a NavgwE2EChecksum attribute (TOML: the attribute's labels).
  can::E2eAlgorithmName e2e_fallback = can::E2eAlgorithmName::kNone;
  can::J1939Lookup j1939 = can::J1939Lookup::kAuto;  // TOML: "auto" | "all" | "off"
  // SO_RCVBUF of the live socket, bytes; 0 keeps the kernel default (net.core.rmem_default, ~200 KB, about
  // 250 frames). The kernel caps it at net.core.rmem_max.
  int receive_buffer_bytes = 0;
};

enum class WheelInput : std::uint8_t { kSpeed, kTicks };
enum class SpeedUnit : std::uint8_t { kKmh, kMps, kMph, kRpm, kRadps };

struct WheelsConfig {
  std::string bus;
  double delay_s = 0.0;  // the sensor's latency: a frame describes the time of its arrival minus this
  WheelInput kind = WheelInput::kSpeed;
  SpeedUnit unit = SpeedUnit::kKmh;
  std::array<std::optional<SignalRef>, 4> wheel;      // FL, FR, RL, RR
  std::array<std::optional<SignalRef>, 4> direction;  // optional per-wheel direction signals (ticks)
  bool signed_speeds = false;  // false: magnitudes, direction from the gear (or direction signals)
  double ticks_per_revolution = 0.0;
  unsigned counter_bits = 0;
};

enum class RateUnit : std::uint8_t { kDegps, kRadps };
enum class AccelUnit : std::uint8_t { kMps2, kG };
// The factor from a configured unit to SI (rad/s, m/s^2; 1 g = 9.80665 m/s^2).
[[nodiscard]] double si_scale(RateUnit u) noexcept;
[[nodiscard]] double si_scale(AccelUnit u) noexcept;

struct ImuConfig {
  std::string bus;
  double delay_s = 0.0;  // the sensor's latency: a frame describes the time of its arrival minus this
  RateUnit gyro_unit = RateUnit::kDegps;
  AccelUnit accel_unit = AccelUnit::kMps2;
  std::array<SignalRef, 3> gyro;   // body x, y, z (after the sign)
  std::array<SignalRef, 3> accel;  // body x, y, z
  double gyro_range = 0.0;         // the sensor's full scale in gyro_unit (0: unknown, no clipping check)
  double accel_range = 0.0;        // in accel_unit
};

struct EscConfig {
  std::string bus;
  double delay_s = 0.0;  // the sensor's latency: a frame describes the time of its arrival minus this
  RateUnit yaw_rate_unit = RateUnit::kDegps;
  AccelUnit accel_unit = AccelUnit::kMps2;
  SignalRef yaw_rate;  // about body z (down): positive turning right
  std::optional<SignalRef> accel_x;
  std::optional<SignalRef> accel_y;
};

enum class PressureUnit : std::uint8_t { kPa, kHpa, kKpa };
enum class BaroModeConfig : std::uint8_t { kHeightChange, kStandard, kQnh, kReference };

struct BaroConfigFile {
  std::string bus;
  double delay_s = 0.0;  // the sensor's latency: a frame describes the time of its arrival minus this
  SignalRef pressure;
  PressureUnit unit = PressureUnit::kPa;
  BaroModeConfig mode = BaroModeConfig::kReference;  // reference: calibrated at the initial height
  double qnh_hpa = 0.0;
};

struct MagConfig {
  std::string bus;
  double delay_s = 0.0;  // the sensor's latency: a frame describes the time of its arrival minus this
  std::array<SignalRef, 3> axis;
  double declination_deg = 0.0;
  std::array<double, 3> hard_iron{};  // subtracted, in the signal's unit
  std::array<std::array<double, 3>, 3> soft_iron{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
};

struct GearConfig {
  std::string bus;
  double delay_s = 0.0;  // the sensor's latency: a frame describes the time of its arrival minus this
  SignalRef signal;
  std::vector<std::string> reverse;  // value-table labels or integers that mean reverse
  std::vector<std::string> park;
  std::vector<std::string> neutral;
};

struct SteeringConfig {
  std::string bus;
  double delay_s = 0.0;  // the sensor's latency: a frame describes the time of its arrival minus this
  SignalRef signal;      // steering-wheel angle in degrees; positive right after the sign
  double ratio = 0.0;    // steering-wheel angle / road-wheel angle
};

struct GnssConfig {
  std::string bus;
  SignalRef latitude;
  SignalRef longitude;
  std::optional<SignalRef> altitude;
  std::optional<SignalRef> vel_n, vel_e, vel_d;
  std::optional<SignalRef> fix;
  double min_fix = 0.0;
  double position_sigma_m = 2.0;    // 1 sigma per horizontal axis
  double height_sigma_m = 4.0;      // 1 sigma
  double velocity_sigma_mps = 0.2;  // 1 sigma per axis
  double delay_s = 0.0;  // the receiver's latency: a fix describes the time of its frame minus this
  std::optional<double> stop_after_s;  // GNSS is ignored from this long after the first fix on
};

enum class HeadingSourceConfig : std::uint8_t { kGyro, kOdometry, kMagnetometer, kGyroMagnetometer };
enum class InitSource : std::uint8_t { kConfig, kGnss, kStored };

// Which navigator runs. TOML: "dead_reckoning", "ins" (kFilter: the Kalman filter on the IMU or the ESC,
// dead reckoning behind it) or "auto" (the default), which loading resolves: kFilter when a six-axis IMU or
// an ESC yaw rate is configured, else kDeadReckoning.
enum class NavigationMode : std::uint8_t { kDeadReckoning, kFilter };

struct NavigationConfig {
  NavigationMode mode = NavigationMode::kDeadReckoning;
  // The filter's process noise and bias priors are this IMU grade's (nav imu_grades.hpp; TOML: its
  // imu_grade_name); default industrial with [inputs.imu], esc without.
  nav::ImuGrade imu_grade = nav::ImuGrade::kIndustrial;
  HeadingSourceConfig heading = HeadingSourceConfig::kGyro;
  bool standstill_bias = true;         // learn the gyro bias at rest
  bool odometry_bias = false;          // observe the gyro bias against differential odometry while driving
  double max_position_sigma_m = 50.0;  // the position is flagged invalid beyond this 1-sigma horizontal
};

struct InitConfig {
  InitSource source = InitSource::kConfig;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double height_m = 0.0;
  double heading_deg = 0.0;
  // 1 sigma of the configured (or stored) heading: the start of every navigator's heading uncertainty.
  double heading_sigma_deg = 2.0;
  bool heading_configured = true;  // false: source = "gnss" without heading_deg (heading from the sensors)
  std::optional<std::filesystem::path> state_file;
  // `navgw run` writes the state file this often (s) and at shutdown, each time from a storable solution.
  double state_write_interval_s = 60.0;
  StoredCalibration calibration;  // from the state file, when [init] source = "stored"
};

struct VehicleConfig {
  double wheelbase_m = 0.0;
  double track_front_m = 0.0;
  double track_rear_m = 0.0;
  double wheel_radius_m = 0.0;
  std::array<double, 4> wheel_scale{1.0, 1.0, 1.0, 1.0};
  nav::SpeedWheels speed_wheels = nav::SpeedWheels::kRearAxle;  // TOML: "rear" | "front" | "all"
  // TOML: "lever_arm" | "axle_average"
  nav::TurnCompensation turn_compensation = nav::TurnCompensation::kLeverArm;
  std::array<double, 3> imu_mounting_deg{};  // roll, pitch, yaw of the IMU axes in the vehicle frame
};

struct OutputMessageConfig {
  std::optional<std::uint32_t> id;
  std::optional<bool> extended;
  std::optional<double> rate_hz;
  bool enabled = true;
};

struct OutputConfig {
  std::string bus;
  std::filesystem::path dbc;
  bool fd_single_frame = false;                         // send NAV_SOLUTION_FD instead of the classic frames
  std::map<std::string, OutputMessageConfig> messages;  // by DBC message name
};

struct HealthConfig {
  double timeout_cycles = 2.0;
  std::uint32_t invalid_after = 5;
  double log_interval_s = 10.0;
  // Seconds between systemd watchdog notifications (WATCHDOG=1); 0: half of systemd's WATCHDOG_USEC (the
  // unit's WatchdogSec), none without it.
  double watchdog_interval_s = 0.0;
};

struct Config {
  std::filesystem::path file;
  NavigationConfig navigation;
  InitConfig init;
  VehicleConfig vehicle;
  std::vector<BusConfig> buses;
  std::optional<WheelsConfig> wheels;
  std::optional<ImuConfig> imu;
  std::optional<EscConfig> esc;
  std::optional<BaroConfigFile> baro;
  std::optional<MagConfig> mag;
  std::optional<GearConfig> gear;
  std::optional<SteeringConfig> steering;
  std::optional<GnssConfig> gnss;
  OutputConfig output;
  HealthConfig health;

  [[nodiscard]] const BusConfig* find_bus(const std::string& name) const noexcept;
};

// Parses and validates; throws ConfigError.
[[nodiscard]] Config load_config(const std::filesystem::path& file);
[[nodiscard]] Config parse_config(std::string_view text, const std::filesystem::path& file);

}  // namespace navgw::gw
