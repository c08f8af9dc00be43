#include "navgw/fusion/vehicle_inputs.hpp"

#include <algorithm>
#include <cmath>

namespace navgw::gw {

nav::OdometryInput VehicleInputs::odometry_input(const WheelSample& sample) const noexcept {
  nav::OdometryInput in;
  in.t_s = sample.t_s;
  in.gear = gear_;
  bool any_backwards = false;
  for (std::size_t i = 0; i < nav::kWheelCount; ++i) {
    in.wheel_valid[i] = sample.valid[i];
    in.wheel_ticks[i] = sample.ticks[i];
    const bool backwards = sample.backwards[i].value_or(false);
    any_backwards = any_backwards || backwards;
    in.wheel_speed[i] = sample.speed[i] * (backwards ? -1.0 : 1.0);
  }
  // Direction signals on a tick counter decide the sign the gear would otherwise give.
  if (any_backwards && config_.sign == nav::SpeedSign::kMagnitudeWithGear &&
      config_.input == nav::WheelInputKind::kTickCounter) {
    in.gear = nav::Gear::kReverse;
  }
  in.steering_angle_rad = steering_rad_;
  return in;
}

bool VehicleInputs::update_odometer(const nav::OdometryInput& in) {
  const nav::OdometryOutput out = odometer_.update(in);
  if (out.has(nav::OdometryFlag::kTimeNotIncreasing)) return false;
  odo_ = out;
  have_odo_ = out.usable();
  max_wheel_mps_ = 0.0;
  for (double s : out.wheel_speed_mps)
    max_wheel_mps_ = std::max(max_wheel_mps_, std::abs(s));
  if (max_wheel_mps_ > 0.0) wheels_moving_at_s_ = in.t_s;
  if (have_odo_) distance_m_ += out.distance_m;
  set_event(kWheelSlip, out.usable() && !out.trusted());
  return true;
}

void VehicleInputs::note_gnss(double t_s, const GnssOutcome& outcome) noexcept {
  set_event(kGnssRejected, outcome.rejected);
  if (outcome.used) {
    used_.mark(kSensorGnss, t_s);
    last_gnss_t_s_ = t_s;
  }
}

void VehicleInputs::fill_status(double t_s, Solution& out) const noexcept {
  out.timed_out = timed_out_;
  out.events = events_;
  out.used = used_.recent(t_s);
  out.time_faults = time_faults_;
  out.time_discontinuity = t_s - bridged_at_s_ <= kUsedHoldS;
}

void VehicleInputs::fill_odometry(double odo_scale_error, Solution& out) const noexcept {
  out.speed_mps = have_odo_ ? odo_.speed_mps * (1.0 + odo_scale_error) : 0.0;
  out.distance_m = distance_m_ * (1.0 + odo_scale_error);
}

double VehicleInputs::dead_reckoning_s(double t_s, double start_t_s) const noexcept {
  return t_s - std::max(last_gnss_t_s_, start_t_s);
}

NavMode VehicleInputs::filter_mode(double t_s, bool usable, bool moved) const noexcept {
  if (!usable) return NavMode::kInvalid;
  if (!moved) return NavMode::kAligning;
  if (t_s - last_gnss_t_s_ <= kUsedHoldS) return NavMode::kNavigating;
  return NavMode::kCoasting;
}

}  // namespace navgw::gw
