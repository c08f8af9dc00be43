#include "navgw/tools/latency.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace navgw::gw {
namespace {

// floor(t / period) * period for negative times too.
std::int64_t slot_start(std::int64_t t_ns, std::int64_t period_ns) noexcept {
  std::int64_t q = t_ns / period_ns;
  if (t_ns % period_ns < 0) --q;
  return q * period_ns;
}

// The smallest sample with at least p x n samples at or below it; `sorted` is ascending and not empty.
std::int64_t nearest_rank(const std::vector<std::int64_t>& sorted, double p) {
  const double n = static_cast<double>(sorted.size());
  const auto rank = static_cast<std::size_t>(std::max(1.0, std::ceil(p * n)));
  return sorted[std::min(rank, sorted.size()) - 1];
}

}  // namespace

OutputLatency::OutputLatency(std::int64_t slot_period_ns) : period_ns_(slot_period_ns) {
  if (slot_period_ns <= 0) throw std::invalid_argument("output latency: the slot period must be positive");
}

void OutputLatency::add_input(std::int64_t t_ns) noexcept {
  have_input_ = true;
  const std::int64_t slot = slot_start(t_ns, period_ns_);
  if (first_input_slot_ns_ && slot <= *first_input_slot_ns_) return;
  first_input_slot_ns_ = slot;
  first_input_ns_ = t_ns;
}

void OutputLatency::add_output(std::int64_t t_ns) {
  const std::int64_t slot = slot_start(t_ns, period_ns_);
  if (!bursts_.empty() && slot <= bursts_.back().slot_ns) {
    ++bursts_.back().frames;
    return;
  }
  LatencyBurst b;
  b.slot_ns = slot;
  b.first_output_ns = t_ns;
  if (first_input_slot_ns_ == slot) b.trigger_ns = first_input_ns_;
  b.frames = 1;
  b.after_input = have_input_;
  bursts_.push_back(b);
}

LatencyStats latency_stats(std::vector<std::int64_t> samples_ns) {
  LatencyStats s;
  s.count = samples_ns.size();
  if (samples_ns.empty()) return s;
  std::sort(samples_ns.begin(), samples_ns.end());
  s.min_ns = samples_ns.front();
  s.max_ns = samples_ns.back();
  s.p50_ns = nearest_rank(samples_ns, 0.50);
  s.p90_ns = nearest_rank(samples_ns, 0.90);
  s.p99_ns = nearest_rank(samples_ns, 0.99);
  s.mean_ns = std::accumulate(samples_ns.begin(), samples_ns.end(), 0.0,
                              [](double a, std::int64_t b) { return a + static_cast<double>(b); }) /
              static_cast<double>(samples_ns.size());
  return s;
}

LatencyReport latency_report(std::span<const LatencyBurst> bursts) {
  std::vector<std::int64_t> by_frame, by_timer;
  LatencyReport r;
  for (const LatencyBurst& b : bursts) {
    if (!b.after_input) {
      ++r.before_input;
    } else {
      (b.frame_triggered() ? by_frame : by_timer).push_back(b.latency_ns());
    }
  }
  r.frame_triggered = latency_stats(std::move(by_frame));
  r.timer_triggered = latency_stats(std::move(by_timer));
  return r;
}

}  // namespace navgw::gw
