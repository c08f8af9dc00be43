#include "navgw/can/candump.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "chunked_streambuf.hpp"

namespace navgw::can {
namespace {

const std::string kTestData = NAVGW_TESTDATA;

CandumpRecord parse_ok(std::string_view line) {
  CandumpRecord r;
  const CandumpParse p = parse_candump_line(line, r);
  EXPECT_TRUE(p.ok()) << '"' << line << "\": " << describe(p.error) << " at offset " << p.offset;
  EXPECT_EQ(p.kind, CandumpLineKind::kFrame) << line;
  return r;
}

CandumpParse parse_bad(std::string_view line) {
  CandumpRecord r;
  const CandumpParse p = parse_candump_line(line, r);
  EXPECT_FALSE(p.ok()) << '"' << line << "\" was accepted";
  return p;
}

std::vector<std::uint8_t> bytes_of(const Frame& f) {
  return {f.data.begin(), f.data.begin() + f.len};
}

void expect_same_frame(const Frame& actual, const Frame& expected, const std::string& context) {
  EXPECT_EQ(actual.id, expected.id) << context;
  EXPECT_EQ(actual.extended, expected.extended) << context;
  EXPECT_EQ(actual.kind, expected.kind) << context;
  EXPECT_EQ(actual.len, expected.len) << context;
  EXPECT_EQ(actual.brs, expected.brs) << context;
  EXPECT_EQ(actual.esi, expected.esi) << context;
  if (expected.kind != FrameKind::kRemote) {
    EXPECT_EQ(bytes_of(actual), bytes_of(expected)) << context;
  }
}

std::string write_line(const CandumpRecord& r, const CandumpWriteOptions& o = {}) {
  std::array<char, kMaxCandumpLineLen> buf{};
  return {buf.data(), format_candump_line(r, o, buf.data())};
}

// Everything a reader returns, in order: records and rejected lines.
struct Outcome {
  std::vector<CandumpRecord> records;  // `iface` views die with the reader: use ifaces
  std::vector<std::string> ifaces;
  std::vector<CandumpLineError> errors;
  CandumpStats stats;
  std::vector<std::string> buses;
};

Outcome read_all(CandumpReader& reader) {
  Outcome out;
  CandumpRecord r;
  for (;;) {
    const ReadResult res = reader.next(r);
    if (res == ReadResult::kEnd) break;
    if (res == ReadResult::kBadLine) {
      out.errors.push_back(reader.last_error());
    } else {
      out.records.push_back(r);
      out.ifaces.emplace_back(r.iface);
    }
  }
  EXPECT_EQ(reader.next(r), ReadResult::kEnd) << "kEnd must be sticky";
  out.stats = reader.stats();
  for (std::size_t i = 0; i < reader.bus_count(); ++i)
    out.buses.emplace_back(reader.bus_name(i));
  return out;
}

Outcome read_text(std::string_view text, CandumpReaderOptions options = {}) {
  CandumpReader reader(text, options);
  return read_all(reader);
}

void expect_same_outcome(const Outcome& a, const Outcome& b) {
  ASSERT_EQ(a.records.size(), b.records.size());
  for (std::size_t i = 0; i < a.records.size(); ++i) {
    EXPECT_EQ(a.records[i].t_ns, b.records[i].t_ns) << i;
    EXPECT_EQ(a.records[i].line, b.records[i].line) << i;
    EXPECT_EQ(a.records[i].bus, b.records[i].bus) << i;
    EXPECT_EQ(a.ifaces[i], b.ifaces[i]) << i;
    expect_same_frame(a.records[i].frame, b.records[i].frame, "record " + std::to_string(i));
  }
  ASSERT_EQ(a.errors.size(), b.errors.size());
  for (std::size_t i = 0; i < a.errors.size(); ++i) {
    EXPECT_EQ(a.errors[i].line, b.errors[i].line);
    EXPECT_EQ(a.errors[i].column, b.errors[i].column);
    EXPECT_EQ(a.errors[i].error, b.errors[i].error);
  }
  EXPECT_EQ(a.stats.lines, b.stats.lines);
  EXPECT_EQ(a.stats.bytes, b.stats.bytes);
  EXPECT_EQ(a.buses, b.buses);
}

using testing::ChunkedStreambuf;

// ---- the log format (-L) ----

TEST(CandumpLog, ClassicLineFromCandumpL) {
  const CandumpRecord r = parse_ok("(1700000000.123456) can0 123#DEADBEEF");
  EXPECT_EQ(r.format, CandumpFormat::kLog);
  EXPECT_EQ(r.time, CandumpTime::kSeconds);
  EXPECT_EQ(r.t_ns, 1'700'000'000'123'456'000);
  EXPECT_EQ(r.iface, "can0");
  EXPECT_EQ(r.direction, FrameDirection::kUnknown);
  EXPECT_EQ(r.frame.id, 0x123U);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_EQ(r.frame.kind, FrameKind::kClassic);
  EXPECT_EQ(bytes_of(r.frame), (std::vector<std::uint8_t>{0xDE, 0xAD, 0xBE, 0xEF}));
}

TEST(CandumpLog, EveryFrameKind) {
  CandumpRecord r = parse_ok("(0000000001.000000) vcan0 18FEF100#0102");
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x18FEF100U);

