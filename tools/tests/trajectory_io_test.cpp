#include "navgw/tools/trajectory_io.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "json_reader.hpp"
#include "navgw/nav/rotation.hpp"
#include "xml_reader.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;
using nav::kRadToDeg;

TrajectoryPoint point(double t_s, double lat_deg, double lon_deg, double h_m, double yaw_deg = 0.0) {
  TrajectoryPoint p;
  p.t_s = t_s;
  p.lat_rad = lat_deg * kDegToRad;
  p.lon_rad = lon_deg * kDegToRad;
  p.h_m = h_m;
  p.yaw_rad = yaw_deg * kDegToRad;
  return p;
}

TrajectoryLoad read_text(const std::string& text) {
  std::istringstream in(text);
  return read_trajectory_csv(in);
}

std::string first_line(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

TEST(TrajectoryCsv, WritesTheGrovesHeaderAndReadsBackEveryValue) {
  // GIVEN points with awkward values: a 17-digit time, negative longitude, headings in [0, 2pi)
  std::vector<TrajectoryPoint> points;
  for (int i = 0; i < 50; ++i) {
    TrajectoryPoint p =
        point(46408.547498 + 0.05 * i, 37.721000009 + 1e-7 * i, -122.472299089, 31.6 + 0.01 * i);
    p.vn_mps = 7.935647823 + 0.1 * i;
    p.ve_mps = -0.294400012;
    p.vd_mps = 1.0 / 3.0;
    p.roll_rad = 1.668131823 * kDegToRad;
    p.pitch_rad = -4.300984911 * kDegToRad;
    p.yaw_rad = (7.3 * i) * kDegToRad;  // 0 .. 357.7 deg
    points.push_back(p);
  }
  // WHEN written and read back
  std::ostringstream out;
  TrajectoryCsvWriter writer(out);
  for (const TrajectoryPoint& p : points)
    writer.write(p);
  EXPECT_EQ(writer.rows(), points.size());
  EXPECT_EQ(first_line(out.str()), "t,lat_deg,lon_deg,h_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg");
  const TrajectoryLoad load = read_text(out.str());
  // THEN every value survives (degrees <-> radians costs at most an ulp or two)
  ASSERT_TRUE(load.ok()) << load.error->to_string("mem");
  ASSERT_EQ(load.points.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const TrajectoryPoint& a = points[i];
    const TrajectoryPoint& b = load.points[i];
    EXPECT_EQ(a.t_s, b.t_s);  // shortest round-trip text: exact
    EXPECT_NEAR(a.lat_rad, b.lat_rad, 1e-15);
    EXPECT_NEAR(a.lon_rad, b.lon_rad, 1e-15);
    EXPECT_EQ(a.h_m, b.h_m);
    EXPECT_EQ(a.vn_mps, b.vn_mps);
    EXPECT_EQ(a.ve_mps, b.ve_mps);
    EXPECT_EQ(a.vd_mps, b.vd_mps);
    EXPECT_NEAR(a.roll_rad, b.roll_rad, 1e-15);
    EXPECT_NEAR(a.pitch_rad, b.pitch_rad, 1e-15);
    EXPECT_NEAR(nav::wrap_pi(a.yaw_rad - b.yaw_rad), 0.0, 1e-14);
  }
}

TEST(TrajectoryCsv, YawIsWrittenInTheGrovesRangeMinus180To180) {
  std::ostringstream out;
  TrajectoryCsvWriter writer(out);
  for (double yaw_deg : {0.0, 90.0, 179.0, 180.0, 270.0, 359.5})
    writer.write(point(yaw_deg, 0, 0, 0, yaw_deg));
  const TrajectoryLoad load = read_text(out.str());
  ASSERT_TRUE(load.ok());
  std::vector<double> yaw_deg;
  for (const TrajectoryPoint& p : load.points)
    yaw_deg.push_back(std::round(p.yaw_rad * kRadToDeg * 10.0) / 10.0);
  EXPECT_EQ(yaw_deg, (std::vector<double>{0.0, 90.0, 179.0, -180.0, -90.0, -0.5}));
}

TEST(TrajectoryCsvReader, ReadsTheHeaderlessGrovesProfiles) {
  // Profile_1: the car with two 90-degree turns, 60 s at 100 Hz, no header (testdata/groves_profiles)
  const TrajectoryLoad load =
      load_trajectory_csv(std::string(NAVGW_TESTDATA) + "/groves_profiles/Profile_1.csv");
  ASSERT_TRUE(load.ok()) << load.error->to_string("Profile_1.csv");
  ASSERT_EQ(load.points.size(), 6001U);
  EXPECT_EQ(load.points.front().t_s, 0.0);
  EXPECT_EQ(load.points.back().t_s, 60.0);
  EXPECT_NEAR(load.points.front().lat_rad * kRadToDeg, 51.0, 1e-12);
  EXPECT_NEAR(load.points.back().yaw_rad * kRadToDeg, 0.00119690891189, 1e-12);
}

TEST(TrajectoryCsvReader, ReadsTheRav4TruthWithItsHeader) {
  std::ifstream in(std::string(NAVGW_TESTDATA) + "/comma2k19_rav4/truth.csv");
  TrajectoryCsvReader reader(in);
  TrajectoryPoint p;
  ASSERT_EQ(reader.next(p), TrajectoryRead::kPoint);
  EXPECT_TRUE(reader.had_header());
  EXPECT_EQ(reader.line(), 2U);
  EXPECT_EQ(p.t_s, 46408.547498);
  EXPECT_NEAR(p.lon_rad * kRadToDeg, -122.472299089, 1e-12);
  std::size_t n = 1;
  while (reader.next(p) == TrajectoryRead::kPoint)
    ++n;
  EXPECT_EQ(reader.next(p), TrajectoryRead::kEnd);
  EXPECT_EQ(n, 1200U);  // 60 s at 20 Hz
}

TEST(TrajectoryCsvReader, AcceptsCrlfSpacesAndBlankLines) {
  const TrajectoryLoad load = read_text(
      "t, lat_deg, lon_deg, h_m, vn, ve, vd, roll_deg, pitch_deg, yaw_deg\r\n"
      "\r\n"
      "0, 51, 0, 10, 0, 0, 0, 0, 0, 90\r\n"
      "  \n"
      "0.5,51,1e-10,10,0,0,0,0,0,-4.69E-12\n");
  ASSERT_TRUE(load.ok()) << load.error->to_string("mem");
  ASSERT_EQ(load.points.size(), 2U);
  EXPECT_NEAR(load.points[0].yaw_rad, nav::kPi / 2, 1e-15);
  EXPECT_NEAR(load.points[1].lon_rad, 1e-10 * kDegToRad, 1e-25);
}

struct BadInput {
  const char* text;
  std::uint64_t line;
  std::size_t column;
  const char* message;  // a part of the message
};

TEST(TrajectoryCsvReader, ReportsTheLineAndFieldOfBadInput) {
  const std::string good = "0,51,0,10,0,0,0,0,0,0\n";
  const std::vector<BadInput> cases{
      {"0,51,0,10,0,0,0,0,0,0\n1,51,0,1O,0,0,0,0,0,0\n", 2, 4, "'1O' is not a number"},
      {"0,51,0,10,0,0,0,0,0\n", 1, 0, "expected 10 fields, found 9"},
      {"0,51,0,10,0,0,0,0,0,0,7\n", 1, 0, "more than 10 fields"},
      {"0,51,0,10,0,0,0,0,0,0\n0,51,0,10,0,0,0,0,0,0\n", 2, 1, "does not follow"},
      {"0,91,0,10,0,0,0,0,0,0\n", 1, 2, "latitude 91 outside"},
      {"0,51,-180.5,10,0,0,0,0,0,0\n", 1, 3, "longitude"},
      {"0,51,0,nan,0,0,0,0,0,0\n", 1, 4, "not a finite number"},
      {"time,lat,lon,h,vn,ve,vd,r,p,y\n", 1, 0, "expected the header"},
      {"0,51,0,10,0,0,0,0,0,0\nt,lat_deg,lon_deg,h_m,vn,ve,vd,roll_deg,pitch_deg,yaw_deg\n", 2, 1,
       "not a number"},
      {"0,51,0,10,,0,0,0,0,0\n", 1, 5, "'' is not a number"},
  };
  for (const BadInput& c : cases) {
    const TrajectoryLoad load = read_text(c.text);
    ASSERT_FALSE(load.ok()) << c.text;
    EXPECT_EQ(load.error->line, c.line) << c.text;
    EXPECT_EQ(load.error->column, c.column) << c.text;
    EXPECT_NE(load.error->message.find(c.message), std::string::npos) << load.error->message;
  }
  const TrajectoryLoad bad = read_text(good + "1,51,0,1O,0,0,0,0,0,0\n");
  EXPECT_EQ(bad.error->to_string("truth.csv"), "truth.csv:2: field 4 (h_m): '1O' is not a number");
  EXPECT_EQ(bad.points.size(), 1U);  // what was read before the error
}

TEST(TrajectoryCsvReader, AMissingFileIsAnErrorAtLineZero) {
  const TrajectoryLoad load = load_trajectory_csv("/nonexistent/navgw/truth.csv");
  ASSERT_FALSE(load.ok());
  EXPECT_EQ(load.error->line, 0U);
}

TEST(UtcTimestamp, FormatsUnixSecondsAsXsdDateTimeWithMilliseconds) {
  EXPECT_EQ(utc_timestamp(0.0), "1970-01-01T00:00:00.000Z");
  // The RAV4 segment's first GNSS fix: utc_ms 1533226488299 (gnss.csv).
  EXPECT_EQ(utc_timestamp(1533226488.299), "2018-08-02T16:14:48.299Z");
  EXPECT_EQ(utc_timestamp(1582934400.0), "2020-02-29T00:00:00.000Z");  // leap day
  EXPECT_EQ(utc_timestamp(-0.5), "1969-12-31T23:59:59.500Z");
  EXPECT_EQ(utc_timestamp(86399.9996), "1970-01-02T00:00:00.000Z");  // rounds into the next day
}

TEST(HasPosition, NeedsThePositionBitAndAUsableMode) {
  Solution s;
  s.valid = kPositionValid;
  s.mode = NavMode::kNavigating;
  EXPECT_TRUE(has_position(s));
  s.mode = NavMode::kDeadReckoning;
  EXPECT_TRUE(has_position(s));
  s.mode = NavMode::kInitialising;
  EXPECT_FALSE(has_position(s));
  s.mode = NavMode::kInvalid;
  EXPECT_FALSE(has_position(s));
  s.mode = NavMode::kNavigating;
  s.valid = kHeadingValid | kVelocityValid;
  EXPECT_FALSE(has_position(s));
}

// ---------------------------------------------------------------------------------------------------------
// GPX

TEST(GpxWriter, WritesAWellFormedGpx11TrackWithSegmentsAndTimes) {
  // GIVEN three points, a gap, two more, and a known UTC offset
  std::ostringstream out;
  GpxWriter gpx(out, "RAV4 <drive> & co", 1533180079.6);
  gpx.write(point(46408.7, 37.7210, -122.4723, 31.64));
  gpx.write(point(46408.8, 37.7211, -122.4723, 31.65));
  gpx.write(point(46408.9, 37.7212, -122.4723, 31.66));
  gpx.break_segment();
  gpx.break_segment();  // a second break adds nothing
  gpx.write(point(46410.0, 37.7220, -122.4722, 32.0));
  gpx.write(point(46410.1, 37.7221, -122.4722, 32.1));
  gpx.finish();
  gpx.finish();  // idempotent
  EXPECT_EQ(gpx.points(), 5U);
  EXPECT_EQ(gpx.segments(), 2U);

  // THEN it parses as XML with the GPX 1.1 structure
  const test::XmlElement root = test::parse_xml(out.str());
  EXPECT_EQ(root.name, "gpx");
  EXPECT_EQ(root.attr("version"), "1.1");
  EXPECT_EQ(root.attr("xmlns"), "http://www.topografix.com/GPX/1/1");
  ASSERT_EQ(root.children.size(), 1U);
  const test::XmlElement& trk = root.children[0];
  EXPECT_EQ(trk.name, "trk");
  EXPECT_EQ(trk.find_all("name").at(0)->text, "RAV4 <drive> & co");
  const auto segments = trk.find_all("trkseg");
  ASSERT_EQ(segments.size(), 2U);
  EXPECT_EQ(segments[0]->children.size(), 3U);
  EXPECT_EQ(segments[1]->children.size(), 2U);
  const test::XmlElement& first = segments[0]->children[0];
  EXPECT_EQ(first.name, "trkpt");
  EXPECT_NEAR(std::stod(first.attr("lat")), 37.7210, 1e-9);
  EXPECT_NEAR(std::stod(first.attr("lon")), -122.4723, 1e-9);
  EXPECT_EQ(first.find_all("ele").at(0)->text, "31.640");
  // 46408.7 + 1533180079.6 = 1533226488.3
  EXPECT_EQ(first.find_all("time").at(0)->text, "2018-08-02T16:14:48.300Z");
}

TEST(GpxWriter, WithoutAnEpochWritesNoTimes) {
  std::ostringstream out;
  GpxWriter gpx(out, "sim", std::nullopt);
  gpx.write(point(1.0, 51, 0, 10));
  gpx.finish();
  const test::XmlElement root = test::parse_xml(out.str());
  EXPECT_EQ(root.find_all("trkpt").size(), 1U);
  EXPECT_TRUE(root.find_all("time").empty());
}

TEST(GpxWriter, AnEmptyTrackIsStillAValidDocument) {
  std::ostringstream out;
  GpxWriter gpx(out, "empty", std::nullopt);
  gpx.finish();
  const test::XmlElement root = test::parse_xml(out.str());
  EXPECT_EQ(root.find_all("trk").size(), 1U);
  EXPECT_TRUE(root.find_all("trkseg").empty());
}

// ---------------------------------------------------------------------------------------------------------
// GeoJSON

test::Json geojson_of(const std::vector<std::pair<TrajectoryPoint, NavMode>>& points,
                      std::vector<std::size_t> breaks, UtcOffset utc = std::nullopt) {
  std::ostringstream out;
  GeoJsonWriter writer(out, "track \"1\"", utc);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (std::find(breaks.begin(), breaks.end(), i) != breaks.end()) writer.break_segment();
    writer.write(points[i].first, points[i].second);
  }
  writer.finish();
  return test::parse_json(out.str());
}

