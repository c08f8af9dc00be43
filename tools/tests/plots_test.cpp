#include "navgw/tools/plots.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"
#include "xml_reader.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;

const nav::Geodetic kOrigin{48.0 * kDegToRad, 11.0 * kDegToRad, 500.0};

TrajectoryPoint at_ned(double t_s, double north_m, double east_m) {
  const nav::Geodetic g = nav::geodetic_from_ned({north_m, east_m, 0.0}, kOrigin);
  TrajectoryPoint p;
  p.t_s = t_s;
  p.lat_rad = g.lat_rad;
  p.lon_rad = g.lon_rad;
  p.h_m = g.h_m;
  return p;
}

struct Xy {
  double x;
  double y;
};

std::vector<Xy> polyline_points(const test::XmlElement& polyline) {
  std::vector<Xy> out;
  std::istringstream in(polyline.attr("points"));
  std::string pair;
  while (in >> pair) {
    const std::size_t comma = pair.find(',');
    out.push_back({std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1))});
  }
  return out;
}

TEST(TrackDecimator, KeepsFewPointsAsTheyAre) {
  TrackDecimator d(10);
  for (int i = 0; i < 10; ++i)
    d.add(at_ned(i, i, 0));
  const std::vector<TrajectoryPoint> p = d.points();
  ASSERT_EQ(p.size(), 10U);
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(p[static_cast<std::size_t>(i)].t_s, i);
}

TEST(TrackDecimator, ThinsALongTrackToTheBudgetWithAnEvenStrideAndBothEnds) {
  // GIVEN 100001 points and a budget of 5000
  TrackDecimator d(5000);
  for (int i = 0; i <= 100000; ++i) {
    TrajectoryPoint p;
    p.t_s = i;
    d.add(p);
  }
  const std::vector<TrajectoryPoint> p = d.points();
  // THEN at most 5000 remain, the first and last among them, evenly strided in between
  ASSERT_LE(p.size(), 5000U);
  EXPECT_GE(p.size(), 2500U);
  EXPECT_EQ(p.front().t_s, 0.0);
  EXPECT_EQ(p.back().t_s, 100000.0);
  const auto stride = static_cast<double>(d.stride());
  EXPECT_EQ(stride, 32.0);  // 100001 / 32 = 3126 kept; a stride of 16 would need 6251
  for (std::size_t i = 1; i + 1 < p.size(); ++i)
    EXPECT_EQ(p[i].t_s - p[i - 1].t_s, stride);
  // AND the same input gives the same points
  TrackDecimator again(5000);
  for (int i = 0; i <= 100000; ++i) {
    TrajectoryPoint q;
    q.t_s = i;
    again.add(q);
  }
  ASSERT_EQ(again.points().size(), p.size());
  EXPECT_EQ(again.points()[1234].t_s, p[1234].t_s);
}

TEST(TrackDecimator, RejectsABudgetBelowTwo) {
  EXPECT_THROW(TrackDecimator(1), std::invalid_argument);
}

TEST(MinmaxDecimate, KeepsThePeaksAndSkipsNaN) {
  std::vector<double> v(100000, 0.0);
  v[777] = -3.0;
  v[12345] = 7.0;
  v[500] = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::size_t> keep = minmax_decimate(v, 5000);
  ASSERT_LE(keep.size(), 5000U);
  EXPECT_EQ(keep.front(), 0U);
  EXPECT_EQ(keep.back(), v.size() - 1);
  EXPECT_NE(std::find(keep.begin(), keep.end(), 777U), keep.end());
  EXPECT_NE(std::find(keep.begin(), keep.end(), 12345U), keep.end());
  EXPECT_EQ(std::find(keep.begin(), keep.end(), 500U), keep.end());
  EXPECT_TRUE(std::is_sorted(keep.begin(), keep.end()));
  EXPECT_EQ(std::adjacent_find(keep.begin(), keep.end()), keep.end());  // no index twice
  const std::vector<std::size_t> all = minmax_decimate(std::vector<double>{1, 2, 3}, 5000);
  EXPECT_EQ(all, (std::vector<std::size_t>{0, 1, 2}));
}

TEST(NiceStep, PicksOneTwoOrFiveTimesAPowerOfTen) {
  EXPECT_DOUBLE_EQ(nice_step(1000.0, 8.0), 100.0);  // 125 -> 100
  EXPECT_DOUBLE_EQ(nice_step(1000.0, 5.0), 200.0);
  EXPECT_DOUBLE_EQ(nice_step(0.37, 5.0), 0.05);  // 0.074 -> 0.05
  EXPECT_DOUBLE_EQ(nice_step(60.0, 10.0), 5.0);  // 6 -> 5
  EXPECT_DOUBLE_EQ(nice_step(9.0, 1.0), 10.0);
  EXPECT_DOUBLE_EQ(nice_step(0.0, 5.0), 1.0);  // degenerate range
}

