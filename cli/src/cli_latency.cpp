// `navgw log latency CAPTURE`: the gateway's input-to-output latency from a candump -L capture of its bus
// (latency.hpp: measure_capture_latency). This file wires the options and prints the report.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <string>

#include "navgw/cli/cli.hpp"
#include "navgw/tools/latency.hpp"

namespace navgw::gw {
namespace {

std::string microseconds(std::int64_t ns) {
  return fmt::format("{:.1f}", static_cast<double>(ns) * 1e-3);
}

std::string stats_line(const LatencyStats& s) {
  if (s.count == 0) return "none";
  return fmt::format("min {} us, p50 {} us, p90 {} us, p99 {} us, max {} us, mean {:.1f} us",
                     microseconds(s.min_ns), microseconds(s.p50_ns), microseconds(s.p90_ns),
                     microseconds(s.p99_ns), microseconds(s.max_ns), s.mean_ns * 1e-3);
}

void run_latency(const CaptureLatencyOptions& o) {
  const CaptureLatency c = measure_capture_latency(o);
  const LatencyReport& report = c.report;
  fmt::print("{}: {} input frames, {} output frames in {} bursts (slots of {} ms)\n", o.capture,
             c.input_frames, c.output_frames, c.bursts, static_cast<double>(c.period_ns) * 1e-6);
  fmt::print("frame-triggered {} bursts, first input frame of the slot -> first output frame: {}\n",
             report.frame_triggered.count, stats_line(report.frame_triggered));
  fmt::print("timer-triggered {} bursts, slot start -> first output frame: {}\n",
             report.timer_triggered.count, stats_line(report.timer_triggered));
  if (report.before_input > 0)
    fmt::print("{} bursts before the first input frame (not measured)\n", report.before_input);
}

}  // namespace

void add_log_latency_command(CLI::App& app) {
  CLI::App* log = app.get_subcommand("log");
  CLI::App* latency = log->add_subcommand(
      "latency",
      "Input-to-output latency of the gateway from a candump -L capture of its bus: the input frame that "
      "passed each output slot -> the slot's first output frame, kernel timestamps");
  const auto a = std::make_shared<CaptureLatencyOptions>();
  latency->add_option("capture", a->capture, "candump -L capture ('-' reads standard input)")->required();
  latency->add_option("--dbc", a->dbc,
                      "output DBC: its ids are the output frames (default: the build tree's or the "
                      "installation's dbc/nav_output.dbc, found from the executable)");
  latency->add_option("--interface", a->interface, "only frames of this interface (default: all)");
  latency->add_option("--period-ms", a->period_ms,
                      "output slot period in ms (default: the smallest GenMsgCycleTime of the output DBC)");
  latency->callback([a] {
    if (a->dbc.empty()) a->dbc = shipped_data_file("dbc/nav_output.dbc").string();
    run_latency(*a);
  });
}

}  // namespace navgw::gw
