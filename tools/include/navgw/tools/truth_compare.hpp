// Comparison of a solution stream with a reference trajectory ("truth"), both on the same time base.
//
// The truth is interpolated linearly in time at each solution time; latitude, longitude, height and
// velocity component-wise, the Euler angles along the shorter way round (angles unwrapped across ±180°).
// Errors are solution minus truth:
//   horizontal  |(north, east)| of the solution in the local NED frame at the interpolated truth position
//               (nav::ned_from_geodetic, WGS84), metres;
//   vertical    solution height minus truth height (positive: solution above), metres;
//   heading     solution heading minus truth yaw, wrapped to [-180, 180) degrees.
// Only solutions with a position (has_position()) inside the truth's time span [first, last] are
// compared; the others are counted. Vertical and heading errors are taken only from solutions whose
// kAltitudeValid / kHeadingValid bits are set (NaN otherwise).
// Distances are horizontal path lengths (the sum of the horizontal NED steps between consecutive
// points): the truth's between the first and the last compared solution time, and the compared
// solutions' own.
//
// Scoring from a start (the accuracy protocol of docs/accuracy.md: calibrate on GNSS, then score the
// unaided part): with a score start `from_s` seconds after the truth's first point, over the compared
// solutions at or after it,
//   final error / distance  the last compared solution's horizontal error over the truth's path length
//                           from the score start to that solution's time;
//   heading while moving    the largest |heading error| of the solutions where the truth moves (its
//                           horizontal speed >= kAtRestSpeed_mps);
//   step at rest            the largest horizontal distance between two consecutive compared solutions
//                           (in the order given) at both of whose times the truth is at rest (horizontal
//                           speed < kAtRestSpeed_mps): a solution at standstill should not move.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "navgw/fusion/solution.hpp"
#include "navgw/tools/trajectory_io.hpp"

namespace navgw::gw {

// The reference at `t_s` between two points a.t_s <= t_s <= b.t_s, interpolated as described above;
// longitude, roll and yaw in [-pi, pi).
[[nodiscard]] TrajectoryPoint interpolate(const TrajectoryPoint& a, const TrajectoryPoint& b,
                                          double t_s) noexcept;

// Horizontal distance in metres between two positions: |(north, east)| of `b` in the NED frame at `a`.
[[nodiscard]] double horizontal_distance_m(const TrajectoryPoint& a, const TrajectoryPoint& b) noexcept;

inline constexpr double kAtRestSpeed_mps = 0.05;

struct ErrorSample {
  double t_s = 0.0;
  double north_m = 0.0;  // solution minus truth in NED at the truth position
  double east_m = 0.0;
  double horizontal_m = 0.0;     // hypot(north, east)
  double vertical_m = 0.0;       // NaN if the solution's altitude is not valid
  double heading_deg = 0.0;      // NaN if the solution's heading is not valid
  double truth_speed_mps = 0.0;  // the truth's horizontal speed
  double step_m = 0.0;           // horizontal distance from the previous compared solution; NaN: the first
};

// The scored part of a comparison (see the file comment). NaN where no solution qualifies.
struct ScoreReport {
  double from_s = 0.0;         // the score start, seconds after the truth's first point
  double start_t_s = 0.0;      // the same on the time base of the truth and the solutions
  std::uint64_t compared = 0;  // compared solutions at or after the start
  double last_t_s = 0.0;       // the last one's time (before the log's end if the position went invalid)
  double distance_m = 0.0;     // truth path length from the start to the last of them
  double final_horizontal_m = 0.0;
  double final_horizontal_percent = 0.0;  // of distance_m
  double max_heading_moving_deg = 0.0;
  std::uint64_t rest_steps = 0;     // consecutive pairs at rest
  double max_step_at_rest_m = 0.0;  // 0 without such a pair
};

// Statistics of one error quantity over the samples where it is defined. Percentiles interpolate
// linearly between order statistics (the "type 7" estimator of Hyndman and Fan (1996), as numpy's
// default); p50/p95/max are of |error|, `mean` and `last` keep the sign.
struct ErrorStatistics {
  std::size_t count = 0;
  double rms = 0.0;
  double mean = 0.0;
  double max_abs = 0.0;
  double p50_abs = 0.0;
  double p95_abs = 0.0;
  double last = 0.0;  // the last sample's error ("final" in summary.json)
};

// Statistics of `values` (NaN entries skipped); all fields 0 (count 0) if none is defined.
[[nodiscard]] ErrorStatistics error_statistics(std::span<const double> values);

struct TruthComparisonReport {
  std::uint64_t solutions = 0;  // every solution given to add()
  std::uint64_t compared = 0;
  std::uint64_t without_position = 0;  // !has_position()
  std::uint64_t before_truth = 0;      // earlier than the first truth point
  std::uint64_t after_truth = 0;       // later than the last truth point
  double t_first_s = 0.0;              // first and last compared solution times
  double t_last_s = 0.0;
  ErrorStatistics horizontal_m;
  ErrorStatistics vertical_m;
  ErrorStatistics heading_deg;
  double truth_distance_m = 0.0;     // truth path length over [t_first_s, t_last_s]
  double solution_distance_m = 0.0;  // path length of the compared solution positions
  double odometer_distance_m = 0.0;  // Solution::distance_m of the last compared minus the first's
  // Final horizontal error as a percentage of truth_distance_m; NaN if that distance is 0.
  double final_horizontal_percent = 0.0;
  std::optional<ScoreReport> score;  // with a score start
};

// One line for people: "against truth (N solutions): horizontal error rms .. m, max .. m, final .. m =
// .. % of .. m; vertical rms .. m; heading rms .. deg"; with a score, a second line "scored from .. s
// (N solutions): final .. m = .. % of .. m; max heading error while moving .. deg; largest position step
// at rest .. m".
[[nodiscard]] std::string describe(const TruthComparisonReport& report);

class TruthComparison {
 public:
  // Throws std::invalid_argument unless the truth has at least two points with strictly increasing
  // times (what load_trajectory_csv() guarantees for a file of two rows or more), or for a score start
  // that is negative or not finite.
  explicit TruthComparison(std::vector<TrajectoryPoint> truth,
                           std::optional<double> score_from_s = std::nullopt);

  // Solutions may come in any time order; the solution path length follows the order given.
  void add(const Solution& solution);

  [[nodiscard]] const std::vector<TrajectoryPoint>& truth() const noexcept { return truth_; }
  // Precondition: truth().front().t_s <= t_s <= truth().back().t_s.
  [[nodiscard]] TrajectoryPoint truth_at(double t_s) const noexcept;
  // Truth path length from its first point to t_s (clamped to the span).
  [[nodiscard]] double truth_distance_to(double t_s) const noexcept;

  [[nodiscard]] const std::vector<ErrorSample>& samples() const noexcept { return samples_; }
  [[nodiscard]] TruthComparisonReport report() const;

 private:
  [[nodiscard]] ScoreReport score(double from_s) const;
  [[nodiscard]] std::size_t segment_for(double t_s) const noexcept;  // i with truth_[i].t_s <= t_s <= [i+1]

  std::vector<TrajectoryPoint> truth_;
  std::vector<double> cumulative_m_;  // truth path length from the first point to each point
  std::vector<ErrorSample> samples_;
  std::optional<double> score_from_s_;
  TruthComparisonReport counts_;
  bool have_compared_ = false;
  TrajectoryPoint last_compared_{};
  double first_odometer_m_ = 0.0;
  double last_odometer_m_ = 0.0;
};

}  // namespace navgw::gw
