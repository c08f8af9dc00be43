// `navgw log evaluate`: a capture of the navigation output (candump -L of the bus, or a replay's nav.log)
// decoded back into solutions (SolutionDecoder) and written as the files of a replay — trajectories,
// summary.json, plots — with errors against a truth trajectory when one is given.
//
// Time: a live gateway stamps its solutions with the kernel receive clock, while a simulated drive's truth
// is on the time base of the log that was played. With `align_to` (the played log), the offset between
// the two is measured: the first frame of the played log is looked up, by id and payload (its alive
// counter and CRC make it unique), among the frames of the capture, and the difference of their times is
// subtracted from every solution time. Otherwise `time_offset_s` is subtracted (default 0: a replay's
// nav.log is already on the log's time base).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "navgw/gateway/solution_decoder.hpp"
#include "navgw/tools/truth_compare.hpp"

namespace navgw::gw {

struct EvaluateOptions {
  std::filesystem::path dbc;                   // the output contract, e.g. dbc/nav_output.dbc
  std::filesystem::path capture;               // candump -L log
  std::optional<std::string> interface;        // only frames of this interface (default: all)
  std::optional<std::filesystem::path> truth;  // Groves-layout trajectory CSV
  std::optional<std::filesystem::path> align_to;
  double time_offset_s = 0.0;
  std::filesystem::path out_dir;
};

struct EvaluateResult {
  SolutionDecoderCounters decoder;
  std::uint64_t capture_records = 0;
  std::uint64_t bad_log_lines = 0;
  double time_offset_s = 0.0;  // subtracted from solution times (measured with align_to)
  std::optional<TruthComparisonReport> truth;
  std::vector<std::filesystem::path> files;
};

// Throws std::runtime_error naming the file for unreadable inputs, a bad DBC or truth, or a played log
// whose first frame is not in the capture.
[[nodiscard]] EvaluateResult evaluate_nav_log(const EvaluateOptions& options);

}  // namespace navgw::gw
