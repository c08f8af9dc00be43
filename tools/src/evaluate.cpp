#include "navgw/tools/evaluate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/can/file_input.hpp"
#include "navgw/gateway/atomic_file.hpp"
#include "navgw/tools/dbc_commands.hpp"
#include "navgw/tools/replay_files.hpp"
#include "navgw/tools/trajectory_io.hpp"

namespace navgw::gw {
namespace {

std::ifstream open_log(const std::filesystem::path& path) {
  std::ifstream in;
  const std::string error = can::open_input(in, path);
  if (!error.empty()) throw std::runtime_error(fmt::format("{}: {}", path.string(), error));
  return in;
}

bool same_frame(const can::Frame& a, const can::Frame& b) {
  return a.id == b.id && a.extended == b.extended && a.kind == b.kind && a.len == b.len &&
         std::equal(a.data.begin(), a.data.begin() + a.len, b.data.begin());
}

// Capture time minus played-log time of the played log's first frame.
double measure_offset_s(const std::filesystem::path& played, const std::filesystem::path& capture) {
  std::ifstream played_in = open_log(played);
  can::CandumpReader played_reader(played_in);
  can::CandumpRecord first;
  can::ReadResult r;
  while ((r = played_reader.next(first)) == can::ReadResult::kBadLine) {
  }
  if (r != can::ReadResult::kRecord) throw std::runtime_error(fmt::format("{}: no frame", played.string()));
  std::ifstream capture_in = open_log(capture);
  can::CandumpReader capture_reader(capture_in);
  can::CandumpRecord rec;
  while ((r = capture_reader.next(rec)) != can::ReadResult::kEnd) {
    if (r == can::ReadResult::kRecord && same_frame(rec.frame, first.frame))
      return static_cast<double>(rec.t_ns - first.t_ns) * 1e-9;
  }
  throw std::runtime_error(fmt::format("{}: the first frame of {} (line {}) is not in the capture",
                                       capture.string(), played.string(), first.line));
}

}  // namespace

EvaluateResult evaluate_nav_log(const EvaluateOptions& options) {
  // Nothing is removed or written before the outputs are known not to be inputs.
  std::vector<std::filesystem::path> outputs;
  for (const std::string_view name : kReplayFileNames)
    outputs.push_back(options.out_dir / name);
  std::vector<std::filesystem::path> inputs{options.capture, options.dbc};
  if (options.truth) inputs.push_back(*options.truth);
  if (options.align_to) inputs.push_back(*options.align_to);
  refuse_overwriting_inputs(outputs, inputs);

  EvaluateResult result;
  SolutionDecoder decoder(load_dbc_or_throw(options.dbc.string()));
  result.time_offset_s =
      options.align_to ? measure_offset_s(*options.align_to, options.capture) : options.time_offset_s;

  std::optional<std::vector<TrajectoryPoint>> truth;
  if (options.truth) {
    TrajectoryLoad t = load_trajectory_csv(*options.truth);
    if (!t.ok()) throw std::runtime_error(t.error->to_string(options.truth->string()));
    truth = std::move(t.points);
  }
  remove_previous_run(options.out_dir, {});
  ReplayFilesOptions fo;
  fo.directory = options.out_dir;
  fo.name = options.capture.stem().string();
  // Solution times are the capture's minus the offset: UTC again with the offset added back.
  if (const UtcOffset utc = utc_offset_of_log(first_frame_time_s(options.capture)))
    fo.utc_minus_t_s = *utc + result.time_offset_s;
  ReplayFiles files(fo, std::move(truth));

  RunCounters rc;
  const auto add = [&](std::optional<Solution> s) {
    if (!s) return;
    s->t_s -= result.time_offset_s;
    files.add(*s);
  };
  std::ifstream in = open_log(options.capture);
  can::CandumpReader reader(in);
  can::CandumpRecord rec;
  for (can::ReadResult r; (r = reader.next(rec)) != can::ReadResult::kEnd;) {
    if (r != can::ReadResult::kRecord) continue;
    ++result.capture_records;
    if (options.interface && rec.iface != *options.interface) continue;
    const double t_s = static_cast<double>(rec.t_ns) * 1e-9 - result.time_offset_s;
    if (rc.input_frames == 0) rc.first_frame_s = t_s;
    rc.last_frame_s = t_s;
    ++rc.input_frames;
    add(decoder.feed(rec.frame));
  }
  add(decoder.finish());
  result.decoder = decoder.counters();
  result.bad_log_lines = reader.stats().bad_lines;
  rc.unknown_id = result.decoder.other_id;
  rc.bad_log_lines = result.bad_log_lines;

  SummaryInputs si;
  si.generator = "navgw 0.1.0";
  si.log = options.capture.string();
  si.config = options.dbc.string();
  si.truth = options.truth ? options.truth->string() : "";
  files.finish(si, rc);
  result.files = files.files();
  if (files.comparison() != nullptr) result.truth = files.comparison()->report();
  return result;
}

}  // namespace navgw::gw
