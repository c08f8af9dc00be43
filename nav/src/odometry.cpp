#include "navgw/nav/odometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace navgw::nav {
namespace {

constexpr std::array<WheelPosition, kWheelCount> kWheels{WheelPosition::kFrontLeft,
                                                         WheelPosition::kFrontRight, WheelPosition::kRearLeft,
                                                         WheelPosition::kRearRight};

constexpr bool is_front(WheelPosition w) noexcept {
  return w == WheelPosition::kFrontLeft || w == WheelPosition::kFrontRight;
}

constexpr bool contributes(SpeedWheels set, WheelPosition w) noexcept {
  switch (set) {
    case SpeedWheels::kRearAxle:
      return !is_front(w);
    case SpeedWheels::kFrontAxle:
      return is_front(w);
    case SpeedWheels::kAllFour:
      return true;
  }
  return false;
}

void set_flag(std::uint8_t& flags, WheelFlag f) noexcept {
  flags = static_cast<std::uint8_t>(flags | static_cast<std::uint8_t>(f));
}
void set_flag(std::uint32_t& flags, OdometryFlag f) noexcept {
  flags |= static_cast<std::uint32_t>(f);
}

// Median of the first n (1..4) values. Insertion sort of a copy: four elements, no library sort needed.
double median(std::array<double, kWheelCount> v, std::size_t n) noexcept {
  for (std::size_t i = 1; i < n; ++i) {
    for (std::size_t j = i; j > 0 && v[j - 1] > v[j]; --j)
      std::swap(v[j - 1], v[j]);
  }
  return (n % 2U == 1U) ? v[n / 2U] : 0.5 * (v[n / 2U - 1U] + v[n / 2U]);
}

}  // namespace

WheelLeverArm wheel_lever_arm(const VehicleGeometry& g, WheelPosition w) noexcept {
  switch (w) {
    case WheelPosition::kFrontLeft:
      return {g.wheelbase_m, -0.5 * g.track_front_m};
    case WheelPosition::kFrontRight:
      return {g.wheelbase_m, 0.5 * g.track_front_m};
    case WheelPosition::kRearLeft:
      return {0.0, -0.5 * g.track_rear_m};
    case WheelPosition::kRearRight:
      return {0.0, 0.5 * g.track_rear_m};
  }
  return {0.0, 0.0};
}

double ackermann_wheel_angle_rad(const VehicleGeometry& g, WheelPosition w,
                                 double bicycle_angle_rad) noexcept {
  if (!is_front(w)) return 0.0;
  const double t = std::tan(bicycle_angle_rad);
  const double y = wheel_lever_arm(g, w).y_m;
  // The wheel at (L, y) turns about the instantaneous centre (0, L / tan(delta)).
  return std::atan2(g.wheelbase_m * t, g.wheelbase_m - y * t);
}

std::int64_t tick_delta(std::uint32_t previous, std::uint32_t current, unsigned width_bits,
                        bool as_signed) noexcept {
  const unsigned bits = std::clamp(width_bits, 1U, 32U);
  const std::uint64_t modulus = std::uint64_t{1} << bits;
  const std::uint64_t mask = modulus - 1U;
  const std::uint64_t diff = (std::uint64_t{current} - std::uint64_t{previous}) & mask;
  if (as_signed && diff >= (modulus >> 1U))
    return static_cast<std::int64_t>(diff) - static_cast<std::int64_t>(modulus);
  return static_cast<std::int64_t>(diff);
}

std::optional<double> reference_speed_from_wheel(const VehicleGeometry& g, WheelPosition w,
                                                 double wheel_speed_mps, std::optional<double> yaw_rate_radps,
                                                 std::optional<double> steering_angle_rad,
                                                 double geometry_tolerance_mps) noexcept {
  const WheelLeverArm l = wheel_lever_arm(g, w);
  if (steering_angle_rad) {
    const double cos_delta_i = std::cos(ackermann_wheel_angle_rad(g, w, *steering_angle_rad));
    if (yaw_rate_radps) return wheel_speed_mps * cos_delta_i + *yaw_rate_radps * l.y_m;
    const double denom = 1.0 - l.y_m * std::tan(*steering_angle_rad) / g.wheelbase_m;
    if (denom <= 0.0) return std::nullopt;  // wheel on the far side of the turn centre
    return wheel_speed_mps * cos_delta_i / denom;
  }
  if (yaw_rate_radps) {
    const double lateral_mps = *yaw_rate_radps * l.x_m;
    const double longitudinal_sq = wheel_speed_mps * wheel_speed_mps - lateral_mps * lateral_mps;
    if (longitudinal_sq < 0.0) {
      // |s| < |omega x|: accept within the tolerance (noise at low speed), reject beyond it.
      if (std::abs(lateral_mps) - std::abs(wheel_speed_mps) > geometry_tolerance_mps) return std::nullopt;
      return *yaw_rate_radps * l.y_m;
    }
    return *yaw_rate_radps * l.y_m + std::copysign(std::sqrt(longitudinal_sq), wheel_speed_mps);
  }
  return std::nullopt;
}

