// `navgw log latency CAPTURE`: the gateway's input-to-output latency from a candump -L capture of its bus
// (latency.hpp). Output frames are the ids of the output DBC; every other data frame is an input.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <utility>

#include "navgw/can/candump.hpp"
#include "navgw/can/dbc_parser.hpp"
#include "navgw/cli/cli.hpp"
#include "navgw/tools/latency.hpp"

namespace navgw::gw {
namespace {

struct LatencyArgs {
  std::string capture;
  std::string dbc = "dbc/nav_output.dbc";
  std::string interface;   // "" = every interface of the capture
  double period_ms = 0.0;  // 0 = the smallest cycle time of the output DBC
};

std::string microseconds(std::int64_t ns) {
  return fmt::format("{:.1f}", static_cast<double>(ns) * 1e-3);
}

std::string stats_line(const LatencyStats& s) {
  if (s.count == 0) return "none";
  return fmt::format("min {} us, p50 {} us, p90 {} us, p99 {} us, max {} us, mean {:.1f} us",
                     microseconds(s.min_ns), microseconds(s.p50_ns), microseconds(s.p90_ns),
                     microseconds(s.p99_ns), microseconds(s.max_ns), s.mean_ns * 1e-3);
}

void run_latency(const LatencyArgs& a) {
  const can::DbcLoad dbc = can::load_dbc_for_use(a.dbc, fmt::format("{}: cannot load the output DBC", a.dbc));
  if (!dbc.ok()) throw CliError(dbc.error);
  std::set<std::pair<std::uint32_t, bool>> outputs;
  std::int64_t min_cycle_ms = std::numeric_limits<std::int64_t>::max();
  for (const can::Message& m : dbc.database->messages()) {
    outputs.insert({m.id(), m.is_extended()});
    if (m.cycle_time_ms().value_or(0) > 0) min_cycle_ms = std::min(min_cycle_ms, *m.cycle_time_ms());
  }
  std::int64_t period_ns = 0;
  if (a.period_ms > 0) {
    period_ns = static_cast<std::int64_t>(std::llround(a.period_ms * 1e6));
  } else if (min_cycle_ms != std::numeric_limits<std::int64_t>::max()) {
    period_ns = min_cycle_ms * 1'000'000;
  } else {
    throw CliError(fmt::format("{}: no message has a GenMsgCycleTime: give --period-ms", a.dbc));
  }

  std::ifstream file;
  std::istream* in = &std::cin;
  if (a.capture != "-") {
    file.open(a.capture, std::ios::binary);
    if (!file) throw CliError(fmt::format("{}: cannot open the file", a.capture));
    in = &file;
  }
  can::CandumpReader reader(*in);
  OutputLatency latency(period_ns);
  std::uint64_t inputs = 0;
  std::uint64_t output_frames = 0;
  can::CandumpRecord r;
  for (can::ReadResult res; (res = reader.next(r)) != can::ReadResult::kEnd;) {
    if (res != can::ReadResult::kRecord) {
      const can::CandumpLineError& e = reader.last_error();
      throw CliError(fmt::format("{}:{}:{}: {}", a.capture, e.line, e.column, can::describe(e.error)));
    }
    if (!r.frame.is_data() || (!a.interface.empty() && r.iface != a.interface)) continue;
    if (outputs.count({r.frame.id, r.frame.extended}) != 0) {
      latency.add_output(r.t_ns);
      ++output_frames;
    } else {
      latency.add_input(r.t_ns);
      ++inputs;
    }
  }
  const LatencyReport report = latency_report(latency.bursts());
  fmt::print("{}: {} input frames, {} output frames in {} bursts (slots of {} ms)\n", a.capture, inputs,
             output_frames, latency.bursts().size(), static_cast<double>(period_ns) * 1e-6);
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
  const auto a = std::make_shared<LatencyArgs>();
  latency->add_option("capture", a->capture, "candump -L capture ('-' reads standard input)")->required();
  latency->add_option("--dbc", a->dbc,
                      "output DBC: its ids are the output frames (default dbc/nav_output.dbc)");
  latency->add_option("--interface", a->interface, "only frames of this interface (default: all)");
  latency->add_option("--period-ms", a->period_ms,
                      "output slot period in ms (default: the smallest GenMsgCycleTime of the output DBC)");
  latency->callback([a] { run_latency(*a); });
}

}  // namespace navgw::gw
