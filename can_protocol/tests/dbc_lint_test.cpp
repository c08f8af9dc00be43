// Warnings: valid DBC text with suspicious content. The model must still load (and round-trip).
#include <gtest/gtest.h>

#include <string>

#include "dbc_test_util.hpp"
#include "navgw/can/dbc_parser.hpp"

namespace navgw::can {
namespace {

using testing::count_code;
using testing::kHeader;
using testing::parse_ok;

// Parses header + body; the body starts on line 5.
DbcParseResult lint(std::string_view body) {
  return parse_ok(std::string(kHeader) + std::string(body));
}

std::vector<DbcDiagnostic> with_code(const DbcParseResult& r, DbcDiagnosticCode code) {
  std::vector<DbcDiagnostic> out;
  for (const DbcDiagnostic& d : r.warnings)
    if (d.code == code) out.push_back(d);
  return out;
}

TEST(DbcLint, OverlappingIntelSignals) {
  const DbcParseResult r = lint(
      "BO_ 1 M: 8 ECU\n"
      " SG_ A : 0|12@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ B : 8|8@1+ (1,0) [0|0] \"\" GW\n");
  const auto w = with_code(r, DbcDiagnosticCode::kSignalOverlap);
  ASSERT_EQ(w.size(), 1U) << testing::all_diagnostics(r);
  EXPECT_EQ(w[0].line, 7U);
  EXPECT_EQ(w[0].column, 2U);
  EXPECT_EQ(w[0].message, "signal 'B' of 'M' overlaps 'A'");
  EXPECT_EQ(w[0].severity, DbcSeverity::kWarning);
}

TEST(DbcLint, MotorolaAgainstIntelOverlapUsesSawtoothBits) {
  // Motorola 3|8 covers byte 0 bits 3..0 and byte 1 bits 7..4; Intel 12|4 is byte 1 bits 4..7.
  const DbcParseResult r = lint(
      "BO_ 1 M: 8 ECU\n"
      " SG_ MOT : 3|8@0+ (1,0) [0|0] \"\" GW\n"
      " SG_ INT : 12|4@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ LOW : 8|4@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ HIGH : 4|4@1+ (1,0) [0|0] \"\" GW\n");
  const auto w = with_code(r, DbcDiagnosticCode::kSignalOverlap);
  ASSERT_EQ(w.size(), 1U) << testing::all_diagnostics(r);
  EXPECT_EQ(w[0].message, "signal 'INT' of 'M' overlaps 'MOT'");
}

TEST(DbcLint, AdjacentSignalsDoNotOverlap) {
  const DbcParseResult r = lint(
      "BO_ 1 M: 8 ECU\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ B : 8|8@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ C : 23|8@0+ (1,0) [0|0] \"\" GW\n"
      " SG_ D : 31|16@0+ (1,0) [0|0] \"\" GW\n"
      " SG_ E : 48|16@1+ (1,0) [0|0] \"\" GW\n");
  EXPECT_TRUE(r.warnings.empty()) << testing::all_diagnostics(r);
}

TEST(DbcLint, OverlapIsMultiplexAware) {
  // X is present when S0 = 1 and S1 in {2, 3}; Z when S0 = 1; Y when S0 = 0: X and Z can coexist.
  const DbcParseResult r = lint(
      "BO_ 200 EXT_MUX: 8 ECU\n"
      " SG_ S0 M : 0|4@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ S1 m1M : 4|4@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ X m2 : 8|8@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ Y m0 : 8|8@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ Z m1 : 12|8@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ ON_SWITCH m0 : 0|2@1+ (1,0) [0|0] \"\" GW\n"
      "SG_MUL_VAL_ 200 X S1 2-3;\n");
  const auto w = with_code(r, DbcDiagnosticCode::kSignalOverlap);
  ASSERT_EQ(w.size(), 2U) << testing::all_diagnostics(r);
  EXPECT_EQ(w[0].message, "signal 'Z' of 'EXT_MUX' overlaps 'X'");           // both need S0 = 1: they coexist
  EXPECT_EQ(w[1].message, "signal 'ON_SWITCH' of 'EXT_MUX' overlaps 'S0'");  // its own switch is present
}

TEST(DbcLint, SignalBeyondMessageLength) {
  const DbcParseResult r = lint(
      "BO_ 1 M: 2 ECU\n"
      " SG_ A : 8|16@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ B : 15|16@0+ (1,0) [0|0] \"\" GW\n"
      " SG_ OK : 7|16@0+ (1,0) [0|0] \"\" GW\n");
  const auto w = with_code(r, DbcDiagnosticCode::kSignalBeyondMessage);
  ASSERT_EQ(w.size(), 2U) << testing::all_diagnostics(r);
  EXPECT_EQ(w[0].message, "signal 'A' of 'M' needs 3 bytes but the message has 2");
  EXPECT_EQ(w[0].line, 6U);
  EXPECT_EQ(w[1].message, "signal 'B' of 'M' needs 3 bytes but the message has 2");
}

TEST(DbcLint, RangeOutsideWhatTheRawBitsExpress) {
  const DbcParseResult r = lint(
      "BO_ 1 M: 8 ECU\n"
      " SG_ U8_TOO_HIGH : 0|8@1+ (1,0) [0|300] \"\" GW\n"  // raw 0..255
      " SG_ U8_OK : 8|8@1+ (1,0) [0|255] \"\" GW\n"
      " SG_ S8_HALF_OK : 16|8@1- (0.5,0) [-64|63.5] \"\" GW\n"  // raw -128..127 -> -64..63.5
      " SG_ S8_HALF_LOW : 24|8@1- (0.5,0) [-65|63.5] \"\" GW\n"
      " SG_ UNSPECIFIED : 32|8@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ NEGATIVE_FACTOR : 40|8@1+ (-1,0) [-255|0] \"\" GW\n"
      " SG_ INVERTED : 48|8@1+ (1,0) [10|5] \"\" GW\n"
      "BO_ 2 F: 8 ECU\n"
      " SG_ FLT : 0|32@1- (1,0) [-1e30|1e30] \"\" GW\n"
      " SG_ U32 : 32|32@1+ (0.001,0) [0|4294967.295] \"\" GW\n"
      "BO_ 3 W: 8 ECU\n"
      " SG_ U64 : 0|64@1+ (1,0) [0|1.8446744073709552e+19] \"\" GW\n"
      "SIG_VALTYPE_ 2 FLT : 1;\n");
  const auto w = with_code(r, DbcDiagnosticCode::kRangeOutsideRaw);
  ASSERT_EQ(w.size(), 3U) << testing::all_diagnostics(r);
  EXPECT_EQ(
      w[0].message,
      "signal 'U8_TOO_HIGH' of 'M' range [0|300] is outside what its 8-bit unsigned raw value can express "
      "[0|255]");
  EXPECT_EQ(w[0].line, 6U);
  EXPECT_EQ(w[1].message,
            "signal 'S8_HALF_LOW' of 'M' range [-65|63.5] is outside what its 8-bit signed raw value can "
            "express [-64|63.5]");
  EXPECT_EQ(w[2].message, "signal 'INVERTED' of 'M' has minimum 10 above maximum 5");
}

TEST(DbcLint, DuplicatesAreWarnedAndTheFirstWinsLookups) {
  const DbcParseResult r = lint(
      "BU_: ECU\n"
      "VAL_TABLE_ T 0 \"a\" ;\n"
      "VAL_TABLE_ T 1 \"b\" ;\n"
      "BO_ 1 FIRST: 8 ECU\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ A : 8|8@1+ (1,0) [0|0] \"\" GW\n"
      "BO_ 1 SECOND: 8 ECU\n"
      "BO_ 2 FIRST: 8 ECU\n"
      "CM_ BO_ 1 \"one\";\n"
      "CM_ BO_ 1 \"two\";\n");
  ASSERT_TRUE(r.ok());
  const auto w = with_code(r, DbcDiagnosticCode::kDuplicate);
  ASSERT_EQ(w.size(), 6U) << testing::all_diagnostics(r);
  EXPECT_EQ(w[0].message, "node 'ECU' is listed twice in BU_");
  EXPECT_EQ(w[1].message, "second VAL_TABLE_ 'T' ignored");
  EXPECT_EQ(w[2].message, "signal 'A' is defined twice in message 'FIRST'; references name the first");
  EXPECT_EQ(w[2].line, 10U);
  EXPECT_EQ(w[3].message,
            "message id 0x1 of 'SECOND' is already used by 'FIRST'; lookups by id find the first");
  EXPECT_EQ(w[4].message, "message name 'FIRST' is already used; lookups by name find the first");
  EXPECT_EQ(w[5].message, "second comment for message 'FIRST' replaces the first");
  const Database& db = *r.database;
  EXPECT_EQ(db.nodes().size(), 2U);  // ECU, GW from the header; the repeated ECU is dropped
  EXPECT_EQ(db.value_tables()[0].values[0].label, "a");
  EXPECT_EQ(db.messages().size(), 3U);  // duplicates stay in the list
  EXPECT_EQ(db.find_message(1, false)->name(), "FIRST");
  EXPECT_EQ(db.find_message("FIRST")->dbc_id(), 1U);
  EXPECT_EQ(db.find_message(1, false)->comment(), "two");
  EXPECT_EQ(db.find_message(1, false)->find_signal("A")->start_bit, 0U);
}

TEST(DbcLint, ReferencesToUnknownObjectsAreWarnedAndDropped) {
  const DbcParseResult r = lint(
      "BO_ 1 M: 8 ECU\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ SW M : 8|8@1+ (1,0) [0|0] \"\" GW\n"
      "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 1000;\n"
      "VAL_ 9 A 0 \"x\" ;\n"
      "CM_ SG_ 1 GONE \"removed signal\";\n"
      "CM_ BU_ NOBODY \"x\";\n"
      "CM_ EV_ NOVAR \"x\";\n"
      "BA_ \"Undefined\" BO_ 1 5;\n"
      "BA_ \"GenMsgCycleTime\" BO_ 7 5;\n"
      "BA_ \"GenMsgCycleTime\" SG_ 1 A 5;\n"
      "SG_MUL_VAL_ 1 A NOSWITCH 1-1;\n"
      "SIG_VALTYPE_ 1 GONE : 1;\n"
      "BO_TX_BU_ 8 : ECU;\n"
      "SIG_GROUP_ 1 G 1 : A GONE;\n"
      "ENVVAR_DATA_ NOVAR: 4;\n"
      "BA_DEF_DEF_ \"NoSuchAttribute\" 1;\n");
  ASSERT_TRUE(r.ok());
  const auto w = with_code(r, DbcDiagnosticCode::kUnknownReference);
  ASSERT_EQ(w.size(), 13U) << testing::all_diagnostics(r);
  EXPECT_EQ(w[0].message, "VAL_ refers to unknown message 9 (0x9); statement ignored");
  EXPECT_EQ(w[0].line, 9U);
  EXPECT_EQ(w[0].column, 1U);
  EXPECT_EQ(w[1].message, "CM_ refers to unknown signal 'GONE' of message 'M'; statement ignored");
  EXPECT_EQ(w[2].message, "CM_ refers to unknown node 'NOBODY'; statement ignored");
  EXPECT_EQ(w[3].message, "CM_ refers to unknown environment variable 'NOVAR'; statement ignored");
  EXPECT_EQ(w[4].message, "BA_ refers to attribute 'Undefined' not defined for BO_; statement ignored");
  EXPECT_EQ(w[5].message, "BA_ refers to unknown message 7 (0x7); statement ignored");
  EXPECT_EQ(w[6].message, "BA_ refers to attribute 'GenMsgCycleTime' not defined for SG_; statement ignored");
  EXPECT_EQ(w[7].message,
            "SG_MUL_VAL_ refers to unknown switch signal 'NOSWITCH' of message 'M'; statement ignored");
  EXPECT_EQ(w[8].message, "SIG_VALTYPE_ refers to unknown signal 'GONE' of message 'M'; statement ignored");
  EXPECT_EQ(w[9].message, "BO_TX_BU_ refers to unknown message 8 (0x8); statement ignored");
  EXPECT_EQ(w[10].message,
            "SIG_GROUP_ 'G' names unknown signal 'GONE' of message 'M'; dropped from the group");
  EXPECT_EQ(w[11].message, "ENVVAR_DATA_ refers to unknown environment variable 'NOVAR'; statement ignored");
  EXPECT_EQ(w[12].message, "BA_DEF_DEF_ refers to undefined attribute 'NoSuchAttribute'; statement ignored");
}

TEST(DbcLint, UndeclaredNodesAreCountedOncePerName) {
  const DbcParseResult r = lint(
      "BO_ 1 M: 8 BCM\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" FCM,GW\n"
      " SG_ B : 8|8@1+ (1,0) [0|0] \"\" FCM\n"
      "BO_TX_BU_ 1 : ECU,BCM;\n");
  const auto w = with_code(r, DbcDiagnosticCode::kUnknownReference);
  ASSERT_EQ(w.size(), 2U) << testing::all_diagnostics(r);
  EXPECT_EQ(w[0].message, "node 'BCM' is not declared in BU_ (used 2 times)");
  EXPECT_EQ(w[0].line, 5U);
  EXPECT_EQ(w[0].column, 12U);
  EXPECT_EQ(w[1].message, "node 'FCM' is not declared in BU_ (used 2 times)");
  EXPECT_EQ(w[1].line, 6U);
  EXPECT_EQ(w[1].column, 32U);
}

TEST(DbcLint, FrameFormatsAndFdLengths) {
  const DbcParseResult r = lint(
      "BO_ 1 ODD_LENGTH: 10 ECU\n"
      "BO_ 2 STD_AS_EXT: 8 ECU\n"
      "BO_ 3 FD_AS_CLASSIC: 16 ECU\n"
      "BO_ 2147483652 EXT_OK: 8 ECU\n"
      "BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"reserved\",\"J1939PG\";\n"
      "BA_ \"VFrameFormat\" BO_ 2 1;\n"
      "BA_ \"VFrameFormat\" BO_ 3 0;\n"
      "BA_ \"VFrameFormat\" BO_ 2147483652 3;\n");
  const auto w = with_code(r, DbcDiagnosticCode::kFrameFormat);
  ASSERT_EQ(w.size(), 3U) << testing::all_diagnostics(r);
  EXPECT_EQ(w[0].message,
            "message 'ODD_LENGTH' length 10 is not a CAN FD length (0-8, 12, 16, 20, 24, 32, 48, 64)");
  EXPECT_EQ(w[1].message, "message 'STD_AS_EXT' has VFrameFormat for 29-bit ids but an 11-bit id");
  EXPECT_EQ(w[2].message,
            "message 'FD_AS_CLASSIC' is 16 bytes long but its VFrameFormat is not a CAN FD format");
  EXPECT_EQ(r.database->find_message("EXT_OK")->frame_format(), FrameFormat::kJ1939Pg);
  // No default: the message without BA_ derives its format from the id and length.
  EXPECT_EQ(r.database->find_message("ODD_LENGTH")->frame_format(), FrameFormat::kStandardCanFd);
}

TEST(DbcLint, AttributeValuesOutsideTheirDefinition) {
  const DbcParseResult r = lint(
      "BO_ 1 M: 8 ECU\n"
      "BA_DEF_ BO_ \"Cycle\" INT 0 1000;\n"
      "BA_DEF_ BO_ \"Gain\" FLOAT 0 1;\n"
      "BA_DEF_ BO_ \"Mode\" ENUM \"a\",\"b\";\n"
      "BA_DEF_ BO_ \"Unbounded\" INT 0 0;\n"
      "BA_DEF_DEF_ \"Mode\" \"\";\n"
      "BA_ \"Cycle\" BO_ 1 2000;\n"
      "BA_ \"Gain\" BO_ 1 1.5;\n"
      "BA_ \"Mode\" BO_ 1 7;\n"
      "BA_ \"Unbounded\" BO_ 1 -99999;\n");
  const auto w = with_code(r, DbcDiagnosticCode::kAttributeRange);
  ASSERT_EQ(w.size(), 4U) << testing::all_diagnostics(r);
  EXPECT_EQ(w[0].message, "empty default for ENUM attribute 'Mode' is not a label; no default applied");
  EXPECT_EQ(w[1].message, "attribute 'Cycle' value 2000 is outside [0, 1000]");
  EXPECT_EQ(w[2].message, "attribute 'Gain' value 1.5 is outside [0, 1]");
  EXPECT_EQ(w[3].message, "attribute 'Mode' ENUM index 7 has no label (2 labels)");
  EXPECT_FALSE(r.database->find_attribute_definition("Mode", AttributeObjectType::kMessage)->default_value);
  EXPECT_EQ(r.database->messages()[0].find_attribute("Cycle")->value, AttributeValue{std::int64_t{2000}});
}

TEST(DbcLint, WarningsAreSortedByLocation) {
  const DbcParseResult r = lint(
      "CM_ SG_ 1 GONE \"x\";\n"
      "BO_ 1 M: 1 ECU\n"
      " SG_ A : 0|16@1+ (1,0) [0|0] \"\" GW\n");
  ASSERT_EQ(r.warnings.size(), 2U) << testing::all_diagnostics(r);
  EXPECT_EQ(r.warnings[0].line, 5U);
  EXPECT_EQ(r.warnings[1].line, 7U);
}

}  // namespace
}  // namespace navgw::can