void WheelOdometer::reset() noexcept {
  wheels_ = {};
  has_time_ = false;
  last_t_s_ = 0.0;
  has_speed_ = false;
  last_speed_mps_ = 0.0;
}

OdometryOutput WheelOdometer::update(const OdometryInput& in) noexcept {
  OdometryOutput out;
  out.t_s = in.t_s;
  if (has_time_ && !(in.t_s > last_t_s_)) {
    set_flag(out.flags, OdometryFlag::kTimeNotIncreasing);
    return out;
  }
  const double dt_s = has_time_ ? in.t_s - last_t_s_ : 0.0;
  const bool reverse_gear = in.gear == Gear::kReverse;
  const bool magnitude = config_.sign == SpeedSign::kMagnitudeWithGear;
  const double gear_sign = (magnitude && reverse_gear) ? -1.0 : 1.0;
  const VehicleGeometry& geo = config_.geometry;
  const SlipDetectionConfig& slip = config_.slip;

  // 1. Each wheel's signed rolling speed.
  std::array<bool, kWheelCount> have{};
  bool primed = false;
  for (const WheelPosition w : kWheels) {
    const std::size_t i = wheel_index(w);
    const WheelCalibration& cal = config_.wheels[i];
    if (!in.wheel_valid[i]) {
      set_flag(out.wheel_flags[i], WheelFlag::kInvalidInput);
      continue;
    }
    double s = 0.0;
    switch (config_.input) {
      case WheelInputKind::kLinearSpeedMps:
        s = (magnitude ? std::abs(in.wheel_speed[i]) : in.wheel_speed[i]) * cal.scale;
        break;
      case WheelInputKind::kAngularSpeedRadps:
        s = (magnitude ? std::abs(in.wheel_speed[i]) : in.wheel_speed[i]) * cal.radius_m * cal.scale;
        break;
      case WheelInputKind::kTickCounter: {
        WheelState& st = wheels_[i];
        const std::uint32_t count = in.wheel_ticks[i];
        if (!st.has_count) {
          st = WheelState{true, count, in.t_s, false, 0.0, 0.0};
          set_flag(out.wheel_flags[i], WheelFlag::kInvalidInput);
          primed = true;
          continue;
        }
        const std::int64_t ticks = tick_delta(st.count, count, config_.ticks.width_bits, !magnitude);
        const double revolutions = static_cast<double>(ticks) / config_.ticks.ticks_per_revolution;
        const double distance_m = revolutions * 2.0 * std::numbers::pi * cal.radius_m * cal.scale;
        s = distance_m / (in.t_s - st.count_t_s);
        st.count = count;
        st.count_t_s = in.t_s;
        break;
      }
    }
    out.wheel_speed_mps[i] = s * gear_sign;
    have[i] = true;
  }

  // 2. Differential odometry on the unsteered rear axle (z down: left faster = right turn = positive).
  const std::size_t rl = wheel_index(WheelPosition::kRearLeft);
  const std::size_t rr = wheel_index(WheelPosition::kRearRight);
  if (have[rl] && have[rr]) {
    out.yaw_rate_radps = (out.wheel_speed_mps[rl] - out.wheel_speed_mps[rr]) / geo.track_rear_m;
  }
  // Yaw rate for the lever-arm correction: gyro first; with only a steering angle the geometry supplies it;
  // otherwise the differential-odometry rate (which makes the rear wheels agree by construction).
  std::optional<double> omega_radps = in.yaw_rate_radps;
  if (!omega_radps && !in.steering_angle_rad) omega_radps = out.yaw_rate_radps;

  // 3. Each wheel moved to the reference point.
  std::array<bool, kWheelCount> candidate{};
  std::array<double, kWheelCount> values{};
  std::size_t n_candidates = 0;
  bool compensation_missing = false;
  for (const WheelPosition w : kWheels) {
    const std::size_t i = wheel_index(w);
    if (!have[i]) continue;
    std::optional<double> ref = reference_speed_from_wheel(geo, w, out.wheel_speed_mps[i], omega_radps,
                                                           in.steering_angle_rad, slip.consistency_abs_mps);
    if (!ref) {
      if (omega_radps || in.steering_angle_rad) {
        set_flag(out.wheel_flags[i], WheelFlag::kGeometry);
        set_flag(out.wheel_flags[i], WheelFlag::kExcluded);
        continue;
      }
      ref = out.wheel_speed_mps[i];
      compensation_missing = true;
    }
    out.reference_speed_mps[i] = *ref;
    if (contributes(config_.speed_wheels, w)) {
      candidate[i] = true;
      values[n_candidates++] = *ref;
    } else {
      set_flag(out.wheel_flags[i], WheelFlag::kExcluded);
    }
  }
  if (compensation_missing && config_.compensation == TurnCompensation::kLeverArm) {
    set_flag(out.flags, OdometryFlag::kNoTurnCompensation);
  }

  // 4. Wheel-to-wheel consistency after compensation.
  if (n_candidates >= 2) {
    const double m = median(values, n_candidates);
    const double tol = slip.consistency_abs_mps + slip.consistency_rel * std::abs(m);
    for (std::size_t i = 0; i < kWheelCount; ++i) {
      // With two wheels the median is their mean, so half the spread is compared with the tolerance.
      const double spread = std::abs(out.reference_speed_mps[i] - m) * (n_candidates == 2 ? 2.0 : 1.0);
      if (candidate[i] && spread > tol) {
        set_flag(out.wheel_flags[i], WheelFlag::kInconsistent);
        set_flag(out.flags, OdometryFlag::kWheelsInconsistent);
      }
    }
  }

  // 5. Wheel acceleration vs the IMU's longitudinal acceleration a_x = f_x - g sin(pitch).
  if (in.specific_force_x_mps2) {
    const double a_imu = *in.specific_force_x_mps2 - slip.gravity_mps2 * std::sin(in.pitch_rad.value_or(0.0));
    for (std::size_t i = 0; i < kWheelCount; ++i) {
      const WheelState& st = wheels_[i];
      if (!candidate[i] || !st.has_speed) continue;
      const double a_wheel = (out.reference_speed_mps[i] - st.reference_speed_mps) / (in.t_s - st.speed_t_s);
      if (std::abs(a_wheel - a_imu) > slip.accel_mismatch_mps2) {
        set_flag(out.wheel_flags[i], WheelFlag::kAccelMismatch);
        set_flag(out.flags, OdometryFlag::kAccelMismatch);
      }
    }
  }

  // 6. Differential-odometry yaw rate vs gyro.
  if (out.yaw_rate_radps && in.yaw_rate_radps &&
      std::abs(*out.yaw_rate_radps - *in.yaw_rate_radps) > slip.yaw_rate_mismatch_radps) {
    set_flag(out.flags, OdometryFlag::kYawRateMismatch);
  }

  // 7. Exclude flagged wheels as long as at least one unflagged contributing wheel remains.
  constexpr auto kBad = static_cast<std::uint8_t>(static_cast<std::uint8_t>(WheelFlag::kInconsistent) |
                                                  static_cast<std::uint8_t>(WheelFlag::kAccelMismatch));
  std::array<bool, kWheelCount> used = candidate;
  const bool any_good = std::any_of(kWheels.begin(), kWheels.end(), [&](WheelPosition w) {
    return candidate[wheel_index(w)] && (out.wheel_flags[wheel_index(w)] & kBad) == 0U;
  });
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    if (candidate[i] && any_good && (out.wheel_flags[i] & kBad) != 0U) {
      used[i] = false;
      set_flag(out.wheel_flags[i], WheelFlag::kExcluded);
    }
  }

  // 8. Vehicle speed.
  double sum = 0.0;
  std::size_t n_used = 0;
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    if (!used[i]) continue;
    sum += out.reference_speed_mps[i];
    ++n_used;
  }
  if (config_.compensation == TurnCompensation::kAxleAverage) {
    // Left/right mean per complete axle; a steered wheel contributes its longitudinal component s
    // cos(delta_i).
    double axle_sum = 0.0;
    std::size_t n_axles = 0;
    for (const auto& [left, right] : {std::pair{WheelPosition::kFrontLeft, WheelPosition::kFrontRight},
                                      std::pair{WheelPosition::kRearLeft, WheelPosition::kRearRight}}) {
      if (!used[wheel_index(left)] || !used[wheel_index(right)]) continue;
      double axle = 0.0;
      for (const WheelPosition w : {left, right}) {
        const double delta =
            in.steering_angle_rad ? ackermann_wheel_angle_rad(geo, w, *in.steering_angle_rad) : 0.0;
        axle += 0.5 * out.wheel_speed_mps[wheel_index(w)] * std::cos(delta);
      }
      axle_sum += axle;
      ++n_axles;
    }
    if (n_axles > 0) {
      sum = axle_sum;
      n_used = n_axles;
    }
  }

  // 9. State update.
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    WheelState& st = wheels_[i];
    st.has_speed = have[i] && !has_flag(out.wheel_flags[i], WheelFlag::kGeometry);
    if (st.has_speed) {
      st.reference_speed_mps = out.reference_speed_mps[i];
      st.speed_t_s = in.t_s;
    }
  }
  has_time_ = true;
  last_t_s_ = in.t_s;

  if (n_used == 0) {
    set_flag(out.flags, primed ? OdometryFlag::kInitialising : OdometryFlag::kNoValidWheel);
    has_speed_ = false;
    return out;
  }
  out.speed_mps = sum / static_cast<double>(n_used);
  if (out.speed_mps < 0.0 || (magnitude && reverse_gear)) set_flag(out.flags, OdometryFlag::kReverse);
  if (config_.input == WheelInputKind::kTickCounter) {
    out.distance_m = out.speed_mps * dt_s;  // tick speeds are means over the interval: exact
  } else if (has_speed_) {
    out.distance_m = 0.5 * (last_speed_mps_ + out.speed_mps) * dt_s;  // trapezoidal
  }
  has_speed_ = true;
  last_speed_mps_ = out.speed_mps;
  return out;
}

}  // namespace navgw::nav
