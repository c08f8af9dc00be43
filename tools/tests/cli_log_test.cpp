#include "navgw/tools/log_tools.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "navgw/can/candump.hpp"
#include "navgw/can/dbc_parser.hpp"
#include "navgw/can/e2e.hpp"
#include "navgw/nav/rotation.hpp"
#include "navgw/tools/column_expression.hpp"
#include "navgw/tools/input_error.hpp"

namespace navgw::gw {
namespace {

using nav::kRadToDeg;

// The InputError message of `f()`, or "" if it did not throw.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const can::Codec& sensors_codec() {
  static const can::Codec codec = [] {
    can::DbcParseResult r = can::load_dbc(std::string(NAVGW_SOURCE_DIR) + "/dbc/vehicle_sensors.dbc");
    if (!r.ok()) throw std::runtime_error("vehicle_sensors.dbc does not load");
    return can::Codec(r.database);
  }();
  return codec;
}

std::vector<can::CandumpRecord> read_log(const std::string& text, std::vector<std::string>& names) {
  can::CandumpReader reader{std::string_view(text)};
  std::vector<can::CandumpRecord> out;
  can::CandumpRecord r;
  while (reader.next(r) == can::ReadResult::kRecord) {
    out.push_back(r);
    names.emplace_back(r.iface);
  }
  EXPECT_EQ(reader.stats().bad_lines, 0U);
  return out;
}

std::string encode(const EncodeCsvOptions& o, const std::string& csv, EncodeCsvStats* stats = nullptr) {
  std::istringstream in(csv);
  std::ostringstream out;
  const EncodeCsvStats s = encode_csv(sensors_codec(), o, in, out);
  if (stats != nullptr) *stats = s;
  return out.str();
}

std::vector<SignalMapping> maps(std::initializer_list<const char*> specs) {
  std::vector<SignalMapping> out;
  for (const char* s : specs)
    out.push_back(parse_signal_mapping(s));
  return out;
}

// ---------------------------------------------------------------------------------------------------------
// Expressions

double eval(std::string_view text, std::vector<double> current = {}, std::vector<std::string> columns = {}) {
  const ColumnExpression e(text, columns);
  CsvRowWindow w;
  w.current = current;
  return e.evaluate(w);
}

TEST(ColumnExpression, FollowsTheUsualPrecedenceAndAssociativity) {
  EXPECT_DOUBLE_EQ(eval("1 + 2 * 3"), 7.0);
  EXPECT_DOUBLE_EQ(eval("(1 + 2) * 3"), 9.0);
  EXPECT_DOUBLE_EQ(eval("10 - 4 - 3"), 3.0);
  EXPECT_DOUBLE_EQ(eval("12 / 3 / 2"), 2.0);
  EXPECT_DOUBLE_EQ(eval("-2 * -3"), 6.0);
  EXPECT_DOUBLE_EQ(eval("--2 + +1"), 3.0);
  EXPECT_DOUBLE_EQ(eval("1.5e3 + .25"), 1500.25);
}

TEST(ColumnExpression, ReadsColumnsAndCallsFunctions) {
  const std::vector<std::string> cols{"t", "wx", "speed_mps", "bearing_deg"};
  const std::vector<double> row{1.0, 0.5, 10.0, 30.0};
  EXPECT_DOUBLE_EQ(eval("deg(wx)", row, cols), 0.5 * kRadToDeg);
  EXPECT_DOUBLE_EQ(eval("wx*57.29577951308232", row, cols), 0.5 * 57.29577951308232);
  EXPECT_NEAR(eval("speed_mps * cos(rad(bearing_deg))", row, cols), 10.0 * std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_NEAR(eval("speed_mps*sin(bearing_deg*pi/180)", row, cols), 5.0, 1e-12);
  EXPECT_NEAR(eval("atan2(1, 1)"), nav::kPi / 4, 1e-15);
  EXPECT_DOUBLE_EQ(eval("abs(-2) + sqrt(16)"), 6.0);
  EXPECT_DOUBLE_EQ(eval("3"), 3.0);
  // A column called pi shadows the constant.
  EXPECT_DOUBLE_EQ(eval("pi", {42.0}, {"pi"}), 42.0);
  const ColumnExpression e("wx + wx * speed_mps", cols);
  EXPECT_EQ(e.columns_used(), (std::vector<std::size_t>{1, 2}));
}

TEST(ColumnExpression, RejectsMalformedTextWithThePosition) {
  const std::vector<std::string> cols{"t", "wx"};
  const auto message = [&](std::string_view text) {
    try {
      ColumnExpression e(text, cols);
    } catch (const std::invalid_argument& ex) {
      return std::string(ex.what());
    }
    return std::string();
  };
  EXPECT_EQ(message("wy * 2"), "position 1: unknown column 'wy'");
  EXPECT_EQ(message("2 * sine(wx)"), "position 5: unknown function 'sine'");
  EXPECT_EQ(message("(wx + 1"), "position 8: expected ')' at the end");
  EXPECT_EQ(message("wx 2"), "position 4: unexpected '2'");
  EXPECT_EQ(message("wx +"), "position 5: expected a number, a column or '(' at the end");
  EXPECT_EQ(message("ddt(3)"), "position 5: ddt() takes a column name");
  EXPECT_EQ(message("atan2(wx)"), "position 9: expected ',', found ')'");
  EXPECT_EQ(message(std::string(40, '(') + "1" + std::string(40, ')')),
            "");  // parentheses alone need no stack
  std::string deep = "1";
  for (int i = 0; i < 40; ++i)
    deep = "1 + (" + deep + ")";
  EXPECT_NE(message(deep).find("nested more than"), std::string::npos);
}

// The expression fuzzer's corpus (seeds and every input it ever found): each parses or is rejected.
TEST(ColumnExpressionFuzzCorpus, EveryInputParsesOrIsRejected) {
  const std::vector<std::string> cols{"t", "x", "y", "speed_mps"};
  std::size_t files = 0;
  std::size_t parsed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(NAVGW_SOURCE_DIR) /
                                                               "tools/fuzz/corpus/column")) {
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    try {
      const ColumnExpression e(text, cols);
      ++parsed;
    } catch (const std::invalid_argument&) {
    }
    ++files;
  }
  EXPECT_GE(files, 10U);
  EXPECT_GE(parsed, 5U);  // the seeds but the four nested too deep and the malformed one
}

