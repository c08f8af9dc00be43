// The navigator: what turns mapped sensor measurements into a Solution. The pipeline calls the on_*
// functions in time order with measurements already in SI units and in the vehicle frame (x forward,
// y right, z down; the IMU mounting rotation and the signs of the configuration applied), times in seconds
// of the pipeline's time base. Implementations: DeadReckoningNavigator (dr_navigator.hpp); the Kalman
// fusion plugs in here too.
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <optional>

#include "navgw/fusion/calibration.hpp"
#include "navgw/fusion/solution.hpp"
#include "navgw/nav/kalman.hpp"
#include "navgw/nav/odometry.hpp"
#include "navgw/nav/types.hpp"

namespace navgw::gw {

struct EscSample {
  double t_s = 0.0;
  double yaw_rate_radps = 0.0;  // about vehicle z (down), instantaneous
  std::optional<double> accel_x_mps2;
  std::optional<double> accel_y_mps2;
};

struct WheelSample {
  double t_s = 0.0;
  std::array<double, nav::kWheelCount> speed{};         // m/s (signed or magnitude) or rad/s, per config
  std::array<std::uint32_t, nav::kWheelCount> ticks{};  // tick counters
  std::array<bool, nav::kWheelCount> valid{};
  std::array<std::optional<bool>, nav::kWheelCount> backwards;  // per-wheel direction signals, if mapped
};

struct GnssSample {
  double t_s = 0.0;
  double lat_rad = 0.0;
  double lon_rad = 0.0;
  std::optional<double> h_m;
  std::optional<nav::Vec3> v_eb_n_mps;
  double age_s = 0.0;  // age of the fix at t_s: the receiver's latency (inputs.gnss.delay_s)
  // 1 sigma accuracies (inputs.gnss.position_sigma_m, height_sigma_m, velocity_sigma_mps)
  double sigma_horizontal_m = 2.0;  // per horizontal axis
  double sigma_vertical_m = 4.0;
  double sigma_velocity_mps = 0.2;  // per axis
};

class Navigator {
 public:
  Navigator() = default;
  Navigator(const Navigator&) = delete;
  Navigator& operator=(const Navigator&) = delete;
  virtual ~Navigator() = default;

  virtual void on_imu(const nav::ImuSample& sample) = 0;  // mean rates over the interval ending at t_s
  virtual void on_esc(const EscSample& sample) = 0;
  virtual void on_wheels(const WheelSample& sample) = 0;
  virtual void on_gear(double t_s, nav::Gear gear) = 0;
  virtual void on_steering(double t_s, double road_wheel_angle_rad) = 0;  // bicycle-model angle, + right
  virtual void on_baro(double t_s, double pressure_pa) = 0;
  virtual void on_mag(double t_s, const nav::Vec3& field_b) = 0;  // calibrated, any unit
  virtual void on_gnss(const GnssSample& sample) = 0;
  // Sensors (SensorBit) currently timed out, as the pipeline's monitor sees them.
  virtual void on_timeouts(double t_s, std::uint8_t timed_out) = 0;

  // The solution as of the latest measurement; `t_s` is the time it is reported for.
  virtual void fill(double t_s, Solution& out) const = 0;
};

// A sensor counts as used for kUsedHoldS after its last contribution (SBG's convention for "used" bits).
inline constexpr double kUsedHoldS = 3.0;

// The USED bits of the status frame: when each sensor (SensorBit) last contributed.
class SensorUse {
 public:
  void mark(std::uint8_t sensor_bit, double t_s) noexcept {
    used_at_s_[static_cast<std::size_t>(std::countr_zero(static_cast<unsigned>(sensor_bit)))] = t_s;
  }
  // The SensorBits of the sensors that contributed within kUsedHoldS before t_s.
  [[nodiscard]] std::uint8_t recent(double t_s) const noexcept {
    std::uint8_t bits = 0;
    for (std::size_t i = 0; i < used_at_s_.size(); ++i)
      if (used_at_s_[i] > 0 && t_s - used_at_s_[i] <= kUsedHoldS) bits |= static_cast<std::uint8_t>(1U << i);
    return bits;
  }

 private:
  std::array<double, 8> used_at_s_{};  // per SensorBit position
};

// Sets or clears one EventBit of a solution's event byte.
inline void set_event(std::uint8_t& events, std::uint8_t bit, bool on) noexcept {
  events = static_cast<std::uint8_t>((events & ~bit) | (on ? bit : 0U));
}

// The outcome of a GNSS fix's filter epochs (position, then velocity): any component rejected, any fused.
struct GnssOutcome {
  bool rejected = false;
  bool used = false;
  void add(const nav::UpdateResult& r) noexcept {
    rejected = rejected || r.rejected > 0;
    used = used || r.fused > 0;
  }
};

// The odometer's input from a wheel sample: each wheel's signal in the odometer's unit (speed_scale),
// negated where the wheel's direction signal says backwards.
[[nodiscard]] nav::OdometryInput odometry_input(const WheelSample& sample, double speed_scale, nav::Gear gear,
                                                std::optional<double> steering_angle_rad) noexcept;

// A heading in [0, 2 pi), as the output publishes it.
[[nodiscard]] inline double wrap_two_pi(double a) noexcept {
  const double w = std::fmod(a, 2.0 * std::numbers::pi);
  return w < 0 ? w + 2.0 * std::numbers::pi : w;
}

}  // namespace navgw::gw
