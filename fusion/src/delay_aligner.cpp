#include "navgw/fusion/delay_aligner.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::gw {
namespace {

// Initial room in the queue: an H of 0.2 s of a 1 kHz IMU and every other input; it grows if needed.
constexpr std::size_t kQueueReserve = 1024;

}  // namespace

double InputDelays::horizon_s() const noexcept {
  return std::max({imu_s, esc_s, wheels_s, gear_s, steering_s, baro_s, magnetometer_s});
}

double InputDelays::of(const Measurement& measurement) const noexcept {
  struct Latency {
    const InputDelays& d;
    double operator()(const nav::ImuSample&) const noexcept { return d.imu_s; }
    double operator()(const EscSample&) const noexcept { return d.esc_s; }
    double operator()(const WheelSample&) const noexcept { return d.wheels_s; }
    double operator()(const GearSample&) const noexcept { return d.gear_s; }
    double operator()(const SteeringSample&) const noexcept { return d.steering_s; }
    double operator()(const BaroSample&) const noexcept { return d.baro_s; }
    double operator()(const MagSample&) const noexcept { return d.magnetometer_s; }
    double operator()(const GnssSample&) const noexcept { return 0.0; }
    double operator()(const SensorTimeouts&) const noexcept { return 0.0; }
  };
  return std::visit(Latency{*this}, measurement);
}

void extrapolate_solution(Solution& s, double dt_s) noexcept {
  const nav::Geodetic pos{s.lat_rad, s.lon_rad, s.h_m};
  const nav::Vec3 v_n(s.vn_mps, s.ve_mps, s.vd_mps);
  const nav::Mat3 C_v_n = nav::dcm_from_euler({s.roll_rad, s.pitch_rad, s.heading_rad});
  const nav::Vec3 a_n =
      C_v_n * nav::Vec3(s.accel_x_mps2, s.accel_y_mps2, s.accel_z_mps2) + nav::gravity_n(pos);
  // Position over the interval with the mean velocity v + a dt / 2.
  const nav::Vec3 mean_pos_rate = nav::geodetic_rate(pos, v_n + 0.5 * dt_s * a_n);
  s.lat_rad += mean_pos_rate.x() * dt_s;
  s.lon_rad += mean_pos_rate.y() * dt_s;
  s.h_m += mean_pos_rate.z() * dt_s;
  s.vn_mps += a_n.x() * dt_s;
  s.ve_mps += a_n.y() * dt_s;
  s.vd_mps += a_n.z() * dt_s;
  const double sr = std::sin(s.roll_rad), cr = std::cos(s.roll_rad);
  const double tp = std::tan(s.pitch_rad), cp = std::cos(s.pitch_rad);
  const double p = s.rate_x_radps, q = s.rate_y_radps, r = s.rate_z_radps;
  s.roll_rad = nav::wrap_pi(s.roll_rad + (p + (q * sr + r * cr) * tp) * dt_s);
  s.pitch_rad += (q * cr - r * sr) * dt_s;
  s.heading_rad = wrap_two_pi(s.heading_rad + (q * sr + r * cr) / cp * dt_s);
  s.distance_m += s.speed_mps * dt_s;
}

DelayAlignedNavigator::DelayAlignedNavigator(std::unique_ptr<Navigator> inner, const InputDelays& delays)
    : inner_(std::move(inner)), delays_(delays), horizon_s_(delays.horizon_s()) {
  heap_.reserve(kQueueReserve);
}

void DelayAlignedNavigator::update(const Measurement& measurement) {
  // The measurement describes its arrival time minus its sensor's latency.
  const double arrival_s = measurement_time_s(measurement);
  const double delay_s = delays_.of(measurement);
  Measurement delayed = measurement;
  std::visit([delay_s](auto& sample) { sample.t_s -= delay_s; }, delayed);
  const auto later = [](const Queued& a, const Queued& b) {
    return a.t_s != b.t_s ? a.t_s > b.t_s : a.order > b.order;
  };
  heap_.push_back({arrival_s - delay_s, arrivals_++, std::move(delayed)});
  std::push_heap(heap_.begin(), heap_.end(), later);
  // Every input still to arrive (at arrival_s or later, with a latency of at most H) describes a time of at
  // least arrival_s - H: everything up to then is complete and goes to the navigator in time order.
  const double due_s = arrival_s - horizon_s_;
  while (!heap_.empty() && heap_.front().t_s <= due_s) {
    std::pop_heap(heap_.begin(), heap_.end(), later);
    const Measurement next = std::move(heap_.back().measurement);
    heap_.pop_back();
    inner_->update(next);
  }
}

void DelayAlignedNavigator::fill(double t_s, Solution& out) const {
  inner_->fill(t_s - horizon_s_, out);
  extrapolate_solution(out, horizon_s_);
}

}  // namespace navgw::gw
