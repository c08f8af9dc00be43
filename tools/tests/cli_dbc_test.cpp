#include "navgw/tools/dbc_commands.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "json_reader.hpp"
#include "navgw/can/dbc_parser.hpp"
#include "navgw/tools/input_error.hpp"

namespace navgw::gw {
namespace {

using testing::HasSubstr;
using testing::Not;

std::shared_ptr<const can::Database> parse_ok(const std::string& text) {
  can::DbcParseResult r = can::parse_dbc(text, "test.dbc");
  for (const can::DbcDiagnostic& e : r.errors)
    ADD_FAILURE() << e.to_string();
  return r.database;
}

// BASIC has a VAL_ label in Latin-1 ("caf\xE9", not UTF-8) to check the JSON escaping.
const std::string kDbc = std::string(R"(VERSION ""
NS_ :
BS_:
BU_: ECU GW

BO_ 256 BASIC: 8 ECU
 SG_ SPEED : 7|16@0+ (0.01,0) [0|250] "km/h" GW
 SG_ GEAR : 16|3@1+ (1,0) [0|5] "" GW
 SG_ TEMP : 24|8@1- (1,0) [-40|40] "degC" GW

BO_ 2566848512 EXT29: 2 ECU
 SG_ VALUE : 0|16@1+ (0.5,0) [0|0] "" GW

VAL_ 256 GEAR 0 "P" 3 "D" 7 "caf)") +
                         "\xE9" + R"(";
)";

// A second network with only message 0x200, for the bus-binding tests.
const std::string kOtherDbc = R"(VERSION ""
NS_ :
BS_:
BU_: ECU

BO_ 512 OTHER: 1 ECU
 SG_ X : 0|8@1+ (1,0) [0|0] "" ECU
)";

can::CandumpRecord record_of(std::string_view line) {
  can::CandumpRecord r;
  const can::CandumpParse p = can::parse_candump_line(line, r);
  EXPECT_TRUE(p.ok()) << line << ": " << can::describe(p.error);
  return r;
}

std::string decode_line(FrameDecoder& decoder, std::string_view line) {
  std::string out;
  EXPECT_TRUE(decoder.decode(record_of(line), out)) << line;
  return out;
}

FrameDecoder basic_decoder(DecodeFormat format = DecodeFormat::kJson) {
  DecodeOptions options;
  options.format = format;
  return FrameDecoder({{"test.dbc", "", parse_ok(kDbc)}}, options);
}

TEST(DbcDecode, JsonLineWithSignalsAndLabels) {
  FrameDecoder decoder = basic_decoder();
  // SPEED = 0x0E10 * 0.01 = 36 km/h, GEAR = 3 ("D"), TEMP = 0xD8 = -40 degC (at its minimum, in range)
  EXPECT_EQ(decode_line(decoder, "(1700000000.123456) can0 100#0E1003D800000000"),
            R"({"t":1700000000.123456,"bus":"can0","id":256,"extended":false,"name":"BASIC",)"
            R"("signals":{"SPEED":36,"GEAR":3,"TEMP":-40},"labels":{"GEAR":"D"}})"
            "\n");
}

TEST(DbcDecode, JsonReportsMissingSignalsAndLengthAndRangeErrors) {
  FrameDecoder decoder = basic_decoder();
  // Two bytes: GEAR and TEMP are not in the frame.
  EXPECT_EQ(decode_line(decoder, "(1.000001) can0 100#0E10"),
            R"({"t":1.000001,"bus":"can0","id":256,"extended":false,"name":"BASIC","signals":{"SPEED":36},)"
            R"("missing":["GEAR","TEMP"],"errors":["length: 2 bytes, the DBC says 8"]})"
            "\n");
  // TEMP = 127 is outside [-40, 40]; GEAR = 7 is outside [0, 5] but labelled, so not an error. The Latin-1
  // byte of the label, not UTF-8, comes out as U+FFFD (text_escape.hpp's rule).
  EXPECT_EQ(decode_line(decoder, "(2.000000) can0 100#0E10077F00000000"),
            R"({"t":2.000000,"bus":"can0","id":256,"extended":false,"name":"BASIC",)"
            R"("signals":{"SPEED":36,"GEAR":7,"TEMP":127},"labels":{"GEAR":"caf)"
            "\xEF\xBF\xBD"
            R"("},"errors":["range: TEMP = 127 is outside [-40, 40]"]})"
            "\n");
  EXPECT_EQ(decoder.summary().decoded, 2U);
  EXPECT_EQ(decoder.summary().frames_with_errors, 2U);
}