TEST(ColumnExpression, NestingIsBoundedInsteadOfOverflowingTheStack) {
  const std::vector<std::string> cols{"t", "wx"};
  const auto message = [&](const std::string& text) {
    try {
      ColumnExpression e(text, cols);
    } catch (const std::invalid_argument& ex) {
      return std::string(ex.what());
    }
    return std::string();
  };
  const std::size_t limit = ColumnExpression::kMaxNesting;
  // At the limit: parsed (parentheses and signs need no evaluation stack).
  EXPECT_EQ(message(std::string(limit - 1, '(') + "wx" + std::string(limit - 1, ')')), "");
  EXPECT_EQ(message(std::string(limit - 1, '-') + "wx"), "");
  // 30,000 deep (a SIGSEGV before the bound): an error at the first level too many.
  EXPECT_EQ(message(std::string(30000, '(') + "wx" + std::string(30000, ')')),
            "position 257: nested more than 256 levels deep");
  EXPECT_EQ(message(std::string(30000, '-') + "wx"), "position 257: nested more than 256 levels deep");
  std::string calls;
  for (int i = 0; i < 30000; ++i)
    calls += "sin(";
  EXPECT_EQ(message(calls + "wx" + std::string(30000, ')')),
            "position 1025: nested more than 256 levels deep");
}

TEST(ColumnExpression, DdtIsACentralDifferenceOneSidedAtTheEnds) {
  const std::vector<std::string> cols{"t", "alt"};
  const ColumnExpression e("ddt(alt)", cols);
  const std::vector<double> prev{0.0, 10.0}, cur{0.1, 10.5}, next{0.3, 11.0};
  CsvRowWindow w{prev, cur, next, 0.0, 0.1, 0.3};
  EXPECT_DOUBLE_EQ(e.evaluate(w), (11.0 - 10.0) / 0.3);  // uneven spacing: over t_next - t_previous
  CsvRowWindow first{{}, cur, next, 0.0, 0.1, 0.3};
  EXPECT_DOUBLE_EQ(first.current[1], 10.5);
  EXPECT_DOUBLE_EQ(e.evaluate(first), (11.0 - 10.5) / 0.2);
  CsvRowWindow last{prev, cur, {}, 0.0, 0.1, 0.0};
  EXPECT_DOUBLE_EQ(e.evaluate(last), (10.5 - 10.0) / 0.1);
  CsvRowWindow alone{{}, cur, {}, 0.0, 0.1, 0.0};
  EXPECT_TRUE(std::isnan(e.evaluate(alone)));
}

