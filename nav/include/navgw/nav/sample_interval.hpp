// The time rule of every navigator and of `navgw ins`: what a sample's time step may be integrated over.
//
// A sensor's samples are integrated over the interval since its previous sample (strapdown increments,
// the dead reckoner's heading and distance, the planar filter's prediction, wheel-tick distances). An
// interval is only as good as the assumption that the motion was that of the samples at its ends; across
// a long one (bus silence, a stalled process, a log with a time jump, a wall-clock step) that assumption is
// void, and integrating it turns a parked car into one that drove kilometres. So:
//   - a time at or before the previous one (backwards, duplicate) is kNotIncreasing: the sample is dropped
//     and counted, the state does not change; the motion those samples measured is lost all the same, so
//     the next accepted sample's step counts their time too (their number times the cycle: a clock that
//     stepped back by 5 s drops 5 s of samples, which is a 5 s gap however small the next step is);
//   - a step longer than bound_s() is kGap: it is not integrated; the caller bridges it (gap_growth.hpp
//     grows the uncertainty by the motion a vehicle can make in that time) and integrates again from it;
//   - the bound is gap_cycles of the sensor's cycle, learned from its normal intervals (their mean), but
//     at least min_gap_s (the receive jitter of a loaded host) and at most max_gap_s (also the bound until
//     the cycle is learned).
// The defaults: 2 cycles (the gateway's health.timeout_cycles default, which it passes on: a sensor whose
// step is a gap is also one the gateway reports timed out); 0.1 s; 1 s.
#pragma once

#include <cstdint>

namespace navgw::nav {

struct SampleIntervalConfig {
  double gap_cycles = 2.0;
  double min_gap_s = 0.1;
  double max_gap_s = 1.0;
};

enum class IntervalKind : std::uint8_t {
  kFirst,          // no previous sample: nothing to integrate yet
  kNormal,         // integrate over dt_s()
  kGap,            // longer than the bound: do not integrate; dt_s() says how long
  kNotIncreasing,  // at or before the previous time (or not finite): drop the sample
};

class SampleInterval {
 public:
  static constexpr int kLearnIntervals = 4;  // normal intervals before the learned cycle sets the bound
  static constexpr int kMeanWindow = 16;     // the cycle is a running mean over about this many intervals

  explicit SampleInterval(const SampleIntervalConfig& config = {}) noexcept : config_(config) {}

  // Classifies the sample at t_s against the previous one; every kind but kNotIncreasing makes t_s the
  // previous time.
  IntervalKind next(double t_s) noexcept;

  // The step of the latest accepted sample (0 for kFirst), with the time of the samples dropped before it.
  [[nodiscard]] double dt_s() const noexcept { return dt_s_; }
  [[nodiscard]] double cycle_s() const noexcept { return cycle_s_; }  // 0 until learned
  [[nodiscard]] double bound_s() const noexcept;
  [[nodiscard]] bool started() const noexcept { return started_; }
  // Forgets the previous time (the next sample is kFirst) but keeps the learned cycle.
  void restart() noexcept { started_ = false; }

 private:
  SampleIntervalConfig config_;
  bool started_ = false;
  double last_t_s_ = 0.0;
  double dt_s_ = 0.0;
  double cycle_s_ = 0.0;
  int intervals_ = 0;
  int dropped_ = 0;  // kNotIncreasing samples since the latest accepted one
};

// What a gap leaves unknown: the motion a land vehicle can make in gap_s seconds nobody measured, from the
// speed it had before (speed_mps, signed or not). Each is a worst case B over the gap, published as 3
// sigma (the caller adds (B / 3)^2 to the variance of a state it holds through the gap):
//   distance d = |v| T + a T^2 / 2            position held: B_pos = d
//   velocity                                   velocity held: B_vel = a T
//   heading  B_psi = min(pi, w T, d / R)       a turn needs motion: at most d / R on the tightest circle
//   level    B_lvl = min(tilt, w T)            the road's grade and bank change, not more than that
// with a = kGapAccelMps2 (0.4 g: beyond braking and cornering in traffic), w = kGapYawRateRadps (a full-lock
// turn at walking pace), R = kGapTurnRadiusM (a car's turning circle), tilt = kGapTiltRad (a 10 % grade).
inline constexpr double kGapAccelMps2 = 4.0;
inline constexpr double kGapYawRateRadps = 0.5;
inline constexpr double kGapTurnRadiusM = 5.0;
inline constexpr double kGapTiltRad = 0.1;

struct GapGrowth {  // 1-sigma growths
  double position_m = 0.0;
  double velocity_mps = 0.0;
  double heading_rad = 0.0;
  double level_rad = 0.0;
};
[[nodiscard]] GapGrowth gap_growth(double gap_s, double speed_mps) noexcept;

}  // namespace navgw::nav