TEST(DbcDecode, JsonLinesStayJsonWhenTheDbcIsNotUtf8) {
  // GIVEN the Latin-1 label of BASIC, WHEN a frame shows it, THEN the line parses with U+FFFD in its place
  FrameDecoder decoder = basic_decoder();
  const test::Json j = test::parse_json(decode_line(decoder, "(2.000000) can0 100#0E10070000000000"));
  EXPECT_EQ(j["labels"]["GEAR"].string, "caf\xEF\xBF\xBD");
}

TEST(DbcDecode, ExtendedIdsAndLinesWithoutTimestamps) {
  FrameDecoder decoder = basic_decoder();
  // candump's screen format has no time: "t" is null.
  EXPECT_EQ(decode_line(decoder, "  vcan1  18FF0000   [2]  10 00"),
            R"({"t":null,"bus":"vcan1","id":419364864,"extended":true,"name":"EXT29","signals":{"VALUE":8}})"
            "\n");
}

TEST(DbcDecode, TextFormatLikeCantools) {
  FrameDecoder decoder = basic_decoder(DecodeFormat::kText);
  EXPECT_EQ(
      decode_line(decoder, "(1700000000.123456) can0 100#0E1003D800000000"),
      "(1700000000.123456) can0 100#0E1003D800000000 :: BASIC(SPEED: 36 km/h, GEAR: 'D', TEMP: -40 degC)\n");
  EXPECT_EQ(decode_line(decoder, "(3.000000) can0 100#0E10"),
            "(3.000000) can0 100#0E10 :: BASIC(SPEED: 36 km/h) !! length: 2 bytes, the DBC says 8\n");
}

TEST(DbcDecode, UnknownIdsAndRemoteFramesAreSkippedAndCounted) {
  FrameDecoder decoder = basic_decoder();
  std::string out;
  EXPECT_FALSE(decoder.decode(record_of("(1.0) can0 123#00"), out));
  EXPECT_FALSE(decoder.decode(record_of("(1.0) can0 123#01"), out));
  EXPECT_FALSE(decoder.decode(record_of("(1.0) can0 12345678#01"), out));
  EXPECT_FALSE(decoder.decode(record_of("(1.0) can0 100#R"), out));
  EXPECT_TRUE(out.empty());
  const DecodeSummary& s = decoder.summary();
  EXPECT_EQ(s.frames, 4U);
  EXPECT_EQ(s.unknown, 3U);
  EXPECT_EQ(s.not_data, 1U);
  EXPECT_EQ((s.unknown_ids.at({false, 0x123})), 2U);
  EXPECT_EQ(format_summary(s),
            "4 frames: 0 decoded (0 with errors), 3 with an unknown id (2 ids: 123 x2, 12345678 x1), "
            "1 remote/error frames, 0 bad lines");
}

TEST(DbcDecode, DbcsBoundToABusOnlyDecodeThatBus) {
  // GIVEN kOtherDbc bound to can1 and kDbc for every other bus
  FrameDecoder decoder({{"other.dbc", "can1", parse_ok(kOtherDbc)}, {"test.dbc", "", parse_ok(kDbc)}}, {});
  std::string out;
  EXPECT_TRUE(decoder.decode(record_of("(1.0) can1 200#05"), out));
  EXPECT_THAT(out, HasSubstr(R"("name":"OTHER")"));
  out.clear();
  EXPECT_FALSE(decoder.decode(record_of("(1.0) can1 100#0E1003D800000000"), out));  // not on can1
  EXPECT_FALSE(decoder.decode(record_of("(1.0) can0 200#05"), out));                // not on can0
  EXPECT_TRUE(decoder.decode(record_of("(1.0) can0 100#0E1003D800000000"), out));
  EXPECT_TRUE(decoder.decode(record_of("(1.0) can2 100#0E1003D800000000"), out));
  EXPECT_EQ(decoder.summary().unknown, 2U);
}