// ---------------------------------------------------------------------------------------------------------
// Argument parsing

TEST(ParseSecondsNs, ReadsDecimalSecondsExactly) {
  EXPECT_EQ(parse_seconds_ns("46408.654976041"), 46408654976041);
  EXPECT_EQ(parse_seconds_ns("1700000000.123456789"), 1700000000123456789);
  EXPECT_EQ(parse_seconds_ns("-0.5"), -500000000);
  EXPECT_EQ(parse_seconds_ns("12"), 12000000000);
  EXPECT_EQ(parse_seconds_ns(".25"), 250000000);
  EXPECT_EQ(parse_seconds_ns("1.0000000004"), 1000000000);  // rounded at the 10th digit
  EXPECT_EQ(parse_seconds_ns("1.0000000005"), 1000000001);
  EXPECT_EQ(parse_seconds_ns("1.5e3"), 1500000000000);
  EXPECT_EQ(parse_seconds_ns("abc"), std::nullopt);
  EXPECT_EQ(parse_seconds_ns(""), std::nullopt);
  EXPECT_EQ(parse_seconds_ns("1.2.3"), std::nullopt);
  EXPECT_EQ(parse_seconds_ns("99999999999999999999"), std::nullopt);
}

TEST(ParseArguments, MappingsAndRenames) {
  const SignalMapping m = parse_signal_mapping("RATE_X = deg(wx)");
  EXPECT_EQ(m.signal, "RATE_X");
  EXPECT_EQ(m.expression, "deg(wx)");
  EXPECT_NE(error_of([] { (void)parse_signal_mapping("RATE_X"); }).find("expected SIGNAL=EXPRESSION"),
            std::string::npos);
  EXPECT_NE(error_of([] { (void)parse_signal_mapping("=wx"); }), "");

  const InterfaceRename all = parse_interface_rename("can0=can2");
  EXPECT_EQ(all.input, "");
  EXPECT_EQ(all.from, "can0");
  EXPECT_EQ(all.to, "can2");
  const InterfaceRename one = parse_interface_rename("/tmp/a:b/phone.log:can0=can2");
  EXPECT_EQ(one.input, "/tmp/a:b/phone.log");
  EXPECT_EQ(one.from, "can0");
  EXPECT_NE(error_of([] { (void)parse_interface_rename("can0"); }), "");
  EXPECT_NE(error_of([] { (void)parse_interface_rename(":can0=can1"); }), "");
  EXPECT_NE(error_of([] { (void)parse_interface_rename("can0=bad name"); }), "");
}

// ---------------------------------------------------------------------------------------------------------
// encode-csv

const char* const kImuCsv =
    "t,wx,wy,wz,fx,fy,fz\n"
    "46408.580034,-0.018326,0.005814,0.003723,1.074371,-0.129211,-9.544968\n"
    "46408.589617,-0.020767,0.015579,0.003723,0.593414,-0.189026,-9.248260\n";

