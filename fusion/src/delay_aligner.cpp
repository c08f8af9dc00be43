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

void DelayAlignedNavigator::queue(double t_s, double arrival_s, Input input) {
  const auto later = [](const Queued& a, const Queued& b) {
    return a.t_s != b.t_s ? a.t_s > b.t_s : a.order > b.order;
  };
  heap_.push_back({t_s, arrivals_++, std::move(input)});
  std::push_heap(heap_.begin(), heap_.end(), later);
  // Every input still to arrive (at arrival_s or later, with a latency of at most H) describes a time of at
  // least arrival_s - H: everything up to then is complete and goes to the navigator in time order.
  const double due_s = arrival_s - horizon_s_;
  while (!heap_.empty() && heap_.front().t_s <= due_s) {
    std::pop_heap(heap_.begin(), heap_.end(), later);
    const Input next = std::move(heap_.back().input);
    heap_.pop_back();
    dispatch(next);
  }
}

void DelayAlignedNavigator::dispatch(const Input& input) {
  struct Visitor {
    Navigator& n;
    void operator()(const nav::ImuSample& s) const { n.on_imu(s); }
    void operator()(const EscSample& s) const { n.on_esc(s); }
    void operator()(const WheelSample& s) const { n.on_wheels(s); }
    void operator()(const Gear& g) const { n.on_gear(g.t_s, g.gear); }
    void operator()(const Steering& s) const { n.on_steering(s.t_s, s.angle_rad); }
    void operator()(const Baro& b) const { n.on_baro(b.t_s, b.pressure_pa); }
    void operator()(const Mag& m) const { n.on_mag(m.t_s, m.field_b); }
    void operator()(const GnssSample& s) const { n.on_gnss(s); }
    void operator()(const Timeouts& t) const { n.on_timeouts(t.t_s, t.timed_out); }
  };
  std::visit(Visitor{*inner_}, input);
}

void DelayAlignedNavigator::on_imu(const nav::ImuSample& sample) {
  nav::ImuSample s = sample;
  s.t_s -= delays_.imu_s;
  queue(s.t_s, sample.t_s, s);
}

void DelayAlignedNavigator::on_esc(const EscSample& sample) {
  EscSample s = sample;
  s.t_s -= delays_.esc_s;
  queue(s.t_s, sample.t_s, s);
}

void DelayAlignedNavigator::on_wheels(const WheelSample& sample) {
  WheelSample s = sample;
  s.t_s -= delays_.wheels_s;
  queue(s.t_s, sample.t_s, s);
}

void DelayAlignedNavigator::on_gear(double t_s, nav::Gear gear) {
  queue(t_s - delays_.gear_s, t_s, Gear{t_s - delays_.gear_s, gear});
}

void DelayAlignedNavigator::on_steering(double t_s, double road_wheel_angle_rad) {
  queue(t_s - delays_.steering_s, t_s, Steering{t_s - delays_.steering_s, road_wheel_angle_rad});
}

void DelayAlignedNavigator::on_baro(double t_s, double pressure_pa) {
  queue(t_s - delays_.baro_s, t_s, Baro{t_s - delays_.baro_s, pressure_pa});
}

void DelayAlignedNavigator::on_mag(double t_s, const nav::Vec3& field_b) {
  queue(t_s - delays_.magnetometer_s, t_s, Mag{t_s - delays_.magnetometer_s, field_b});
}

void DelayAlignedNavigator::on_gnss(const GnssSample& sample) {
  // The fix keeps its time and age: the navigators align it themselves.
  queue(sample.t_s, sample.t_s, sample);
}

void DelayAlignedNavigator::on_timeouts(double t_s, std::uint8_t timed_out) {
  queue(t_s, t_s, Timeouts{t_s, timed_out});
}

void DelayAlignedNavigator::fill(double t_s, Solution& out) const {
  inner_->fill(t_s - horizon_s_, out);
  extrapolate_solution(out, horizon_s_);
  out.t_s = t_s;
}

}  // namespace navgw::gw
