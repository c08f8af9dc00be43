// Malformed DBC input: every case must give an error at an exact line and column, say what was
// expected, and return no Database.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "dbc_test_util.hpp"
#include "navgw/can/dbc_parser.hpp"

namespace navgw::can {
namespace {

struct ErrorCase {
  const char* name;
  std::string text;
  std::uint32_t line;
  std::uint32_t column;
  DbcDiagnosticCode code;
  const char* message;  // the full message
};

constexpr const char* kSig = " SG_ A : 0|8@1+ (1,0) [0|0] \"\" E\n";

std::vector<ErrorCase> error_cases() {
  const std::string bo = "BO_ 1 M: 8 E\n";
  return {
      {"UnknownKeyword", "FOO_ 1 2;", 1, 1, DbcDiagnosticCode::kSyntax,
       "expected a DBC keyword (BO_, SG_, CM_, BA_, VAL_, ...), found 'FOO_'"},
      {"MessageMissingColon", "BO_ 1 MSG 8 ECU", 1, 11, DbcDiagnosticCode::kSyntax,
       "expected ':' after the message name, found '8'"},
      {"MessageIdNotANumber", "BO_ ABC MSG: 8 ECU", 1, 5, DbcDiagnosticCode::kSyntax,
       "expected the message id, found 'ABC'"},
      {"MessageIdNegative", "BO_ -1 M: 8 E", 1, 5, DbcDiagnosticCode::kSyntax,
       "expected the message id, found '-1'"},
      {"MessageIdAbove32Bits", "BO_ 4294967296 M: 8 E", 1, 5, DbcDiagnosticCode::kInvalidValue,
       "the message id 4294967296 is out of range (0..4294967295)"},
      {"MessageLengthAbove64", "BO_ 1 M: 65 E", 1, 10, DbcDiagnosticCode::kInvalidValue,
       "message length 65 exceeds 64 bytes"},
      {"StandardIdAbove7FF", "BO_ 2048 M: 8 E", 1, 5, DbcDiagnosticCode::kInvalidValue,
       "message id 2048 is above 0x7FF but bit 31 (29-bit id) is not set"},
      {"ExtendedIdAbove29Bits", "BO_ 4294967295 M: 8 E", 1, 5, DbcDiagnosticCode::kInvalidValue,
       "message id 4294967295 exceeds 29 bits"},
      {"MessageEndsEarly", "BO_ 1 M:", 1, 9, DbcDiagnosticCode::kSyntax,
       "expected the message length, found end of file"},
      {"SignalOutsideMessage", kSig, 1, 2, DbcDiagnosticCode::kSyntax,
       "expected a BO_ message before this SG_ signal, found 'SG_'"},
      {"SignalBadByteOrder", bo + " SG_ A : 0|8@2+ (1,0) [0|0] \"\" E\n", 2, 14, DbcDiagnosticCode::kSyntax,
       "expected byte order 0 (Motorola) or 1 (Intel), found '2'"},
      {"SignalMissingSign", bo + " SG_ A : 0|8@1 (1,0) [0|0] \"\" E\n", 2, 16, DbcDiagnosticCode::kSyntax,
       "expected '+' (unsigned) or '-' (signed), found '('"},
      {"SignalLengthZero", bo + " SG_ A : 0|0@1+ (1,0) [0|0] \"\" E\n", 2, 12,
       DbcDiagnosticCode::kInvalidValue, "signal length 0 is outside 1..64"},
      {"SignalLength65", bo + " SG_ A : 0|65@1+ (1,0) [0|0] \"\" E\n", 2, 12,
       DbcDiagnosticCode::kInvalidValue, "signal length 65 is outside 1..64"},
      {"SignalStartBeyond64Bytes", bo + " SG_ A : 512|8@1+ (1,0) [0|0] \"\" E\n", 2, 10,
       DbcDiagnosticCode::kInvalidValue, "start bit 512 is beyond a 64-byte frame (0..511)"},
      {"SignalMissingUnit", bo + " SG_ A : 0|8@1+ (1,0) [0|0] E\n", 2, 29, DbcDiagnosticCode::kSyntax,
       "expected the unit string, found 'E'"},
      {"SignalBadMuxIndicator", bo + " SG_ A X : 0|8@1+ (1,0) [0|0] \"\" E\n", 2, 8,
       DbcDiagnosticCode::kSyntax, "expected ':' or a multiplexer indicator (M, mN or mNM), found 'X'"},
      {"SignalFactorNotANumber", bo + " SG_ A : 0|8@1+ (x,0) [0|0] \"\" E\n", 2, 18,
       DbcDiagnosticCode::kSyntax, "expected the factor, found 'x'"},
      {"SignalFactorOverflows", bo + " SG_ A : 0|8@1+ (1e999,0) [0|0] \"\" E\n", 2, 18,
       DbcDiagnosticCode::kInvalidValue, "the factor 1e999 is not a finite double"},
      {"SignalMissingBracket", bo + " SG_ A : 0|8@1+ (1,0) 0|0] \"\" E\n", 2, 23, DbcDiagnosticCode::kSyntax,
       "expected '[' before the minimum, found '0'"},
      {"UnterminatedString", "CM_ \"abc", 1, 5, DbcDiagnosticCode::kSyntax,
       "expected a comment string or BU_, BO_, SG_, EV_, found a string without its closing '\"'"},
      {"CommentMissingSemicolon", "CM_ \"a\" x", 1, 9, DbcDiagnosticCode::kSyntax,
       "expected ';' ending CM_, found 'x'"},
      {"CommentBadObject", "CM_ XY_ 1 \"a\";", 1, 5, DbcDiagnosticCode::kSyntax,
       "expected a comment string or BU_, BO_, SG_, EV_, found 'XY_'"},
      {"AttributeDefinitionBadType", "BA_DEF_ BO_ \"X\" LONG 0 1;", 1, 17, DbcDiagnosticCode::kSyntax,
       "expected an attribute type (INT, HEX, FLOAT, STRING or ENUM), found 'LONG'"},
      {"AttributeDefinitionBadObject", "BA_DEF_ XX_ \"X\" INT 0 1;", 1, 9, DbcDiagnosticCode::kSyntax,
       "expected the attribute name string or BU_, BO_, SG_, EV_, found 'XX_'"},
      {"AttributeValueTypeMismatch", "BA_DEF_ BO_ \"X\" INT 0 10;\n" + bo + "BA_ \"X\" BO_ 1 \"text\";", 3,
       15, DbcDiagnosticCode::kAttributeType, "attribute 'X': expected an integer, found string \"text\""},
      {"AttributeFloatGivenString", "BA_DEF_ \"F\" FLOAT 0 1;\nBA_ \"F\" \"x\";", 2, 9,
       DbcDiagnosticCode::kAttributeType, "attribute 'F': expected a number, found string \"x\""},
      {"AttributeStringGivenNumber", "BA_DEF_ \"S\" STRING;\nBA_DEF_DEF_ \"S\" 5;", 2, 17,
       DbcDiagnosticCode::kAttributeType, "attribute 'S': expected a string, found '5'"},
      {"AttributeEnumUnknownLabel", "BA_DEF_ \"E\" ENUM \"a\",\"b\";\nBA_DEF_DEF_ \"E\" \"c\";", 2, 17,
       DbcDiagnosticCode::kAttributeType,
       "attribute 'E': expected one of the ENUM labels, found string \"c\""},
      {"AttributeIntGivenFraction", "BA_DEF_ \"I\" INT 0 10;\nBA_ \"I\" 1.5;", 2, 9,
       DbcDiagnosticCode::kAttributeType, "attribute 'I': expected an integer, found '1.5'"},
      {"AttributeValueMissing", "BA_ \"I\" BO_ 1;", 1, 14, DbcDiagnosticCode::kSyntax,
       "expected an attribute value (a number or a string), found ';'"},
      {"RelationBadType", "BA_REL_ \"X\" BU_XX_REL_ N 1 2;", 1, 13, DbcDiagnosticCode::kSyntax,
       "expected BU_BO_REL_, BU_SG_REL_ or BU_EV_REL_, found 'BU_XX_REL_'"},
      {"RelationSignalMissingSg", "BA_REL_ \"X\" BU_SG_REL_ N 1 A 2;", 1, 26, DbcDiagnosticCode::kSyntax,
       "expected 'SG_', found '1'"},
      {"Float32OnSixteenBits", bo + " SG_ F : 0|16@1- (1,0) [0|0] \"\" E\nSIG_VALTYPE_ 1 F : 1;", 3, 20,
       DbcDiagnosticCode::kInvalidValue,
       "SIG_VALTYPE_ 1 (float32) needs a 32-bit signal, but 'F' has 16 bits"},
      {"Float64OnThirtyTwoBits", bo + " SG_ F : 0|32@1- (1,0) [0|0] \"\" E\nSIG_VALTYPE_ 1 F : 2;", 3, 20,
       DbcDiagnosticCode::kInvalidValue,
       "SIG_VALTYPE_ 2 (float64) needs a 64-bit signal, but 'F' has 32 bits"},
      {"ValueTypeOutOfRange", bo + kSig + "SIG_VALTYPE_ 1 A : 3;", 3, 20, DbcDiagnosticCode::kInvalidValue,
       "the value type (0 integer, 1 float32, 2 float64) 3 is out of range (0..2)"},
      {"MuxValueWithoutSwitch", bo + " SG_ A m1 : 0|8@1+ (1,0) [0|0] \"\" E\n", 2, 2,
       DbcDiagnosticCode::kInvalidMultiplexing,
       "signal 'A' is multiplexed (m1) but message 'M' has no plain 'M' switch and no SG_MUL_VAL_ names its "
       "switch"},
      {"MuxValueWithTwoSwitches",
       bo + " SG_ S : 0|4@1+ (1,0) [0|0] \"\" E\n SG_ T M : 4|4@1+ (1,0) [0|0] \"\" E\n"
            " SG_ S2 M : 8|4@1+ (1,0) [0|0] \"\" E\n SG_ A m1 : 16|8@1+ (1,0) [0|0] \"\" E\n",
       5, 2, DbcDiagnosticCode::kInvalidMultiplexing,
       "signal 'A' is multiplexed (m1) but message 'M' has more than one plain 'M' switch and no SG_MUL_VAL_ "
       "names its switch"},
      {"MuxSwitchNotMarked",
       bo + " SG_ S : 0|4@1+ (1,0) [0|0] \"\" E\n SG_ A : 8|8@1+ (1,0) [0|0] \"\" E\nSG_MUL_VAL_ 1 A S 1-1;",
       4, 1, DbcDiagnosticCode::kInvalidMultiplexing,
       "SG_MUL_VAL_ switch 'S' of 'A' is not another signal marked as multiplexer (M or mNM)"},
      {"MuxRangeReversed",
       bo + " SG_ S M : 0|4@1+ (1,0) [0|0] \"\" E\n SG_ A m5 : 8|8@1+ (1,0) [0|0] \"\" E\nSG_MUL_VAL_ 1 A S "
            "5-2;",
       4, 1, DbcDiagnosticCode::kInvalidMultiplexing,
       "SG_MUL_VAL_ range 5-2 of 'A' is empty (first above last)"},
      {"MuxRangeMissingDash", "SG_MUL_VAL_ 1 A B 3 4;", 1, 21, DbcDiagnosticCode::kSyntax,
       "expected '-' between the values of a range, found '4'"},
      {"MuxCycle",
       bo + " SG_ A m1M : 0|4@1+ (1,0) [0|0] \"\" E\n SG_ B m1M : 4|4@1+ (1,0) [0|0] \"\" E\n"
            "SG_MUL_VAL_ 1 A B 1-1;\nSG_MUL_VAL_ 1 B A 1-1;",
       2, 2, DbcDiagnosticCode::kInvalidMultiplexing, "the multiplexer switches of 'A' form a cycle"},
      {"ControlByte", bo + "\x01", 2, 1, DbcDiagnosticCode::kSyntax,
       "expected a DBC keyword (BO_, SG_, CM_, BA_, VAL_, ...), found byte 0x01"},
      {"ColumnsCountAfterByteOrderMark",
       "\xEF\xBB\xBF"
       "BO_ x",
       1, 5, DbcDiagnosticCode::kSyntax, "expected the message id, found 'x'"},
      {"CrlfLines", "VERSION \"\"\r\nBO_ 1 M 8 E\r\n", 2, 9, DbcDiagnosticCode::kSyntax,
       "expected ':' after the message name, found '8'"},
      {"TabsCountAsOneColumn", "BO_\t1\tM\t8", 1, 9, DbcDiagnosticCode::kSyntax,
       "expected ':' after the message name, found '8'"},
      {"ValueNotAnInteger", "VAL_ 1 S 1.5 \"x\";", 1, 10, DbcDiagnosticCode::kSyntax,
       "expected an integer value, found '1.5'"},
      {"ValueLabelMissing", "VAL_ 1 S 1 2 \"x\";", 1, 12, DbcDiagnosticCode::kSyntax,
       "expected the value's label string, found '2'"},
      {"EnvVarBadAccessType", "EV_ E: 0 [0|1] \"\" 0 1 NODE_VECTOR0 Vector__XXX;", 1, 23,
       DbcDiagnosticCode::kSyntax, "expected the access type DUMMY_NODE_VECTOR<n>, found 'NODE_VECTOR0'"},
      {"EnvVarTypeOutOfRange", "EV_ E: 3 [0|1] \"\" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;", 1, 8,
       DbcDiagnosticCode::kInvalidValue,
       "the variable type (0 integer, 1 float, 2 string) 3 is out of range (0..2)"},
      {"BitTimingMissingColon", "BS_: 500 12", 1, 10, DbcDiagnosticCode::kSyntax,
       "expected ':' after the baud rate, found '12'"},
      {"NewSymbolsMissingColon", "NS_ CM_", 1, 5, DbcDiagnosticCode::kSyntax,
       "expected ':' after NS_, found 'CM_'"},
      {"VersionWithoutString", "VERSION 1", 1, 9, DbcDiagnosticCode::kSyntax,
       "expected the version string after VERSION, found '1'"},
      {"SkippedSectionWithoutSemicolon", "SGTYPE_ T1 : 8", 1, 15, DbcDiagnosticCode::kSyntax,
       "expected ';' ending SGTYPE_, found end of file"},
      {"TransmittersTrailingComma", "BO_TX_BU_ 1 : A,;", 1, 17, DbcDiagnosticCode::kSyntax,
       "expected a transmitting node after ',', found ';'"},
      {"SignalGroupMissingColon", "SIG_GROUP_ 1 G 1 A B;", 1, 18, DbcDiagnosticCode::kSyntax,
       "expected ':' before the group's signals, found 'A'"},
      {"EnvVarDataMissingSize", "ENVVAR_DATA_ E: ;", 1, 17, DbcDiagnosticCode::kSyntax,
       "expected the data size, found ';'"},
  };
}

class DbcErrorCase : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(DbcErrorCase, ReportsExactLocationAndNoDatabase) {
  const ErrorCase& c = GetParam();
  const DbcParseResult r = parse_dbc(c.text, "bad.dbc");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.database, nullptr);
  ASSERT_FALSE(r.errors.empty());
  const DbcDiagnostic& e = r.errors.front();
  EXPECT_EQ(e.severity, DbcSeverity::kError);
  EXPECT_EQ(e.file, "bad.dbc");
  EXPECT_EQ(e.line, c.line) << e.to_string();
  EXPECT_EQ(e.column, c.column) << e.to_string();
  EXPECT_EQ(e.code, c.code) << e.to_string();
  EXPECT_EQ(e.message, c.message);
}

INSTANTIATE_TEST_SUITE_P(Malformed, DbcErrorCase, ::testing::ValuesIn(error_cases()),
                         [](const ::testing::TestParamInfo<ErrorCase>& p) { return p.param.name; });

TEST(DbcErrors, RecoversAtTheNextStatementAndReportsEachError) {
  // GIVEN two independent mistakes around a valid message
  const DbcParseResult r =
      parse_dbc(std::string("BO_ x\nBO_ 1 M: 8 E\n") + kSig + "FOO_\nCM_ BO_ 1 \"ok\";\n");
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.errors.size(), 2U) << testing::all_diagnostics(r);
  EXPECT_EQ(r.errors[0].line, 1U);
  EXPECT_EQ(r.errors[1].line, 4U);
}

