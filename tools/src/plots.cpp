#include "navgw/tools/plots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/tools/text_escape.hpp"

namespace navgw::gw {
namespace {

constexpr std::string_view kFont = "DejaVu Sans, Arial, Helvetica, sans-serif";
constexpr std::string_view kTruthColour = "#222222";
constexpr std::string_view kSolutionColour = "#1f5fd6";
constexpr std::string_view kGridColour = "#dddddd";
constexpr std::string_view kAxisColour = "#444444";
constexpr std::string_view kStartColour = "#2ca02c";
constexpr std::string_view kEndColour = "#d62728";

using Buffer = fmt::memory_buffer;

template <typename... Args>
void put(Buffer& b, fmt::format_string<Args...> format, Args&&... args) {
  fmt::format_to(std::back_inserter(b), format, std::forward<Args>(args)...);
}

void begin_svg(Buffer& b, int width, int height, std::string_view title) {
  put(b,
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{0}\" height=\"{1}\" "
      "viewBox=\"0 0 {0} {1}\" font-family=\"{2}\" font-size=\"13\">\n"
      "<title>{3}</title>\n"
      "<rect x=\"0\" y=\"0\" width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n"
      "<text id=\"title\" x=\"{4}\" y=\"28\" text-anchor=\"middle\" font-size=\"17\" "
      "font-weight=\"bold\">{3}</text>\n",
      width, height, kFont, xml_text(title), width / 2);
}

void end_svg(Buffer& b, std::ostream& out) {
  put(b, "</svg>\n");
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

// Decimals that print every multiple of `step` distinctly (step from nice_step()).
int decimals_for(double step) noexcept {
  return std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 9);
}

std::string tick_label(double value, double step) {
  const double v = std::abs(value) < step * 1e-6 ? 0.0 : value;  // no "-0"
  return fmt::format("{:.{}f}", v, decimals_for(step));
}

// A plot rectangle in pixels and the data window it shows.
struct Axes {
  double left = 0, top = 0, width = 0, height = 0;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  [[nodiscard]] double px(double x) const noexcept { return left + (x - x_min) / (x_max - x_min) * width; }
  [[nodiscard]] double py(double y) const noexcept { return top + (y_max - y) / (y_max - y_min) * height; }
};

void polyline(Buffer& b, const Axes& a, std::string_view id, std::string_view colour, double stroke_width,
              std::span<const double> xs, std::span<const double> ys, std::string_view clip) {
  put(b,
      "<polyline id=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\" "
      "clip-path=\"url(#{})\" points=\"",
      id, colour, stroke_width, clip);
  for (std::size_t i = 0; i < xs.size(); ++i)
    put(b, "{}{:.2f},{:.2f}", i == 0 ? "" : " ", a.px(xs[i]), a.py(ys[i]));
  put(b, "\"/>\n");
}

void clip_rect(Buffer& b, const Axes& a, std::string_view id) {
  put(b,
      "<clipPath id=\"{}\"><rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\"/></clipPath>\n",
      id, a.left, a.top, a.width, a.height);
}

// Grid lines and tick labels on the left (y) and, if `x_labels`, bottom (x) edges.
void grid(Buffer& b, const Axes& a, double x_step, double y_step, bool x_labels, std::string_view id) {
  put(b, "<g id=\"{}\" stroke=\"{}\" stroke-width=\"1\">\n", id, kGridColour);
  for (double x = std::ceil(a.x_min / x_step) * x_step; x <= a.x_max + 1e-9 * x_step; x += x_step)
    put(b, "<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\"/>\n", a.px(x), a.top,
        a.top + a.height);
  for (double y = std::ceil(a.y_min / y_step) * y_step; y <= a.y_max + 1e-9 * y_step; y += y_step)
    put(b, "<line x1=\"{1:.2f}\" y1=\"{0:.2f}\" x2=\"{2:.2f}\" y2=\"{0:.2f}\"/>\n", a.py(y), a.left,
        a.left + a.width);
  put(b, "</g>\n<g class=\"ticks\" fill=\"{}\" font-size=\"12\">\n", kAxisColour);
  if (x_labels) {
    for (double x = std::ceil(a.x_min / x_step) * x_step; x <= a.x_max + 1e-9 * x_step; x += x_step)
      put(b, "<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\">{}</text>\n", a.px(x),
          a.top + a.height + 17, tick_label(x, x_step));
  }
  for (double y = std::ceil(a.y_min / y_step) * y_step; y <= a.y_max + 1e-9 * y_step; y += y_step)
    put(b, "<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"end\">{}</text>\n", a.left - 6, a.py(y) + 4,
        tick_label(y, y_step));
  put(b,
      "</g>\n<rect class=\"frame\" x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" "
      "fill=\"none\" "
      "stroke=\"{}\" stroke-width=\"1\"/>\n",
      a.left, a.top, a.width, a.height, kAxisColour);
}

void y_label(Buffer& b, double x, double y, std::string_view text) {
  put(b,
      "<text class=\"axis-label\" x=\"{0:.2f}\" y=\"{1:.2f}\" text-anchor=\"middle\" "
      "transform=\"rotate(-90 {0:.2f} {1:.2f})\">{2}</text>\n",
      x, y, xml_text(text));
}

void start_marker(Buffer& b, double x, double y, std::string_view track) {
  put(b,
      "<circle class=\"start\" data-track=\"{}\" cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"6\" fill=\"{}\" "
      "stroke=\"black\" stroke-width=\"1\"/>\n",
      track, x, y, kStartColour);
}

void end_marker(Buffer& b, double x, double y, std::string_view track) {
  put(b,
      "<rect class=\"end\" data-track=\"{}\" x=\"{:.2f}\" y=\"{:.2f}\" width=\"11\" height=\"11\" "
      "fill=\"{}\" "
      "stroke=\"black\" stroke-width=\"1\"/>\n",
      track, x - 5.5, y - 5.5, kEndColour);
}

// A track in local east/north metres relative to `origin`, thinned to max_points.
struct PlanTrack {
  std::vector<double> east_m;
  std::vector<double> north_m;
};

PlanTrack plan_track(std::span<const TrajectoryPoint> points, const nav::Geodetic& origin,
                     std::size_t max_points) {
  TrackDecimator decimator(max_points);
  for (const TrajectoryPoint& p : points)
    decimator.add(p);
  PlanTrack t;
  for (const TrajectoryPoint& p : decimator.points()) {
    const nav::Vec3 ned = nav::ned_from_geodetic({p.lat_rad, p.lon_rad, p.h_m}, origin);
    t.east_m.push_back(ned.y());
    t.north_m.push_back(ned.x());
  }
  return t;
}

std::string degrees_text(double angle_rad, char positive, char negative) {
  const double deg = angle_rad * nav::kRadToDeg;
  return fmt::format("{:.7f}\u00B0{}", std::abs(deg), deg >= 0.0 ? positive : negative);
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------

TrackDecimator::TrackDecimator(std::size_t max_points) : capacity_(max_points) {
  if (max_points < 2) throw std::invalid_argument("TrackDecimator: max_points must be at least 2");
  kept_.reserve(capacity_ + 1);
}

void TrackDecimator::add(const TrajectoryPoint& point) {
  if (seen_ % stride_ == 0) {
    kept_.push_back(point);
    if (kept_.size() > capacity_) {
      // Keep the points whose index is a multiple of the doubled stride: kept_[0], kept_[2], ...
      std::size_t out = 0;
      for (std::size_t i = 0; i < kept_.size(); i += 2)
        kept_[out++] = kept_[i];
      kept_.resize(out);
      stride_ *= 2;
    }
  }
  last_ = point;
  ++seen_;
}

std::vector<TrajectoryPoint> TrackDecimator::points() const {
  std::vector<TrajectoryPoint> out = kept_;
  if (seen_ > 0 && (seen_ - 1) % stride_ != 0) {
    // The track must end where it ends: with the buffer full, the last point takes the last kept place.
    if (out.size() == capacity_) out.pop_back();
    out.push_back(last_);
  }
  return out;
}

std::vector<std::size_t> minmax_decimate(std::span<const double> values, std::size_t max_points) {
  std::vector<std::size_t> out;
  const std::size_t n = values.size();
  const auto keep = [&](std::size_t i) {
    if (!std::isnan(values[i]) && (out.empty() || out.back() != i)) out.push_back(i);
  };
  if (n <= std::max<std::size_t>(max_points, 4)) {
    for (std::size_t i = 0; i < n; ++i)
      keep(i);
    return out;
  }
  const std::size_t buckets = std::max<std::size_t>(max_points, 4) / 2 - 1;
  const std::size_t interior = n - 2;
  keep(0);
  for (std::size_t k = 0; k < buckets; ++k) {
    const std::size_t begin = 1 + k * interior / buckets;
    const std::size_t end = 1 + (k + 1) * interior / buckets;
    std::size_t lo = end;
    std::size_t hi = end;
    for (std::size_t i = begin; i < end; ++i) {
      if (std::isnan(values[i])) continue;
      if (lo == end || values[i] < values[lo]) lo = i;
      if (hi == end || values[i] > values[hi]) hi = i;
    }
    if (lo == end) continue;
    keep(std::min(lo, hi));
    keep(std::max(lo, hi));
  }
  keep(n - 1);
  return out;
}

double nice_step(double range, double target) noexcept {
  if (!(range > 0.0) || !std::isfinite(range)) return 1.0;
  const double raw = range / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / magnitude;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * magnitude;
}

// ---------------------------------------------------------------------------------------------------------
// Map

void write_map_svg(std::ostream& out, std::span<const TrajectoryPoint> solution,
                   std::span<const TrajectoryPoint> truth, std::string_view title, std::size_t max_points) {
  constexpr int kWidth = 900;
  constexpr int kHeight = 930;
  constexpr double kPlot = 760.0;  // square plot area: equal scales on both axes
  Buffer b;
  begin_svg(b, kWidth, kHeight, title);

  const TrajectoryPoint* first = !truth.empty()      ? &truth.front()
                                 : !solution.empty() ? &solution.front()
                                                     : nullptr;
  const nav::Geodetic origin =
      first ? nav::Geodetic{first->lat_rad, first->lon_rad, first->h_m} : nav::Geodetic{};
  const PlanTrack truth_track = plan_track(truth, origin, max_points);
  const PlanTrack solution_track = plan_track(solution, origin, max_points);

  // The data window: both tracks, padded by 6 %, the shorter side widened to the longer (equal scales).
  double e_lo = 0, e_hi = 0, n_lo = 0, n_hi = 0;
  for (const PlanTrack* t : {&truth_track, &solution_track}) {
    for (std::size_t i = 0; i < t->east_m.size(); ++i) {
      e_lo = std::min(e_lo, t->east_m[i]);
      e_hi = std::max(e_hi, t->east_m[i]);
      n_lo = std::min(n_lo, t->north_m[i]);
      n_hi = std::max(n_hi, t->north_m[i]);
    }
  }
  const double extent = std::max({e_hi - e_lo, n_hi - n_lo, 10.0}) * 1.12;  // at least 10 m across
  Axes a;
  a.left = 95;
  a.top = 50;
  a.width = kPlot;
  a.height = kPlot;
  a.x_min = 0.5 * (e_lo + e_hi) - 0.5 * extent;
  a.x_max = a.x_min + extent;
  a.y_min = 0.5 * (n_lo + n_hi) - 0.5 * extent;
  a.y_max = a.y_min + extent;

  const double step = nice_step(extent, 8.0);
  grid(b, a, step, step, true, "grid");
  put(b, "<text class=\"axis-label\" x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\">east [m]</text>\n",
      a.left + a.width / 2, a.top + a.height + 40);
  y_label(b, a.left - 62, a.top + a.height / 2, "north [m]");
  clip_rect(b, a, "map-area");

  if (!truth_track.east_m.empty())
    polyline(b, a, "truth", kTruthColour, 3.0, truth_track.east_m, truth_track.north_m, "map-area");
  if (!solution_track.east_m.empty())
    polyline(b, a, "solution", kSolutionColour, 1.6, solution_track.east_m, solution_track.north_m,
             "map-area");
  put(b, "<g id=\"markers\">\n");
  for (const auto& [track, name] :
       {std::pair{&truth_track, "truth"}, std::pair{&solution_track, "solution"}}) {
    if (track->east_m.empty()) continue;
    start_marker(b, a.px(track->east_m.front()), a.py(track->north_m.front()), name);
    end_marker(b, a.px(track->east_m.back()), a.py(track->north_m.back()), name);
  }
  put(b, "</g>\n");

  // Scale bar, bottom right: a nice length near a fifth of the window.
  const double bar_m = nice_step(extent, 5.0);
  const double bar_px = bar_m / extent * a.width;
  const double bar_x = a.left + a.width - 20 - bar_px;
  const double bar_y = a.top + a.height - 22;
  put(b,
      "<g id=\"scale-bar\">\n<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"34\" fill=\"white\" "
      "fill-opacity=\"0.85\"/>\n",
      bar_x - 10, bar_y - 24, bar_px + 20);
  put(b, "<path d=\"M{0:.2f},{1:.2f} v6 h{2:.2f} v-6\" fill=\"none\" stroke=\"black\" stroke-width=\"2\"/>\n",
      bar_x, bar_y, bar_px);
  put(b, "<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\">{} m</text>\n</g>\n", bar_x + bar_px / 2,
      bar_y - 6, tick_label(bar_m, bar_m));

  // Legend, top left.
  const double lx = a.left + 14;
  const double ly = a.top + 14;
  const int rows = (truth.empty() ? 0 : 1) + (solution.empty() ? 0 : 1) + 2;
  put(b,
      "<g id=\"legend\">\n<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"190\" height=\"{}\" fill=\"white\" "
      "fill-opacity=\"0.9\" stroke=\"{}\"/>\n",
      lx, ly, 12 + 22 * rows, kAxisColour);
  double row_y = ly + 22;
  const auto legend_line = [&](std::string_view colour, double width, std::string_view text) {
    put(b,
        "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"{}\" stroke-width=\"{}\"/>\n",
        lx + 10, row_y - 4, lx + 42, row_y - 4, colour, width);
    put(b, "<text x=\"{:.2f}\" y=\"{:.2f}\">{}</text>\n", lx + 52, row_y, text);
    row_y += 22;
  };
  if (!truth.empty()) legend_line(kTruthColour, 3.0, "truth");
  if (!solution.empty()) legend_line(kSolutionColour, 1.6, "navgw solution");
  start_marker(b, lx + 26, row_y - 4, "legend");
  put(b, "<text x=\"{:.2f}\" y=\"{:.2f}\">start</text>\n", lx + 52, row_y);
  row_y += 22;
  end_marker(b, lx + 26, row_y - 4, "legend");
  put(b, "<text x=\"{:.2f}\" y=\"{:.2f}\">end</text>\n</g>\n", lx + 52, row_y);

  put(b,
      "<text id=\"origin\" x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"12\" fill=\"{}\">origin {} {}, h {:.1f} m "
      "(first {} point); grid {} m</text>\n",
      a.left, a.top + a.height + 68, kAxisColour, degrees_text(origin.lat_rad, 'N', 'S'),
      degrees_text(origin.lon_rad, 'E', 'W'), origin.h_m, truth.empty() ? "solution" : "truth",
      tick_label(step, step));
  end_svg(b, out);
}

// ---------------------------------------------------------------------------------------------------------
// Errors against time

void write_error_svg(std::ostream& out, std::span<const ErrorSample> errors, std::string_view title,
                     std::size_t max_points) {
  constexpr int kWidth = 1000;
  constexpr double kPanelHeight = 200.0;
  constexpr double kPanelGap = 46.0;
  constexpr double kTop = 62.0;
  const int height = static_cast<int>(kTop + 3 * kPanelHeight + 2 * kPanelGap + 70);
  Buffer b;
  begin_svg(b, kWidth, height, title);

  const double t0 = errors.empty() ? 0.0 : errors.front().t_s;
  const double t1 = errors.empty() ? 1.0 : errors.back().t_s;
  const double t_span = t1 > t0 ? t1 - t0 : 1.0;
  std::vector<double> t(errors.size());
  std::transform(errors.begin(), errors.end(), t.begin(), [t0](const ErrorSample& e) { return e.t_s - t0; });

  struct Panel {
    std::string_view id;
    std::string_view label;
    std::string_view unit;
    double ErrorSample::*member;
    bool non_negative;
  };
  const std::array<Panel, 3> panels{
      {{"horizontal", "horizontal error", "m", &ErrorSample::horizontal_m, true},
       {"vertical", "vertical error (up +)", "m", &ErrorSample::vertical_m, false},
       {"heading", "heading error", "deg", &ErrorSample::heading_deg, false}}};
  const double x_step = nice_step(t_span, 10.0);
  std::vector<double> values(errors.size());
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const Panel& panel = panels[p];
    std::transform(errors.begin(), errors.end(), values.begin(),
                   [&](const ErrorSample& e) { return e.*panel.member; });
    const ErrorStatistics stats = error_statistics(values);
    double lo = 0.0;  // zero is always in view
    double hi = 0.0;
    for (double v : values) {
      if (std::isnan(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (hi - lo <= 0.0) hi = lo + 1.0;
    const double y_step = nice_step(hi - lo, 5.0);
    Axes a;
    a.left = 90;
    a.top = kTop + static_cast<double>(p) * (kPanelHeight + kPanelGap);
    a.width = kWidth - a.left - 30;
    a.height = kPanelHeight;
    a.x_min = 0.0;
    a.x_max = t_span;
    a.y_min = panel.non_negative ? 0.0 : std::floor(lo / y_step) * y_step;
    a.y_max = std::ceil(hi / y_step) * y_step;
    if (a.y_max <= a.y_min) a.y_max = a.y_min + y_step;

    put(b, "<g id=\"panel-{}\">\n", panel.id);
    grid(b, a, x_step, y_step, p + 1 == panels.size(), fmt::format("grid-{}", panel.id));
    if (a.y_min < 0.0 && a.y_max > 0.0)
      put(b,
          "<line class=\"zero\" x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"{}\" "
          "stroke-width=\"1\"/>\n",
          a.left, a.py(0.0), a.left + a.width, a.py(0.0), kAxisColour);
    const std::string heading = stats.count == 0
                                    ? fmt::format("{} [{}]: no data", panel.label, panel.unit)
                                    : fmt::format("{} [{}]: RMS {:.3f}, p95 {:.3f}, max {:.3f}", panel.label,
                                                  panel.unit, stats.rms, stats.p95_abs, stats.max_abs);
    put(b, "<text class=\"panel-title\" x=\"{:.2f}\" y=\"{:.2f}\" font-weight=\"bold\">{}</text>\n", a.left,
        a.top - 8, xml_text(heading));
    y_label(b, a.left - 58, a.top + a.height / 2, fmt::format("{} [{}]", panel.id, panel.unit));
    const std::string clip = fmt::format("clip-{}", panel.id);
    clip_rect(b, a, clip);

    // One polyline per run of defined values, each thinned keeping its bucket minima and maxima.
    std::size_t run = 0;
    std::size_t part = 0;
    while (run < values.size()) {
      while (run < values.size() && std::isnan(values[run]))
        ++run;
      std::size_t end = run;
      while (end < values.size() && !std::isnan(values[end]))
        ++end;
      if (end > run) {
        const auto span = std::span<const double>(values).subspan(run, end - run);
        std::vector<double> xs;
        std::vector<double> ys;
        for (std::size_t i : minmax_decimate(span, max_points)) {
          xs.push_back(t[run + i]);
          ys.push_back(span[i]);
        }
        polyline(b, a, fmt::format("{}-error-{}", panel.id, part++), kSolutionColour, 1.3, xs, ys, clip);
      }
      run = end;
    }
    put(b, "</g>\n");
  }
  const double bottom = kTop + 3 * kPanelHeight + 2 * kPanelGap;
  put(b,
      "<text class=\"axis-label\" x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\">time since {:.3f} s "
      "[s]</text>\n",
      90 + (kWidth - 120) / 2.0, bottom + 44, t0);
  end_svg(b, out);
}

}  // namespace navgw::gw