TEST(DbcDecode, BusBindingArguments) {
  EXPECT_EQ(parse_bus_binding("can0=a.dbc"), (std::pair<std::string, std::string>{"can0", "a.dbc"}));
  EXPECT_EQ(parse_bus_binding("vcan0=dir/x=y.dbc"),
            (std::pair<std::string, std::string>{"vcan0", "dir/x=y.dbc"}));
  EXPECT_THROW((void)parse_bus_binding("can0"), InputError);
  EXPECT_THROW((void)parse_bus_binding("=a.dbc"), InputError);
  EXPECT_THROW((void)parse_bus_binding("can0="), InputError);
  EXPECT_THROW(FrameDecoder({}, {}), InputError);
}

const std::string kRav4 = std::string(NAVGW_TESTDATA) + "/comma2k19_rav4/";

TEST(DbcDecode, ToyotaChecksumsAreCheckedAndFlagged) {
  DecodeOptions options;
  options.checksum = *can::parse_e2e_algorithm("toyota");
  FrameDecoder decoder({{"rav4.dbc", "can0", load_dbc_or_throw(kRav4 + "toyota_rav4_2017.dbc")}}, options);
  // SPEED (0xB4): checksum = (0x00 + 0xB4 + 8 + 0x1D + 0x0B + 0x7A) & 0xFF = 0x5E, as sent.
  EXPECT_THAT(decode_line(decoder, "(46408.584954) can0 0B4#000000001D0B7A5E"), Not(HasSubstr("errors")));
  const std::string corrupted = decode_line(decoder, "(46408.594954) can0 0B4#000000001D0B7A5F");
  EXPECT_THAT(corrupted, HasSubstr(R"("errors":["checksum: )"));
  EXPECT_THAT(corrupted, HasSubstr("(0x5F, expected 0x5E)"));
}

TEST(DbcDecode, EveryToyotaChecksumOfTheRav4LogValidates) {
  DecodeOptions options;
  options.checksum = *can::parse_e2e_algorithm("toyota");
  FrameDecoder decoder({{"rav4.dbc", "can0", load_dbc_or_throw(kRav4 + "toyota_rav4_2017.dbc")}}, options);
  EXPECT_THAT(decoder.e2e_problems(), testing::IsEmpty());
  std::ifstream log(kRav4 + "can.log");
  ASSERT_TRUE(log.good());
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  ASSERT_NE(out, nullptr);
  ASSERT_NE(err, nullptr);
  const DecodeSummary s = decode_log(log, "can.log", decoder, out, err, false);
  EXPECT_EQ(s.frames, 135468U);
  // can0 frames whose id the DBC lists (counted independently with awk over the log and the BO_ lines).
  EXPECT_EQ(s.decoded, 37680U);
  EXPECT_EQ(s.bad_lines, 0U);
  std::rewind(out);
  std::size_t with_checksum = 0;
  std::size_t e2e_errors = 0;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), out) != nullptr) {
    const std::string_view line(buf.data());
    if (line.find("\"CHECKSUM\":") != std::string_view::npos) ++with_checksum;
    if (line.find("\"checksum: ") != std::string_view::npos ||
        line.find("\"counter: ") != std::string_view::npos ||
        line.find("\"e2e: ") != std::string_view::npos) {
      ++e2e_errors;
    }
  }
  std::fclose(out);
  std::fclose(err);
  EXPECT_GT(with_checksum, 10000U);
  EXPECT_EQ(e2e_errors, 0U);
}