TEST(EncodeCsv, ImuRatesDecodeBackWithinQuantizationWithValidCounterAndCrc) {
  // GIVEN 40 rows of phone gyro data in rad/s
  std::ostringstream csv;
  csv << "t,wx,wy,wz\n";
  std::vector<std::array<double, 4>> rows;
  for (int i = 0; i < 40; ++i) {
    const std::array<double, 4> r{46408.58 + 0.0096 * i, 0.3 * std::sin(0.3 * i), -0.02 * i,
                                  1.2 * std::cos(0.1 * i)};
    rows.push_back(r);
    csv << std::fixed << std::setprecision(6) << r[0] << std::defaultfloat << std::setprecision(17) << ','
        << r[1] << ',' << r[2] << ',' << r[3] << '\n';
  }
  EncodeCsvOptions o;
  o.message = "IMU_RATES";
  o.mappings = maps({"RATE_X=deg(wx)", "RATE_Y=deg(wy)", "RATE_Z=wz*57.29577951308232"});
  o.interface = "can2";
  o.e2e = true;
  o.time_offset_ns = 1'000'000;  // +1 ms
  EncodeCsvStats stats;
  // WHEN encoded
  const std::string log = encode(o, csv.str(), &stats);
  EXPECT_EQ(stats.rows, 40U);
  std::vector<std::string> names;
  const std::vector<can::CandumpRecord> frames = read_log(log, names);
  ASSERT_EQ(frames.size(), 40U);

  // THEN each frame decodes to the CSV values within half the 0.005 deg/s quantum
  const can::MessageCodec* mc = sensors_codec().find("IMU_RATES");
  const can::Message& msg = mc->message();
  std::vector<can::SignalValue> values(mc->signal_count());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const can::Frame& f = frames[i].frame;
    EXPECT_EQ(names[i], "can2");
    EXPECT_EQ(f.id, 0x170U);
    EXPECT_EQ(f.len, 8U);
    EXPECT_EQ(frames[i].t_ns, llround(rows[i][0] * 1e6) * 1000 + 1'000'000);
    mc->decode(f, values);
    EXPECT_NEAR(values[*msg.signal_index("RATE_X")].value, rows[i][1] * kRadToDeg, 0.0025 + 1e-9);
    EXPECT_NEAR(values[*msg.signal_index("RATE_Y")].value, rows[i][2] * kRadToDeg, 0.0025 + 1e-9);
    EXPECT_NEAR(values[*msg.signal_index("RATE_Z")].value, rows[i][3] * kRadToDeg, 0.0025 + 1e-9);
    // ALIVE (bits 8..11) counts 0, 1, ... modulo 16
    EXPECT_EQ(f.data[1] & 0x0FU, i % 16);
    // CRC (byte 0): CRC-8 SAE J1850 over NavgwE2EDataId 32 (low, high byte) and bytes 1..7, computed here
    // independently of the E2E codec's data-id handling
    std::array<std::uint8_t, 9> covered{32, 0};
    std::copy(f.data.begin() + 1, f.data.begin() + 8, covered.begin() + 2);
    EXPECT_EQ(f.data[0], can::crc8_sae_j1850(covered)) << "frame " << i;
  }
  // AND the receiver-side checker accepts the whole sequence
  const can::E2eFromDbc e2e = can::e2e_profile_from_dbc(msg);
  ASSERT_TRUE(e2e.profile.has_value());
  can::E2eChecker checker(*e2e.profile);
  for (const can::CandumpRecord& r : frames)
    EXPECT_TRUE(checker.check(r.frame).frame_ok());
}

TEST(EncodeCsv, TimesKeepCandumpsMicroseconds) {
  EncodeCsvOptions o;
  o.message = "IMU_ACCEL";
  o.mappings = maps({"ACCEL_X=fx", "ACCEL_Y=fy", "ACCEL_Z=fz"});
  const std::string log = encode(o, kImuCsv);
  // candump -L's "%010lu.%06lu"
  EXPECT_EQ(log.substr(0, 29), "(0000046408.580034) can0 171#");
  EXPECT_NE(log.find("\n(0000046408.589617) can0 171#"), std::string::npos);
}

TEST(EncodeCsv, GnssVelocityFromSpeedBearingAndAltitudeDifferences) {
  // GIVEN fixes 0.1 s apart, 20 m/s on a bearing of 30 deg, climbing 0.5 m per fix (5 m/s up)
  std::ostringstream csv;
  csv << std::setprecision(17) << "t,speed_mps,bearing_deg,alt_m\n";
  for (int i = 0; i < 5; ++i)
    csv << 100.0 + 0.1 * i << ",20,30," << 33.0 + 0.5 * i << '\n';
  EncodeCsvOptions o;
  o.message = "GNSS_VELOCITY";
  o.mappings =
      maps({"GNSS_VEL_N=speed_mps*cos(rad(bearing_deg))", "GNSS_VEL_E=speed_mps*sin(rad(bearing_deg))",
            "GNSS_VEL_D=-ddt(alt_m)", "GNSS_SPEED_ACCURACY=0.5"});
  o.e2e = true;
  std::vector<std::string> names;
  const std::vector<can::CandumpRecord> frames = read_log(encode(o, csv.str()), names);
  ASSERT_EQ(frames.size(), 5U);
  const can::MessageCodec* mc = sensors_codec().find("GNSS_VELOCITY");
  std::vector<can::SignalValue> v(mc->signal_count());
  for (const can::CandumpRecord& r : frames) {
    mc->decode(r.frame, v);
    EXPECT_NEAR(v[*mc->message().signal_index("GNSS_VEL_N")].value, 20.0 * std::sqrt(3.0) / 2.0,
                0.005 + 1e-9);
    EXPECT_NEAR(v[*mc->message().signal_index("GNSS_VEL_E")].value, 10.0, 0.005 + 1e-9);
    EXPECT_NEAR(v[*mc->message().signal_index("GNSS_VEL_D")].value, -5.0,
                0.005 + 1e-9);  // every row, ends too
    EXPECT_NEAR(v[*mc->message().signal_index("GNSS_SPEED_ACCURACY")].value, 0.5, 1e-9);
  }
}

