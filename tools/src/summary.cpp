#include "navgw/tools/summary.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <limits>
#include <string_view>

#include "navgw/tools/text_escape.hpp"

namespace navgw::gw {
namespace {

// A pretty-printing JSON emitter: one member per line, two-space indentation, commas handled here.
class JsonEmitter {
 public:
  explicit JsonEmitter(fmt::memory_buffer& out) : out_(out) {}

  void begin_object(std::string_view key = {}) { open(key, '{'); }
  void end_object() { close('}'); }
  void begin_array(std::string_view key) { open(key, '['); }
  void end_array() { close(']'); }
  void string(std::string_view key, std::string_view value) {
    member(key);
    append(json_string(value));
  }
  void integer(std::string_view key, std::uint64_t value) {
    member(key);
    fmt::format_to(std::back_inserter(out_), "{}", value);
  }
  void boolean(std::string_view key, bool value) {
    member(key);
    append(value ? "true" : "false");
  }
  // Fixed decimals; JSON has no NaN or infinity, so those are null.
  void number(std::string_view key, double value, int decimals) {
    member(key);
    if (std::isfinite(value)) {
      // -0.0000 and 0.0000 read the same; print the sign only for values that are not zero.
      fmt::format_to(std::back_inserter(out_), "{:.{}f}", value == 0.0 ? 0.0 : value, decimals);
    } else {
      append("null");
    }
  }

 private:
  void member(std::string_view key) {
    append(first_ ? "\n" : ",\n");
    first_ = false;
    for (int i = 0; i < depth_; ++i)
      append("  ");
    if (!key.empty()) {
      append(json_string(key));
      append(": ");
    }
  }
  void open(std::string_view key, char bracket) {
    if (depth_ > 0 || !first_) member(key);
    out_.push_back(bracket);
    ++depth_;
    first_ = true;
  }
  void close(char bracket) {
    --depth_;
    if (!first_) {
      append("\n");
      for (int i = 0; i < depth_; ++i)
        append("  ");
    }
    out_.push_back(bracket);
    first_ = false;
  }
  void append(std::string_view text) { out_.append(text.data(), text.data() + text.size()); }

