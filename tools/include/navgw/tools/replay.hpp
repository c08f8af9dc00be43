// `navgw replay`: the live pipeline (pipeline.hpp) run on a candump log, as fast as possible (time from the
// log) or in real time. Writes, into the output directory, nav.log (the output frames, candump -L, on the
// output bus's log interface name) and the files of replay_files.hpp (trajectories, summary.json, plots).
// Before it writes, it refuses an output that is one of its inputs (the log, the truth, the configuration);
// once the truth has loaded, before any file of its own is in place, it removes the files a previous run
// left in the directory. Every file is an AtomicFile, so that under its name it is complete or absent,
// also when the process is killed. A stop request (ReplayOptions::stop,
// set by the CLI's SIGINT/SIGTERM handler) ends the reading at the next frame: the files are completed
// as at the end of the log, and summary.json says "interrupted": true.
#pragma once

#include <atomic>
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
  // With a truth: score from this many seconds after the truth's first point (truth_compare.hpp).
  std::optional<double> score_from_s;
  bool realtime = false;
  bool progress = false;  // a progress bar on stderr (the CLI enables it on a terminal)
  // When set and true, the replay stops reading (checked before every frame, during --realtime waits and
  // every 50 ms while it waits for standard input).
  const std::atomic<bool>* stop = nullptr;
};

struct ReplayResult {
  PipelineCounters counters;
  std::uint64_t log_records = 0;
  std::uint64_t bad_log_lines = 0;
  std::uint64_t other_interface = 0;  // frames on interfaces no bus maps
  std::uint64_t output_frames = 0;
  TimeFaults time_faults;  // of the last solution: the time rule's counts over the whole log
  double wall_s = 0.0;
  std::optional<TruthComparisonReport> truth;
  std::vector<std::filesystem::path> files;
  std::vector<std::string> bad_line_messages;  // the first few, "log:line:column: reason"
  bool interrupted = false;                    // stopped by ReplayOptions::stop before the log's end
};

// Throws ConfigError for a bad configuration, std::runtime_error for unreadable inputs,
// std::invalid_argument for an output that is an input, std::system_error for files it cannot write.
[[nodiscard]] ReplayResult run_replay(const Config& config, const ReplayOptions& options);

}  // namespace navgw::gw