TEST(EncodeCsv, OutOfRangeValuesNameTheCsvLineUnlessSaturated) {
  // 4 rad/s = 229 deg/s is beyond RATE_X's +-163.84 deg/s; it is on line 3 of the file.
  const std::string csv = "t,wx\n1.0,0.1\n1.01,4.0\n1.02,0.1\n";
  EncodeCsvOptions o;
  o.message = "IMU_RATES";
  o.mappings = maps({"RATE_X=deg(wx)"});
  o.csv_name = "imu.csv";
  const std::string error = error_of([&] { (void)encode(o, csv); });
  EXPECT_NE(error.find("imu.csv:3: RATE_X = 229.18"), std::string::npos) << error;
  EXPECT_NE(error.find("outside [-163.84, 163.835]"), std::string::npos) << error;
  EXPECT_NE(error.find("--saturate"), std::string::npos) << error;

  o.saturate = true;
  EncodeCsvStats stats;
  std::vector<std::string> names;
  const std::vector<can::CandumpRecord> frames = read_log(encode(o, csv, &stats), names);
  ASSERT_EQ(frames.size(), 3U);
  EXPECT_EQ(stats.saturated, 1U);
  const can::MessageCodec* mc = sensors_codec().find("IMU_RATES");
  std::vector<can::SignalValue> v(mc->signal_count());
  mc->decode(frames[1].frame, v);
  EXPECT_NEAR(v[*mc->message().signal_index("RATE_X")].value, 163.835, 1e-9);
}