TEST(GeoJsonWriter, SplitsTheLineByModeAndGapsWithSharedBoundaries) {
  // GIVEN navigating x3, dead reckoning x2, then a gap and one lone navigating point
  const auto nav = NavMode::kNavigating;
  const auto dr = NavMode::kDeadReckoning;
  const test::Json doc = geojson_of({{point(0, 51.0, 0.0, 10), nav},
                                     {point(1, 51.0001, 0.0, 10), nav},
                                     {point(2, 51.0002, 0.0, 10), nav},
                                     {point(3, 51.0003, 0.0, 11), dr},
                                     {point(4, 51.0004, 0.0, 12), dr},
                                     {point(9, 51.0010, 0.001, 13), nav}},
                                    {5});
  EXPECT_EQ(doc["type"].string, "FeatureCollection");
  EXPECT_EQ(doc["name"].string, "track \"1\"");
  const auto& features = doc["features"].array;
  ASSERT_EQ(features.size(), 3U);

  // THEN the navigating run ends at the first dead-reckoning point, which also starts the next run
  const test::Json& a = features[0];
  EXPECT_EQ(a["type"].string, "Feature");
  EXPECT_EQ(a["geometry"]["type"].string, "LineString");
  ASSERT_EQ(a["geometry"]["coordinates"].array.size(), 4U);
  EXPECT_EQ(a["properties"]["mode"].string, "navigating");
  EXPECT_EQ(a["properties"]["t_start_s"].number, 0.0);
  EXPECT_EQ(a["properties"]["t_end_s"].number, 3.0);
  EXPECT_EQ(a["properties"]["points"].number, 4.0);
  const test::Json& last_of_a = a["geometry"]["coordinates"][3];
  ASSERT_EQ(last_of_a.array.size(), 3U);  // [lon, lat, h]
  EXPECT_NEAR(last_of_a[0].number, 0.0, 1e-12);
  EXPECT_NEAR(last_of_a[1].number, 51.0003, 1e-9);
  EXPECT_NEAR(last_of_a[2].number, 11.0, 1e-9);

  const test::Json& b = features[1];
  EXPECT_EQ(b["properties"]["mode"].string, "dead_reckoning");
  ASSERT_EQ(b["geometry"]["coordinates"].array.size(), 2U);
  EXPECT_NEAR(b["geometry"]["coordinates"][0][1].number, 51.0003, 1e-9);  // shared boundary
  EXPECT_EQ(b["properties"]["t_start_s"].number, 3.0);
  EXPECT_EQ(b["properties"]["t_end_s"].number, 4.0);
  EXPECT_FALSE(b["properties"].has("utc_start"));

  // and the lone point after the gap is a Point feature
  const test::Json& c = features[2];
  EXPECT_EQ(c["geometry"]["type"].string, "Point");
  ASSERT_EQ(c["geometry"]["coordinates"].array.size(), 3U);
  EXPECT_NEAR(c["geometry"]["coordinates"][0].number, 0.001, 1e-12);
  EXPECT_EQ(c["properties"]["points"].number, 1.0);
}