TEST(DbcErrors, SignalsOfAFailedMessageAreNotReportedAgain) {
  const DbcParseResult r = parse_dbc(std::string("BO_ 1 M 8 E\n") + kSig + kSig);
  ASSERT_EQ(r.errors.size(), 1U) << testing::all_diagnostics(r);
  EXPECT_EQ(r.errors[0].line, 1U);
}

TEST(DbcErrors, OneBadSignalKeepsTheRestOfTheMessageParsingButNoModel) {
  const DbcParseResult r = parse_dbc(
      std::string("BO_ 1 M: 8 E\n SG_ A : 0|0@1+ (1,0) [0|0] \"\" E\n SG_ B : 8|8@1- (1,0) [0|0] \"\" E\n"
                  " SG_ C : 16|8@1+ (1,0 [0|0] \"\" E\n"));
  ASSERT_EQ(r.errors.size(), 2U) << testing::all_diagnostics(r);
  EXPECT_EQ(r.errors[0].line, 2U);
  EXPECT_EQ(r.errors[1].line, 4U);
  EXPECT_EQ(r.database, nullptr);
}

TEST(DbcErrors, StopsAfterTooManyErrors) {
  std::string text;
  for (int i = 0; i < 80; ++i)
    text += "FOO_\n";
  const DbcParseResult r = parse_dbc(text);
  ASSERT_EQ(r.errors.size(), kMaxDbcErrors + 1);
  EXPECT_EQ(r.errors.back().code, DbcDiagnosticCode::kTooManyErrors);
  EXPECT_EQ(r.errors.back().line, kMaxDbcErrors + 1);
}

