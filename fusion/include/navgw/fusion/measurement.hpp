// The measurements a navigator takes, one type for all: every sample in SI units and in the vehicle frame
// (x forward, y right, z down; the IMU mounting rotation and the signs of the configuration applied),
// stamped with the time it describes in seconds of the caller's time base (the pipeline's: since its
// first frame). The gateway's pipeline converts every input to this form; nothing downstream knows a
// configured unit.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <variant>

#include "navgw/nav/odometry.hpp"
#include "navgw/nav/types.hpp"

namespace navgw::gw {

// The yaw rate and the two horizontal accelerations of a car's ESC sensor cluster.
struct EscSample {
  double t_s = 0.0;
  double yaw_rate_radps = 0.0;  // about vehicle z (down), instantaneous
  std::optional<double> accel_x_mps2;
  std::optional<double> accel_y_mps2;
};

struct WheelSample {
  double t_s = 0.0;
  // Per wheel (FL FR RL RR): linear speed in m/s (signed, or a magnitude whose sign the gear or the
  // direction signal gives) or angular speed in rad/s, as the odometer's WheelInputKind says.
  std::array<double, nav::kWheelCount> speed{};
  std::array<std::uint32_t, nav::kWheelCount> ticks{};  // tick counters (WheelInputKind::kTickCounter)
  std::array<bool, nav::kWheelCount> valid{};
  std::array<std::optional<bool>, nav::kWheelCount> backwards;  // per-wheel direction signals, if mapped
};

struct GearSample {
  double t_s = 0.0;
  nav::Gear gear = nav::Gear::kUnknown;
};

struct SteeringSample {
  double t_s = 0.0;
  double road_wheel_angle_rad = 0.0;  // bicycle-model angle at the front axle, + right
};

struct BaroSample {
  double t_s = 0.0;
  double pressure_pa = 0.0;
};

struct MagSample {
  double t_s = 0.0;
  nav::Vec3 field_b = nav::Vec3::Zero();  // calibrated (hard and soft iron removed), vehicle frame, any unit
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

// The sensors (SensorBit, solution.hpp) currently timed out, as the pipeline's monitor sees them.
struct SensorTimeouts {
  double t_s = 0.0;
  std::uint8_t timed_out = 0;
};

// One measurement. The IMU's sample (nav::ImuSample) holds the mean rates over the interval ending at t_s.
using Measurement = std::variant<nav::ImuSample, EscSample, WheelSample, GearSample, SteeringSample,
                                 BaroSample, MagSample, GnssSample, SensorTimeouts>;

// The time a measurement describes.
[[nodiscard]] inline double measurement_time_s(const Measurement& m) noexcept {
  return std::visit([](const auto& sample) { return sample.t_s; }, m);
}

}  // namespace navgw::gw