TEST(MapSvg, DrawsBothTracksWithEqualScalesMarkersLegendAndScaleBar) {
  // GIVEN an L-shaped truth (200 m east, then 100 m north) and a solution 5 m beside it
  std::vector<TrajectoryPoint> truth;
  std::vector<TrajectoryPoint> solution;
  for (int i = 0; i <= 300; ++i) {
    const double e = std::min(i, 200);
    const double n = std::max(i - 200, 0);
    truth.push_back(at_ned(i, n, e));
    solution.push_back(at_ned(i, n - 5.0, e + 5.0));
  }
  std::ostringstream out;
  write_map_svg(out, solution, truth, "map & <test>");
  // THEN the SVG is well-formed with the expected parts
  const test::XmlElement svg = test::parse_xml(out.str());
  EXPECT_EQ(svg.name, "svg");
  EXPECT_EQ(svg.attr("xmlns"), "http://www.w3.org/2000/svg");
  EXPECT_EQ(svg.find_all("title").at(0)->text, "map & <test>");
  const test::XmlElement* truth_line = svg.find_id("truth");
  const test::XmlElement* solution_line = svg.find_id("solution");
  ASSERT_NE(truth_line, nullptr);
  ASSERT_NE(solution_line, nullptr);
  EXPECT_NE(svg.find_id("legend"), nullptr);
  EXPECT_NE(svg.find_id("scale-bar"), nullptr);
  EXPECT_NE(svg.find_id("grid"), nullptr);
  std::size_t starts = 0;
  std::size_t ends = 0;
  for (const test::XmlElement* c : svg.find_all("circle"))
    starts += c->attr("class") == "start";
  for (const test::XmlElement* r : svg.find_all("rect"))
    ends += r->has("class") && r->attr("class") == "end";
  EXPECT_EQ(starts, 3U);  // truth, solution, legend
  EXPECT_EQ(ends, 3U);

  // AND one metre is the same number of pixels east and north (y grows downwards in SVG)
  const std::vector<Xy> t = polyline_points(*truth_line);
  ASSERT_EQ(t.size(), 301U);
  const double px_per_m_east = (t[200].x - t[0].x) / 200.0;
  const double px_per_m_north = (t[200].y - t[300].y) / 100.0;
  EXPECT_GT(px_per_m_east, 0.0);
  EXPECT_NEAR(px_per_m_east, px_per_m_north, 0.002);
  EXPECT_NEAR(t[0].y, t[200].y, 0.02);  // the first leg is due east
  const std::vector<Xy> s = polyline_points(*solution_line);
  EXPECT_NEAR(s[0].x - t[0].x, 5.0 * px_per_m_east, 0.02);
}

TEST(MapSvg, ThinsLongTracksAndWorksWithoutATruth) {
  std::vector<TrajectoryPoint> solution;
  for (int i = 0; i < 20000; ++i)
    solution.push_back(at_ned(0.01 * i, 0.1 * i, 10.0 * std::sin(0.001 * i)));
  std::ostringstream out;
  write_map_svg(out, solution, {}, "solution only", 1000);
  const test::XmlElement svg = test::parse_xml(out.str());
  EXPECT_EQ(svg.find_id("truth"), nullptr);
  const test::XmlElement* line = svg.find_id("solution");
  ASSERT_NE(line, nullptr);
  EXPECT_LE(polyline_points(*line).size(), 1000U);
  EXPECT_NE(svg.find_id("origin")->text.find("first solution point"), std::string::npos);
}

TEST(ErrorSvg, HasThreePanelsAndBreaksCurvesAtUndefinedValues) {
  std::vector<ErrorSample> errors;
  for (int i = 0; i < 600; ++i) {
    ErrorSample e;
    e.t_s = 1000.0 + 0.1 * i;
    e.horizontal_m = 0.01 * i;
    e.vertical_m = std::sin(0.05 * i);
    e.heading_deg = i >= 200 && i < 300 ? std::numeric_limits<double>::quiet_NaN() : 0.5;
    errors.push_back(e);
  }
  std::ostringstream out;
  write_error_svg(out, errors, "errors");
  const test::XmlElement svg = test::parse_xml(out.str());
  for (const char* id : {"panel-horizontal", "panel-vertical", "panel-heading"})
    EXPECT_NE(svg.find_id(id), nullptr) << id;
  ASSERT_NE(svg.find_id("horizontal-error-0"), nullptr);
  EXPECT_EQ(polyline_points(*svg.find_id("horizontal-error-0")).size(), 600U);
  EXPECT_NE(svg.find_id("vertical-error-0"), nullptr);
  // The heading has a gap of undefined values: two separate curves of 200 and 300 points.
  ASSERT_NE(svg.find_id("heading-error-1"), nullptr);
  EXPECT_EQ(svg.find_id("heading-error-2"), nullptr);
  EXPECT_EQ(polyline_points(*svg.find_id("heading-error-0")).size(), 200U);
  EXPECT_EQ(polyline_points(*svg.find_id("heading-error-1")).size(), 300U);
  // Panel titles carry the statistics: horizontal max is 5.99 m.
  bool found = false;
  for (const test::XmlElement* text : svg.find_all("text"))
    found = found || text->text.find("max 5.990") != std::string::npos;
  EXPECT_TRUE(found);
}

TEST(ErrorSvg, AnEmptySeriesIsStillADocument) {
  std::ostringstream out;
  write_error_svg(out, {}, "nothing compared");
  const test::XmlElement svg = test::parse_xml(out.str());
  EXPECT_NE(svg.find_id("panel-heading"), nullptr);
  EXPECT_EQ(svg.find_id("heading-error-0"), nullptr);
}

}  // namespace
}  // namespace navgw::gw
