// Plots as self-contained SVG 1.1 (written here, no plotting tools needed; any browser shows them):
//   map     the solution track and the truth track in local east/north metres around the first truth
//           point (or the first solution point without a truth), equal axis scales, grid, scale bar,
//           start (circle) and end (square) markers and a legend;
//   errors  horizontal, vertical and heading error against time in three stacked panels sharing the time
//           axis, each with its RMS, p95 and max in the panel title.
// Long tracks are thinned deterministically to at most `max_points` per polyline: tracks by a streaming
// stride decimation (TrackDecimator), error curves by keeping each bucket's minimum and maximum so that
// peaks survive.
#pragma once

#include <cstddef>
#include <cstdint>
#include <ostream>
#include <span>
#include <string_view>
#include <vector>

#include "navgw/tools/trajectory_io.hpp"
#include "navgw/tools/truth_compare.hpp"

namespace navgw::gw {

inline constexpr std::size_t kMaxPlotPoints = 5000;

// Keeps every stride-th point of a stream, doubling the stride (and dropping every other kept point)
// whenever more than `max_points` would be kept, and the last point (in place of the last kept one if
// the buffer is full): at most `max_points` points, the first and last among them, evenly spaced but
// for the final gap, in constant memory, the same points for the same input.
class TrackDecimator {
 public:
  explicit TrackDecimator(std::size_t max_points = kMaxPlotPoints);  // throws std::invalid_argument if < 2
  void add(const TrajectoryPoint& point);
  [[nodiscard]] std::vector<TrajectoryPoint> points() const;
  [[nodiscard]] std::uint64_t seen() const noexcept { return seen_; }
  [[nodiscard]] std::uint64_t stride() const noexcept { return stride_; }

 private:
  std::size_t capacity_;  // max_points
  std::uint64_t stride_ = 1;
  std::uint64_t seen_ = 0;
  std::vector<TrajectoryPoint> kept_;
  TrajectoryPoint last_{};
};

// Indices of `values` to draw so that no more than max_points (>= 4) remain: the first and last index
// and, in each of max_points / 2 - 1 equal-count buckets, the minimum and the maximum, in index order.
// NaN values are never selected. All indices if there are few enough values.
[[nodiscard]] std::vector<std::size_t> minmax_decimate(std::span<const double> values,
                                                       std::size_t max_points);

// A "nice" step for about `target` intervals over `range`: 1, 2 or 5 times a power of ten.
[[nodiscard]] double nice_step(double range, double target) noexcept;

void write_map_svg(std::ostream& out, std::span<const TrajectoryPoint> solution,
                   std::span<const TrajectoryPoint> truth, std::string_view title,
                   std::size_t max_points = kMaxPlotPoints);

void write_error_svg(std::ostream& out, std::span<const ErrorSample> errors, std::string_view title,
                     std::size_t max_points = kMaxPlotPoints);

}  // namespace navgw::gw