TEST(EncodeCsv, ReportsBadInputAndBadOptionsClearly) {
  EncodeCsvOptions o;
  o.message = "IMU_RATES";
  o.csv_name = "imu.csv";
  o.mappings = maps({"RATE_X=deg(wq)"});
  EXPECT_NE(error_of([&] {
              (void)encode(o, kImuCsv);
            }).find("unknown column 'wq' (columns: t, wx, wy, wz, fx, fy, fz)"),
            std::string::npos);
  o.mappings = maps({"RATE_W=wx"});
  EXPECT_NE(
      error_of([&] { (void)encode(o, kImuCsv); }).find("no signal 'RATE_W' (signals: CRC, ALIVE, IMU_STATUS"),
      std::string::npos);
  o.mappings = maps({"RATE_X=wx", "RATE_X=wy"});
  EXPECT_NE(error_of([&] { (void)encode(o, kImuCsv); }).find("mapped twice"), std::string::npos);
  o.mappings = maps({"ALIVE=3"});
  o.e2e = true;
  EXPECT_NE(error_of([&] { (void)encode(o, kImuCsv); }).find("alive counter or checksum"), std::string::npos);
  o.e2e = false;
  EXPECT_EQ(error_of([&] { (void)encode(o, kImuCsv); }), "");  // without --e2e the field is the user's

  o.mappings = maps({"RATE_X=wx"});
  EXPECT_NE(error_of([&] { (void)encode(o, "t,wx\n1,0\n0.5,0\n"); }).find("imu.csv:3: time 0.5 is before"),
            std::string::npos);
  EXPECT_NE(
      error_of([&] { (void)encode(o, "t,wx\n1,0\n2,x\n"); }).find("imu.csv:3: column wx 'x' is not a number"),
      std::string::npos);
  EXPECT_NE(error_of([&] { (void)encode(o, "t,wx\n1,0,5\n"); }).find("imu.csv:2: 3 fields, the header has 2"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)encode(o, "time,wx\n1,0\n"); }).find("no time column 't'"),
            std::string::npos);
  EXPECT_EQ(error_of([&] { (void)encode(o, "t,wx,comment\n1,0,hello\n"); }),
            "");  // unused columns may be text

  o.message = "GNSS_POSITION";
  o.mappings = maps({"GNSS_LATITUDE=wx"});
  o.e2e = true;
  EXPECT_NE(error_of([&] { (void)encode(o, kImuCsv); }).find("has no alive counter or checksum"),
            std::string::npos);
  o.message = "NO_SUCH_MESSAGE";
  EXPECT_NE(error_of([&] { (void)encode(o, kImuCsv); }).find("not in the DBC"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------------------
// merge

std::string merge(const std::vector<std::pair<std::string, std::string>>& logs,
                  const std::vector<InterfaceRename>& renames = {}, MergeStats* stats = nullptr) {
  std::vector<std::unique_ptr<std::istringstream>> streams;
  std::vector<MergeInput> inputs;
  for (const auto& [name, text] : logs) {
    streams.push_back(std::make_unique<std::istringstream>(text));
    inputs.push_back({name, streams.back().get()});
  }
  std::ostringstream out;
  const MergeStats s = merge_logs(inputs, renames, out);
  if (stats != nullptr) *stats = s;
  return out.str();
}

TEST(MergeLogs, InterleavesByTimeKeepsEveryLineAndBreaksTiesByInputOrder) {
  // GIVEN three time-ordered logs with equal times across them
  const std::string a =
      "(1.000000) can0 100#01\n(2.000000) can0 100#02\n(2.000000) can0 100#03\n(5.000000) can0 100#04\n";
  const std::string b = "(0.500000) can0 200#11\n(2.000000) can0 200#12\n\n(6.000000) can0 200#13\n";
  const std::string c = "(2.000000) vcan1 300#21\n(3.500000) vcan1 300#22\n";
  MergeStats stats;
  const std::string out =
      merge({{"a.log", a}, {"b.log", b}, {"c.log", c}}, {parse_interface_rename("b.log:can0=can2")}, &stats);
  // THEN the output is time-ordered, holds all nine frames, and equal times follow a, b, c
  EXPECT_EQ(out,
            "(0000000000.500000) can2 200#11\n"
            "(0000000001.000000) can0 100#01\n"
            "(0000000002.000000) can0 100#02\n"
            "(0000000002.000000) can0 100#03\n"
            "(0000000002.000000) can2 200#12\n"
            "(0000000002.000000) vcan1 300#21\n"
            "(0000000003.500000) vcan1 300#22\n"
            "(0000000005.000000) can0 100#04\n"
            "(0000000006.000000) can2 200#13\n");
  EXPECT_EQ(stats.frames, 9U);
  EXPECT_EQ(stats.frames_per_input, (std::vector<std::uint64_t>{4, 3, 2}));
  EXPECT_EQ(stats.skipped_lines, 1U);  // b's blank line
  EXPECT_TRUE(stats.unused_renames.empty());
}

TEST(MergeLogs, MergesTheRav4LogWithAnEncodedSensorLosingNoLine) {
  // The car's real log (135,468 frames on 4 buses) and 500 phone-IMU frames encoded from imu.csv.
  std::ifstream imu(std::string(NAVGW_TESTDATA) + "/comma2k19_rav4/imu.csv");
  std::string head;
  std::string line;
  for (int i = 0; i < 501 && std::getline(imu, line); ++i)
    head += line + "\n";
  EncodeCsvOptions o;
  o.message = "IMU_ACCEL";
  o.mappings = maps({"ACCEL_X=fx", "ACCEL_Y=fy", "ACCEL_Z=fz"});
  o.interface = "can2";
  o.e2e = true;
  const std::string phone = encode(o, head);

  std::ifstream car(std::string(NAVGW_TESTDATA) + "/comma2k19_rav4/can.log", std::ios::binary);
  std::istringstream phone_in(phone);
  const std::vector<MergeInput> inputs{{"can.log", &car}, {"phone.log", &phone_in}};
  std::ostringstream out;
  const MergeStats stats = merge_logs(inputs, {}, out);
  EXPECT_EQ(stats.frames, 135468U + 500U);

  const std::string merged = out.str();
  can::CandumpReader reader{std::string_view(merged)};
  can::CandumpRecord r;
  std::int64_t last = 0;
  std::uint64_t n = 0;
  std::uint64_t can2 = 0;
  std::uint64_t out_of_order = 0;
  while (reader.next(r) == can::ReadResult::kRecord) {
    out_of_order += r.t_ns < last;
    last = r.t_ns;
    can2 += r.iface == "can2";
    ++n;
  }
  EXPECT_EQ(n, stats.frames);
  EXPECT_EQ(out_of_order, 0U);
  EXPECT_EQ(can2, 500U);
  EXPECT_EQ(reader.stats().bad_lines, 0U);
}

TEST(MergeLogs, RejectsUnorderedInputsBadLinesAndUnknownRenameTargets) {
  EXPECT_NE(error_of([] {
              (void)merge({{"x.log", "(2.0) can0 100#01\n(1.0) can0 100#02\n"}});
            }).find("x.log:2: earlier than the line before"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              (void)merge({{"x.log", "(1.0) can0 100#01\n(2.0) can0 1G0#02\n"}});
            }).find("x.log:2:"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              (void)merge({{"x.log", "  can0  100   [1]  01\n"}});
            }).find("x.log:1: the frame has no timestamp"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              (void)merge({{"x.log", "(1.0) can0 100#01\n"}}, {parse_interface_rename("y.log:can0=can1")});
            }).find("no input is named 'y.log'"),
            std::string::npos);
  MergeStats stats;
  (void)merge({{"x.log", "(1.0) can0 100#01\n"}}, {parse_interface_rename("can9=can1")}, &stats);
  EXPECT_EQ(stats.unused_renames, (std::vector<std::string>{"can9=can1"}));
}

