// The navigators' shared helpers (navigator.hpp).
#include "navgw/fusion/navigator.hpp"

namespace navgw::gw {
nav::OdometryInput odometry_input(const WheelSample& sample, double speed_scale, nav::Gear gear,
                                  std::optional<double> steering_angle_rad) noexcept {
  nav::OdometryInput in;
  in.t_s = sample.t_s;
  in.gear = gear;
  for (std::size_t i = 0; i < nav::kWheelCount; ++i) {
    in.wheel_valid[i] = sample.valid[i];
    in.wheel_ticks[i] = sample.ticks[i];
    const bool backwards = sample.backwards[i].value_or(false);
    in.wheel_speed[i] = sample.speed[i] * speed_scale * (backwards ? -1.0 : 1.0);
  }
  in.steering_angle_rad = steering_angle_rad;
  return in;
}

}  // namespace navgw::gw