  r = parse_ok("(1.0) vcan0 123##3112233");  // FD, BRS and ESI
  EXPECT_EQ(r.frame.kind, FrameKind::kFd);
  EXPECT_TRUE(r.frame.brs);
  EXPECT_TRUE(r.frame.esi);
  EXPECT_EQ(bytes_of(r.frame), (std::vector<std::uint8_t>{0x11, 0x22, 0x33}));

  r = parse_ok("(1.0) vcan0 7FF#R3");
  EXPECT_EQ(r.frame.kind, FrameKind::kRemote);
  EXPECT_EQ(r.frame.len, 3);

  // candump -l of a bus-off error frame: CAN_ERR_FLAG | CAN_ERR_BUSOFF.
  r = parse_ok("(1.0) can0 20000040#0000000000000000");
  EXPECT_EQ(r.frame.kind, FrameKind::kError);
  EXPECT_EQ(r.frame.id, 0x40U);
  EXPECT_EQ(r.frame.len, 8);
}

TEST(CandumpLog, PythonCanDirectionMarkers) {
  EXPECT_EQ(parse_ok("(1700000000.000001) can0 123#11 R").direction, FrameDirection::kRx);
  EXPECT_EQ(parse_ok("(1700000000.000001) can0 123#11 T").direction, FrameDirection::kTx);
  EXPECT_EQ(parse_ok("(0.0) 0 123##1AABB t").direction, FrameDirection::kTx);  // python-can channel "0"
  const CandumpParse p = parse_bad("(1.0) can0 123#11 X");
  EXPECT_EQ(p.error, CandumpError::kTrailingText);
  EXPECT_EQ(p.offset, 18U);
}

TEST(CandumpLog, CandumpAlignsInterfaceNamesToTheLongest) {
  // candump -L can0 can128 prints "%*s" with the longest name's width.
  const CandumpRecord r = parse_ok("(1.000000)   can0 123#");
  EXPECT_EQ(r.iface, "can0");
  EXPECT_EQ(r.frame.len, 0);
}

TEST(CandumpLog, TimestampsAreExactIntegerNanoseconds) {
  // 1700000000.123456 is not a double: the nearest one is 1700000000.1234560013. The reader never rounds.
  EXPECT_EQ(parse_ok("(1700000000.123456) c 123#").t_ns, 1'700'000'000'123'456'000);
  EXPECT_EQ(parse_ok("(0.000000001) c 123#").t_ns, 1);
  EXPECT_EQ(parse_ok("(46408.584930) c 123#").t_ns, 46'408'584'930'000);
  EXPECT_EQ(parse_ok("(1.5) c 123#").t_ns, 1'500'000'000);
  EXPECT_EQ(parse_ok("(7) c 123#").t_ns, 7'000'000'000);
  EXPECT_EQ(parse_ok("(7.) c 123#").t_ns, 7'000'000'000);
  EXPECT_EQ(parse_ok("(-1.25) c 123#").t_ns, -1'250'000'000);
  EXPECT_EQ(parse_ok("(9223372036.854775807) c 123#").t_ns, std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(parse_bad("(9223372036.854775808) c 123#").error, CandumpError::kTimestampRange);
  EXPECT_EQ(parse_bad("(9223372037) c 123#").error, CandumpError::kTimestampRange);
  EXPECT_EQ(parse_bad("(1.1234567890) c 123#").error, CandumpError::kTimestampRange);
  EXPECT_EQ(parse_bad("() c 123#").error, CandumpError::kBadTimestamp);
  EXPECT_EQ(parse_bad("(1.5 c 123#").error, CandumpError::kBadTimestamp);
  EXPECT_EQ(parse_bad("(1.5)c 123#").error, CandumpError::kBadTimestamp);
}

TEST(CandumpLog, RejectsElevenBitIdsAboveSevenFF) {
  // candump prints 11-bit ids as "%03X" of can_id & 0x7FF, so "800#" cannot come from it.
  const CandumpParse p = parse_bad("(1.0) can0 800#11");
  EXPECT_EQ(p.error, CandumpError::kBadId);
  EXPECT_EQ(p.offset, 11U);
}

// ---- the screen format (candump's default output) ----

TEST(CandumpScreen, ClassicRemoteAndExtended) {
  CandumpRecord r = parse_ok("  vcan0  123   [4]  DE AD BE EF");
  EXPECT_EQ(r.format, CandumpFormat::kScreen);
  EXPECT_EQ(r.time, CandumpTime::kNone);
  EXPECT_EQ(r.iface, "vcan0");
  EXPECT_EQ(r.frame.kind, FrameKind::kClassic);
  EXPECT_EQ(bytes_of(r.frame), (std::vector<std::uint8_t>{0xDE, 0xAD, 0xBE, 0xEF}));

  r = parse_ok("  vcan0  123   [4]  remote request");
  EXPECT_EQ(r.frame.kind, FrameKind::kRemote);
  EXPECT_EQ(r.frame.len, 4);

  r = parse_ok("  vcan0  12345678   [2]  01 02");
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.id, 0x12345678U);

  // An empty frame leaves lib.c's trailing space after "[0]".
  r = parse_ok("  vcan0  123   [0] ");
  EXPECT_EQ(r.frame.len, 0);

  // Once candump saw a 29-bit id it indents 11-bit ones.
  r = parse_ok("  vcan0       123   [1]  7F");
  EXPECT_EQ(r.frame.id, 0x123U);
}

TEST(CandumpScreen, FdFramesHaveTwoDigitLengths) {
  CandumpRecord r = parse_ok("  vcan0  123  [12]  01 02 03 04 05 06 07 08 09 0A 0B 0C");
  EXPECT_EQ(r.frame.kind, FrameKind::kFd);
  EXPECT_EQ(r.frame.len, 12);
  EXPECT_EQ(r.frame.data[11], 0x0C);
  r = parse_ok("  vcan0  123  [08]  01 02 03 04 05 06 07 08");
  EXPECT_EQ(r.frame.kind, FrameKind::kFd);  // "[08]" is FD, "[8]" classic
  EXPECT_EQ(parse_bad("  vcan0  123  [10]  01 02 03 04 05 06 07 08 09 0A").error, CandumpError::kBadLength);
  EXPECT_EQ(parse_bad("  vcan0  123   [9]  01 02 03 04 05 06 07 08 09").error, CandumpError::kBadLength);
}

TEST(CandumpScreen, ErrorFrame) {
  // lib.c right-aligns "ERRORFRAME" in 3 * (8 - len) + 13 columns after the data.
  const CandumpRecord r = parse_ok("  can0  20000004   [8]  00 04 00 00 00 00 00 00   ERRORFRAME");
  EXPECT_EQ(r.frame.kind, FrameKind::kError);
  EXPECT_EQ(r.frame.id, 0x4U);
  EXPECT_EQ(r.frame.data[1], 0x04);
}

TEST(CandumpScreen, TimestampVariants) {
  CandumpRecord r = parse_ok(" (1700000000.123456)  vcan0  123   [1]  01");  // -t a
  EXPECT_EQ(r.time, CandumpTime::kSeconds);
  EXPECT_EQ(r.t_ns, 1'700'000'000'123'456'000);
  r = parse_ok(" (2023-11-14 22:13:20.123456)  vcan0  123   [1]  01");  // -t A, read as UTC
  EXPECT_EQ(r.time, CandumpTime::kDate);
  EXPECT_EQ(r.t_ns, 1'700'000'000'123'456'000);
  r = parse_ok(" (1970-01-01 00:00:00.000000)  vcan0  123   [1]  01");
  EXPECT_EQ(r.t_ns, 0);
  r = parse_ok(" (2024-02-29 23:59:59.5)  vcan0  123   [1]  01");  // a leap day
  EXPECT_EQ(r.t_ns, 1'709'251'199'500'000'000);
  r = parse_ok(" (000.012345)  vcan0  123   [1]  01");  // -t d / -t z
  EXPECT_EQ(r.t_ns, 12'345'000);
  EXPECT_EQ(parse_bad(" (2023-02-29 00:00:00.000000)  vcan0  123   [1]  01").error, CandumpError::kBadDate);
  EXPECT_EQ(parse_bad(" (2023-11-14 24:00:00.000000)  vcan0  123   [1]  01").error, CandumpError::kBadDate);
  EXPECT_EQ(parse_bad(" (2023-11-14 22:13)  vcan0  123   [1]  01").error, CandumpError::kBadTimestamp);
  EXPECT_EQ(parse_bad(" (2263-01-01 00:00:00.000000)  vcan0  123   [1]  01").error,
            CandumpError::kTimestampRange);
}

TEST(CandumpScreen, DeltaTimestampsAccumulateWhenAsked) {
  const std::string text =
      " (000.000000)  vcan0  123   [1]  01\n"
      " (000.010000)  vcan0  123   [1]  02\n"
      " (000.012500)  vcan0  123   [1]  03\n";
  const Outcome raw = read_text(text);
  ASSERT_EQ(raw.records.size(), 3U);
  EXPECT_EQ(raw.records[2].t_ns, 12'500'000);
  const Outcome summed = read_text(text, {.accumulate_deltas = true});
  ASSERT_EQ(summed.records.size(), 3U);
  EXPECT_EQ(summed.records[1].t_ns, 10'000'000);
  EXPECT_EQ(summed.records[2].t_ns, 22'500'000);
}

TEST(CandumpScreen, ExtraInfoColumnsGiveDirectionAndFdFlags) {
  CandumpRecord r = parse_ok("  vcan0  TX B -  123  [12]  01 02 03 04 05 06 07 08 09 0A 0B 0C");
  EXPECT_EQ(r.direction, FrameDirection::kTx);
  EXPECT_TRUE(r.frame.brs);
  EXPECT_FALSE(r.frame.esi);
  r = parse_ok("  vcan0  RX - E  123  [01]  01");
  EXPECT_EQ(r.direction, FrameDirection::kRx);
  EXPECT_FALSE(r.frame.brs);
  EXPECT_TRUE(r.frame.esi);
  r = parse_ok("  vcan0  RX - -  123   [1]  01");
  EXPECT_EQ(r.frame.kind, FrameKind::kClassic);
  EXPECT_EQ(parse_bad("  vcan0  RX X -  123   [1]  01").error, CandumpError::kBadFlags);
}

TEST(CandumpScreen, AsciiColumnIsCheckedAndIgnored) {
  // -a: "%*s" of "'" in 3 * (8 - len) + 4 columns, then one character per byte ('.' if unprintable).
  const std::string pad(3 * 6 + 3, ' ');
  const CandumpRecord r = parse_ok("  vcan0  123   [2]  41 00" + pad + "'A.'");
  EXPECT_EQ(r.frame.data[0], 0x41);
  EXPECT_EQ(parse_bad("  vcan0  123   [2]  41 00" + pad + "'AB'").error, CandumpError::kTrailingText);
}

TEST(CandumpScreen, RawDlcOfEightByteFrames) {
  // candump -8 prints a classic frame's DLC 9..15 in braces; the payload is 8 bytes.
  const CandumpRecord r = parse_ok("  can0  123   {D}  01 02 03 04 05 06 07 08");
  EXPECT_EQ(r.frame.kind, FrameKind::kClassic);
  EXPECT_EQ(r.frame.len, 8);
}

TEST(CandumpScreen, MalformedLines) {
  CandumpParse p = parse_bad("  vcan0  123   [4]  DE AD BE");
  EXPECT_EQ(p.error, CandumpError::kLengthMismatch);
  EXPECT_EQ(p.offset, 28U);
  p = parse_bad("  vcan0  123   [2]  DE AD BE");
  EXPECT_EQ(p.error, CandumpError::kLengthMismatch);
  EXPECT_EQ(p.offset, 26U);
  p = parse_bad("  vcan0  123   [2]  DE A");
  EXPECT_EQ(p.error, CandumpError::kBadDataByte);
  EXPECT_EQ(p.offset, 23U);
  p = parse_bad("  vcan0  1234   [2]  DE AD");
  EXPECT_EQ(p.error, CandumpError::kBadId);
  EXPECT_EQ(p.offset, 9U);
  p = parse_bad("  vcan0  123   4  DE AD");
  EXPECT_EQ(p.error, CandumpError::kBadLength);
  EXPECT_EQ(p.offset, 15U);
  EXPECT_EQ(parse_bad("  vcan0  123   [2]  DE AD   ERRORFRAME").error, CandumpError::kTrailingText);
  EXPECT_EQ(parse_bad("  vcan0").error, CandumpError::kMissingFrame);
  EXPECT_EQ(parse_bad(" (1.0)").error, CandumpError::kMissingInterface);
  EXPECT_EQ(parse_bad("  an_interface_name_of_33_chars_xxx 123   [0] ").error,
            CandumpError::kInterfaceTooLong);
}

// ---- lines that are not frames ----

TEST(CandumpLines, BlankDropcountAndErrorDetails) {
  CandumpRecord r;
  EXPECT_EQ(parse_candump_line("", r).kind, CandumpLineKind::kBlank);
  EXPECT_EQ(parse_candump_line("   ", r).kind, CandumpLineKind::kBlank);
  const CandumpParse d =
      parse_candump_line("DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 7)", r);
  EXPECT_TRUE(d.ok());
  EXPECT_EQ(d.kind, CandumpLineKind::kDropCount);
  EXPECT_EQ(d.dropped, 3U);
  EXPECT_EQ(parse_candump_line("\tbus-off", r).kind, CandumpLineKind::kErrorDetail);

  const std::string text =
      "  can0  20000040   [8]  00 00 00 00 00 00 00 00   ERRORFRAME\n"
      "\tbus-off\n"
      "\terror-counter-tx-rx{{248}{0}}\n"
      "DROPCOUNT: dropped 1 CAN frame on 'can0' socket (total drops 1)\n"
      "\tbus-off\n"
      "  can0  123   [0] \n";
  const Outcome o = read_text(text);
  EXPECT_EQ(o.records.size(), 2U);
  EXPECT_EQ(o.stats.detail_lines, 2U);
  EXPECT_EQ(o.stats.dropcount_lines, 1U);
  EXPECT_EQ(o.stats.dropped_frames, 1U);
  ASSERT_EQ(o.errors.size(), 1U);  // a detail line after the DROPCOUNT notice has no error frame above it
  EXPECT_EQ(o.errors[0].line, 5U);
  EXPECT_EQ(o.errors[0].error, CandumpError::kUnexpectedDetail);
}

// ---- the reader ----

TEST(CandumpReader, BadLinesAreReportedWithLineAndColumnAndReadingGoesOn) {
  const std::string text =
      "(1.000000) can0 123#11\n"       // 1 ok
      "(1.000001) can0 12#11\n"        // 2 frame text: 2-digit id, column of the id
      "(1.000002 can0 123#11\n"        // 3 no ')'
      "(1.000003) can0 123#1\n"        // 4 odd hex digit count
      "\n"                             // 5 blank
      "(1.000004) can0 800#11\n"       // 6 11-bit id above 7FF
      "(1.000005) can0 123#11 X\n"     // 7 trailing text
      "(1.0000051234567) can0 123#\n"  // 8 ten fraction digits
      "(1.000006) can0\n"              // 9 no frame
      "(1.000007) can1 123#22\r\n";    // 10 ok, CRLF
  const Outcome o = read_text(text);
  ASSERT_EQ(o.records.size(), 2U);
  EXPECT_EQ(o.records[0].line, 1U);
  EXPECT_EQ(o.records[1].line, 10U);
  EXPECT_EQ(o.ifaces[1], "can1");
  EXPECT_EQ(o.records[1].bus, 1U);
  EXPECT_EQ(o.records[1].t_ns, 1'000'007'000);
  struct Expected {
    std::uint64_t line;
    std::size_t column;
    CandumpError error;
  };
  const std::vector<Expected> expected{
      {2, 17, CandumpError::kBadFrame},     {3, 10, CandumpError::kBadTimestamp},
      {4, 21, CandumpError::kBadFrame},     {6, 17, CandumpError::kBadId},
      {7, 24, CandumpError::kTrailingText}, {8, 2, CandumpError::kTimestampRange},
      {9, 16, CandumpError::kMissingFrame},
  };
  ASSERT_EQ(o.errors.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(o.errors[i].line, expected[i].line) << i;
    EXPECT_EQ(o.errors[i].column, expected[i].column) << "line " << expected[i].line;
    EXPECT_EQ(o.errors[i].error, expected[i].error) << "line " << expected[i].line;
  }
  EXPECT_EQ(o.errors[0].frame_error, FrameTextError::kBadId);
  EXPECT_EQ(o.errors[2].frame_error, FrameTextError::kBadData);
  EXPECT_EQ(o.stats.lines, 10U);
  EXPECT_EQ(o.stats.records, 2U);
  EXPECT_EQ(o.stats.bad_lines, 7U);
  EXPECT_EQ(o.stats.blank_lines, 1U);
  EXPECT_EQ(o.stats.bytes, text.size());
}

TEST(CandumpReader, LastLineWithoutNewlineAndEmptyInput) {
  EXPECT_EQ(read_text("(1.0) can0 123#11\n(2.0) can0 123#22").records.size(), 2U);
  const Outcome empty = read_text("");
  EXPECT_TRUE(empty.records.empty());
  EXPECT_EQ(empty.stats.lines, 0U);
}

TEST(CandumpReader, StreamAndMemoryAgreeAcrossChunkBoundaries) {
  std::string text;
  for (int i = 0; i < 300; ++i) {
    text += "(" + std::to_string(1000 + i) + ".000001) can" + std::to_string(i % 3) + " 1" +
            std::to_string(i % 10) + "0#0102\n";
    if (i % 50 == 7) text += "garbage line " + std::to_string(i) + "\r\n";
    if (i % 70 == 3) text += std::string(5000, 'x') + "\n";  // longer than max_line_length
  }
  text += "(9.0) can0 123#";  // no final newline
  const Outcome memory = read_text(text);
  EXPECT_EQ(memory.records.size(), 301U);
  EXPECT_EQ(memory.errors.size(), 6U + 5U);
  for (const std::size_t chunk : {1U, 7U, 64U, 4097U, 100000U}) {
    ChunkedStreambuf buf(text, chunk);
    std::istream in(&buf);
    CandumpReader reader(in);
    SCOPED_TRACE("chunk " + std::to_string(chunk));
    expect_same_outcome(read_all(reader), memory);
  }
}

TEST(CandumpReader, LinesLongerThanTheLimitAreBadLinesInBothModes) {
  const std::string text = "(1.0) can0 123#11\n" + std::string(300, ' ') + "\n(2.0) can0 123#22\n" +
                           std::string(70000, 'y');  // longer than the stream buffer, no newline
  const CandumpReaderOptions options{.max_line_length = 200};
  const Outcome memory = read_text(text, options);
  ASSERT_EQ(memory.records.size(), 2U);
  ASSERT_EQ(memory.errors.size(), 2U);
  EXPECT_EQ(memory.errors[0].line, 2U);
  EXPECT_EQ(memory.errors[0].error, CandumpError::kLineTooLong);
  EXPECT_EQ(memory.errors[1].line, 4U);
  std::istringstream in(text);
  CandumpReader reader(in, options);
  expect_same_outcome(read_all(reader), memory);
  EXPECT_EQ(reader.stats().bytes, text.size());
  EXPECT_THROW(CandumpReader(std::string_view{}, {.max_line_length = kMaxLineLengthLimit + 1}),
               std::invalid_argument);
}

TEST(CandumpReader, InternsAtMostTheInterfaceLimit) {
  std::string text;
  for (std::size_t i = 0; i <= kMaxInterfaces; ++i)
    text += "(1.0) bus" + std::to_string(i) + " 123#\n";
  text += "(1.0) bus7 123#\n";
  const Outcome o = read_text(text);
  EXPECT_EQ(o.records.size(), kMaxInterfaces + 1);
  ASSERT_EQ(o.errors.size(), 1U);
  EXPECT_EQ(o.errors[0].error, CandumpError::kTooManyInterfaces);
  EXPECT_EQ(o.errors[0].line, kMaxInterfaces + 1);
  EXPECT_EQ(o.errors[0].column, 7U);
  EXPECT_EQ(o.records.back().bus, 7U);
  EXPECT_EQ(o.ifaces.back(), "bus7");
}

// Generates `count` log lines on demand, one per underflow: the text never exists as a whole.
class GeneratedLog : public std::streambuf {
 public:
  explicit GeneratedLog(std::uint64_t count) : count_(count) {}
  [[nodiscard]] std::uint64_t bytes() const noexcept { return bytes_; }

 protected:
  int_type underflow() override {
    if (next_ == count_) return traits_type::eof();
    const std::uint64_t i = next_++;
    const int n =
        std::snprintf(line_.data(), line_.size(), "(%010llu.%06llu) can%llu %03llX#%016llX\n",
                      static_cast<unsigned long long>(1'600'000'000 + i / 1'000'000),
                      static_cast<unsigned long long>(i % 1'000'000), static_cast<unsigned long long>(i % 4),
                      static_cast<unsigned long long>(i % 0x800),
                      static_cast<unsigned long long>(i * 0x9E3779B97F4A7C15ULL));
    bytes_ += static_cast<std::uint64_t>(n);
    setg(line_.data(), line_.data(), line_.data() + n);
    return traits_type::to_int_type(line_[0]);
  }

 private:
  std::uint64_t count_;
  std::uint64_t next_ = 0;
  std::uint64_t bytes_ = 0;
  std::array<char, 96> line_{};
};

TEST(CandumpReader, StreamsInConstantMemory) {
  // GIVEN a million generated lines (~46 MB, fed one line at a time, never materialised)
  constexpr std::uint64_t kLines = 1'000'000;
  GeneratedLog log(kLines);
  std::istream in(&log);
  CandumpReader reader(in);
  const std::size_t capacity = reader.buffer_capacity();
  // WHEN all are read
  CandumpRecord r;
  std::uint64_t i = 0;
  bool all_match = true;
  while (reader.next(r) == ReadResult::kRecord) {
    const std::int64_t t_ns = (1'600'000'000 + static_cast<std::int64_t>(i / 1'000'000)) * 1'000'000'000 +
                              static_cast<std::int64_t>(i % 1'000'000) * 1000;
    const std::uint64_t payload = i * 0x9E3779B97F4A7C15ULL;
    all_match = all_match && r.t_ns == t_ns && r.frame.id == i % 0x800 && r.bus == i % 4 &&
                r.frame.len == 8 && r.frame.data[0] == static_cast<std::uint8_t>(payload >> 56) &&
                r.frame.data[7] == static_cast<std::uint8_t>(payload);
    ++i;
  }
  // THEN every line came back in order, with the same fixed buffer throughout
  EXPECT_TRUE(all_match);
  EXPECT_EQ(i, kLines);
  EXPECT_EQ(reader.stats().bad_lines, 0U);
  EXPECT_EQ(reader.stats().bytes, log.bytes());
  EXPECT_EQ(reader.buffer_capacity(), capacity);
  EXPECT_EQ(reader.bus_count(), 4U);
}

class ThrowingBuf : public std::streambuf {
 protected:
  int_type underflow() override {
    if (served_) throw std::runtime_error("device unplugged");
    served_ = true;
    static char line[] = "(1.0) can0 123#11\n";
    setg(line, line, line + sizeof line - 1);
    return traits_type::to_int_type(line[0]);
  }

 private:
  bool served_ = false;
};

TEST(CandumpReader, AThrowingStreamEndsTheInput) {
  ThrowingBuf buf;
  std::istream in(&buf);
  CandumpReader reader(in);
  const Outcome o = read_all(reader);
  EXPECT_EQ(o.records.size(), 1U);
  EXPECT_TRUE(reader.stream_failed());
}

// ---- writing ----

TEST(CandumpWriter, LogLinesAsCandumpPrintsThem) {
  CandumpRecord r;
  r.t_ns = 1'700'000'000'123'456'789;
  r.iface = "can0";
  r.frame = parse_ok("(0) x 123#DEADBEEF").frame;
  EXPECT_EQ(write_line(r), "(1700000000.123456) can0 123#DEADBEEF");  // truncated to microseconds
  EXPECT_EQ(write_line(r, {.subsecond_digits = 9}), "(1700000000.123456789) can0 123#DEADBEEF");
  r.t_ns = 1'000'001'000;
  EXPECT_EQ(write_line(r), "(0000000001.000001) can0 123#DEADBEEF");
  EXPECT_EQ(write_line(r, {.iface_width = 6}), "(0000000001.000001)   can0 123#DEADBEEF");
  r.direction = FrameDirection::kRx;
  EXPECT_EQ(write_line(r, {.direction = true}), "(0000000001.000001) can0 123#DEADBEEF R");
  r.t_ns = -1'500'000'000;
  EXPECT_EQ(write_line(r), "(-0000000001.500000) can0 123#DEADBEEF");
  r.iface = "";
  EXPECT_EQ(write_line(r), "");
}

TEST(CandumpWriter, ScreenLinesAsCandumpPrintsThem) {
  CandumpRecord r;
  r.t_ns = 1'700'000'000'123'456'000;
  r.iface = "vcan0";
  r.frame = parse_ok("(0) x 123#DEADBEEF").frame;
  CandumpWriteOptions o{.format = CandumpFormat::kScreen};
  EXPECT_EQ(write_line(r, o), "  vcan0  123   [4]  DE AD BE EF");
  o.screen_time = ScreenTime::kAbsolute;
  EXPECT_EQ(write_line(r, o), " (1700000000.123456)  vcan0  123   [4]  DE AD BE EF");
  o.screen_time = ScreenTime::kDate;
  EXPECT_EQ(write_line(r, o), " (2023-11-14 22:13:20.123456)  vcan0  123   [4]  DE AD BE EF");
  o.screen_time = ScreenTime::kRelative;
  r.t_ns = 12'345'000;
  EXPECT_EQ(write_line(r, o), " (000.012345)  vcan0  123   [4]  DE AD BE EF");
  o.screen_time = ScreenTime::kNone;

  r.frame = parse_ok("(0) x 123#R4").frame;
  EXPECT_EQ(write_line(r, o), "  vcan0  123   [4]  remote request");
  r.frame = parse_ok("(0) x 20000004#0004000000000000").frame;
  EXPECT_EQ(write_line(r, o), "  vcan0  20000004   [8]  00 04 00 00 00 00 00 00   ERRORFRAME");
  r.frame = parse_ok("(0) x 123##1010203").frame;
  EXPECT_EQ(write_line(r, o), "  vcan0  123  [03]  01 02 03");
  o.direction = true;
  r.direction = FrameDirection::kTx;
  EXPECT_EQ(write_line(r, o), "  vcan0  TX B -  123  [03]  01 02 03");
  o.direction = false;
  r.frame = parse_ok("(0) x 123#").frame;
  EXPECT_EQ(write_line(r, o), "  vcan0  123   [0] ");
  o.indent_sff = true;
  o.iface_width = 6;
  EXPECT_EQ(write_line(r, o), "   vcan0       123   [0] ");
}

// Random frames of every kind through every format and back (seed printed on failure).
TEST(CandumpWriter, WriteReadRoundTrip) {
  constexpr std::uint32_t kSeed = 20240517;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  std::mt19937_64 rng(kSeed);
  const auto uniform = [&](std::uint64_t n) { return rng() % n; };
  const std::array<std::string_view, 3> ifaces{"can0", "vcan12", "a_32_character_interface_name_xx"};
  constexpr std::array<std::uint8_t, 16> kFdLengths{0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};

  std::vector<CandumpWriteOptions> variants;
  for (const int digits : {6, 9}) {
    variants.push_back({.subsecond_digits = digits});
    variants.push_back({.subsecond_digits = digits, .direction = true});
    for (const ScreenTime st :
         {ScreenTime::kNone, ScreenTime::kAbsolute, ScreenTime::kDate, ScreenTime::kRelative})
      for (const bool extra : {false, true})
        variants.push_back({.format = CandumpFormat::kScreen,
                            .screen_time = st,
                            .subsecond_digits = digits,
                            .iface_width = 8,
                            .direction = extra,
                            .indent_sff = extra});
  }

  for (int n = 0; n < 4000; ++n) {
    CandumpRecord in;
    in.t_ns = static_cast<std::int64_t>(uniform(4'000'000'000'000'000'000ULL));
    in.iface = ifaces[uniform(ifaces.size())];
    in.direction = uniform(2) == 0 ? FrameDirection::kRx : FrameDirection::kTx;
    Frame& f = in.frame;
    switch (uniform(4)) {
      case 0:
        f.kind = FrameKind::kClassic;
        f.len = static_cast<std::uint8_t>(uniform(9));
        break;
      case 1:
        f.kind = FrameKind::kFd;
        f.len = kFdLengths[uniform(kFdLengths.size())];
        f.brs = uniform(2) == 0;
        f.esi = uniform(2) == 0;
        break;
      case 2:
        f.kind = FrameKind::kRemote;
        f.len = static_cast<std::uint8_t>(uniform(9));
        break;
      default:
        f.kind = FrameKind::kError;
        f.len = 8;
        break;
    }
    f.extended = f.kind != FrameKind::kError && uniform(2) == 0;
    f.id = static_cast<std::uint32_t>(f.kind == FrameKind::kError ? uniform(0x200)
                                                                  : uniform(f.extended ? 0x20000000 : 0x800));
    if (f.kind != FrameKind::kRemote)
      for (std::size_t i = 0; i < f.len; ++i)
        f.data[i] = static_cast<std::uint8_t>(uniform(256));

    const CandumpWriteOptions& o = variants[static_cast<std::size_t>(n) % variants.size()];
    const std::string line = write_line(in, o);
    ASSERT_FALSE(line.empty());
    const CandumpRecord out = parse_ok(line);
    const bool screen = o.format == CandumpFormat::kScreen;
    const bool timed = !screen || o.screen_time != ScreenTime::kNone;
    const std::int64_t unit = o.subsecond_digits == 6 ? 1000 : 1;
    EXPECT_EQ(out.t_ns, timed ? in.t_ns - in.t_ns % unit : 0) << line;
    EXPECT_EQ(out.iface, in.iface) << line;
    EXPECT_EQ(out.format, o.format) << line;
    EXPECT_EQ(out.direction, o.direction ? in.direction : FrameDirection::kUnknown) << line;
    Frame expected = in.frame;
    if (screen && !o.direction) expected.brs = expected.esi = false;  // only -x shows the FD flags
    expect_same_frame(out.frame, expected, line);
  }
}

TEST(CandumpWriter, StreamWriterWritesLines) {
  std::ostringstream os;
  CandumpWriter writer(os);
  CandumpRecord r;
  r.iface = "can0";
  r.t_ns = 5'000'000;
  r.frame = parse_ok("(0) x 123#01").frame;
  EXPECT_TRUE(writer.write(r));
  r.iface = "";
  EXPECT_FALSE(writer.write(r));
  EXPECT_EQ(os.str(), "(0000000000.005000) can0 123#01\n");
}

// ---- the real logs in testdata/ ----

Outcome read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.is_open()) << path;
  CandumpReader reader(in);
  return read_all(reader);
}

TEST(CandumpRealLogs, Rav4LogReadsWithoutBadLines) {
  const Outcome o = read_file(kTestData + "/comma2k19_rav4/can.log");
  EXPECT_EQ(o.records.size(), 135'468U);
  EXPECT_TRUE(o.errors.empty());
  EXPECT_EQ(o.buses, (std::vector<std::string>{"can0", "can128", "can1", "can129"}));
  std::map<std::string, std::size_t> per_bus;
  for (const std::string& iface : o.ifaces)
    ++per_bus[iface];
  std::uint64_t payload_bytes = 0;
  for (const CandumpRecord& r : o.records)
    payload_bytes += r.frame.len;
  EXPECT_EQ(per_bus["can0"], 53'800U);
  EXPECT_EQ(per_bus["can1"], 45'000U);
  EXPECT_EQ(per_bus["can128"], 12'434U);
  EXPECT_EQ(per_bus["can129"], 24'234U);
  EXPECT_EQ(payload_bytes, 956'577U);
  ASSERT_FALSE(o.records.empty());
  EXPECT_EQ(o.records.front().t_ns, 46'408'584'930'000);
  EXPECT_EQ(o.records.back().t_ns, 46'468'577'630'000);
  EXPECT_EQ(o.records.back().frame.id, 0x260U);
}

TEST(CandumpRealLogs, CssCanmodLogsReadWithoutBadLines) {
  struct Expected {
    const char* file;
    std::size_t frames;
    std::size_t extended;
    std::uint64_t payload_bytes;
  };
  // The first 100,000 frames of each drive (testdata/css_canmod_gps/PROVENANCE.md); the expectations come
  // from awk over the text: lines, 8-hex-digit ids, payload hex digits / 2.
  for (const Expected& e : {Expected{"session164.log", 100'000, 1'655, 782'818},
                            Expected{"session165.log", 100'000, 1'654, 782'862}}) {
    SCOPED_TRACE(e.file);
    const Outcome o = read_file(kTestData + "/css_canmod_gps/" + e.file);
    EXPECT_EQ(o.records.size(), e.frames);
    EXPECT_TRUE(o.errors.empty());
    EXPECT_EQ(o.buses, (std::vector<std::string>{"can1", "can2"}));
    std::size_t extended = 0;
    std::uint64_t payload_bytes = 0;
    for (const CandumpRecord& r : o.records) {
      extended += r.frame.extended ? 1U : 0U;
      payload_bytes += r.frame.len;
    }
    EXPECT_EQ(extended, e.extended);
    EXPECT_EQ(payload_bytes, e.payload_bytes);
  }
}

TEST(CandumpRealLogs, Rav4LogRewritesByteForByte) {
  // candump -L pads the seconds to 10 digits ("%010lu"); the RAV4 log, converted from another format, has
  // 5. The rewrite must be the original with its seconds padded, and otherwise identical.
  std::ifstream in(kTestData + "/comma2k19_rav4/can.log", std::ios::binary);
  std::stringstream original;
  original << in.rdbuf();
  const std::string text = original.str();
  CandumpReader reader(std::string_view{text});
  std::ostringstream rewritten;
  CandumpWriter writer(rewritten);
  CandumpRecord r;
  while (reader.next(r) == ReadResult::kRecord)
    ASSERT_TRUE(writer.write(r));
  std::string padded;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    padded += "(00000" + line.substr(1) + "\n";
  EXPECT_EQ(rewritten.str(), padded);
}

// ---- the fuzzer's seed corpus, as a regression test ----

TEST(CandumpFuzzCorpus, EverySeedReadsTheSameFromMemoryAndStream) {
  const std::filesystem::path dir =
      std::filesystem::path(NAVGW_SOURCE_DIR) / "can_protocol/fuzz/corpus/candump";
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string data = ss.str();
    SCOPED_TRACE(entry.path().filename().string());
    const Outcome memory = read_text(data);
    EXPECT_EQ(memory.stats.bytes, data.size());
    EXPECT_EQ(memory.stats.lines, memory.stats.records + memory.stats.bad_lines + memory.stats.blank_lines +
                                      memory.stats.detail_lines + memory.stats.dropcount_lines);
    ChunkedStreambuf buf(data, 13);
    std::istream stream(&buf);
    CandumpReader reader(stream);
    expect_same_outcome(read_all(reader), memory);
    ++files;
  }
  EXPECT_GE(files, 5U);
}

}  // namespace
}  // namespace navgw::can