TEST(DbcDecode, DecodeLogReportsBadLinesWithTheirLineNumbers) {
  FrameDecoder decoder = basic_decoder();
  std::istringstream in("(1.000000) can0 100#0E1003D800000000\n(1.1) can0 100#0E1\n\n(1.2) can0 123#00\n");
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  ASSERT_NE(out, nullptr);
  ASSERT_NE(err, nullptr);
  const DecodeSummary s = decode_log(in, "x.log", decoder, out, err, true);
  EXPECT_EQ(s.frames, 2U);
  EXPECT_EQ(s.decoded, 1U);
  EXPECT_EQ(s.bad_lines, 1U);
  const auto read_all = [](std::FILE* f) {
    std::rewind(f);
    std::string text;
    for (int c = std::fgetc(f); c != EOF; c = std::fgetc(f))
      text += static_cast<char>(c);
    std::fclose(f);
    return text;
  };
  EXPECT_THAT(read_all(out), testing::StartsWith(R"({"t":1.000000,"bus":"can0","id":256,)"));
  EXPECT_THAT(read_all(err), testing::StartsWith("x.log:2:"));
}

// ---------------------------------------------------------------------------------------------------------
// encode

TEST(DbcEncode, SignalsByNameAndByLabel) {
  const can::Codec codec(parse_ok(kDbc));
  std::vector<std::string> warnings;
  EXPECT_EQ(
      encode_frame(codec, "BASIC", {"SPEED=36", "GEAR=D", "TEMP=-40"}, can::RangePolicy::kReject, warnings),
      "100#0E1003D800000000");
  EXPECT_EQ(encode_frame(codec, "0x100", {"SPEED=36"}, can::RangePolicy::kReject, warnings),
            "100#0E10000000000000");
  EXPECT_EQ(encode_frame(codec, "256", {}, can::RangePolicy::kReject, warnings), "100#0000000000000000");
  // An id above 0x7FF, or written with 8 hex digits, is a 29-bit id.
  EXPECT_EQ(encode_frame(codec, "0x18FF0000", {"VALUE=8"}, can::RangePolicy::kReject, warnings),
            "18FF0000#1000");
  EXPECT_TRUE(warnings.empty());
}