  fmt::memory_buffer& out_;
  int depth_ = 0;
  bool first_ = true;
};

constexpr int kMetres = 4;
constexpr int kSeconds = 6;
constexpr int kDegrees = 4;
constexpr int kRatio = 6;

std::string id_text(std::uint32_t id, bool extended) {
  return extended ? fmt::format("0x{:08X}", id) : fmt::format("0x{:03X}", id);
}

struct Rejections {
  std::uint64_t checksum = 0, counter = 0, length = 0, range = 0, invalid = 0;
  void add(const MessageFrameCounts& m) {
    checksum += m.rejected_checksum;
    counter += m.rejected_counter;
    length += m.rejected_length;
    range += m.rejected_range;
    invalid += m.rejected_invalid;
  }
  [[nodiscard]] std::uint64_t total() const { return checksum + counter + length + range + invalid; }
  void emit(JsonEmitter& j) const {
    j.begin_object("rejected");
    j.integer("checksum", checksum);
    j.integer("counter", counter);
    j.integer("length", length);
    j.integer("range", range);
    j.integer("invalid", invalid);
    j.integer("total", total());
    j.end_object();
  }
};

void emit_statistics(JsonEmitter& j, std::string_view key, const ErrorStatistics& s, int decimals) {
  j.begin_object(key);
  j.integer("count", s.count);
  const bool any = s.count > 0;
  constexpr double kNull = std::numeric_limits<double>::quiet_NaN();
  j.number("rms", any ? s.rms : kNull, decimals);
  j.number("mean", any ? s.mean : kNull, decimals);
  j.number("max", any ? s.max_abs : kNull, decimals);
  j.number("p50", any ? s.p50_abs : kNull, decimals);
  j.number("p95", any ? s.p95_abs : kNull, decimals);
  j.number("final", any ? s.last : kNull, decimals);
  j.end_object();
}

}  // namespace

void SolutionTally::add(const Solution& s) {
  if (count_ == 0) {
    first_t_s_ = s.t_s;
    first_odometer_m_ = s.distance_m;
  } else {
    mode_s_[static_cast<std::size_t>(last_mode_)] += s.t_s - last_t_s_;
  }
  ++count_;
  last_t_s_ = s.t_s;
  last_mode_ = static_cast<std::size_t>(s.mode) < kNavModeCount ? s.mode : NavMode::kInvalid;
  last_odometer_m_ = s.distance_m;
  time_faults_ = s.time_faults;
  if (has_position(s)) {
    ++with_position_;
    const TrajectoryPoint p = to_trajectory_point(s);
    if (last_position_) path_m_ += horizontal_distance_m(*last_position_, p);
    last_position_ = p;
  }
}

double SolutionTally::mode_seconds(NavMode mode) const noexcept {
  const auto i = static_cast<std::size_t>(mode);
  return i < mode_s_.size() ? mode_s_[i] : 0.0;
}

void write_summary_json(std::ostream& out, const SummaryInputs& inputs, const RunCounters& counters,
                        const SolutionTally& solutions, const std::optional<TruthComparisonReport>& truth) {
  fmt::memory_buffer buffer;
  JsonEmitter j(buffer);
  j.begin_object();
  j.string("generator", inputs.generator);
  j.boolean("interrupted", inputs.interrupted);

  j.begin_object("input");
  j.string("log", inputs.log);
  j.string("config", inputs.config);
  j.string("truth", inputs.truth);
  j.end_object();

  j.begin_object("time");
  j.number("first_frame_s", counters.first_frame_s, kSeconds);
  j.number("last_frame_s", counters.last_frame_s, kSeconds);
  j.number("frames_span_s", counters.last_frame_s - counters.first_frame_s, kSeconds);
  const bool any = solutions.count() > 0;
  constexpr double kNull = std::numeric_limits<double>::quiet_NaN();
  j.number("first_solution_s", any ? solutions.first_t_s() : kNull, kSeconds);
  j.number("last_solution_s", any ? solutions.last_t_s() : kNull, kSeconds);
  j.number("duration_s", solutions.duration_s(), kSeconds);
  j.end_object();

  j.begin_object("distance");
  j.number("odometer_m", solutions.odometer_m(), kMetres);
  j.number("path_m", solutions.path_m(), kMetres);
  j.end_object();

  // The time rule (nav/sample_interval.hpp): steps not integrated, those the solution was held through,
  // samples dropped for not being after their sensor's previous one.
  j.begin_object("time_faults");
  j.integer("gaps", solutions.time_faults().gaps);
  j.integer("bridged", solutions.time_faults().bridged);
  j.integer("out_of_order", solutions.time_faults().out_of_order);
  j.end_object();

  j.begin_object("frames");
  j.integer("input", counters.input_frames);
  Rejections all;
  std::uint64_t decoded = 0;
  for (const MessageFrameCounts& m : counters.messages) {
    all.add(m);
    decoded += m.decoded;
  }
  j.integer("decoded", decoded);
  j.integer("unknown_id", counters.unknown_id);
  j.integer("unmapped", counters.unmapped);
  j.integer("other_interface", counters.other_interface);
  j.integer("bad_log_lines", counters.bad_log_lines);
  j.integer("sensor_timeouts", counters.sensor_timeouts);
  all.emit(j);
  j.begin_array("messages");
  for (const MessageFrameCounts& m : counters.messages) {
    j.begin_object();
    j.string("bus", m.bus);
    j.string("name", m.name);
    j.string("id", id_text(m.id, m.extended));
    j.integer("decoded", m.decoded);
    Rejections r;
    r.add(m);
    r.emit(j);
    j.end_object();
  }
  j.end_array();
  std::uint64_t output = 0;
  for (const OutputFrameCounts& o : counters.outputs)
    output += o.frames;
  j.integer("output", output);
  j.begin_array("output_messages");
  for (const OutputFrameCounts& o : counters.outputs) {
    j.begin_object();
    j.string("name", o.name);
    j.string("id", id_text(o.id, o.extended));
    j.integer("frames", o.frames);
    j.end_object();
  }
  j.end_array();
  j.end_object();

  j.begin_object("solutions");
  j.integer("count", solutions.count());
  j.integer("with_position", solutions.with_position());
  j.end_object();

  j.begin_object("modes");
  const double duration_s = solutions.duration_s();
  for (std::size_t i = 0; i < kNavModeCount; ++i) {
    const auto mode = static_cast<NavMode>(i);
    j.begin_object(mode_name(mode));
    j.number("seconds", solutions.mode_seconds(mode), kSeconds);
    j.number("share", duration_s > 0.0 ? solutions.mode_seconds(mode) / duration_s : kNull, kRatio);
    j.end_object();
  }
  j.end_object();

  if (truth) {
    j.begin_object("truth");
    j.integer("compared", truth->compared);
    j.integer("without_position", truth->without_position);
    j.integer("before_truth", truth->before_truth);
    j.integer("after_truth", truth->after_truth);
    emit_statistics(j, "horizontal_m", truth->horizontal_m, kMetres);
    emit_statistics(j, "vertical_m", truth->vertical_m, kMetres);
    emit_statistics(j, "heading_deg", truth->heading_deg, kDegrees);
    j.number("truth_distance_m", truth->truth_distance_m, kMetres);
    j.number("solution_distance_m", truth->solution_distance_m, kMetres);
    j.number("odometer_distance_m", truth->odometer_distance_m, kMetres);
    j.number("final_horizontal_percent_of_distance", truth->final_horizontal_percent, kRatio);
    if (const std::optional<ScoreReport>& score = truth->score) {
      j.begin_object("score");
      j.number("from_s", score->from_s, kSeconds);
      j.number("start_s", score->start_t_s, kSeconds);
      j.integer("compared", score->compared);
      j.number("last_s", score->last_t_s, kSeconds);
      j.number("distance_m", score->distance_m, kMetres);
      j.number("final_horizontal_m", score->final_horizontal_m, kMetres);
      j.number("final_horizontal_percent_of_distance", score->final_horizontal_percent, kRatio);
      j.number("max_heading_error_moving_deg", score->max_heading_moving_deg, kDegrees);
      j.integer("rest_steps", score->rest_steps);
      j.number("max_position_step_at_rest_m", score->max_step_at_rest_m, kMetres);
      j.end_object();
    }
    j.end_object();
  }
  j.end_object();
  buffer.push_back('\n');
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

}  // namespace navgw::gw
