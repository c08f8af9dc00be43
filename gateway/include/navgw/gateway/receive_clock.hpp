// The live time base: what the navigation integrates over must not jump when the wall clock does.
//
// SocketCAN stamps frames with CLOCK_REALTIME (SO_TIMESTAMPNS), which NTP, a GNSS time source or `date -s`
// may step by any amount, forward or back. The gateway keeps the wall clock for what it publishes
// (SOLUTION_TIME) and takes the physics from CLOCK_MONOTONIC: at every reading it measures the offset
// realtime - monotonic; its changes since the start (slews of microseconds, or a step) are removed from
// the receive stamps, so the navigation time is monotonic time on the start's wall-clock epoch. A change of
// the offset by more than kStepThresholdNs between two readings is a step: counted (NAV_EVENTS
// CLOCK_STEPS) and reported by the caller; SOLUTION_TIME follows it (wall_offset_ns()), the physics do
// not. A frame stamped before a step but read after it (it waited in the socket's queue while the clock
// stepped) carries the wall clock of before the step: to_navigation() puts it on the offset of before the
// step (see there), so that a step back by an hour does not place it an hour ahead, after which every
// later frame would be "backwards" (dropped by nav/sample_interval.hpp) and the output slots an hour away.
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
    const std::int64_t previous_reading_ns = reading_ns_;
    reading_ns_ = monotonic_ns + start_offset_ns_;
    if (change > kStepThresholdNs || change < -kStepThresholdNs) {
      ++steps_;
      last_step_ns_ = change;
      offset_before_step_ns_ = offset_ns_;
      reading_before_step_ns_ = previous_reading_ns;
      step_seen_ns_ = reading_ns_;
      offset_ns_ = offset;
      return true;
    }
    offset_ns_ = offset;
    return false;
  }

  // A receive stamp (CLOCK_REALTIME) of a frame received before the latest observe() on the navigation
  // time base. After a step the stamp has two readings, on the offsets after and before it; it is taken
  // as stamped before the step when that reading is not after the reading that saw the step, and the
  // current one is impossible for a frame received since the reading before the step: after the latest
  // reading (a step back) or before the reading preceding the step (a step forward). Exact for every
  // frame that waited in the queue less than the step; one that waited longer lands at most its wait
  // off, never after the latest reading.
  [[nodiscard]] std::int64_t to_navigation(std::int64_t realtime_ns) const noexcept {
    const std::int64_t current = realtime_ns - wall_offset_ns();
    if (steps_ == 0) return current;
    const std::int64_t before = realtime_ns - (offset_before_step_ns_ - start_offset_ns_);
    const bool stamped_before_step =
        before <= step_seen_ns_ && (current > reading_ns_ || current < reading_before_step_ns_);
    return stamped_before_step ? before : current;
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
  std::int64_t reading_ns_ = 0;              // the latest reading, on the navigation time base
  std::int64_t offset_before_step_ns_ = 0;   // realtime - monotonic before the latest step
  std::int64_t reading_before_step_ns_ = 0;  // the reading before the one that saw the latest step
  std::int64_t step_seen_ns_ = 0;            // the reading that saw the latest step
};

}  // namespace navgw::gw