TEST(DbcEncode, ErrorsNameTheProblem) {
  const can::Codec codec(parse_ok(kDbc));
  std::vector<std::string> warnings;
  const auto error_of = [&](std::string_view message, const std::vector<std::string>& values) {
    try {
      (void)encode_frame(codec, message, values, can::RangePolicy::kReject, warnings);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of("NOPE", {}), HasSubstr("unknown message 'NOPE'"));
  EXPECT_THAT(error_of("0x101", {}), HasSubstr("unknown message"));
  EXPECT_THAT(error_of("BASIC", {"SPED=1"}),
              HasSubstr("BASIC has no signal 'SPED'; its signals: SPEED, GEAR, TEMP"));
  EXPECT_THAT(error_of("BASIC", {"SPEED"}), HasSubstr("expected SIGNAL=VALUE"));
  EXPECT_THAT(error_of("BASIC", {"SPEED=1", "SPEED=2"}), HasSubstr("given twice"));
  EXPECT_THAT(error_of("BASIC", {"GEAR=X"}), HasSubstr("nor one of its labels (P, D, caf"));
  EXPECT_THAT(error_of("BASIC", {"SPEED=fast"}), HasSubstr("'fast' is not a number"));
  EXPECT_THAT(error_of("BASIC", {"SPEED=300"}),
              HasSubstr("signal SPEED: 300 is outside [0, 250] km/h and its 16-bit unsigned field"));
}

TEST(DbcEncode, SaturationIsAWarning) {
  const can::Codec codec(parse_ok(kDbc));
  std::vector<std::string> warnings;
  // 300 km/h saturates to 250 km/h = raw 25000 = 0x61A8.
  EXPECT_EQ(encode_frame(codec, "BASIC", {"SPEED=300"}, can::RangePolicy::kSaturate, warnings),
            "100#61A8000000000000");
  ASSERT_EQ(warnings.size(), 1U);
  EXPECT_THAT(warnings[0], HasSubstr("signal SPEED: 300 saturated to 250"));
}

// ---------------------------------------------------------------------------------------------------------
// dump and lint

TEST(DbcDump, MessagesAndSignalTables) {
  const std::string text = dump_database(*parse_ok(kDbc));
  EXPECT_THAT(text, HasSubstr("0x100  BASIC  8 bytes  tx ECU\n"));
  EXPECT_THAT(text, HasSubstr("0x18FF0000  EXT29  2 bytes  29-bit  tx ECU\n"));
  // Columns are aligned: the header and the rows start each column at the same offset.
  EXPECT_THAT(text, HasSubstr("  signal  bits     type      factor  offset  min  max  unit  mux  labels\n"
                              "  SPEED   7|16@0+  unsigned  0.01    0       0    250  km/h  -    -\n"
                              "  GEAR    16|3@1+  unsigned  1       0       0    5    -     -    3\n"
                              "  TEMP    24|8@1-  signed    1       0       -40  40   degC  -    -\n"));
  EXPECT_THAT(text, HasSubstr("2 messages, 4 signals\n"));
}

TEST(DbcDump, MultiplexingColumn) {
  const std::string text = dump_database(*parse_ok(R"(VERSION ""
NS_ :
BS_:
BU_: ECU
BO_ 769 EXTMUX: 8 ECU
 SG_ S1 M : 0|4@1+ (1,0) [0|0] "" ECU
 SG_ S2 m1M : 4|4@1+ (1,0) [0|0] "" ECU
 SG_ X m2 : 8|8@1+ (1,0) [0|0] "" ECU
SG_MUL_VAL_ 769 S2 S1 1-1;
SG_MUL_VAL_ 769 X S2 2-3, 5-5;
)"));
  EXPECT_THAT(text, HasSubstr("  S1      0|4@1+  unsigned  1       0       0    0    -     M         -\n"
                              "  S2      4|4@1+  unsigned  1       0       0    0    -     M S1=1    -\n"
                              "  X       8|8@1+  unsigned  1       0       0    0    -     S2=2-3,5  -\n"));
}

TEST(DbcLint, ErrorsAndWarningsWithLocations) {
  const std::filesystem::path dir(NAVGW_TEST_OUTPUT_DIR);
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    const std::string path = (dir / name).string();
    std::ofstream(path) << text;
    return path;
  };
  const std::string header = "VERSION \"\"\nNS_ :\nBS_:\nBU_: ECU\n";
  // GIVEN a signal that needs 3 bytes of a 2-byte message (line 6): a warning, the file still loads.
  const std::string warn = write("lint_warning.dbc", header +
                                                         "BO_ 256 OK: 2 ECU\n"
                                                         " SG_ BEYOND : 8|16@1+ (1,0) [0|0] \"\" ECU\n");
  LintReport report = lint_dbc(warn);
  EXPECT_EQ(report.errors, 0U);
  EXPECT_GE(report.warnings, 1U);
  EXPECT_THAT(report.text, HasSubstr(warn + ":6:"));
  EXPECT_THAT(report.text, HasSubstr(": warning: "));
  EXPECT_THAT(report.text,
              HasSubstr(warn + ": 0 error(s), " + std::to_string(report.warnings) + " warning(s)\n"));
  // GIVEN a message without ':' after its name (line 5): an error.
  const std::string bad = write("lint_error.dbc", header + "BO_ 257 BAD 8 ECU\n");
  report = lint_dbc(bad);
  EXPECT_GE(report.errors, 1U);
  EXPECT_THAT(report.text, HasSubstr(bad + ":5:"));
  EXPECT_THAT(report.text, HasSubstr(": error: "));
  EXPECT_THROW((void)load_dbc_or_throw(bad), InputError);
  // A missing file is an error too.
  EXPECT_GE(lint_dbc((dir / "does_not_exist.dbc").string()).errors, 1U);
}

}  // namespace
}  // namespace navgw::gw
