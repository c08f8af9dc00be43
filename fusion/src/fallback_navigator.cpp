#include "navgw/fusion/fallback_navigator.hpp"

#include <algorithm>
#include <utility>
#include <variant>

#include "navgw/fusion/delay_aligner.hpp"

namespace navgw::gw {
namespace {

// How often the filter's solution is examined (s of input time): a tenth of a second loses at most that
// much of a failing filter's output and costs one solution per 0.1 s.
constexpr double kCheckIntervalS = 0.1;
// Longer than a few check intervals since the filter was last usable, the input has stopped in between.
constexpr double kMaxExtrapolationS = 1.0;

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
    last_usable_t_s_ = t_s;
    have_usable_ = true;
    falling_back_ = false;
    return;
  }
  if (falling_back_) return;
  if (have_usable_) {
    // Hand over from where the filter last was usable, moved on to now: extrapolated over a check
    // interval; held through a gap (the input stopped, or the filter bridged one since: the time it lost
    // may be longer than the span, when samples were dropped) with its growth (grow_through_gap).
    Solution from = last_usable_;
    const double span_s = t_s - last_usable_t_s_;
    const bool bridged = s.time_faults.bridged != last_usable_.time_faults.bridged;
    if (!bridged && span_s <= kMaxExtrapolationS) {
      extrapolate_solution(from, span_s);
    } else {
      grow_through_gap(from, bridged ? std::max(span_s, s.time_faults.last_gap_s) : span_s);
    }
    dr_->continue_from(t_s, from);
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

void FallbackNavigator::update(const Measurement& measurement) {
  filter_->update(measurement);
  dr_->update(measurement);
  if (const auto* t = std::get_if<SensorTimeouts>(&measurement)) {
    // A new timeout can end the filter's usability while no input arrives any more (the IMU went silent):
    // decide now rather than at the next input.
    if (t->timed_out != timed_out_) next_check_s_ = std::min(next_check_s_, t->t_s);
    timed_out_ = t->timed_out;
    check(t->t_s);
    return;
  }
  // The rates, the wheels and the fixes move the solution on; gear, steering, baro and magnetometer
  // samples alone do not need a decision.
  if (std::holds_alternative<nav::ImuSample>(measurement) || std::holds_alternative<EscSample>(measurement) ||
      std::holds_alternative<WheelSample>(measurement) || std::holds_alternative<GnssSample>(measurement)) {
    check(measurement_time_s(measurement));
  }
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
