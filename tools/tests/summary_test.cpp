#include "navgw/tools/summary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "json_reader.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/tools/text_escape.hpp"

namespace navgw::gw {
namespace {

using nav::kDegToRad;

Solution solution(double t_s, NavMode mode, double north_m, double distance_m) {
  static const nav::Geodetic origin{45.0 * kDegToRad, 7.0 * kDegToRad, 200.0};
  const nav::Geodetic g = nav::geodetic_from_ned({north_m, 0.0, 0.0}, origin);
  Solution s;
  s.t_s = t_s;
  s.mode = mode;
  s.valid = mode == NavMode::kInitialising ? 0 : kPositionValid;
  s.lat_rad = g.lat_rad;
  s.lon_rad = g.lon_rad;
  s.h_m = g.h_m;
  s.distance_m = distance_m;
  return s;
}

TEST(SolutionTally, AttributesEachIntervalToTheModeAtItsStart) {
  // GIVEN initialising at 10 s, aligning at 11 s, navigating from 13 s to 16 s, moving 30 m north
  SolutionTally tally;
  tally.add(solution(10.0, NavMode::kInitialising, 0.0, 0.0));
  tally.add(solution(11.0, NavMode::kAligning, 0.0, 0.0));
  tally.add(solution(13.0, NavMode::kNavigating, 0.0, 0.5));
  tally.add(solution(14.5, NavMode::kNavigating, 15.0, 15.5));
  tally.add(solution(16.0, NavMode::kDeadReckoning, 30.0, 30.5));
  // THEN
  EXPECT_EQ(tally.count(), 5U);
  EXPECT_EQ(tally.with_position(), 4U);
  EXPECT_DOUBLE_EQ(tally.duration_s(), 6.0);
  EXPECT_DOUBLE_EQ(tally.mode_seconds(NavMode::kInitialising), 1.0);
  EXPECT_DOUBLE_EQ(tally.mode_seconds(NavMode::kAligning), 2.0);
  EXPECT_DOUBLE_EQ(tally.mode_seconds(NavMode::kNavigating), 3.0);
  EXPECT_DOUBLE_EQ(tally.mode_seconds(NavMode::kDeadReckoning), 0.0);  // the last solution adds no time
  EXPECT_DOUBLE_EQ(tally.odometer_m(), 30.5);
  EXPECT_NEAR(tally.path_m(), 30.0, 1e-6);
}

RunCounters example_counters() {
  RunCounters c;
  c.input_frames = 1000;
  c.unknown_id = 60;
  c.unmapped = 30;
  c.other_interface = 10;
  c.bad_log_lines = 2;
  c.sensor_timeouts = 4;
  c.first_frame_s = 46408.5849;
  c.last_frame_s = 46468.5849;
  c.messages.push_back({"can0", "WHEEL_SPEEDS", 0xAA, false, 500, 1, 2, 3, 4, 5});
  c.messages.push_back({"can2", "IMU_RATES", 0x170, false, 300, 10, 20, 0, 0, 0});
  c.messages.push_back({"j1939", "CCVS", 0x18FEF100, true, 80, 0, 0, 0, 0, 0});
  c.outputs.push_back({"NAV_STATUS", 0x600, false, 600});
  c.outputs.push_back({"NAV_POSITION", 0x601, false, 3000});
  return c;
}

std::string summary_text(const SummaryInputs& in, const RunCounters& c, const SolutionTally& t,
                         const std::optional<TruthComparisonReport>& truth) {
  std::ostringstream out;
  write_summary_json(out, in, c, t, truth);
  return out.str();
}

TEST(SummaryJson, IsValidJsonWithTheFrameCountsAndTotals) {
  SolutionTally tally;
  tally.add(solution(10.0, NavMode::kInitialising, 0.0, 0.0));
  tally.add(solution(12.0, NavMode::kNavigating, 0.0, 0.0));
  Solution last = solution(20.0, NavMode::kNavigating, 100.0, 101.0);
  last.time_faults.gaps = 3;
  last.time_faults.bridged = 1;
  last.time_faults.out_of_order = 7;
  tally.add(last);
  SummaryInputs in;
  in.generator = "navgw 0.1.0";
  in.log = "can.log";
  in.config = "rav4.toml";
  const test::Json j = test::parse_json(summary_text(in, example_counters(), tally, std::nullopt));

  EXPECT_EQ(j["generator"].string, "navgw 0.1.0");
  ASSERT_EQ(j["interrupted"].type, test::Json::Type::kBool);
  EXPECT_FALSE(j["interrupted"].boolean);
  in.interrupted = true;
  EXPECT_TRUE(
      test::parse_json(summary_text(in, example_counters(), tally, std::nullopt))["interrupted"].boolean);
  EXPECT_EQ(j["time_faults"]["gaps"].number, 3.0);
  EXPECT_EQ(j["time_faults"]["bridged"].number, 1.0);
  EXPECT_EQ(j["time_faults"]["out_of_order"].number, 7.0);
  EXPECT_EQ(j["input"]["log"].string, "can.log");
  EXPECT_EQ(j["input"]["truth"].string, "");
  EXPECT_NEAR(j["time"]["frames_span_s"].number, 60.0, 1e-6);
  EXPECT_EQ(j["time"]["duration_s"].number, 10.0);
  EXPECT_NEAR(j["distance"]["odometer_m"].number, 101.0, 1e-4);
  EXPECT_NEAR(j["distance"]["path_m"].number, 100.0, 1e-4);

  const test::Json& f = j["frames"];
  EXPECT_EQ(f["input"].number, 1000.0);
  EXPECT_EQ(f["decoded"].number, 880.0);
  EXPECT_EQ(f["unknown_id"].number, 60.0);
  EXPECT_EQ(f["unmapped"].number, 30.0);
  EXPECT_EQ(f["other_interface"].number, 10.0);
  EXPECT_EQ(f["bad_log_lines"].number, 2.0);
  EXPECT_EQ(f["sensor_timeouts"].number, 4.0);
  EXPECT_EQ(f["rejected"]["checksum"].number, 11.0);
  EXPECT_EQ(f["rejected"]["counter"].number, 22.0);
  EXPECT_EQ(f["rejected"]["length"].number, 3.0);
  EXPECT_EQ(f["rejected"]["range"].number, 4.0);
  EXPECT_EQ(f["rejected"]["invalid"].number, 5.0);
  EXPECT_EQ(f["rejected"]["total"].number, 45.0);
  ASSERT_EQ(f["messages"].array.size(), 3U);
  EXPECT_EQ(f["messages"][0]["id"].string, "0x0AA");
  EXPECT_EQ(f["messages"][0]["bus"].string, "can0");
  EXPECT_EQ(f["messages"][0]["rejected"]["total"].number, 15.0);
  EXPECT_EQ(f["messages"][2]["id"].string, "0x18FEF100");
  EXPECT_EQ(f["output"].number, 3600.0);
  EXPECT_EQ(f["output_messages"][1]["name"].string, "NAV_POSITION");

  EXPECT_EQ(j["solutions"]["count"].number, 3.0);
  EXPECT_EQ(j["solutions"]["with_position"].number, 2.0);
  const test::Json& m = j["modes"];
  ASSERT_EQ(m.keys.size(), kNavModeCount);
  EXPECT_NEAR(m["initialising"]["share"].number, 0.2, 1e-6);
  EXPECT_NEAR(m["navigating"]["seconds"].number, 8.0, 1e-6);
  double share = 0.0;
  for (const test::Json& mode : m.values)
    share += mode["share"].number;
  EXPECT_NEAR(share, 1.0, 1e-5);
  EXPECT_FALSE(j.has("truth"));
}

TEST(SummaryJson, WithATruthCarriesTheErrorStatistics) {
  TruthComparisonReport r;
  r.compared = 900;
  r.without_position = 5;
  r.before_truth = 1;
  r.after_truth = 2;
  r.horizontal_m = {900, 2.5, 2.0, 7.25, 1.9, 5.5, 6.0};
  r.vertical_m = {900, 0.5, -0.25, 1.5, 0.4, 1.0, -1.0};
  r.heading_deg = {0, 0, 0, 0, 0, 0, 0};  // no valid heading
  r.truth_distance_m = 1012.0;
  r.solution_distance_m = 998.0;
  r.odometer_distance_m = 999.0;
  r.final_horizontal_percent = 100.0 * 6.0 / 1012.0;
  SummaryInputs in;
  in.truth = "truth.csv";
  const test::Json j = test::parse_json(summary_text(in, RunCounters{}, SolutionTally{}, r));
  const test::Json& t = j["truth"];
  EXPECT_EQ(t["compared"].number, 900.0);
  EXPECT_EQ(t["after_truth"].number, 2.0);
  EXPECT_EQ(t["horizontal_m"]["rms"].number, 2.5);
  EXPECT_EQ(t["horizontal_m"]["max"].number, 7.25);
  EXPECT_EQ(t["horizontal_m"]["p95"].number, 5.5);
  EXPECT_EQ(t["horizontal_m"]["final"].number, 6.0);
  EXPECT_EQ(t["vertical_m"]["final"].number, -1.0);
  EXPECT_EQ(t["heading_deg"]["count"].number, 0.0);
  EXPECT_EQ(t["heading_deg"]["rms"].type, test::Json::Type::kNull);  // undefined, not 0
  EXPECT_NEAR(t["final_horizontal_percent_of_distance"].number, 0.592885, 1e-6);
  // Without frames the times are unknown: null, not NaN (which JSON cannot carry).
  EXPECT_EQ(j["time"]["first_frame_s"].type, test::Json::Type::kNull);
  EXPECT_EQ(j["modes"]["navigating"]["share"].type, test::Json::Type::kNull);
}

TEST(SummaryJson, EscapesStringsSoThatAnyPathStaysValidJson) {
  SummaryInputs in;
  in.log = "logs/\"quoted\" back\\slash\nnew\tline\x01.log";
  in.config = "caf\xC3\xA9.toml";  // valid UTF-8 passes through
  in.truth = "bad\xFFutf8.csv";    // a Latin-1 byte becomes U+FFFD
  const std::string text = summary_text(in, RunCounters{}, SolutionTally{}, std::nullopt);
  const test::Json j = test::parse_json(text);
  EXPECT_EQ(j["input"]["log"].string, in.log);
  EXPECT_EQ(j["input"]["config"].string, in.config);
  EXPECT_EQ(j["input"]["truth"].string, "bad\xEF\xBF\xBDutf8.csv");
}

TEST(TextEscape, JsonStringEscapesExactlyWhatRfc8259Requires) {
  EXPECT_EQ(json_string("plain"), "\"plain\"");
  EXPECT_EQ(json_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(json_string("\b\f\n\r\t"), "\"\\b\\f\\n\\r\\t\"");
  EXPECT_EQ(json_string(std::string_view("\x00\x1f", 2)), "\"\\u0000\\u001f\"");
  EXPECT_EQ(json_string("/"), "\"/\"");
  EXPECT_EQ(json_string("\xE2\x82\xAC"), "\"\xE2\x82\xAC\"");          // euro sign
  EXPECT_EQ(json_string("\xF0\x9F\x9A\x97"), "\"\xF0\x9F\x9A\x97\"");  // 4-byte sequence
  EXPECT_EQ(json_string("\xC0\xAF"), "\"\xEF\xBF\xBD\xEF\xBF\xBD\"");  // overlong: two bad bytes
  EXPECT_EQ(json_string("\xED\xA0\x80"), "\"\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD\"");  // surrogate
  EXPECT_EQ(json_string("\xE2\x82"), "\"\xEF\xBF\xBD\xEF\xBF\xBD\"");                  // truncated
}

TEST(TextEscape, InvalidUtf8BecomesOneReplacementCharacterPerByteInJsonAndXml) {
  // GIVEN text mixing valid UTF-8 with bytes that are not: a Latin-1 e-acute, a lone continuation byte, a
  // lead byte followed by ASCII, a sequence cut off at the end
  const std::string_view text = "caf\xE9 \xC3\xA9 \x80 \xE2x \xF0\x9F\x9A";
  const std::string fffd = "\xEF\xBF\xBD";
  const std::string expected = "caf" + fffd + " \xC3\xA9 " + fffd + " " + fffd + "x " + fffd + fffd + fffd;
  // THEN JSON and XML replace each offending byte alike and keep the rest
  EXPECT_EQ(json_string(text), '"' + expected + '"');
  EXPECT_EQ(xml_text(text), expected);
  // AND the JSON reads back as a document with that string
  EXPECT_EQ(test::parse_json(json_string(text)).string, expected);
  // AND append_json_string appends the same literal to what is there
  std::string line = "{\"label\":";
  append_json_string(line, text);
  EXPECT_EQ(line, "{\"label\":" + json_string(text));
}

TEST(TextEscape, XmlTextEscapesMarkupAndDropsWhatXmlCannotCarry) {
  EXPECT_EQ(xml_text("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
  EXPECT_EQ(xml_text("tab\tnl\n"), "tab\tnl\n");
  EXPECT_EQ(xml_text("bell\x07"), "bell\xEF\xBF\xBD");
  EXPECT_EQ(xml_text("\xFF"), "\xEF\xBF\xBD");
}

}  // namespace
}  // namespace navgw::gw
