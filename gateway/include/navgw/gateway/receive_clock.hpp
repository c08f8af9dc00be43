// The live time base: what the navigation integrates over must not jump when the wall clock does.
//
// SocketCAN stamps frames with CLOCK_REALTIME (SO_TIMESTAMPNS), which NTP, a GNSS time source or `date -s`
// may step by any amount, forward or back. The gateway keeps the wall clock for what it publishes
// (SOLUTION_TIME) and takes the physics from CLOCK_MONOTONIC: at every reading it measures the offset
// realtime - monotonic; its changes since the start (slews of microseconds, or a step) are removed from
// the receive stamps, so the navigation time is monotonic time on the start's wall-clock epoch. A change of
// the offset by more than kStepThresholdNs between two readings is a step: counted (NAV_EVENTS
// CLOCK_STEPS) and reported by the caller; SOLUTION_TIME follows it (wall_offset_ns()), the physics do
// not. A frame stamped before a step but read after it lands up to the step off; the time rule
// (nav/sample_interval.hpp) drops it (backwards) or bridges it (forward).
#pragma once

#include <cstdint>

namespace navgw::gw {

class ReceiveClock {
 public:
  static constexpr std::int64_t kStepThresholdNs = 50'000'000;  // 50 ms: NTP slews at most 0.5 ms/s

  // A reading of both clocks (the caller's: clock_gettime). True if it found a step since the previous.
  bool observe(std::int64_t realtime_ns, std::int64_t monotonic_ns) noexcept {
    const std::int64_t offset = realtime_ns - monotonic_ns;
    if (!started_) {
      started_ = true;
      start_offset_ns_ = offset_ns_ = offset;
      return false;
    }
    const std::int64_t change = offset - offset_ns_;
    offset_ns_ = offset;
    if (change > kStepThresholdNs || change < -kStepThresholdNs) {
      ++steps_;
      last_step_ns_ = change;
      return true;
    }
    return false;
  }

  // A receive stamp (CLOCK_REALTIME) on the navigation time base.
  [[nodiscard]] std::int64_t to_navigation(std::int64_t realtime_ns) const noexcept {
    return realtime_ns - wall_offset_ns();
  }
  // How far the wall clock has moved against the navigation time base since the start.
  [[nodiscard]] std::int64_t wall_offset_ns() const noexcept { return offset_ns_ - start_offset_ns_; }
  [[nodiscard]] std::uint64_t steps() const noexcept { return steps_; }
  [[nodiscard]] std::int64_t last_step_ns() const noexcept { return last_step_ns_; }

 private:
  bool started_ = false;
  std::int64_t start_offset_ns_ = 0;
  std::int64_t offset_ns_ = 0;
  std::uint64_t steps_ = 0;
  std::int64_t last_step_ns_ = 0;
};

}  // namespace navgw::gw
