#include "navgw/tools/trajectory_io.hpp"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>

#include "navgw/can/candump.hpp"
#include "navgw/can/file_input.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/tools/text_escape.hpp"

namespace navgw::gw {
namespace {

using nav::kRadToDeg;

constexpr std::array<std::string_view, 10> kColumns{"t",  "lat_deg", "lon_deg",  "h_m",       "vn",
                                                    "ve", "vd",      "roll_deg", "pitch_deg", "yaw_deg"};

void write_buffer(std::ostream& out, const fmt::memory_buffer& buffer) {
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

// Degrees in [-180, 180): the Groves profiles' yaw convention.
double signed_degrees(double angle_rad) noexcept {
  return nav::wrap_pi(angle_rad) * kRadToDeg;
}

std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

}  // namespace

TrajectoryPoint to_trajectory_point(const Solution& s) noexcept {
  return {s.t_s,    s.lat_rad, s.lon_rad,  s.h_m,       s.vn_mps,
          s.ve_mps, s.vd_mps,  s.roll_rad, s.pitch_rad, s.heading_rad};
}

bool has_position(const Solution& s) noexcept {
  return (s.valid & kPositionValid) != 0 && s.mode != NavMode::kInitialising && s.mode != NavMode::kInvalid;
}

std::string utc_timestamp(double unix_s) {
  using namespace std::chrono;
  const auto total_ms = static_cast<std::int64_t>(std::llround(unix_s * 1000.0));
  constexpr std::int64_t kMsPerDay = 86'400'000;
  std::int64_t day = total_ms / kMsPerDay;
  std::int64_t ms_of_day = total_ms % kMsPerDay;
  if (ms_of_day < 0) {  // floor division for times before 1970
    ms_of_day += kMsPerDay;
    --day;
  }
  const year_month_day date{sys_days{days{day}}};
  const std::int64_t s_of_day = ms_of_day / 1000;
  return fmt::format("{:04d}-{:02d}-{:02d}T{:02d}:{:02d}:{:02d}.{:03d}Z", static_cast<int>(date.year()),
                     static_cast<unsigned>(date.month()), static_cast<unsigned>(date.day()), s_of_day / 3600,
                     (s_of_day / 60) % 60, s_of_day % 60, ms_of_day % 1000);
}

// ---------------------------------------------------------------------------------------------------------
// CSV

TrajectoryCsvWriter::TrajectoryCsvWriter(std::ostream& out) : out_(out) {
  out_ << kTrajectoryCsvHeader << '\n';
}

void TrajectoryCsvWriter::write(const TrajectoryPoint& p) {
  fmt::memory_buffer line;
  // "{}" is the shortest text that reads back to the same double. The format is compiled (as the other
  // per-point ones): parsing it at run time, once per solution, cost as much as the formatting.
  fmt::format_to(std::back_inserter(line), FMT_COMPILE("{},{},{},{},{},{},{},{},{},{}\n"), p.t_s,
                 p.lat_rad * kRadToDeg, p.lon_rad * kRadToDeg, p.h_m, p.vn_mps, p.ve_mps, p.vd_mps,
                 p.roll_rad * kRadToDeg, p.pitch_rad * kRadToDeg, signed_degrees(p.yaw_rad));
  write_buffer(out_, line);
  ++rows_;
}

// ---------------------------------------------------------------------------------------------------------
// GPX

GpxWriter::GpxWriter(std::ostream& out, std::string_view track_name, UtcOffset utc_minus_t_s)
    : out_(out), utc_minus_t_s_(utc_minus_t_s) {
  out_ << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
          "<gpx version=\"1.1\" creator=\"navgw\" xmlns=\"http://www.topografix.com/GPX/1/1\"\n"
          "     xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
          "     xsi:schemaLocation=\"http://www.topografix.com/GPX/1/1 "
          "http://www.topografix.com/GPX/1/1/gpx.xsd\">\n"
       << "<trk><name>" << xml_text(track_name) << "</name>\n";
}

void GpxWriter::write(const TrajectoryPoint& p) {
  fmt::memory_buffer b;
  auto it = std::back_inserter(b);
  if (!in_segment_) {
    fmt::format_to(it, "<trkseg>\n");
    in_segment_ = true;
    ++segments_;
  }
  // 1e-9 degrees is 0.1 mm on the ground.
  fmt::format_to(it, FMT_COMPILE("<trkpt lat=\"{:.9f}\" lon=\"{:.9f}\"><ele>{:.3f}</ele>"),
                 p.lat_rad * kRadToDeg, p.lon_rad * kRadToDeg, p.h_m);
  if (utc_minus_t_s_) fmt::format_to(it, "<time>{}</time>", utc_timestamp(p.t_s + *utc_minus_t_s_));
  fmt::format_to(it, "</trkpt>\n");
  write_buffer(out_, b);
  ++points_;
}

void GpxWriter::break_segment() {
  if (!in_segment_) return;
  out_ << "</trkseg>\n";
  in_segment_ = false;
}

void GpxWriter::finish() {
  if (finished_) return;
  break_segment();
  out_ << "</trk>\n</gpx>\n";
  finished_ = true;
}

// ---------------------------------------------------------------------------------------------------------
// GeoJSON

GeoJsonWriter::GeoJsonWriter(std::ostream& out, std::string_view track_name, UtcOffset utc_minus_t_s)
    : out_(out), name_json_(json_string(track_name)), utc_minus_t_s_(utc_minus_t_s) {
  // "name" is a foreign member (RFC 7946 §6.1), which common viewers show as the layer name.
  out_ << "{\"type\":\"FeatureCollection\",\"name\":" << name_json_ << ",\"features\":[";
}

void GeoJsonWriter::write_position(const TrajectoryPoint& p) {
  fmt::memory_buffer b;
  fmt::format_to(std::back_inserter(b), FMT_COMPILE("{}\n[{:.9f},{:.9f},{:.3f}]"),
                 run_points_ == 0 ? "" : ",", p.lon_rad * kRadToDeg, p.lat_rad * kRadToDeg, p.h_m);
  write_buffer(out_, b);
  ++run_points_;
  t_end_s_ = p.t_s;
}

void GeoJsonWriter::open_feature(std::string_view geometry_type, const TrajectoryPoint& first) {
  out_ << (features_ == 0 ? "\n" : ",\n") << R"({"type":"Feature","geometry":{"type":")" << geometry_type
       << R"(","coordinates":)" << (geometry_type == "Point" ? "" : "[");
  ++features_;
  feature_open_ = true;
  run_points_ = 0;
  t_start_s_ = first.t_s;
  if (geometry_type == "Point") {
    fmt::memory_buffer b;
    fmt::format_to(std::back_inserter(b), "[{:.9f},{:.9f},{:.3f}]", first.lon_rad * kRadToDeg,
                   first.lat_rad * kRadToDeg, first.h_m);
    write_buffer(out_, b);
    run_points_ = 1;
    t_end_s_ = first.t_s;
  } else {
    write_position(first);
  }
}

void GeoJsonWriter::close_feature() {
  fmt::memory_buffer b;
  auto it = std::back_inserter(b);
  fmt::format_to(it,
                 "{}}},\"properties\":{{\"name\":{},\"mode\":\"{}\",\"t_start_s\":{:.6f},\"t_end_s\":{:.6f}",
                 run_points_ == 1 ? "" : "\n]", name_json_, mode_name(mode_), t_start_s_, t_end_s_);
  if (utc_minus_t_s_) {
    fmt::format_to(it, ",\"utc_start\":\"{}\",\"utc_end\":\"{}\"",
                   utc_timestamp(t_start_s_ + *utc_minus_t_s_), utc_timestamp(t_end_s_ + *utc_minus_t_s_));
  }
  fmt::format_to(it, ",\"points\":{}}}}}", run_points_);
  write_buffer(out_, b);
  feature_open_ = false;
}

void GeoJsonWriter::write(const TrajectoryPoint& p, NavMode mode) {
  ++points_;
  if (!feature_open_ && !pending_) {
    pending_ = p;
    pending_mode_ = mode;
    pending_connected_ = false;
    return;
  }
  if (pending_) {
    mode_ = pending_mode_;
    open_feature("LineString", *pending_);
    pending_.reset();
  }
  write_position(p);
  if (mode != mode_) {
    // The segment into p belongs to the run that ends here; p also starts the next run.
    close_feature();
    pending_ = p;
    pending_mode_ = mode;
    pending_connected_ = true;
  }
}

void GeoJsonWriter::break_segment() {
  if (feature_open_) close_feature();
  if (pending_ && !pending_connected_) {
    mode_ = pending_mode_;
    open_feature("Point", *pending_);
    close_feature();
  }
  pending_.reset();
}

void GeoJsonWriter::finish() {
  if (finished_) return;
  break_segment();
  out_ << "\n]}\n";
  finished_ = true;
}

// ---------------------------------------------------------------------------------------------------------
// Reading

std::string TrajectoryReadError::to_string(std::string_view file) const {
  if (column == 0) return fmt::format("{}:{}: {}", file, line, message);
  return fmt::format("{}:{}: field {} ({}): {}", file, line, column,
                     column <= kColumns.size() ? kColumns[column - 1] : "extra", message);
}

TrajectoryRead TrajectoryCsvReader::fail(std::size_t column, std::string message) {
  error_ = {line_, column, std::move(message)};
  state_ = TrajectoryRead::kError;
  return state_;
}

TrajectoryRead TrajectoryCsvReader::next(TrajectoryPoint& out) {
  if (state_ != TrajectoryRead::kPoint) return state_;
  while (std::getline(in_, text_)) {
    ++line_;
    const std::string_view line = trim(text_);
    if (line.empty()) continue;

    std::array<std::string_view, kColumns.size()> fields{};
    std::size_t count = 0;
    for (std::string_view rest = line;;) {
      const std::size_t comma = rest.find(',');
      if (count == fields.size()) return fail(0, fmt::format("more than {} fields", fields.size()));
      fields[count++] = trim(rest.substr(0, comma));
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
    std::array<double, kColumns.size()> v{};
    const auto parse = [&](std::size_t i) {
      const std::string_view f = fields[i];
      const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v[i]);
      return !f.empty() && ec == std::errc{} && end == f.data() + f.size();
    };

    // Only the first non-blank line may be text, and then it must be the header.
    if (!had_header_ && !last_t_s_ && !parse(0)) {
      bool header = count == kColumns.size();
      for (std::size_t i = 0; header && i < count; ++i)
        header = fields[i] == kColumns[i];
      if (!header)
        return fail(0, fmt::format("expected the header \"{}\" or ten numbers", kTrajectoryCsvHeader));
      had_header_ = true;
      continue;
    }
    if (count != v.size()) return fail(0, fmt::format("expected {} fields, found {}", v.size(), count));
    for (std::size_t i = 0; i < count; ++i) {
      if (!parse(i)) return fail(i + 1, fmt::format("'{}' is not a number", fields[i]));
      if (!std::isfinite(v[i])) return fail(i + 1, fmt::format("'{}' is not a finite number", fields[i]));
    }
    if (std::abs(v[1]) > 90.0) return fail(2, fmt::format("latitude {} outside [-90, 90]", v[1]));
    if (std::abs(v[2]) > 180.0) return fail(3, fmt::format("longitude {} outside [-180, 180]", v[2]));
    if (last_t_s_ && !(v[0] > *last_t_s_))
      return fail(1, fmt::format("time {} does not follow the previous row's {}", v[0], *last_t_s_));
    last_t_s_ = v[0];
    constexpr double kDegToRad = nav::kDegToRad;
    out = {v[0],
           v[1] * kDegToRad,
           v[2] * kDegToRad,
           v[3],
           v[4],
           v[5],
           v[6],
           v[7] * kDegToRad,
           v[8] * kDegToRad,
           v[9] * kDegToRad};
    return TrajectoryRead::kPoint;
  }
  if (in_.bad()) return fail(0, "read error");
  state_ = TrajectoryRead::kEnd;
  return state_;
}

TrajectoryLoad read_trajectory_csv(std::istream& in) {
  TrajectoryLoad load;
  TrajectoryCsvReader reader(in);
  TrajectoryPoint p;
  TrajectoryRead r = TrajectoryRead::kPoint;
  while ((r = reader.next(p)) == TrajectoryRead::kPoint)
    load.points.push_back(p);
  if (r == TrajectoryRead::kError) load.error = reader.error();
  return load;
}

TrajectoryLoad load_trajectory_csv(const std::filesystem::path& path) {
  std::ifstream in;
  std::string error = can::open_input(in, path);
  if (!error.empty()) {
    TrajectoryLoad load;
    load.error = TrajectoryReadError{0, 0, std::move(error)};
    return load;
  }
  return read_trajectory_csv(in);
}

UtcOffset utc_offset_of_log(std::optional<double> first_frame_s) noexcept {
  constexpr double kYear2000_s = 946'684'800.0;
  constexpr double kYear2100_s = 4'102'444'800.0;
  if (first_frame_s && *first_frame_s >= kYear2000_s && *first_frame_s < kYear2100_s) return 0.0;
  return std::nullopt;
}

std::optional<double> first_frame_time_s(const std::filesystem::path& path) {
  if (path == "-") return std::nullopt;
  std::ifstream in;
  if (!can::open_input(in, path).empty()) return std::nullopt;  // run_replay reports it
  can::CandumpReader reader(in);
  can::CandumpRecord r;
  for (can::ReadResult res; (res = reader.next(r)) != can::ReadResult::kEnd;)
    if (res == can::ReadResult::kRecord) return static_cast<double>(r.t_ns) * 1e-9;
  return std::nullopt;
}

}  // namespace navgw::gw
