#include "navgw/can/dbc_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "dbc_test_util.hpp"
#include "navgw/can/dbc_parser.hpp"

namespace navgw::can {
namespace {

using testing::count_code;
using testing::expect_round_trip;
using testing::load_ok;

TEST(DbcWriter, WritesVectorStatementOrderAndLayout) {
  // GIVEN statements in a scrambled order, defaults, a nested switch and an explicit attribute
  const auto db = load_ok(
      "CM_ SG_ 100 B \"say \\\"hi\\\"\";\n"
      "BA_ \"GenMsgCycleTime\" BO_ 100 10;\n"
      "BA_DEF_DEF_ \"GenMsgCycleTime\" 0;\n"
      "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\n"
      "VERSION \"v\"\nNS_ :\n\tCM_\nBS_:\nBU_: ECU GW\n"
      "BO_ 100 MUX: 8 ECU\n"
      " SG_ SW M : 0|8@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ A m0 : 8|16@1- (0.1,-5) [-3281.8|3271.7] \"m/s\" GW,ECU\n"
      " SG_ B m1 : 8|16@0+ (1e-06,0) [0|0.065535] \"\" Vector__XXX\n"
      " SG_ C m2 : 8|8@1+ (1,0) [0|0] \"\" GW\n"
      "SG_MUL_VAL_ 100 C SW 2-4;\n"
      "VAL_ 100 SW 0 \"a\" 1 \"b\" ;\n"
      "BO_ 2147484648 EXT: 8 Vector__XXX\n"
      "BO_TX_BU_ 100 : GW;\n");
  ASSERT_TRUE(db);
  // THEN the writer emits Vector's order, only the explicit BA_, and SG_MUL_VAL_ only for C
  EXPECT_EQ(write_dbc(*db),
            "VERSION \"v\"\n\n\nNS_ :\n\tCM_\n\nBS_:\n\nBU_: ECU GW\n\n\n"
            "BO_ 100 MUX: 8 ECU\n"
            " SG_ SW M : 0|8@1+ (1,0) [0|0] \"\" GW\n"
            " SG_ A m0 : 8|16@1- (0.1,-5) [-3281.8|3271.7] \"m/s\" GW,ECU\n"
            " SG_ B m1 : 8|16@0+ (1e-06,0) [0|0.065535] \"\" Vector__XXX\n"
            " SG_ C m2 : 8|8@1+ (1,0) [0|0] \"\" GW\n\n"
            "BO_ 2147484648 EXT: 8 Vector__XXX\n\n"
            "BO_TX_BU_ 100 : GW;\n\n"
            "CM_ SG_ 100 B \"say \\\"hi\\\"\";\n"
            "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\n"
            "BA_DEF_DEF_ \"GenMsgCycleTime\" 0;\n"
            "BA_ \"GenMsgCycleTime\" BO_ 100 10;\n"
            "VAL_ 100 SW 0 \"a\" 1 \"b\" ;\n"
            "SG_MUL_VAL_ 100 C SW 2-4;\n");
}

TEST(DbcWriter, NumbersUseTheShortestRoundTripForm) {
  // 0.1 + 0.2 is not 0.3 in binary64; the writer must keep every bit, and nothing more.
  const double sum = 0.1 + 0.2;
  char factor[64];
  std::snprintf(factor, sizeof factor, "%.17g", sum);
  const auto db = load_ok(std::string("BO_ 1 M: 8 E\n SG_ A : 0|8@1+ (") + factor +
                          ",1577840400) [0.03589|1e+300] \"\" E\n");
  ASSERT_TRUE(db);
  const Signal& s = db->messages()[0].signals()[0];
  EXPECT_EQ(s.factor, sum);
  EXPECT_EQ(s.maximum, 1e300);
  const std::string text = write_dbc(*db);
  EXPECT_NE(text.find("(0.30000000000000004,1577840400) [0.03589|1e+300]"), std::string::npos) << text;
}

TEST(DbcWriter, EnvVarsRelationsAndGroupsRoundTrip) {
  const auto db = load_ok(
      "BU_: ECU GW\n"
      "BO_ 291 STD: 8 ECU\n"
      " SG_ A : 0|8@1+ (1,0) [0|0] \"\" GW\n"
      " SG_ F : 32|32@1- (1,0) [0|0] \"\" GW\n"
      "EV_ EnvA: 1 [-1.5|100] \"V\" 5.25 3 DUMMY_NODE_VECTOR8001 ECU,GW;\n"
      "ENVVAR_DATA_ EnvA: 8;\n"
      "VAL_ EnvA 0 \"zero\" ;\n"
      "CM_ EV_ EnvA \"an env var\";\n"
      "BA_DEF_ EV_ \"EvAttr\" HEX 0 4095;\n"
      "BA_ \"EvAttr\" EV_ EnvA 255;\n"
      "BA_DEF_REL_ BU_SG_REL_ \"Rel\" FLOAT 0 10;\n"
      "BA_DEF_DEF_REL_ \"Rel\" 1.5;\n"
      "BA_REL_ \"Rel\" BU_SG_REL_ GW SG_ 291 A 2.5;\n"
      "SIG_GROUP_ 291 G 3 : A F;\n"
      "SIG_VALTYPE_ 291 F : 1;\n");
  ASSERT_TRUE(db);
  const std::string text = write_dbc(*db);
  EXPECT_NE(text.find("EV_ EnvA: 1 [-1.5|100] \"V\" 5.25 3 DUMMY_NODE_VECTOR8001 ECU,GW;\n"),
            std::string::npos);
  EXPECT_NE(text.find("ENVVAR_DATA_ EnvA: 8;\n"), std::string::npos);
  EXPECT_NE(text.find("BA_DEF_DEF_REL_ \"Rel\" 1.5;\n"), std::string::npos);
  EXPECT_NE(text.find("BA_REL_ \"Rel\" BU_SG_REL_ GW SG_ 291 A 2.5;\n"), std::string::npos);
  EXPECT_NE(text.find("SIG_GROUP_ 291 G 3 : A F;\n"), std::string::npos);
  EXPECT_NE(text.find("SIG_VALTYPE_ 291 F : 1;\n"), std::string::npos);
}

// ---- the real DBC files -----------------------------------------------------------------------------

struct RealFile {
  const char* path;
  std::size_t messages;
  std::size_t signals;
};

class RealDbc : public ::testing::TestWithParam<RealFile> {};

TEST_P(RealDbc, LoadsWithoutErrorsAndRoundTrips) {
  const RealFile& f = GetParam();
  const DbcParseResult r = load_dbc(std::string(NAVGW_TESTDATA) + "/" + f.path);
  ASSERT_TRUE(r.ok()) << testing::all_diagnostics(r);
  EXPECT_TRUE(r.errors.empty());
  EXPECT_EQ(r.database->messages().size(), f.messages);
  std::size_t signals = 0;
  for (const Message& m : r.database->messages())
    signals += m.signals().size();
  EXPECT_EQ(signals, f.signals);
  expect_round_trip(*r.database);
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealDbc,
                         ::testing::Values(RealFile{"comma2k19_rav4/toyota_rav4_2017.dbc", 55, 330},
                                           RealFile{"css_canmod_gps/canmod-gps.dbc", 9, 39}),
                         [](const ::testing::TestParamInfo<RealFile>& p) {
                           return p.index == 0 ? std::string("ToyotaRav4") : std::string("CanmodGps");
                         });

TEST(RealDbc, ToyotaRav4ContentAndWarnings) {
  const DbcParseResult r = load_dbc(NAVGW_TESTDATA "/comma2k19_rav4/toyota_rav4_2017.dbc");
  ASSERT_TRUE(r.ok());
  const Database& db = *r.database;
  // Three network comments from the merged opendbc sources, the first before VERSION.
  ASSERT_EQ(db.comments().size(), 3U);
  EXPECT_EQ(db.comments()[0], "AUTOGENERATED FILE, DO NOT EDIT");
  EXPECT_EQ(db.nodes().size(), 7U);
  const Message* wheels = db.find_message(0xAA, false);
  ASSERT_NE(wheels, nullptr);
  EXPECT_EQ(wheels->name(), "WHEEL_SPEEDS");
  const Signal* fr = wheels->find_signal("WHEEL_SPEED_FR");
  ASSERT_NE(fr, nullptr);
  EXPECT_EQ(fr->start_bit, 7U);
  EXPECT_EQ(fr->length, 16U);
  EXPECT_EQ(fr->byte_order, ByteOrder::kBigEndian);
  EXPECT_EQ(fr->factor, 0.01);
  EXPECT_EQ(fr->offset, -67.67);
  EXPECT_EQ(fr->unit, "km/h");
  const Message* steer = db.find_message("STEER_ANGLE_SENSOR");
  ASSERT_NE(steer, nullptr);
  EXPECT_TRUE(steer->find_signal("STEER_ANGLE")->is_signed);
  // The VAL_ without ';' (line 569) still yields its labels.
  EXPECT_EQ(db.find_message(865, false)->find_signal("CLUTCH_RELEASED")->value_descriptions.size(), 2U);
  // Warnings, by kind, as listed in the helper's report.
  EXPECT_EQ(count_code(r.warnings, DbcDiagnosticCode::kRangeOutsideRaw), 10U) << testing::all_diagnostics(r);
  EXPECT_EQ(count_code(r.warnings, DbcDiagnosticCode::kSignalOverlap), 3U);
  EXPECT_EQ(count_code(r.warnings, DbcDiagnosticCode::kUnknownReference), 12U);  // 9 nodes + 3 CM_
  EXPECT_EQ(count_code(r.warnings, DbcDiagnosticCode::kMissingSemicolon), 1U);
  EXPECT_EQ(r.warnings.size(), 26U);
}

TEST(RealDbc, CanmodGpsContentWithoutWarnings) {
  const DbcParseResult r = load_dbc(NAVGW_TESTDATA "/css_canmod_gps/canmod-gps.dbc");
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.warnings.empty()) << testing::all_diagnostics(r);
  const Message* pos = r.database->find_message(3, false);
  ASSERT_NE(pos, nullptr);
  EXPECT_EQ(pos->name(), "gnss_pos");
  const Signal* lat = pos->find_signal("Latitude");
  ASSERT_NE(lat, nullptr);
  EXPECT_EQ(lat->start_bit, 1U);
  EXPECT_EQ(lat->length, 28U);
  EXPECT_EQ(lat->byte_order, ByteOrder::kLittleEndian);
  EXPECT_EQ(lat->factor, 1e-06);
  EXPECT_EQ(lat->offset, -90.0);
  EXPECT_EQ(lat->comment, "Latitude");
  EXPECT_EQ(r.database->find_message("gnss_time")->find_signal("Epoch")->length, 40U);
  EXPECT_EQ(r.database->find_message(1, false)->find_signal("FixType")->value_descriptions.size(), 6U);
}

// ---- randomised round trips -------------------------------------------------------------------------

// A random DBC text exercising every statement kind the writer emits, with doubles of any exponent and
// strings with quotes, backslashes, Latin-1 bytes and line breaks.
class RandomDbc {
 public:
  explicit RandomDbc(std::uint32_t seed) : rng_(seed) {}

