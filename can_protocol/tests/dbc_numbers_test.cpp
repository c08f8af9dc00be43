// The number forms exporters write (CANdb++, cantools, canmatrix, Kvaser, hand edits): every number in a
// DBC goes through one grammar (src/dbc_number.cpp), checked here through attribute bounds and values.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>

#include "dbc_test_util.hpp"
#include "navgw/can/dbc_parser.hpp"

namespace navgw::can {
namespace {

using testing::all_diagnostics;
using testing::count_code;
using testing::load_ok;

constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();

struct IntegerForm {
  std::string_view text;
  std::int64_t value;
  bool clamped;
};

constexpr IntegerForm kIntegerForms[] = {
    {"0", 0, false},
    {"65535", 65535, false},
    {"+5", 5, false},
    {"-5", -5, false},
    {"100.0", 100, false},
    {"1E3", 1000, false},
    {"1.0E+002", 100, false},
    {"+1.5E+001", 15, false},
    {".5e1", 5, false},
    {"1.5e+001", 15, false},
    {"-1E+003", -1000, false},
    {"-0", 0, false},
    {"+0.0E+000", 0, false},
    {"4.294967295E+009", 4294967295, false},
    {"9223372036854775807", kMax, false},
    {"-9223372036854775808", kMin, false},
    // CANdb++'s bounds of 64-bit attributes: rounded to 15 digits, so just beyond int64.
    {"-9.22337203685478E+018", kMin, true},
    {"1.84467440737096E+019", kMax, true},
    {"-1.84467440737096E+019", kMin, true},
    {"1E+400", kMax, true},
    // Unsigned 64-bit bounds as other exporters write them.
    {"18446744073709551615", kMax, true},
    {"+18446744073709551615", kMax, true},
};

TEST(DbcNumbers, IntegerFormsInIntAttributeBoundsDefaultsAndValues) {
  for (const IntegerForm& f : kIntegerForms) {
    SCOPED_TRACE(f.text);
    // GIVEN an INT attribute whose bounds, default and value are written in form `f`
    const std::string t(f.text);
    const DbcParseResult r =
        testing::parse_ok(std::string(testing::kHeader) + "BO_ 1 M: 8 ECU\n" + "BA_DEF_ BO_ \"X\" INT " + t +
                          " " + t + ";\n" + "BA_DEF_ BO_ \"H\" HEX " + t + " " + t + ";\n" +
                          "BA_DEF_DEF_ \"H\" " + t + ";\n" + "BA_ \"X\" BO_ 1 " + t + ";\n");
    ASSERT_TRUE(r.ok());
    // THEN the bounds and the value read as the same integer
    const AttributeDefinition* d = r.database->find_attribute_definition("X", AttributeObjectType::kMessage);
    ASSERT_NE(d, nullptr);
    EXPECT_EQ(d->int_min, f.value);
    EXPECT_EQ(d->int_max, f.value);
    const AttributeDefinition* h = r.database->find_attribute_definition("H", AttributeObjectType::kMessage);
    ASSERT_NE(h, nullptr);
    EXPECT_EQ(h->int_max, f.value);
    ASSERT_TRUE(h->default_value.has_value());
    EXPECT_EQ(std::get<std::int64_t>(*h->default_value), f.value);
    const Attribute* a = r.database->messages()[0].find_attribute("X");
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(std::get<std::int64_t>(a->value), f.value);
    // AND each clamped number (four bounds, the default and the value) says so, nothing else is out of range
    EXPECT_EQ(count_code(r.warnings, DbcDiagnosticCode::kAttributeRange), f.clamped ? 6U : 0U)
        << all_diagnostics(r);
  }
}

struct FloatForm {
  std::string_view text;
  double value;
  bool beyond_range;  // accepted (clamped) in FLOAT attributes, an error in signals
};

constexpr FloatForm kFloatForms[] = {
    {"0", 0.0, false},
    {"-0.5", -0.5, false},
    {"+2", 2.0, false},
    {".25", 0.25, false},
    {"1e-3", 1e-3, false},
    {"-1.5E+003", -1500.0, false},
    {"+2.5e+2", 250.0, false},
    {"3.4E+038", 3.4e38, false},
    // CANdb++'s FLOAT limits: DBL_MAX rounded up to 15 digits, just beyond the double range.
    {"1.79769313486232E+308", std::numeric_limits<double>::max(), true},
    {"-1.79769313486232E+308", -std::numeric_limits<double>::max(), true},
    {"1e-400", 0.0, true},
};

TEST(DbcNumbers, FloatFormsInFloatAttributesAndSignals) {
  for (const FloatForm& f : kFloatForms) {
    SCOPED_TRACE(f.text);
    // GIVEN a FLOAT attribute whose bounds and value are written in form `f`, and a signal factor
    const std::string t(f.text);
    const std::string attribute =
        "BA_DEF_ BO_ \"F\" FLOAT " + t + " " + t + ";\n" + "BA_ \"F\" BO_ 1 " + t + ";\n";
    const std::string message = std::string(testing::kHeader) + "BO_ 1 M: 8 ECU\n";
    const auto db = load_ok(message + attribute);
    const DbcParseResult with_factor =
        parse_dbc(message + " SG_ S : 0|8@1+ (" + t + ",0) [0|0] \"\" GW\n", "test.dbc");
    // THEN the attribute reads as the double
    ASSERT_TRUE(db);
    EXPECT_EQ(db->find_attribute_definition("F", AttributeObjectType::kMessage)->float_max, f.value);
    EXPECT_EQ(std::get<double>(db->messages()[0].find_attribute("F")->value), f.value);
    // AND so does the factor, unless the text is beyond the double range
    ASSERT_EQ(with_factor.ok(), !f.beyond_range) << all_diagnostics(with_factor);
    if (with_factor.ok()) {
      EXPECT_EQ(with_factor.database->messages()[0].signals()[0].factor, f.value);
    }
  }
}

TEST(DbcNumbers, CandbSixtyFourBitBoundsLoad) {
  // GIVEN the definitions CANdb++ writes for 64-bit INT attributes (the file failed to load before)
  const DbcParseResult r =
      parse_dbc(std::string(testing::kHeader) +
                    "BA_DEF_ BU_ \"X\" INT -9.22337203685478E+018 1.84467440737096E+019;\n"
                    "BA_DEF_DEF_ \"X\" 0;\n"
                    "BA_ \"X\" BU_ ECU 1.2345E+004;\n",
                "candb.dbc");
  // THEN it loads, with the value, and lint says where the bounds were clamped
  ASSERT_TRUE(r.ok()) << all_diagnostics(r);
  EXPECT_EQ(std::get<std::int64_t>(r.database->find_node("ECU")->find_attribute("X")->value), 12345);
  ASSERT_EQ(r.warnings.size(), 2U) << all_diagnostics(r);
  EXPECT_EQ(r.warnings[0].message,
            "the minimum -9.22337203685478E+018 is beyond 64 bits; clamped to -9223372036854775808");
  EXPECT_EQ(r.warnings[0].line, 5U);
  EXPECT_EQ(r.warnings[1].message,
            "the maximum 1.84467440737096E+019 is beyond 64 bits; clamped to 9223372036854775807");
}

TEST(DbcNumbers, FractionsAreNotIntegers) {
  // GIVEN fractions where an integer belongs
  const DbcParseResult bound =
      parse_dbc(std::string(testing::kHeader) + "BA_DEF_ BU_ \"X\" INT 0 1.5;\n", "test.dbc");
  const DbcParseResult value = parse_dbc(
      std::string(testing::kHeader) + "BA_DEF_ BU_ \"X\" INT 0 10;\nBA_ \"X\" BU_ ECU 2.5;\n", "test.dbc");
  // THEN each is an error naming the number
  ASSERT_EQ(bound.errors.size(), 1U) << all_diagnostics(bound);
  EXPECT_EQ(bound.errors[0].message, "the maximum 1.5 is not a whole number");
  ASSERT_EQ(value.errors.size(), 1U) << all_diagnostics(value);
  EXPECT_EQ(value.errors[0].message, "attribute 'X': expected an integer, found '2.5'");
}

}  // namespace
}  // namespace navgw::can
