#include "navgw/tools/truth_compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::gw {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nav::Geodetic geodetic(const TrajectoryPoint& p) noexcept {
  return {p.lat_rad, p.lon_rad, p.h_m};
}

// a + f (b - a) the shorter way round the circle.
double lerp_angle(double a_rad, double b_rad, double f) noexcept {
  return a_rad + f * nav::wrap_pi(b_rad - a_rad);
}

// Type-7 quantile of sorted values (Hyndman and Fan (1996)): h = (n - 1) p, linear between neighbours.
double quantile_sorted(const std::vector<double>& sorted, double p) noexcept {
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}

}  // namespace

TrajectoryPoint interpolate(const TrajectoryPoint& a, const TrajectoryPoint& b, double t_s) noexcept {
  const double dt = b.t_s - a.t_s;
  const double f = dt > 0.0 ? (t_s - a.t_s) / dt : 0.0;
  const auto lerp = [f](double x, double y) { return x + f * (y - x); };
  TrajectoryPoint p;
  p.t_s = t_s;
  p.lat_rad = lerp(a.lat_rad, b.lat_rad);
  p.lon_rad = nav::wrap_pi(lerp_angle(a.lon_rad, b.lon_rad, f));
  p.h_m = lerp(a.h_m, b.h_m);
  p.vn_mps = lerp(a.vn_mps, b.vn_mps);
  p.ve_mps = lerp(a.ve_mps, b.ve_mps);
  p.vd_mps = lerp(a.vd_mps, b.vd_mps);
  p.roll_rad = nav::wrap_pi(lerp_angle(a.roll_rad, b.roll_rad, f));
  p.pitch_rad = lerp(a.pitch_rad, b.pitch_rad);
  p.yaw_rad = nav::wrap_pi(lerp_angle(a.yaw_rad, b.yaw_rad, f));
  return p;
}

double horizontal_distance_m(const TrajectoryPoint& a, const TrajectoryPoint& b) noexcept {
  const nav::Vec3 ned = nav::ned_from_geodetic(geodetic(b), geodetic(a));
  return std::hypot(ned.x(), ned.y());
}

ErrorStatistics error_statistics(std::span<const double> values) {
  std::vector<double> abs_values;
  abs_values.reserve(values.size());
  ErrorStatistics s;
  double sum = 0.0;
  double sum_sq = 0.0;
  for (double v : values) {
    if (std::isnan(v)) continue;
    abs_values.push_back(std::abs(v));
    sum += v;
    sum_sq += v * v;
    s.last = v;
  }
  s.count = abs_values.size();
  if (s.count == 0) return s;
  const auto n = static_cast<double>(s.count);
  s.mean = sum / n;
  s.rms = std::sqrt(sum_sq / n);
  std::sort(abs_values.begin(), abs_values.end());
  s.max_abs = abs_values.back();
  s.p50_abs = quantile_sorted(abs_values, 0.50);
  s.p95_abs = quantile_sorted(abs_values, 0.95);
  return s;
}

TruthComparison::TruthComparison(std::vector<TrajectoryPoint> truth, std::optional<double> score_from_s)
    : truth_(std::move(truth)), score_from_s_(score_from_s) {
  if (truth_.size() < 2) throw std::invalid_argument("truth trajectory: at least two points are needed");
  if (score_from_s_ && !(*score_from_s_ >= 0.0 && std::isfinite(*score_from_s_)))
    throw std::invalid_argument(fmt::format("score start {} s: must be a finite time >= 0", *score_from_s_));
  cumulative_m_.reserve(truth_.size());
  cumulative_m_.push_back(0.0);
  for (std::size_t i = 1; i < truth_.size(); ++i) {
    if (!(truth_[i].t_s > truth_[i - 1].t_s))
      throw std::invalid_argument("truth trajectory: times must increase strictly");
    cumulative_m_.push_back(cumulative_m_.back() + horizontal_distance_m(truth_[i - 1], truth_[i]));
  }
}

std::size_t TruthComparison::segment_for(double t_s) const noexcept {
  const auto it = std::upper_bound(truth_.begin(), truth_.end(), t_s,
                                   [](double t, const TrajectoryPoint& p) { return t < p.t_s; });
  const auto i = static_cast<std::size_t>(it - truth_.begin());
  return std::clamp<std::size_t>(i, 1, truth_.size() - 1) - 1;
}

TrajectoryPoint TruthComparison::truth_at(double t_s) const noexcept {
  const std::size_t i = segment_for(t_s);
  return interpolate(truth_[i], truth_[i + 1], t_s);
}

double TruthComparison::truth_distance_to(double t_s) const noexcept {
  const double t = std::clamp(t_s, truth_.front().t_s, truth_.back().t_s);
  const std::size_t i = segment_for(t);
  // Within a segment the path is the chord, covered at a uniform rate.
  const double f = (t - truth_[i].t_s) / (truth_[i + 1].t_s - truth_[i].t_s);
  return cumulative_m_[i] + f * (cumulative_m_[i + 1] - cumulative_m_[i]);
}

