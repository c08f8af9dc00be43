// `navgw replay`: the live pipeline (pipeline.hpp) run on a candump log, as fast as possible (time from the
// log) or in real time. Writes, into the output directory, nav.log (the output frames, candump -L, on the
// output bus's log interface name) and the files of replay_files.hpp (trajectories, summary.json, plots).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "navgw/gateway/config.hpp"
#include "navgw/gateway/pipeline.hpp"
#include "navgw/tools/truth_compare.hpp"

namespace navgw::gw {

struct ReplayOptions {
  std::filesystem::path log;  // "-" reads standard input
  std::filesystem::path out_dir;
  std::optional<std::filesystem::path> truth;
  bool realtime = false;
  bool progress = false;  // a progress bar on stderr (the CLI enables it on a terminal)
};

struct ReplayResult {
  PipelineCounters counters;
  std::uint64_t log_records = 0;
  std::uint64_t bad_log_lines = 0;
  std::uint64_t other_interface = 0;  // frames on interfaces no bus maps
  std::uint64_t output_frames = 0;
  double wall_s = 0.0;
  std::optional<TruthComparisonReport> truth;
  std::vector<std::filesystem::path> files;
  std::vector<std::string> bad_line_messages;  // the first few, "log:line:column: reason"
};

// Throws ConfigError for a bad configuration, std::runtime_error for unreadable inputs.
[[nodiscard]] ReplayResult run_replay(const Config& config, const ReplayOptions& options);

}  // namespace navgw::gw
