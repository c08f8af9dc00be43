#include "navgw/nav/sample_interval.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace navgw::nav {

double SampleInterval::bound_s() const noexcept {
  if (intervals_ < kLearnIntervals) return config_.max_gap_s;
  return std::clamp(config_.gap_cycles * cycle_s_, config_.min_gap_s, config_.max_gap_s);
}

IntervalKind SampleInterval::next(double t_s) noexcept {
  if (!std::isfinite(t_s)) {
    ++dropped_;
    return IntervalKind::kNotIncreasing;
  }
  if (!started_) {
    started_ = true;
    last_t_s_ = t_s;
    dt_s_ = 0.0;
    dropped_ = 0;
    return IntervalKind::kFirst;
  }
  const double dt = t_s - last_t_s_;
  if (!(dt > 0.0)) {
    ++dropped_;
    return IntervalKind::kNotIncreasing;
  }
  last_t_s_ = t_s;
  dt_s_ = dt + dropped_ * cycle_s_;
  const bool after_drops = dropped_ > 0;
  dropped_ = 0;
  if (dt_s_ > bound_s()) return IntervalKind::kGap;
  if (after_drops) return IntervalKind::kNormal;  // dt alone would understate the cycle
  // A gap never enters the cycle: the bound it is judged by stays that of the sensor's normal rate.
  intervals_ = std::min(intervals_ + 1, kMeanWindow);
  cycle_s_ += (dt - cycle_s_) / intervals_;
  return IntervalKind::kNormal;
}

GapGrowth gap_growth(double gap_s, double speed_mps) noexcept {
  const double T = std::max(gap_s, 0.0);
  const double d = std::abs(speed_mps) * T + 0.5 * kGapAccelMps2 * T * T;
  const double psi = std::min({std::numbers::pi, kGapYawRateRadps * T, d / kGapTurnRadiusM});
  return {d / 3.0, kGapAccelMps2 * T / 3.0, psi / 3.0, std::min(kGapTiltRad, kGapYawRateRadps * T) / 3.0};
}

}  // namespace navgw::nav
