// The gateway's processing, free of I/O so that `navgw run` (live SocketCAN) and `navgw replay` (candump
// logs) run exactly the same code: received frames in, navigation output frames out.
//
// Per received frame: id lookup in the bus's DBCs -> decode -> E2E check (checksum, alive counter,
// validity hysteresis) -> length and range checks of the mapped signals -> cycle supervision -> the
// signals of the configuration's inputs, converted to SI units in the vehicle frame -> the navigator.
// A frame that fails a check is counted by reason and its values are not used; nothing else is affected.
// Output frames are due at fixed slots of the sensor time axis and are emitted before the frame that
// passes their slot is processed, so the output depends only on the input sequence and its timestamps.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "navgw/can/codec.hpp"
#include "navgw/can/e2e.hpp"
#include "navgw/can/frame.hpp"
#include "navgw/can/id_filter.hpp"
#include "navgw/can/timing.hpp"
#include "navgw/fusion/navigator.hpp"
#include "navgw/gateway/config.hpp"
#include "navgw/gateway/output.hpp"

namespace navgw::gw {

struct PipelineCounters {
  std::uint64_t frames = 0;      // data frames received on configured buses
  std::uint64_t unknown_id = 0;  // not in any DBC of the bus
  std::uint64_t unmapped = 0;    // in a DBC but not used by the configuration
  std::uint64_t accepted = 0;    // mapped frames whose values were used
  std::uint64_t rejected_checksum = 0;
  std::uint64_t rejected_counter = 0;  // repeated or jumping alive counter
  std::uint64_t rejected_length = 0;   // too short for a mapped signal (or for the E2E fields)
  std::uint64_t rejected_range = 0;    // a mapped signal outside its DBC [min, max]
  std::uint64_t rejected_invalid = 0;  // message declared invalid by the E2E hysteresis
  std::uint64_t timeouts = 0;          // sensor timeout events
  std::uint64_t late_frames = 0;       // stamped before an already processed time (still used)
};

// The words of these counters wherever a person reads them (the replay console, the daemon's health line;
// summary.json uses the same names as keys, "decoded" for `accepted`): "N decoded, N unknown id, N unmapped".
[[nodiscard]] std::string describe_frame_use(const PipelineCounters& counters);
// "rejected: N checksum, N counter, N length, N range, N invalid".
[[nodiscard]] std::string describe_rejections(const PipelineCounters& counters);

// Per mapped input message.
struct MessageCount {
  std::string bus;
  std::string message;
  std::uint32_t id = 0;
  bool extended = false;
  std::uint64_t accepted = 0;
  std::uint64_t rejected_checksum = 0;
  std::uint64_t rejected_counter = 0;
  std::uint64_t rejected_length = 0;
  std::uint64_t rejected_range = 0;
  std::uint64_t rejected_invalid = 0;
};

class Pipeline {
 public:
  using OutputSink = std::function<void(std::int64_t t_ns, const can::Frame& frame)>;
  using SolutionObserver = std::function<void(const Solution& solution)>;

  // Loads every DBC (errors and warnings of the parser are reported as ConfigError / kept in warnings()),
  // resolves every mapped signal (errors name the configuration key and its file position) and builds
  // the navigator and the output schedule.
  explicit Pipeline(const Config& config);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  [[nodiscard]] std::size_t bus_count() const noexcept;
  [[nodiscard]] const BusConfig& bus(std::size_t index) const noexcept;
  [[nodiscard]] std::optional<std::size_t> bus_for_log_interface(std::string_view iface) const noexcept;
  // Kernel receive filters: the mapped ids of the bus (nullopt = everything, for J1939 PGN matches).
  [[nodiscard]] std::optional<std::vector<can::IdFilter>> receive_filters(std::size_t bus) const;
  [[nodiscard]] std::size_t output_bus() const noexcept;
  [[nodiscard]] std::vector<can::IdFilter> owned_ids() const;
  [[nodiscard]] const std::vector<std::string>& warnings() const noexcept;

  void on_frame(std::size_t bus, const can::TimedFrame& frame, const OutputSink& sink);
  // Time passes without input (live): timeouts and output slots up to now_ns.
  void advance(std::int64_t now_ns, const OutputSink& sink);
  [[nodiscard]] std::int64_t next_output_ns() const noexcept;

  void set_observer(SolutionObserver observer) { observer_ = std::move(observer); }
  // Live: the wall-clock steps seen and the wall clock's offset from the frames' time base
  // (receive_clock.hpp), for NAV_EVENTS and SOLUTION_TIME.
  void set_wall_clock(std::uint64_t steps, double offset_s) noexcept {
    diagnostics_.clock_steps = steps;
    diagnostics_.wall_offset_s = offset_s;
  }
  // What the live output port observed, published from the next slot on (NAV_DIAGNOSTICS, NAV_EVENTS).
  void set_link_diagnostics(const LinkDiagnostics& link) noexcept { diagnostics_.link = link; }

  [[nodiscard]] const PipelineCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::vector<OutputMessageCount> output_message_counts() const;
  [[nodiscard]] std::vector<MessageCount> message_counts() const;
  // The solution of the latest output slot: what the output frames last published.
  [[nodiscard]] const Solution& solution() const noexcept { return solution_; }

 private:
  struct Impl;
  void process(std::size_t bus, const can::TimedFrame& frame);
  void poll_timeouts(std::int64_t now_ns);
  void report_timeouts(std::int64_t now_ns);
  void emit_outputs(std::int64_t now_ns, const OutputSink& sink);

  std::unique_ptr<Impl> impl_;
  PipelineCounters counters_;
  OutputDiagnostics diagnostics_;
  Solution solution_;
  SolutionObserver observer_;
  std::int64_t epoch_ns_ = 0;
  bool have_epoch_ = false;
  std::int64_t last_ns_ = 0;
};

}  // namespace navgw::gw
