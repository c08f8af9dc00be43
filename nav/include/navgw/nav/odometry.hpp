#pragma once
// Wheel odometry: per-wheel speeds or tick counters -> vehicle speed at the reference point, with turn
// compensation, differential-odometry yaw rate, reverse handling and slip/skid flags.
//
// Frames and conventions (Groves (2013) §2.1, §6.3): vehicle frame x forward, y right, z down. A positive
// yaw rate is a clockwise turn seen from above, i.e. a right turn. The reference point is the centre of
// the rear axle: with unsteered rear wheels and no side slip its velocity is along vehicle x, so the rigid
// body relation v_i = v_ref + omega x l_i gives each wheel contact point i at lever arm l_i = (x_i, y_i):
//   rolling-direction speed of an unsteered wheel   s_i = v - omega y_i
//   steered wheel (road-wheel angle delta_i)        s_i cos(delta_i) = v - omega y_i
// so the left wheel runs faster than the right in a right turn and the differential-odometry yaw rate is
//   omega = (s_left - s_right) / track        (z down; (s_r - s_l)/track is the z-up form).
//
// Pure and deterministic: time is an input (t_s), no allocation, no exceptions in update().
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace navgw::nav {

enum class WheelPosition : std::uint8_t { kFrontLeft = 0, kFrontRight = 1, kRearLeft = 2, kRearRight = 3 };
inline constexpr std::size_t kWheelCount = 4;
constexpr std::size_t wheel_index(WheelPosition w) noexcept {
  return static_cast<std::size_t>(w);
}

// Wheel contact-point geometry. All lengths in metres, measured on level ground.
struct VehicleGeometry {
  double wheelbase_m = 2.7;    // rear axle to front axle, along vehicle x
  double track_front_m = 1.6;  // between the front contact points, along vehicle y
  double track_rear_m = 1.6;   // between the rear contact points, along vehicle y
};

// Lever arm of a wheel contact point from the reference point (rear axle centre), vehicle frame.
struct WheelLeverArm {
  double x_m;
  double y_m;
};
WheelLeverArm wheel_lever_arm(const VehicleGeometry& g, WheelPosition w) noexcept;

// Road-wheel angle of one front wheel from the bicycle-model angle at the front axle centre, assuming
// Ackermann steering (all wheel normals meet at one instantaneous centre on the rear axle line):
// tan(delta_i) = L tan(delta) / (L - y_i tan(delta)). Positive angles steer right.
double ackermann_wheel_angle_rad(const VehicleGeometry& g, WheelPosition w,
                                 double bicycle_angle_rad) noexcept;

// Per-wheel calibration. speed = rate * radius_m * scale for angular inputs, speed = value * scale for
// linear inputs (the ECU already applied its nominal radius), distance = revolutions * 2 pi radius_m * scale
// for tick counters.
struct WheelCalibration {
  double radius_m = 0.31;  // effective rolling radius
  double scale = 1.0;      // multiplicative correction (1 + scale-factor error estimate)
};

enum class WheelInputKind : std::uint8_t {
  kLinearSpeedMps,     // wheel_speed[] in m/s
  kAngularSpeedRadps,  // wheel_speed[] in rad/s of wheel rotation
  kTickCounter,        // wheel_ticks[] raw counter values
};

enum class SpeedSign : std::uint8_t {
  kSigned,             // speeds / counter deltas carry the direction (negative when rolling backwards)
  kMagnitudeWithGear,  // speeds / counters are magnitudes; Gear::kReverse makes them negative
};

struct TickCounterConfig {
  unsigned width_bits = 16;  // counter wraps modulo 2^width_bits (1..32)
  double ticks_per_revolution = 48.0;
};

enum class TurnCompensation : std::uint8_t {
  kAxleAverage,  // mean of left and right of each used axle (front axle scaled by cos(delta) if known)
  kLeverArm,     // each wheel moved to the reference point with omega x lever arm (and delta_i if known)
};

enum class SpeedWheels : std::uint8_t { kRearAxle, kFrontAxle, kAllFour };

struct SlipDetectionConfig {
  // Wheel-to-wheel: a compensated wheel speed is inconsistent when it differs from the median of the
  // contributing wheels by more than abs + rel * |median|.
  double consistency_abs_mps = 0.25;
  double consistency_rel = 0.03;
  // Wheel vs IMU: |d(v_wheel)/dt - (f_x - g sin(pitch))| above this flags the wheel. Without a pitch input
  // the threshold must also cover road grade (g * grade).
  double accel_mismatch_mps2 = 2.0;
  // Differential-odometry yaw rate vs gyro yaw rate.
  double yaw_rate_mismatch_radps = 0.05;
  double gravity_mps2 = 9.80665;
};

struct OdometryConfig {
  VehicleGeometry geometry;
  std::array<WheelCalibration, kWheelCount> wheels{};
  WheelInputKind input = WheelInputKind::kLinearSpeedMps;
  SpeedSign sign = SpeedSign::kSigned;
  TickCounterConfig ticks;
  TurnCompensation compensation = TurnCompensation::kLeverArm;
  SpeedWheels speed_wheels = SpeedWheels::kRearAxle;
  SlipDetectionConfig slip;
};

enum class Gear : std::uint8_t { kUnknown, kPark, kReverse, kNeutral, kDrive };

struct OdometryInput {
  double t_s = 0.0;
  std::array<double, kWheelCount> wheel_speed{};         // kLinearSpeedMps / kAngularSpeedRadps
  std::array<std::uint32_t, kWheelCount> wheel_ticks{};  // kTickCounter (low width_bits used)
  std::array<bool, kWheelCount> wheel_valid{true, true, true, true};
  Gear gear = Gear::kUnknown;
  std::optional<double> yaw_rate_radps;         // gyro about vehicle z (down), bias-compensated
  std::optional<double> steering_angle_rad;     // bicycle-model road-wheel angle at the front axle, + right
  std::optional<double> specific_force_x_mps2;  // longitudinal specific force at the reference point
  std::optional<double> pitch_rad;              // removes gravity from specific_force_x (nose up +)
};

enum class OdometryFlag : std::uint32_t {
  kNoValidWheel = 1U << 0,        // no usable wheel: speed_mps is 0 and must not be used
  kInitialising = 1U << 1,        // tick input: the first sample of a wheel only primes its counter
  kTimeNotIncreasing = 1U << 2,   // t_s <= previous t_s: sample ignored, state unchanged
  kWheelsInconsistent = 1U << 3,  // compensated wheel speeds disagree (slip / skid / wrong radius)
  kAccelMismatch = 1U << 4,       // a used wheel's acceleration disagrees with the IMU
  kYawRateMismatch = 1U << 5,     // differential-odometry yaw rate disagrees with the gyro
  kReverse = 1U << 6,             // vehicle speed negative (or reverse gear with magnitude inputs)
  kNoTurnCompensation = 1U << 7,  // lever-arm mode had neither yaw rate nor steering angle
};

enum class WheelFlag : std::uint8_t {
  kInvalidInput = 1U << 0,   // input marked invalid, or no previous count yet
  kInconsistent = 1U << 1,   // disagrees with the other wheels after turn compensation
  kAccelMismatch = 1U << 2,  // acceleration disagrees with the IMU (spin or lock)
  kExcluded = 1U << 3,       // not used for speed_mps
  kGeometry = 1U << 4,       // |s_i| < |omega x_i|: speed incompatible with the turn geometry
};

constexpr std::uint32_t flag_bit(OdometryFlag f) noexcept {
  return static_cast<std::uint32_t>(f);
}
// Flags after which speed_mps / distance_m carry no information.
inline constexpr std::uint32_t kOdometryUnusableFlags = flag_bit(OdometryFlag::kNoValidWheel) |
                                                        flag_bit(OdometryFlag::kInitialising) |
                                                        flag_bit(OdometryFlag::kTimeNotIncreasing);
// Flags of the slip / skid consistency checks.
inline constexpr std::uint32_t kOdometrySlipFlags = flag_bit(OdometryFlag::kWheelsInconsistent) |
                                                    flag_bit(OdometryFlag::kAccelMismatch) |
                                                    flag_bit(OdometryFlag::kYawRateMismatch);
constexpr bool has_flag(std::uint32_t flags, OdometryFlag f) noexcept {
  return (flags & static_cast<std::uint32_t>(f)) != 0U;
}
constexpr bool has_flag(std::uint8_t flags, WheelFlag f) noexcept {
  return (flags & static_cast<std::uint8_t>(f)) != 0U;
}

struct OdometryOutput {
  double t_s = 0.0;
  double speed_mps = 0.0;   // signed speed of the reference point along vehicle x
  double distance_m = 0.0;  // signed distance of the reference point since the previous accepted sample
  // Differential-odometry yaw rate from the rear (unsteered) axle, z down; empty without both rear wheels.
  std::optional<double> yaw_rate_radps;
  std::array<double, kWheelCount> wheel_speed_mps{};      // each wheel's signed rolling speed
  std::array<double, kWheelCount> reference_speed_mps{};  // each wheel's speed moved to the reference point
  std::array<std::uint8_t, kWheelCount> wheel_flags{};
  std::uint32_t flags = 0;

  bool has(OdometryFlag f) const noexcept { return has_flag(flags, f); }
  bool has(WheelPosition w, WheelFlag f) const noexcept { return has_flag(wheel_flags[wheel_index(w)], f); }
  // speed_mps / distance_m may be used (possibly with slip flags that the caller weighs).
  bool usable() const noexcept { return (flags & kOdometryUnusableFlags) == 0U; }
  // usable() and none of the consistency checks fired.
  bool trusted() const noexcept { return usable() && (flags & kOdometrySlipFlags) == 0U; }
};

// Rollover-safe counter difference current - previous modulo 2^width_bits; as_signed interprets it in
// two's complement (counters that count down when rolling backwards).
std::int64_t tick_delta(std::uint32_t previous, std::uint32_t current, unsigned width_bits,
                        bool as_signed) noexcept;

// Speed of the reference point implied by one wheel's signed rolling speed (Groves (2013) §6.3 turn
// compensation generalised to any lever arm). With the yaw rate: v = s cos(delta_i) + omega y_i for a
// steered wheel with known angle, v = omega y_i + sgn(s) sqrt(s^2 - (omega x_i)^2) otherwise (the wheel's
// velocity (v - omega y_i, omega x_i) has magnitude |s|). With only the bicycle steering angle delta,
// omega = v tan(delta) / L gives v = s cos(delta_i) / (1 - y_i tan(delta) / L). Returns empty when neither
// omega nor delta is given, or when |s| falls short of |omega x_i| by more than geometry_tolerance_mps (the
// speed is incompatible with the turn; within the tolerance the longitudinal term is taken as zero).
std::optional<double> reference_speed_from_wheel(const VehicleGeometry& g, WheelPosition w,
                                                 double wheel_speed_mps, std::optional<double> yaw_rate_radps,
                                                 std::optional<double> steering_angle_rad,
                                                 double geometry_tolerance_mps) noexcept;

class WheelOdometer {
 public:
  explicit WheelOdometer(const OdometryConfig& config) noexcept : config_(config) {}

  // Processes one sample. Samples with non-increasing time are flagged and do not change the state.
  OdometryOutput update(const OdometryInput& in) noexcept;

  const OdometryConfig& config() const noexcept { return config_; }
  void reset() noexcept;

 private:
  struct WheelState {
    bool has_count = false;
    std::uint32_t count = 0;
    double count_t_s = 0.0;
    bool has_speed = false;
    double reference_speed_mps = 0.0;  // last compensated speed, for the acceleration check
    double speed_t_s = 0.0;
  };

  OdometryConfig config_;
  std::array<WheelState, kWheelCount> wheels_{};
  bool has_time_ = false;
  double last_t_s_ = 0.0;
  bool has_speed_ = false;
  double last_speed_mps_ = 0.0;
};

}  // namespace navgw::nav