void TruthComparison::add(const Solution& s) {
  ++counts_.solutions;
  if (!has_position(s)) {
    ++counts_.without_position;
    return;
  }
  if (s.t_s < truth_.front().t_s) {
    ++counts_.before_truth;
    return;
  }
  if (s.t_s > truth_.back().t_s) {
    ++counts_.after_truth;
    return;
  }
  const TrajectoryPoint truth = truth_at(s.t_s);
  const TrajectoryPoint sol = to_trajectory_point(s);
  const nav::Vec3 ned = nav::ned_from_geodetic(geodetic(sol), geodetic(truth));
  ErrorSample e;
  e.t_s = s.t_s;
  e.north_m = ned.x();
  e.east_m = ned.y();
  e.horizontal_m = std::hypot(ned.x(), ned.y());
  e.vertical_m = (s.valid & kAltitudeValid) != 0 ? s.h_m - truth.h_m : kNaN;
  e.heading_deg =
      (s.valid & kHeadingValid) != 0 ? nav::wrap_pi(s.heading_rad - truth.yaw_rad) * nav::kRadToDeg : kNaN;
  e.truth_speed_mps = std::hypot(truth.vn_mps, truth.ve_mps);
  e.step_m = have_compared_ ? horizontal_distance_m(last_compared_, sol) : kNaN;
  samples_.push_back(e);

  if (!have_compared_) {
    counts_.t_first_s = s.t_s;
    counts_.t_last_s = s.t_s;
    first_odometer_m_ = s.distance_m;
    have_compared_ = true;
  } else {
    counts_.solution_distance_m += horizontal_distance_m(last_compared_, sol);
    counts_.t_first_s = std::min(counts_.t_first_s, s.t_s);
    counts_.t_last_s = std::max(counts_.t_last_s, s.t_s);
  }
  last_compared_ = sol;
  last_odometer_m_ = s.distance_m;
  ++counts_.compared;
}

TruthComparisonReport TruthComparison::report() const {
  TruthComparisonReport r = counts_;
  std::vector<double> values(samples_.size());
  const auto stats_of = [&](double ErrorSample::*member) {
    std::transform(samples_.begin(), samples_.end(), values.begin(),
                   [member](const ErrorSample& e) { return e.*member; });
    return error_statistics(values);
  };
  r.horizontal_m = stats_of(&ErrorSample::horizontal_m);
  r.vertical_m = stats_of(&ErrorSample::vertical_m);
  r.heading_deg = stats_of(&ErrorSample::heading_deg);
  if (have_compared_) {
    r.truth_distance_m = truth_distance_to(r.t_last_s) - truth_distance_to(r.t_first_s);
    r.odometer_distance_m = last_odometer_m_ - first_odometer_m_;
  }
  r.final_horizontal_percent =
      r.truth_distance_m > 0.0 ? 100.0 * r.horizontal_m.last / r.truth_distance_m : kNaN;
  if (score_from_s_) r.score = score(*score_from_s_);
  return r;
}

ScoreReport TruthComparison::score(double from_s) const {
  ScoreReport r;
  r.from_s = from_s;
  r.start_t_s = truth_.front().t_s + from_s;
  r.last_t_s = kNaN;
  r.final_horizontal_m = kNaN;
  r.final_horizontal_percent = kNaN;
  r.max_heading_moving_deg = kNaN;
  const ErrorSample* last = nullptr;
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const ErrorSample& e = samples_[i];
    if (e.t_s < r.start_t_s) continue;
    ++r.compared;
    last = &e;
    if (e.truth_speed_mps >= kAtRestSpeed_mps && !std::isnan(e.heading_deg))
      r.max_heading_moving_deg = std::fmax(r.max_heading_moving_deg, std::abs(e.heading_deg));
    if (i > 0 && !std::isnan(e.step_m) && e.truth_speed_mps < kAtRestSpeed_mps &&
        samples_[i - 1].truth_speed_mps < kAtRestSpeed_mps) {
      ++r.rest_steps;
      r.max_step_at_rest_m = std::max(r.max_step_at_rest_m, e.step_m);
    }
  }
  if (last == nullptr) return r;
  r.last_t_s = last->t_s;
  r.distance_m = truth_distance_to(last->t_s) - truth_distance_to(r.start_t_s);
  r.final_horizontal_m = last->horizontal_m;
  if (r.distance_m > 0.0) r.final_horizontal_percent = 100.0 * last->horizontal_m / r.distance_m;
  return r;
}

std::string describe(const TruthComparisonReport& r) {
  std::string line = fmt::format(
      "against truth ({} solutions): horizontal error rms {:.2f} m, max {:.2f} m, final {:.2f} m = {:.3f} % "
      "of {:.1f} m; vertical rms {:.2f} m; heading rms {:.3f} deg",
      r.compared, r.horizontal_m.rms, r.horizontal_m.max_abs, r.horizontal_m.last, r.final_horizontal_percent,
      r.truth_distance_m, r.vertical_m.rms, r.heading_deg.rms);
  if (!r.score) return line;
  const ScoreReport& s = *r.score;
  return line +
         fmt::format(
             "\nscored from {} s ({} solutions): final {:.2f} m = {:.3f} % of {:.1f} m; max heading error "
             "while moving {:.3f} deg; largest position step at rest {:.3f} m ({} steps)",
             s.from_s, s.compared, s.final_horizontal_m, s.final_horizontal_percent, s.distance_m,
             s.max_heading_moving_deg, s.max_step_at_rest_m, s.rest_steps);
}

}  // namespace navgw::gw