// ---------------------------------------------------------------------------------------------------------
// The real binary

int run_binary(const std::string& args, const std::string& stderr_path) {
  const std::string command = std::string("'") + NAVGW_BINARY + "' " + args + " 2>'" + stderr_path + "'";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(NavgwLogCli, EncodesAndMergesFromTheCommandLine) {
  const std::filesystem::path dir = std::filesystem::path(NAVGW_TEST_OUTPUT_DIR) / "cli_log";
  std::filesystem::create_directories(dir);
  {
    std::ofstream csv(dir / "imu.csv");
    csv << kImuCsv;
  }
  const std::string dbc = std::string(NAVGW_SOURCE_DIR) + "/dbc/vehicle_sensors.dbc";
  const std::string err = (dir / "stderr.txt").string();
  ASSERT_EQ(
      run_binary(
          "log encode-csv --dbc '" + dbc + "' --message IMU_RATES --csv '" + (dir / "imu.csv").string() +
              "' --map 'RATE_X=deg(wx)' --map 'RATE_Z=deg(wz)' --interface can2 --e2e --time-offset 0.5"
              " --out '" +
              (dir / "imu.log").string() + "'",
          err),
      0)
      << slurp(err);
  const std::string imu = slurp(dir / "imu.log");
  EXPECT_EQ(imu.substr(0, 29), "(0000046409.080034) can2 170#");
  EXPECT_EQ(std::count(imu.begin(), imu.end(), '\n'), 2);

  {
    std::ofstream other(dir / "other.log");
    other << "(46409.000000) can0 0AA#0102\n(46410.000000) can0 0AA#0304\n";
  }
  ASSERT_EQ(run_binary("log merge '" + (dir / "other.log").string() + "' '" + (dir / "imu.log").string() +
                           "' --rename '" + (dir / "other.log").string() + ":can0=can5' --out '" +
                           (dir / "merged.log").string() + "'",
                       err),
            0)
      << slurp(err);
  const std::string merged = slurp(dir / "merged.log");
  EXPECT_EQ(merged.substr(0, 33), "(0000046409.000000) can5 0AA#0102");
  EXPECT_EQ(std::count(merged.begin(), merged.end(), '\n'), 4);

  // A value out of range fails with the line number on stderr and exit status 1.
  {
    std::ofstream csv(dir / "fast.csv");
    csv << "t,wx\n1,0\n2,10\n";
  }
  EXPECT_EQ(run_binary("log encode-csv --dbc '" + dbc + "' --message IMU_RATES --csv '" +
                           (dir / "fast.csv").string() + "' --map 'RATE_X=deg(wx)' --out '" +
                           (dir / "fast.log").string() + "'",
                       err),
            1);
  EXPECT_NE(slurp(err).find("fast.csv:3: RATE_X"), std::string::npos) << slurp(err);
}

}  // namespace
}  // namespace navgw::gw
