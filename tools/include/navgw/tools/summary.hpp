// summary.json: what a replay (or a live run, at shutdown) did, for people and for scripts.
//
// Inputs are plain values: RunCounters (filled by the pipeline), a SolutionTally (fed every solution) and,
// with a reference trajectory, a TruthComparisonReport. The document (numbers with fixed decimals: metres
// and degrees to 1e-4, seconds to 1e-6; NaN and infinity as null; strings escaped):
// {
//   "generator": "navgw 0.1.0",                                        (SummaryInputs::generator)
//   "interrupted": false,                            (true: stopped by a signal before the input's end)
//   "input": {"log": "...", "config": "...", "truth": "..."},          (empty strings: not used)
//   "time": {"first_frame_s", "last_frame_s", "frames_span_s", "first_solution_s", "last_solution_s",
//            "duration_s"},                                            (duration: of the solutions)
//   "distance": {"odometer_m", "path_m"},
//   "time_faults": {"gaps", "bridged", "out_of_order"},          (the time rule of the last solution)
//   "frames": {"input", "decoded", "unknown_id", "unmapped", "other_interface", "bad_log_lines",
//              "sensor_timeouts", "rejected": {"checksum", "counter", "length", "range", "invalid", "total"},
//              "messages": [{"bus", "name", "id", "decoded", "rejected": {...}}, ...],
//              "output", "output_messages": [{"name", "id", "frames"}, ...]},
//   "solutions": {"count", "with_position"},
//   "modes": {"initialising": {"seconds", "share"}, ... one per NavMode},
//   "truth": {"compared", "without_position", "before_truth", "after_truth",
//             "horizontal_m" | "vertical_m" | "heading_deg": {"count", "rms", "mean", "max", "p50", "p95",
//                                                           "final"},
//             "truth_distance_m", "solution_distance_m", "odometer_distance_m",
//             "final_horizontal_percent_of_distance",
//             "score": {"from_s", "start_s", "compared", "last_s", "distance_m", "final_horizontal_m",
//                       "final_horizontal_percent_of_distance", "max_heading_error_moving_deg",
//                       "rest_steps", "max_position_step_at_rest_m"}}       (with a score start)
//                                                                    (only with a truth)
// }
// Ids print as "0x0AA" (11-bit) or "0x18FEF100" (29-bit).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "navgw/fusion/solution.hpp"
#include "navgw/tools/trajectory_io.hpp"
#include "navgw/tools/truth_compare.hpp"

namespace navgw::gw {

// Per input message (one DBC message on one bus).
struct MessageFrameCounts {
  std::string bus;   // interface name, e.g. "can0"
  std::string name;  // DBC message name
  std::uint32_t id = 0;
  bool extended = false;
  std::uint64_t decoded = 0;            // frames accepted and decoded
  std::uint64_t rejected_checksum = 0;  // E2E checksum wrong
  std::uint64_t rejected_counter = 0;   // E2E alive counter repeated or jumping
  std::uint64_t rejected_length = 0;    // shorter than the DBC length
  std::uint64_t rejected_range = 0;     // a mapped signal outside its DBC [min|max]
  std::uint64_t rejected_invalid = 0;   // the message declared invalid by the E2E hysteresis
};

struct OutputFrameCounts {
  std::string name;
  std::uint32_t id = 0;
  bool extended = false;
  std::uint64_t frames = 0;
};

struct RunCounters {
  std::uint64_t input_frames = 0;  // every frame read (log records or received frames), all ids
  // The frames not used, by reason, with PipelineCounters' names (and the replay console's words):
  std::uint64_t unknown_id = 0;       // the id is in no DBC of the frame's bus
  std::uint64_t unmapped = 0;         // the id is in a DBC, but the configuration uses none of its signals
  std::uint64_t other_interface = 0;  // replay: on an interface no bus of the configuration reads
  std::uint64_t bad_log_lines = 0;    // replay: lines of the log that are not frames
  std::uint64_t sensor_timeouts = 0;  // sensor timeout events (PipelineCounters::timeouts)
  double first_frame_s = std::numeric_limits<double>::quiet_NaN();  // sensor time base
  double last_frame_s = std::numeric_limits<double>::quiet_NaN();
  std::vector<MessageFrameCounts> messages;  // the rejection totals are sums over these
  std::vector<OutputFrameCounts> outputs;
};

// Accumulates what summary.json says about the solution stream (constant memory).
class SolutionTally {
 public:
  // Time between a solution and the next one is attributed to the first one's mode.
  void add(const Solution& solution);

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::uint64_t with_position() const noexcept { return with_position_; }
  [[nodiscard]] double first_t_s() const noexcept { return first_t_s_; }
  [[nodiscard]] double last_t_s() const noexcept { return last_t_s_; }
  [[nodiscard]] double duration_s() const noexcept { return count_ == 0 ? 0.0 : last_t_s_ - first_t_s_; }
  [[nodiscard]] double mode_seconds(NavMode mode) const noexcept;
  // Solution::distance_m of the last solution minus the first's.
  [[nodiscard]] double odometer_m() const noexcept { return last_odometer_m_ - first_odometer_m_; }
  // Horizontal path length through the solutions with a position.
  [[nodiscard]] double path_m() const noexcept { return path_m_; }
  // The time rule's counts of the latest solution.
  [[nodiscard]] const TimeFaults& time_faults() const noexcept { return time_faults_; }

 private:
  std::uint64_t count_ = 0;
  std::uint64_t with_position_ = 0;
  double first_t_s_ = 0.0;
  double last_t_s_ = 0.0;
  NavMode last_mode_ = NavMode::kInitialising;
  std::array<double, kNavModeCount> mode_s_{};
  double first_odometer_m_ = 0.0;
  double last_odometer_m_ = 0.0;
  std::optional<TrajectoryPoint> last_position_;
  double path_m_ = 0.0;
  TimeFaults time_faults_;
};

struct SummaryInputs {
  std::string generator = "navgw";  // program and version, e.g. "navgw 0.1.0"
  std::string log;                  // input log (replay) or interface list (live)
  std::string config;               // configuration file
  std::string truth;                // reference trajectory file, empty without one
  bool interrupted = false;         // the run was stopped (a signal) before the end of its input
};

void write_summary_json(std::ostream& out, const SummaryInputs& inputs, const RunCounters& counters,
                        const SolutionTally& solutions, const std::optional<TruthComparisonReport>& truth);

}  // namespace navgw::gw
