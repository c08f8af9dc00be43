// Message timing: the cycle time of periodic messages, given (a DBC's GenMsgCycleTime, passed in by the
// caller) or learned from traffic, and a timeout monitor driven by the caller's clock (it never reads one):
// the gateway feeds every received frame with its receive time and polls with its own "now".
//
// Defaults follow openpilot's CAN parser: a message times out after 10 of its cycles without a frame, and
// a bus with no frame at all for 500 ms is silent. One monitor supervises one bus.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace navgw::can {

// Robust cycle estimate: the median of the last kWindow intervals between frames, so that a few lost
// frames (long intervals) or bursts (short ones) do not move it.
class CycleEstimator {
 public:
  static constexpr std::size_t kWindow = 16;

  // Non-positive intervals (repeated or out-of-order timestamps) are ignored.
  void add_interval(std::int64_t interval_ns) noexcept;
  // Intervals held (at most kWindow).
  [[nodiscard]] std::size_t count() const noexcept { return count_; }
  // The median of the held intervals (the upper one of an even count), 0 if none.
  [[nodiscard]] std::int64_t median_ns() const noexcept { return median_ns_; }
  void reset() noexcept;

 private:
  std::array<std::int64_t, kWindow> intervals_{};  // ring in arrival order
  std::array<std::int64_t, kWindow> sorted_{};     // the held intervals, ascending
  std::size_t next_ = 0;
  std::size_t count_ = 0;
  std::int64_t median_ns_ = 0;
};

struct TimeoutConfig {
  double timeout_cycles = 10.0;              // a message times out after this many cycles without a frame
  std::int64_t bus_silent_ns = 500'000'000;  // no frame at all for this long: the bus is silent
  std::size_t learn_min_intervals = 4;       // intervals observed before a learned cycle is trusted (<= 16)
};

enum class MessageState : std::uint8_t {
  kNeverSeen,  // no frame yet
  kAlive,      // frames arrive within the timeout (or its cycle is not known yet)
  kTimedOut,
};

struct MessageTiming {
  std::uint32_t id = 0;
  bool extended = false;
  std::int64_t given_cycle_ns = 0;  // from the caller (GenMsgCycleTime); 0 = learn from traffic
  CycleEstimator observed;          // learned from traffic in any case (a diagnostic for given cycles)
  std::int64_t last_ns = std::numeric_limits<std::int64_t>::min();  // last frame; min() if never seen
  std::uint64_t frames = 0;
  std::uint64_t timeouts = 0;  // times the message went from alive (or never seen) to timed out
  MessageState state = MessageState::kNeverSeen;
};

struct TimeoutEvent {
  std::size_t index = 0;  // the message's index (as returned by TimeoutMonitor::add)
  std::uint32_t id = 0;
  bool extended = false;
  bool never_seen = false;     // timed out without ever having been received since start()
  std::int64_t silent_ns = 0;  // time since its last frame (or since start() if never seen)
};

struct PollResult {
  std::span<const TimeoutEvent> timed_out;  // messages that timed out since the previous poll
  bool bus_silent = false;
  bool bus_silence_changed = false;  // bus_silent differs from the previous poll's
};

enum class FeedStatus : std::uint8_t {
  kUnknownId,  // not registered: counted in unknown_frames(), still proof of bus activity
  kOk,
  kRecovered,  // the message had timed out and is back
};

struct FeedResult {
  FeedStatus status = FeedStatus::kUnknownId;
  std::size_t index = 0;  // valid unless kUnknownId
};

class TimeoutMonitor {
 public:
  explicit TimeoutMonitor(TimeoutConfig config = {});

  // Load time. Registers a message; `cycle_ns` > 0 is its expected cycle (GenMsgCycleTime ms x 1e6),
  // 0 learns it from traffic. Returns the message's index. Throws std::invalid_argument for a negative
  // cycle or an id registered twice.
  std::size_t add(std::uint32_t id, bool extended, std::int64_t cycle_ns = 0);

  // Starts supervision at `now_ns`: messages with a given cycle that never arrive time out relative to
  // it, and so does the bus. Without a call, the first feed() or poll() starts it.
  void start(std::int64_t now_ns) noexcept;

  // A frame arrived at `t_ns`. Never allocates.
  FeedResult feed(std::uint32_t id, bool extended, std::int64_t t_ns) noexcept;

  // Checks every message against `now_ns`. The returned span stays valid until the next poll(). A
  // message with a learned cycle is not timed out until learn_min_intervals intervals were observed.
  PollResult poll(std::int64_t now_ns) noexcept;

  // The cycle used for timeouts: the given one, else the learned median once trusted, else 0.
  [[nodiscard]] std::int64_t cycle_ns(std::size_t index) const noexcept;
  // timeout_cycles x cycle_ns(index), 0 while the cycle is unknown.
  [[nodiscard]] std::int64_t timeout_ns(std::size_t index) const noexcept;
  [[nodiscard]] bool bus_silent(std::int64_t now_ns) const noexcept;
  [[nodiscard]] const MessageTiming& message(std::size_t index) const noexcept { return messages_[index]; }
  [[nodiscard]] std::size_t size() const noexcept { return messages_.size(); }
  [[nodiscard]] std::uint64_t unknown_frames() const noexcept { return unknown_frames_; }
  [[nodiscard]] const TimeoutConfig& config() const noexcept { return config_; }

 private:
  static std::uint32_t key(std::uint32_t id, bool extended) noexcept;
  void ensure_started(std::int64_t now_ns) noexcept;

  TimeoutConfig config_;
  std::vector<MessageTiming> messages_;
  std::vector<std::uint32_t> sorted_keys_;   // id | bit 31 for 29-bit ids, ascending
  std::vector<std::size_t> sorted_indices_;  // message index of each sorted key
  std::vector<TimeoutEvent> events_;         // capacity = number of messages: poll never allocates
  std::vector<std::int64_t> timeouts_ns_;    // timeout_ns() of each message, updated when it changes
  // No message times out at or before this time (a lower bound of the deadlines of the messages that
  // can time out; min() = unknown, the next poll scans them all).
  std::int64_t earliest_deadline_ns_ = std::numeric_limits<std::int64_t>::min();
  std::int64_t start_ns_ = 0;
  std::int64_t last_frame_ns_ = std::numeric_limits<std::int64_t>::min();
  bool started_ = false;
  bool was_silent_ = false;
  std::uint64_t unknown_frames_ = 0;
};

}  // namespace navgw::can
