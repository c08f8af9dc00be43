#include "navgw/can/timing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace navgw::can {
namespace {

constexpr std::uint32_t kExtendedKeyBit = 0x80000000U;  // as a DBC's BO_ id marks 29-bit identifiers

// since + timeout (timeout >= 0), saturated at the largest time instead of overflowing.
std::int64_t deadline_ns(std::int64_t since_ns, std::int64_t timeout_ns) noexcept {
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  return since_ns > kMax - timeout_ns ? kMax : since_ns + timeout_ns;
}

// now - since, 0 if now is not later, saturated instead of overflowing for far-apart clocks.
std::int64_t elapsed_ns(std::int64_t now_ns, std::int64_t since_ns) noexcept {
  if (now_ns <= since_ns) return 0;
  const std::uint64_t d = static_cast<std::uint64_t>(now_ns) - static_cast<std::uint64_t>(since_ns);
  const auto max = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  return static_cast<std::int64_t>(std::min(d, max));
}

}  // namespace

void CycleEstimator::add_interval(std::int64_t interval_ns) noexcept {
  if (interval_ns <= 0) return;
  // sorted_ holds the same count_ intervals as the ring, ascending: the evicted one leaves it and the new
  // one is inserted in place, a few moves instead of a selection over the window on every frame.
  const auto held_end = sorted_.begin() + static_cast<std::ptrdiff_t>(count_);
  auto end = held_end;
  if (count_ == kWindow) {
    const auto evicted = std::lower_bound(sorted_.begin(), held_end, intervals_[next_]);
    end = std::move(evicted + 1, held_end, evicted);
  }
  const auto pos = std::upper_bound(sorted_.begin(), end, interval_ns);
  std::move_backward(pos, end, end + 1);
  *pos = interval_ns;
  intervals_[next_] = interval_ns;
  next_ = (next_ + 1) % kWindow;
  count_ = std::min(count_ + 1, kWindow);
  median_ns_ = sorted_[count_ / 2];
}

void CycleEstimator::reset() noexcept {
  *this = CycleEstimator{};
}

TimeoutMonitor::TimeoutMonitor(TimeoutConfig config) : config_(config) {
  if (!(config.timeout_cycles > 0.0) || !std::isfinite(config.timeout_cycles))
    throw std::invalid_argument("timeout monitor: timeout_cycles must be positive");
  if (config.bus_silent_ns <= 0)
    throw std::invalid_argument("timeout monitor: bus_silent_ns must be positive");
  if (config.learn_min_intervals < 1 || config.learn_min_intervals > CycleEstimator::kWindow)
    throw std::invalid_argument("timeout monitor: learn_min_intervals must be 1..16");
}

std::uint32_t TimeoutMonitor::key(std::uint32_t id, bool extended) noexcept {
  return extended ? (id | kExtendedKeyBit) : id;
}

std::size_t TimeoutMonitor::add(std::uint32_t id, bool extended, std::int64_t cycle_ns) {
  if (cycle_ns < 0) throw std::invalid_argument("timeout monitor: negative cycle time");
  const std::uint32_t k = key(id, extended);
  const auto pos = std::lower_bound(sorted_keys_.begin(), sorted_keys_.end(), k);
  if (pos != sorted_keys_.end() && *pos == k)
    throw std::invalid_argument("timeout monitor: id registered twice");
  const std::size_t index = messages_.size();
  MessageTiming m;
  m.id = id;
  m.extended = extended;
  m.given_cycle_ns = cycle_ns;
  messages_.push_back(m);
  timeouts_ns_.push_back(timeout_ns(index));
  earliest_deadline_ns_ = std::numeric_limits<std::int64_t>::min();  // the next poll checks them all
  const auto offset = pos - sorted_keys_.begin();
  sorted_keys_.insert(pos, k);
  sorted_indices_.insert(sorted_indices_.begin() + offset, index);
  events_.reserve(messages_.size());
  return index;
}

void TimeoutMonitor::start(std::int64_t now_ns) noexcept {
  start_ns_ = now_ns;
  started_ = true;
  earliest_deadline_ns_ = std::numeric_limits<std::int64_t>::min();
}