  std::string text() {
    std::string t = "VERSION " + quoted() + "\nNS_ :\n\tCM_\nBS_:\nBU_: N0 N1 N2\n";
    const int messages = pick(1, 6);
    for (int m = 0; m < messages; ++m)
      message(t, m);
    t += "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 10000;\nBA_DEF_DEF_ \"GenMsgCycleTime\" " +
         std::to_string(pick(0, 100)) + ";\n";
    t += "BA_DEF_ SG_ \"GenSigStartValue\" FLOAT -1e9 1e9;\nBA_DEF_DEF_ \"GenSigStartValue\" 0;\n";
    t += "BA_DEF_ \"DBName\" STRING ;\nBA_ \"DBName\" " + quoted() + ";\n";
    t += "CM_ " + quoted() + ";\n";
    for (const std::string& a : attribute_lines_)
      t += a;
    return t;
  }

 private:
  int pick(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }

  // A finite double with a random mantissa and a decimal exponent in [-12, 12].
  std::string number() {
    const double mantissa = std::uniform_real_distribution<double>(-10.0, 10.0)(rng_);
    const double v = mantissa * std::pow(10.0, pick(-12, 12));
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
  }

  std::string quoted() {
    static constexpr std::string_view kChars = "abcXYZ 019_\"\\\n\t\xB0\xE4\xFF/;:";
    std::string s = "\"";
    const int n = pick(0, 12);
    for (int i = 0; i < n; ++i) {
      const char c = kChars[static_cast<std::size_t>(pick(0, static_cast<int>(kChars.size()) - 1))];
      if (c == '"' || c == '\\') s += '\\';
      s += c;
    }
    return s + "\"";
  }

