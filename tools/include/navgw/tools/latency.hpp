// Input-to-output latency of the gateway from a bus capture (candump -L of the bus that carries both the
// sensor frames and the navigation frames, with kernel timestamps).
//
// Output frames are due at slots on multiples of the finest output period of the sensor time axis and
// are emitted when a received frame passes a slot (pipeline.hpp), or by the live loop's slot timer when no
// frame does. A burst is the output frames of one slot (the same slot_period_ns multiple; input frames
// that the kernel interleaves with it do not split it). Its trigger is the frame that passed the slot: the
// first input frame stamped at or after the slot's start, if it precedes the burst's first output frame
// (frame-triggered: latency = first output - trigger); else the live loop's timer emitted the burst
// (timer-triggered: latency = first output - slot start). The gateway stamps frames with the same kernel
// receive time as the capture, so this is the frame the pipeline emitted for. (The last input frame before
// the burst is that frame only while the gateway keeps up frame by frame: inputs that queue up behind the
// trigger would hide its latency.)
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace navgw::gw {

struct LatencyBurst {
  std::int64_t slot_ns = 0;                // start of the burst's slot
  std::int64_t first_output_ns = 0;        // kernel time of the burst's first output frame
  std::optional<std::int64_t> trigger_ns;  // first input frame of the slot before it, if any
  std::uint32_t frames = 0;                // output frames in the burst
  bool after_input = false;                // an input frame preceded the burst in the capture

  [[nodiscard]] bool frame_triggered() const noexcept { return trigger_ns.has_value(); }
  // first output - trigger (frame-triggered), else first output - slot start.
  [[nodiscard]] std::int64_t latency_ns() const noexcept {
    return first_output_ns - (frame_triggered() ? *trigger_ns : slot_ns);
  }
};

class OutputLatency {
 public:
  // slot_period_ns: the finest output period (10 ms for dbc/nav_output.dbc's 100 Hz messages); > 0.
  // Throws std::invalid_argument otherwise.
  explicit OutputLatency(std::int64_t slot_period_ns);

  // Frames in capture order. A capture is in kernel time order; an output frame stamped before the
  // previous one starts no burst of its own (it is counted in the current burst).
  void add_input(std::int64_t t_ns) noexcept;
  void add_output(std::int64_t t_ns);

  [[nodiscard]] const std::vector<LatencyBurst>& bursts() const noexcept { return bursts_; }

 private:
  std::int64_t period_ns_;
  bool have_input_ = false;
  std::optional<std::int64_t> first_input_slot_ns_;  // slot of the latest input frame
  std::int64_t first_input_ns_ = 0;                  // the first input frame of that slot
  std::vector<LatencyBurst> bursts_;
};

struct LatencyStats {
  std::size_t count = 0;
  // Nearest-rank percentiles (the smallest sample with at least p of the samples at or below it), ns;
  // all 0 when count is 0.
  std::int64_t min_ns = 0;
  std::int64_t p50_ns = 0;
  std::int64_t p90_ns = 0;
  std::int64_t p99_ns = 0;
  std::int64_t max_ns = 0;
  double mean_ns = 0.0;
};

[[nodiscard]] LatencyStats latency_stats(std::vector<std::int64_t> samples_ns);

// The statistics of the frame-triggered and of the timer-triggered bursts, and the bursts before any
// input frame (not measured).
struct LatencyReport {
  LatencyStats frame_triggered;
  LatencyStats timer_triggered;
  std::size_t before_input = 0;
};

[[nodiscard]] LatencyReport latency_report(std::span<const LatencyBurst> bursts);

// `navgw log latency`: a capture's output frames are the ids of the output DBC, every other data frame is
// an input.
struct CaptureLatencyOptions {
  std::string capture;     // candump -L capture; "-" reads standard input
  std::string dbc;         // the output DBC
  std::string interface;   // only frames of this interface; "" = every interface of the capture
  double period_ms = 0.0;  // output slot period; 0 = the smallest GenMsgCycleTime of the output DBC
};

struct CaptureLatency {
  std::uint64_t input_frames = 0;
  std::uint64_t output_frames = 0;
  std::int64_t period_ns = 0;  // the slot period used
  std::size_t bursts = 0;
  LatencyReport report;
};

// Reads the output DBC, then the capture. Throws InputError: "<dbc>: cannot load the output DBC" with the
// DBC's errors below, "<dbc>: no message has a GenMsgCycleTime: give --period-ms", "<capture>: cannot open
// the file", "<capture>:line:column: <candump error>".
[[nodiscard]] CaptureLatency measure_capture_latency(const CaptureLatencyOptions& options);

}  // namespace navgw::gw