TEST(DbcErrors, AnErrorOnTheLastLineStillWithholdsTheWholeModel) {
  const DbcParseResult r =
      parse_dbc(std::string(testing::kHeader) + "BO_ 1 M: 8 E\n" + kSig + "CM_ BO_ 1 \"x\"");
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.errors.size(), 1U);
  EXPECT_EQ(r.errors[0].message, "expected ';' ending CM_, found end of file");
}

// Every diagnostic of `r` as it is printed: printable ASCII only, at most the 400-character message.
void expect_displayable(const DbcParseResult& r) {
  for (const std::vector<DbcDiagnostic>* list : {&r.errors, &r.warnings}) {
    for (const DbcDiagnostic& d : *list) {
      EXPECT_LE(d.message.size(), 403U) << d.message.substr(0, 80);
      for (const char c : d.to_string())
        ASSERT_TRUE(c >= 0x20 && c < 0x7F)
            << "byte " << static_cast<int>(static_cast<unsigned char>(c)) << " in: " << d.message;
    }
  }
}

TEST(DbcErrors, ControlBytesOfTheFileAreShownEscapedNeverRaw) {
  // GIVEN terminal escape sequences (clear screen, set title, bell) in a string where a number belongs
  const DbcParseResult r =
      parse_dbc("BO_ \"\x1B[2J\x1B]0;pwned\x07hello world this is long\" M: 8 E\n", "t.dbc");
  // THEN the excerpt is the first 24 bytes with every control byte as \xNN
  ASSERT_EQ(r.errors.size(), 1U);
  EXPECT_EQ(
      r.errors[0].to_string(),
      "t.dbc:1:5: error: expected the message id, found string \"\\x1B[2J\\x1B]0;pwned\\x07hello worl...\"");
  expect_displayable(r);
}

