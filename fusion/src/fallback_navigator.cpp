#include "navgw/fusion/fallback_navigator.hpp"

#include <algorithm>
#include <utility>

#include "navgw/fusion/delay_aligner.hpp"

namespace navgw::gw {
namespace {

// How often the filter's solution is examined (s of input time): a tenth of a second loses at most that
// much of a failing filter's output and costs one solution per 0.1 s.
constexpr double kCheckIntervalS = 0.1;

}  // namespace

FallbackNavigator::FallbackNavigator(std::unique_ptr<Navigator> filter,
                                     std::unique_ptr<DeadReckoningNavigator> dead_reckoning)
    : filter_(std::move(filter)), dr_(std::move(dead_reckoning)) {}

bool FallbackNavigator::usable(const Solution& s) noexcept {
  return s.mode != NavMode::kInvalid && s.mode != NavMode::kInitialising && (s.valid & kPositionValid) != 0 &&
         (s.valid & kHeadingValid) != 0 && (s.valid & kNumericalFault) == 0;
}

void FallbackNavigator::check(double t_s) {
  if (t_s < next_check_s_) return;
  next_check_s_ = t_s + kCheckIntervalS;
  Solution s;
  filter_->fill(t_s, s);
  if (usable(s)) {
    last_usable_ = s;
    have_usable_ = true;
    falling_back_ = false;
    return;
  }
  if (falling_back_) return;
  if (have_usable_) {
    // Hand over from where the filter last was usable, moved on to now.
    Solution from = last_usable_;
    extrapolate_solution(from, t_s - from.t_s);
    from.t_s = t_s;
    dr_->continue_from(from);
    distance_offset_m_ = from.distance_m;
    falling_back_ = true;
    ++fallbacks_;
    return;
  }
  // The filter has not started: dead reckoning, once it has a start of its own (configured pose or first
  // fix), even before it is usable itself (sensors still timed out, learning at rest): its solution then
  // carries that pose, where the filter's has none.
  Solution d;
  dr_->fill(t_s, d);
  falling_back_ = d.mode != NavMode::kInitialising;
}

void FallbackNavigator::on_imu(const nav::ImuSample& sample) {
  filter_->on_imu(sample);
  dr_->on_imu(sample);
  check(sample.t_s);
}

void FallbackNavigator::on_esc(const EscSample& sample) {
  filter_->on_esc(sample);
  dr_->on_esc(sample);
  check(sample.t_s);
}

void FallbackNavigator::on_wheels(const WheelSample& sample) {
  filter_->on_wheels(sample);
  dr_->on_wheels(sample);
  check(sample.t_s);
}

void FallbackNavigator::on_gear(double t_s, nav::Gear gear) {
  filter_->on_gear(t_s, gear);
  dr_->on_gear(t_s, gear);
}

void FallbackNavigator::on_steering(double t_s, double road_wheel_angle_rad) {
  filter_->on_steering(t_s, road_wheel_angle_rad);
  dr_->on_steering(t_s, road_wheel_angle_rad);
}

void FallbackNavigator::on_baro(double t_s, double pressure_pa) {
  filter_->on_baro(t_s, pressure_pa);
  dr_->on_baro(t_s, pressure_pa);
}

void FallbackNavigator::on_mag(double t_s, const nav::Vec3& field_b) {
  filter_->on_mag(t_s, field_b);
  dr_->on_mag(t_s, field_b);
}

void FallbackNavigator::on_gnss(const GnssSample& sample) {
  filter_->on_gnss(sample);
  dr_->on_gnss(sample);
  check(sample.t_s);
}

void FallbackNavigator::on_timeouts(double t_s, std::uint8_t timed_out) {
  filter_->on_timeouts(t_s, timed_out);
  dr_->on_timeouts(t_s, timed_out);
  // A new timeout can end the filter's usability while no input arrives any more (the IMU went silent):
  // decide now rather than at the next input.
  if (timed_out != timed_out_) next_check_s_ = std::min(next_check_s_, t_s);
  timed_out_ = timed_out;
  check(t_s);
}

void FallbackNavigator::fill(double t_s, Solution& out) const {
  if (!falling_back_) {
    filter_->fill(t_s, out);
    return;
  }
  dr_->fill(t_s, out);
  out.distance_m += distance_offset_m_;
}

}  // namespace navgw::gw
