// Trajectory files: streaming writers for the replay outputs and a reader for reference trajectories.
//
//   trajectory.csv      the Groves profile layout (testdata/groves_profiles/README.md), with a header row:
//                         t,lat_deg,lon_deg,h_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg
//                       geodetic WGS84 degrees, ellipsoidal height in metres, NED velocity in m/s, Euler
//                       angles of the body (x forward, y right, z down) in degrees with yaw clockwise from
//                       north in [-180, 180) as the Groves profiles write it. Every value is printed as the
//                       shortest decimal that reads back to the same double.
//   trajectory.gpx      GPX 1.1 (www.topografix.com/GPX/1/1): one <trk>, a <trkseg> per continuous stretch,
//                       <ele> = ellipsoidal height (navgw has no geoid model; GPX readers often assume
//                       mean sea level), <time> in UTC with milliseconds when the caller knows how the
//                       sensor time base relates to UTC.
//   trajectory.geojson  RFC 7946 FeatureCollection: a LineString Feature per run of one navigation mode,
//                       positions [lon, lat, h], properties {mode, t_start_s, t_end_s, points} (and
//                       utc_start/utc_end with a known epoch). Consecutive runs share their boundary point,
//                       so the line is continuous; a stretch of one point is a Point Feature.
// Writers write each record as it arrives (memory does not grow with the track) into a caller's stream;
// the caller checks the stream state. GPX and GeoJSON documents are complete only after finish().
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "navgw/fusion/solution.hpp"

namespace navgw::gw {

// One pose in the Groves profile layout, SI units and radians.
struct TrajectoryPoint {
  double t_s = 0.0;
  double lat_rad = 0.0;
  double lon_rad = 0.0;
  double h_m = 0.0;
  double vn_mps = 0.0, ve_mps = 0.0, vd_mps = 0.0;
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;  // yaw = heading, clockwise from north
};

[[nodiscard]] TrajectoryPoint to_trajectory_point(const Solution& solution) noexcept;

// True if the solution carries a usable position: kPositionValid set, mode neither initialising nor
// invalid. Only such solutions go into trajectory files and the truth comparison.
[[nodiscard]] bool has_position(const Solution& solution) noexcept;

// "2018-08-02T16:14:48.299Z": Unix seconds (UTC, leap seconds not counted) as an xsd:dateTime with
// milliseconds (rounded to nearest).
[[nodiscard]] std::string utc_timestamp(double unix_s);

inline constexpr std::string_view kTrajectoryCsvHeader =
    "t,lat_deg,lon_deg,h_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg";

class TrajectoryCsvWriter {
 public:
  explicit TrajectoryCsvWriter(std::ostream& out);  // writes the header row
  void write(const TrajectoryPoint& point);
  [[nodiscard]] std::uint64_t rows() const noexcept { return rows_; }

 private:
  std::ostream& out_;
  std::uint64_t rows_ = 0;
};

// How trajectory times map to UTC: utc_unix_s = t_s + utc_minus_t_s. For live runs (kernel CLOCK_REALTIME
// timestamps) it is 0; for a log on another clock (comma2k19's boot clock) the caller derives it, e.g.
// from a GNSS fix's UTC field. Without it no times are written.
using UtcOffset = std::optional<double>;

// The offset of a candump log whose first frame is at first_frame_s: 0 when that reads as a UNIX time
// between 2000 and 2100 (candump -L on a live system stamps CLOCK_REALTIME, i.e. UTC), nullopt for
// another clock (a boot clock starts near 0). nullopt without a first frame.
[[nodiscard]] UtcOffset utc_offset_of_log(std::optional<double> first_frame_s) noexcept;

// The time of the first frame of the candump log at `path`, if it can be read ("-" is not peeked at).
[[nodiscard]] std::optional<double> first_frame_time_s(const std::filesystem::path& path);

class GpxWriter {
 public:
  GpxWriter(std::ostream& out, std::string_view track_name, UtcOffset utc_minus_t_s);  // writes the head
  void write(const TrajectoryPoint& point);
  // Closes the open <trkseg>: the next point starts a new one (a gap: the solution had no position).
  void break_segment();
  void finish();  // closes the document; further calls do nothing
  [[nodiscard]] std::uint64_t points() const noexcept { return points_; }
  [[nodiscard]] std::uint64_t segments() const noexcept { return segments_; }

