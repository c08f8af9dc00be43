#include "navgw/tools/latency.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>
#include <utility>

#include "navgw/can/candump.hpp"
#include "navgw/can/dbc_parser.hpp"
#include "navgw/can/file_input.hpp"
#include "navgw/tools/input_error.hpp"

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

CaptureLatency measure_capture_latency(const CaptureLatencyOptions& options) {
  const can::DbcLoad dbc =
      can::load_dbc_for_use(options.dbc, fmt::format("{}: cannot load the output DBC", options.dbc));
  if (!dbc.ok()) throw InputError(dbc.error);
  std::set<std::pair<std::uint32_t, bool>> outputs;
  std::int64_t min_cycle_ms = std::numeric_limits<std::int64_t>::max();
  for (const can::Message& m : dbc.database->messages()) {
    outputs.insert({m.id(), m.is_extended()});
    if (m.cycle_time_ms().value_or(0) > 0) min_cycle_ms = std::min(min_cycle_ms, *m.cycle_time_ms());
  }
  CaptureLatency out;
  if (options.period_ms > 0) {
    out.period_ns = static_cast<std::int64_t>(std::llround(options.period_ms * 1e6));
  } else if (min_cycle_ms != std::numeric_limits<std::int64_t>::max()) {
    out.period_ns = min_cycle_ms * 1'000'000;
  } else {
    throw InputError(fmt::format("{}: no message has a GenMsgCycleTime: give --period-ms", options.dbc));
  }

  std::ifstream file;
  std::istream* in = &std::cin;
  if (options.capture != "-") {
    const std::string error = can::open_input(file, options.capture);
    if (!error.empty()) throw InputError(fmt::format("{}: {}", options.capture, error));
    in = &file;
  }
  can::CandumpReader reader(*in);
  OutputLatency latency(out.period_ns);
  can::CandumpRecord r;
  for (can::ReadResult res; (res = reader.next(r)) != can::ReadResult::kEnd;) {
    if (res != can::ReadResult::kRecord) {
      const can::CandumpLineError& e = reader.last_error();
      throw InputError(
          fmt::format("{}:{}:{}: {}", options.capture, e.line, e.column, can::describe(e.error)));
    }
    if (!r.frame.is_data() || (!options.interface.empty() && r.iface != options.interface)) continue;
    if (outputs.count({r.frame.id, r.frame.extended}) != 0) {
      latency.add_output(r.t_ns);
      ++out.output_frames;
    } else {
      latency.add_input(r.t_ns);
      ++out.input_frames;
    }
  }
  out.bursts = latency.bursts().size();
  out.report = latency_report(latency.bursts());
  return out;
}

}  // namespace navgw::gw