void TimeoutMonitor::ensure_started(std::int64_t now_ns) noexcept {
  if (!started_) start(now_ns);
}

FeedResult TimeoutMonitor::feed(std::uint32_t id, bool extended, std::int64_t t_ns) noexcept {
  ensure_started(t_ns);
  last_frame_ns_ = std::max(last_frame_ns_, t_ns);
  const std::uint32_t k = key(id, extended);
  const auto pos = std::lower_bound(sorted_keys_.begin(), sorted_keys_.end(), k);
  if (pos == sorted_keys_.end() || *pos != k) {
    ++unknown_frames_;
    return {};
  }
  const std::size_t index = sorted_indices_[static_cast<std::size_t>(pos - sorted_keys_.begin())];
  MessageTiming& m = messages_[index];
  if (m.state != MessageState::kNeverSeen) m.observed.add_interval(elapsed_ns(t_ns, m.last_ns));
  m.last_ns = std::max(m.last_ns, t_ns);
  ++m.frames;
  const bool recovered = m.state == MessageState::kTimedOut;
  m.state = MessageState::kAlive;
  // The learned cycle may have shortened this message's timeout: its deadline can move earlier.
  const std::int64_t timeout = timeout_ns(index);
  timeouts_ns_[index] = timeout;
  if (timeout > 0) earliest_deadline_ns_ = std::min(earliest_deadline_ns_, deadline_ns(m.last_ns, timeout));
  return {recovered ? FeedStatus::kRecovered : FeedStatus::kOk, index};
}

std::int64_t TimeoutMonitor::cycle_ns(std::size_t index) const noexcept {
  const MessageTiming& m = messages_[index];
  if (m.given_cycle_ns > 0) return m.given_cycle_ns;
  return m.observed.count() >= config_.learn_min_intervals ? m.observed.median_ns() : 0;
}

std::int64_t TimeoutMonitor::timeout_ns(std::size_t index) const noexcept {
  const double t = std::round(config_.timeout_cycles * static_cast<double>(cycle_ns(index)));
  constexpr auto kMax = static_cast<double>(std::numeric_limits<std::int64_t>::max() / 2);
  return static_cast<std::int64_t>(std::min(t, kMax));
}

bool TimeoutMonitor::bus_silent(std::int64_t now_ns) const noexcept {
  if (!started_) return false;
  const std::int64_t since =
      last_frame_ns_ == std::numeric_limits<std::int64_t>::min() ? start_ns_ : last_frame_ns_;
  return elapsed_ns(now_ns, since) >= config_.bus_silent_ns;
}

PollResult TimeoutMonitor::poll(std::int64_t now_ns) noexcept {
  ensure_started(now_ns);
  events_.clear();
  // A message times out when now passes its deadline (since + timeout): until the earliest one, which
  // feed() keeps a lower bound of, no message can, and the scan is skipped.
  if (now_ns > earliest_deadline_ns_) {
    std::int64_t earliest = std::numeric_limits<std::int64_t>::max();
    for (std::size_t i = 0; i < messages_.size(); ++i) {
      MessageTiming& m = messages_[i];
      if (m.state == MessageState::kTimedOut) continue;
      const std::int64_t timeout = timeouts_ns_[i];
      if (timeout == 0) continue;
      const bool never_seen = m.state == MessageState::kNeverSeen;
      const std::int64_t since = never_seen ? start_ns_ : m.last_ns;
      const std::int64_t silent = elapsed_ns(now_ns, since);
      if (silent <= timeout) {
        earliest = std::min(earliest, deadline_ns(since, timeout));
        continue;
      }
      m.state = MessageState::kTimedOut;
      ++m.timeouts;
      events_.push_back({i, m.id, m.extended, never_seen, silent});
    }
    earliest_deadline_ns_ = earliest;
  }
  PollResult r;
  r.timed_out = events_;
  r.bus_silent = bus_silent(now_ns);
  r.bus_silence_changed = r.bus_silent != was_silent_;
  was_silent_ = r.bus_silent;
  return r;
}

}  // namespace navgw::can