  void message(std::string& t, int index) {
    const bool extended = pick(0, 1) == 1;
    const std::uint32_t id = extended ? (0x80000000U | static_cast<std::uint32_t>(pick(0, 0x1FFFFFFF)))
                                      : static_cast<std::uint32_t>(index * 100 + pick(0, 99));
    const std::string ids = std::to_string(id);
    t += "BO_ " + ids + " MSG" + std::to_string(index) + ": " + std::to_string(pick(0, 64)) + " N" +
         std::to_string(pick(0, 2)) + "\n";
    const bool mux = pick(0, 2) == 0;
    const int signals = pick(0, 8);
    if (mux) t += " SG_ SW M : 0|8@1+ (1,0) [0|0] \"\" N0\n";
    for (int s = 0; s < signals; ++s) {
      const std::string name = "S" + std::to_string(s);
      const int length = pick(1, 64);
      std::string indicator;
      if (mux && pick(0, 1) == 1) indicator = " m" + std::to_string(pick(0, 5));
      t += " SG_ " + name + indicator + " : " + std::to_string(pick(0, 511)) + "|" + std::to_string(length) +
           "@" + std::to_string(pick(0, 1)) + (pick(0, 1) == 1 ? "-" : "+") + " (" + number() + "," +
           number() + ") [" + number() + "|" + number() + "] " + quoted() + " " +
           (pick(0, 1) == 1 ? "N1,N2" : "Vector__XXX") + "\n";
      if (pick(0, 3) == 0) attribute_lines_.push_back("CM_ SG_ " + ids + " " + name + " " + quoted() + ";\n");
      if (pick(0, 3) == 0) {
        attribute_lines_.push_back("BA_ \"GenSigStartValue\" SG_ " + ids + " " + name + " " + number() +
                                   ";\n");
      }
      if (pick(0, 3) == 0) {
        attribute_lines_.push_back("VAL_ " + ids + " " + name + " " + std::to_string(pick(-5, 5)) + " " +
                                   quoted() + " 7 " + quoted() + ";\n");
      }
      if (length == 32 && pick(0, 1) == 1)
        attribute_lines_.push_back("SIG_VALTYPE_ " + ids + " " + name + " : 1;\n");
      if (!indicator.empty() && pick(0, 2) == 0) {
        const int first = pick(0, 10);
        attribute_lines_.push_back("SG_MUL_VAL_ " + ids + " " + name + " SW " + std::to_string(first) + "-" +
                                   std::to_string(first + pick(0, 10)) + ", 20-21;\n");
      }
    }
    t += "\n";
    if (pick(0, 1) == 1) {
      attribute_lines_.push_back("BA_ \"GenMsgCycleTime\" BO_ " + ids + " " + std::to_string(pick(0, 10000)) +
                                 ";\n");
    }
    if (pick(0, 2) == 0) attribute_lines_.push_back("BO_TX_BU_ " + ids + " : N1,N2;\n");
  }

  std::mt19937 rng_;
  std::vector<std::string> attribute_lines_;
};

TEST(DbcWriter, RandomDbcFilesRoundTrip) {
  constexpr std::uint32_t kSeed = 20240517;
  std::printf("RandomDbcFilesRoundTrip seed %u\n", kSeed);
  std::mt19937 seeds(kSeed);
  for (int i = 0; i < 200; ++i) {
    const auto seed = static_cast<std::uint32_t>(seeds());
    SCOPED_TRACE("file seed " + std::to_string(seed));
    const std::string text = RandomDbc(seed).text();
    const DbcParseResult r = parse_dbc(text, "random.dbc");
    ASSERT_TRUE(r.ok()) << testing::all_diagnostics(r) << text;
    expect_round_trip(*r.database);
    // A written file carries no statement that the parser has to drop or repair.
    const DbcParseResult again = parse_dbc(write_dbc(*r.database), "rewritten.dbc");
    EXPECT_EQ(count_code(again.warnings, DbcDiagnosticCode::kMissingSemicolon), 0U);
    EXPECT_EQ(count_code(again.warnings, DbcDiagnosticCode::kDuplicate), 0U);
  }
}

}  // namespace
}  // namespace navgw::can