 private:
  std::ostream& out_;
  UtcOffset utc_minus_t_s_;
  std::uint64_t points_ = 0;
  std::uint64_t segments_ = 0;
  bool in_segment_ = false;  // a <trkseg> element is open in the output
  bool finished_ = false;
};

class GeoJsonWriter {
 public:
  GeoJsonWriter(std::ostream& out, std::string_view track_name, UtcOffset utc_minus_t_s);
  void write(const TrajectoryPoint& point, NavMode mode);
  // The next point starts a new Feature that does not connect to the previous one.
  void break_segment();
  void finish();
  [[nodiscard]] std::uint64_t points() const noexcept { return points_; }
  [[nodiscard]] std::uint64_t features() const noexcept { return features_; }

 private:
  void open_feature(std::string_view geometry_type, const TrajectoryPoint& first);
  void close_feature();
  void write_position(const TrajectoryPoint& point);

  std::ostream& out_;
  std::string name_json_;  // the track name as a JSON string literal
  UtcOffset utc_minus_t_s_;
  // A run's first point waits until its second arrives, so that a lone point becomes a Point Feature
  // instead of an invalid one-position LineString. A pending point that began a run at a mode change
  // is already the last position of the previous Feature (`pending_connected_`).
  std::optional<TrajectoryPoint> pending_;
  NavMode pending_mode_ = NavMode::kInitialising;
  bool pending_connected_ = false;
  bool feature_open_ = false;
  NavMode mode_ = NavMode::kInitialising;  // of the open Feature
  double t_start_s_ = 0.0;
  double t_end_s_ = 0.0;
  std::uint64_t run_points_ = 0;
  std::uint64_t points_ = 0;
  std::uint64_t features_ = 0;
  bool finished_ = false;
};

// ---------------------------------------------------------------------------------------------------------
// Reading Groves-layout CSV files: with the header row above (truth.csv) or without (the Groves profiles).
// Each row must have exactly the ten fields, every one a finite number (spaces around fields are
// allowed, line ends LF or CRLF, blank lines are skipped), latitude within [-90, 90], longitude within
// [-180, 180], and times strictly increasing.

struct TrajectoryReadError {
  std::uint64_t line = 0;  // 1-based; 0 if the file could not be read at all
  std::size_t column = 0;  // 1-based field number; 0 if the whole line is at fault
  std::string message;
  // "file:line: message" (with "field N (name): " when a field is at fault).
  [[nodiscard]] std::string to_string(std::string_view file) const;
};

enum class TrajectoryRead : std::uint8_t { kPoint, kEnd, kError };

class TrajectoryCsvReader {
 public:
  explicit TrajectoryCsvReader(std::istream& in) : in_(in) {}
  // After kError or kEnd every further call returns the same.
  [[nodiscard]] TrajectoryRead next(TrajectoryPoint& out);
  [[nodiscard]] const TrajectoryReadError& error() const noexcept { return error_; }
  [[nodiscard]] bool had_header() const noexcept { return had_header_; }
  [[nodiscard]] std::uint64_t line() const noexcept { return line_; }

 private:
  TrajectoryRead fail(std::size_t column, std::string message);

  std::istream& in_;
  std::string text_;
  std::uint64_t line_ = 0;
  std::optional<double> last_t_s_;
  bool had_header_ = false;
  TrajectoryRead state_ = TrajectoryRead::kPoint;
  TrajectoryReadError error_;
};

struct TrajectoryLoad {
  std::vector<TrajectoryPoint> points;
  std::optional<TrajectoryReadError> error;
  [[nodiscard]] bool ok() const noexcept { return !error.has_value(); }
};

// Reads a whole file; an unreadable file is an error at line 0.
[[nodiscard]] TrajectoryLoad load_trajectory_csv(const std::filesystem::path& path);
[[nodiscard]] TrajectoryLoad read_trajectory_csv(std::istream& in);

}  // namespace navgw::gw