TEST(GeoJsonWriter, AModeChangeOnTheLastPointAddsNoFeature) {
  const test::Json doc = geojson_of(
      {{point(0, 51, 0, 0), NavMode::kNavigating}, {point(1, 51.001, 0, 0), NavMode::kDeadReckoning}}, {},
      0.0);
  const auto& features = doc["features"].array;
  ASSERT_EQ(features.size(), 1U);
  EXPECT_EQ(features[0]["geometry"]["coordinates"].array.size(), 2U);
  EXPECT_EQ(features[0]["properties"]["utc_start"].string, "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(features[0]["properties"]["utc_end"].string, "1970-01-01T00:00:01.000Z");
}

TEST(GeoJsonWriter, AnEmptyTrackIsAnEmptyCollection) {
  const test::Json doc = geojson_of({}, {});
  EXPECT_EQ(doc["type"].string, "FeatureCollection");
  EXPECT_TRUE(doc["features"].array.empty());
}

// GIVEN a log stamped with UNIX times (candump -L live) and one on a boot clock, THEN the first maps to
// UTC with offset 0 and the second has no UTC.
TEST(UtcOffsetOfLog, UnixTimesAreUtcBootClocksAreNot) {
  EXPECT_EQ(utc_offset_of_log(1700000000.25), UtcOffset(0.0));
  EXPECT_EQ(utc_offset_of_log(52.75), std::nullopt);
  EXPECT_EQ(utc_offset_of_log(std::nullopt), std::nullopt);
  const std::string log = std::string(NAVGW_TEST_OUTPUT_DIR) + "/utc_probe.log";
  std::filesystem::create_directories(NAVGW_TEST_OUTPUT_DIR);
  std::ofstream(log) << "not a frame\n(1700000000.500000) can0 123#01\n(1700000001.000000) can0 123#02\n";
  ASSERT_TRUE(first_frame_time_s(log).has_value());
  EXPECT_NEAR(*first_frame_time_s(log), 1700000000.5, 1e-6);
  EXPECT_EQ(first_frame_time_s(log + ".missing"), std::nullopt);
}

}  // namespace
}  // namespace navgw::gw