TEST(DbcErrors, NamesFromStringsAreShownEscapedInLaterChecksToo) {
  // GIVEN an attribute whose name (a string) carries a colour sequence, then a value of the wrong type
  const DbcParseResult r =
      parse_dbc("BA_DEF_ BO_ \"\x1B[31mX\" INT 0 10;\nBO_ 1 M: 8 E\nBA_ \"\x1B[31mX\" BO_ 1 \"text\";\n");
  ASSERT_EQ(r.errors.size(), 1U) << testing::all_diagnostics(r);
  EXPECT_EQ(r.errors[0].message, "attribute '\\x1B[31mX': expected an integer, found string \"text\"");
  expect_displayable(r);
}

TEST(DbcErrors, AMessageNamingAHugeNameIsCut) {
  // GIVEN two signals of one message with the same 100,000-character name
  const std::string name(100'000, 'S');
  const std::string sig = " SG_ " + name + " : 0|8@1+ (1,0) [0|0] \"\" E\n";
  const DbcParseResult r = parse_dbc("BU_: E\nBO_ 1 M: 8 E\n" + sig + sig);
  ASSERT_FALSE(r.warnings.empty());
  // THEN the duplicate's warning is cut to 400 characters
  EXPECT_EQ(r.warnings[0].message.size(), 403U);
  EXPECT_TRUE(r.warnings[0].message.ends_with("...")) << r.warnings[0].message.substr(0, 80);
  expect_displayable(r);
}

// GIVEN binary content (random bytes, alone and mixed with DBC keywords so that the parser gets past the
// first token), THEN no diagnostic carries a raw byte of it, each names a line and column, and there are
// at most kMaxDbcErrors + 1 of them: the file's content is never echoed.
TEST(DbcErrors, BinaryContentIsNeverEchoed) {
  constexpr std::uint32_t kSeed = 20261218;
  std::mt19937 rng(kSeed);
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  const std::vector<std::string> words{"BO_ ", "SG_ ", "CM_ ", "BA_DEF_ ", "BA_ ",   "VAL_ ",  "\"", ":",
                                       ";",    "1 ",   "M ",   "@1+ ",     "(1,0) ", "[0|1] ", "\n"};
  for (int round = 0; round < 200; ++round) {
    std::string text;
    const std::size_t length = 1 + rng() % 4096;
    while (text.size() < length) {
      if (round % 2 == 1 && rng() % 3 == 0) {
        text += words[rng() % words.size()];
      } else {
        text.push_back(static_cast<char>(rng() & 0xFFU));
      }
    }
    const DbcParseResult r = parse_dbc(text, "binary.dbc");
    EXPECT_LE(r.errors.size(), kMaxDbcErrors + 1);
    for (const DbcDiagnostic& d : r.errors)
      EXPECT_GT(d.line, 0U) << d.to_string();
    expect_displayable(r);
  }
}

}  // namespace
}  // namespace navgw::can
