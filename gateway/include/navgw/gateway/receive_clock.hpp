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
// before a step but read after it (it waited in the socket's queue while the clock stepped) carries the
// wall clock of before the step: to_navigation() puts it on the offset of before the step (see there), so
// that a step back by an hour does not place it an hour ahead, after which every later frame would be
// "backwards" (dropped by nav/sample_interval.hpp) and the output slots an hour away.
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
      reading_ns_ = realtime_ns;
      return false;
    }
    const std::int64_t change = offset - offset_ns_;
    offset_ns_ = offset;
    const std::int64_t previous_reading_ns = reading_ns_;
    const bool step = change > kStepThresholdNs || change < -kStepThresholdNs;
    if (step) {
      ++steps_;
      last_step_ns_ = change;
      wall_offset_before_step_ns_ = wall_offset_ns_;
      wall_offset_ns_ += change;
      reading_before_step_ns_ = previous_reading_ns;
    }
    reading_ns_ = realtime_ns - wall_offset_ns_;
    if (step) step_seen_ns_ = reading_ns_;
    return step;
  }

  // A receive stamp (CLOCK_REALTIME) of a frame received before the latest observe() on the navigation
  // time base. After a step the stamp has two readings, on the offsets after and before it; it is taken
  // as stamped before the step when that reading is not after the reading that saw the step, and the
  // current one is impossible for a frame received since the reading before the step: after the latest
  // reading (a step back) or before the reading preceding the step (a step forward). Exact for every
  // frame that waited in the queue less than the step; one that waited longer lands at most its wait
  // off, never after the latest reading.
  [[nodiscard]] std::int64_t to_navigation(std::int64_t realtime_ns) const noexcept {
    const std::int64_t current = realtime_ns - wall_offset_ns_;
    if (steps_ == 0) return current;
    const std::int64_t before = realtime_ns - wall_offset_before_step_ns_;
    const bool stamped_before_step =
        before <= step_seen_ns_ && (current > reading_ns_ || current < reading_before_step_ns_);
    return stamped_before_step ? before : current;
  }
  // The sum of the wall clock's steps since the start: wall clock minus navigation time.
  [[nodiscard]] std::int64_t wall_offset_ns() const noexcept { return wall_offset_ns_; }
  [[nodiscard]] std::uint64_t steps() const noexcept { return steps_; }
  [[nodiscard]] std::int64_t last_step_ns() const noexcept { return last_step_ns_; }

 private:
  bool started_ = false;
  std::int64_t offset_ns_ = 0;                   // realtime - monotonic of the latest reading
  std::int64_t wall_offset_ns_ = 0;              // the steps' sum
  std::int64_t reading_ns_ = 0;                  // the latest reading, on the navigation time base
  std::int64_t wall_offset_before_step_ns_ = 0;  // the steps' sum before the latest step
  std::int64_t reading_before_step_ns_ = 0;      // the reading before the one that saw the latest step
  std::int64_t step_seen_ns_ = 0;                // the reading that saw the latest step
  std::uint64_t steps_ = 0;
  std::int64_t last_step_ns_ = 0;
};

}  // namespace navgw::gw
