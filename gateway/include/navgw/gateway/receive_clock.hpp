// The live time base: what the navigation integrates over must not jump when the wall clock does.
//
// SocketCAN stamps frames with CLOCK_REALTIME (SO_TIMESTAMPNS), which NTP, a GNSS time source or `date -s`
// may step by any amount, forward or back. The gateway keeps the wall clock for what it publishes
// (SOLUTION_TIME) and keeps the physics free of its steps: at every reading it measures the offset
// realtime - monotonic; a change of more than kStepThresholdNs between two readings is a step, counted
// (NAV_EVENTS CLOCK_STEPS), reported by the caller, and from then on removed from the receive stamps, so
// that the navigation time runs on as before it. Smaller changes are the clocks read a few microseconds
// apart, or an NTP slew (at most 0.5 ms/s: the wall clock being corrected, not stepped); they are left in,
// so that without a step the navigation time is exactly the kernel's receive stamp and a live run equals
// the replay of its own capture. SOLUTION_TIME follows the wall clock (wall_offset_ns()). A frame stamped
// before a step but read after it lands up to the step off; the time rule (nav/sample_interval.hpp)
// drops it (backwards) or bridges it (forward).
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
      offset_ns_ = offset;
      return false;
    }
    const std::int64_t change = offset - offset_ns_;
    offset_ns_ = offset;
    if (change > kStepThresholdNs || change < -kStepThresholdNs) {
      ++steps_;
      last_step_ns_ = change;
      wall_offset_ns_ += change;
      return true;
    }
    return false;
  }

  // A receive stamp (CLOCK_REALTIME) on the navigation time base.
  [[nodiscard]] std::int64_t to_navigation(std::int64_t realtime_ns) const noexcept {
    return realtime_ns - wall_offset_ns_;
  }
  // The sum of the wall clock's steps since the start: wall clock minus navigation time.
  [[nodiscard]] std::int64_t wall_offset_ns() const noexcept { return wall_offset_ns_; }
  [[nodiscard]] std::uint64_t steps() const noexcept { return steps_; }
  [[nodiscard]] std::int64_t last_step_ns() const noexcept { return last_step_ns_; }

 private:
  bool started_ = false;
  std::int64_t offset_ns_ = 0;       // of the latest reading
  std::int64_t wall_offset_ns_ = 0;  // the steps' sum
  std::uint64_t steps_ = 0;
  std::int64_t last_step_ns_ = 0;
};

}  // namespace navgw::gw
