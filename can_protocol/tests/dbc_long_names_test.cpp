// CANdb++ long names: the System*LongSymbol attributes replace the 32-character names at load.
#include <gtest/gtest.h>

#include <string>

#include "dbc_test_util.hpp"
#include "navgw/can/dbc_parser.hpp"
#include "navgw/can/dbc_writer.hpp"

namespace navgw::can {
namespace {

using testing::all_diagnostics;
using testing::count_code;
using testing::load_ok;

constexpr std::string_view kLongMessage = "SSS123456789012345678901234567890123";
constexpr std::string_view kLongSignal = "signal_1_12345678901234567890123456789013";
constexpr std::string_view kLongSwitch = "mux_switch_123456789012345678901234567890";
constexpr std::string_view kLongNode = "Gateway_Node_12345678901234567890123456789";
constexpr std::string_view kLongEnvVar = "EnvVar_123456789012345678901234567890123";

// As CANdb++ writes it: short names everywhere, references by short name both before and after the
// BA_ lines that carry the long names.
constexpr std::string_view kCandbFile =
    "VERSION \"\"\nNS_ :\nBS_:\n"
    "BU_: Gateway_Node_1234567890123456789 ECU\n"
    "VAL_ 100 signal_1_12345678901234567890123 1 \"on\" 0 \"off\" ;\n"
    "CM_ SG_ 100 signal_1_12345678901234567890123 \"the signal\";\n"
    "BO_ 100 SSS123456789012345678901234_0000: 8 Gateway_Node_1234567890123456789\n"
    " SG_ mux_switch_123456789012345678901 M : 0|8@1+ (1,0) [0|0] \"\" ECU\n"
    " SG_ signal_1_12345678901234567890123 m1 : 8|8@1+ (1,0) [0|0] \"\" Gateway_Node_1234567890123456789\n"
    " SG_ Other : 16|8@1+ (1,0) [0|0] \"\" ECU\n"
    "BO_TX_BU_ 100 : ECU,Gateway_Node_1234567890123456789;\n"
    "EV_ EnvVar_1234567890123456789012345: 0 [0|10] \"\" 0 1 DUMMY_NODE_VECTOR0 "
    "Gateway_Node_1234567890123456789;\n"
    "CM_ BU_ Gateway_Node_1234567890123456789 \"the gateway\";\n"
    "BA_DEF_ BU_ \"SystemNodeLongSymbol\" STRING ;\n"
    "BA_DEF_ BO_ \"SystemMessageLongSymbol\" STRING ;\n"
    "BA_DEF_ SG_ \"SystemSignalLongSymbol\" STRING ;\n"
    "BA_DEF_ EV_ \"SystemEnvVarLongSymbol\" STRING ;\n"
    "BA_DEF_ SG_ \"GenSigStartValue\" INT 0 255;\n"
    "BA_DEF_DEF_ \"SystemNodeLongSymbol\" \"\";\n"
    "BA_DEF_DEF_ \"SystemMessageLongSymbol\" \"\";\n"
    "BA_DEF_DEF_ \"SystemSignalLongSymbol\" \"\";\n"
    "BA_DEF_DEF_ \"SystemEnvVarLongSymbol\" \"\";\n"
    "BA_DEF_DEF_ \"GenSigStartValue\" 0;\n"
    "BA_ \"SystemNodeLongSymbol\" BU_ Gateway_Node_1234567890123456789 "
    "\"Gateway_Node_12345678901234567890123456789\";\n"
    "BA_ \"SystemMessageLongSymbol\" BO_ 100 \"SSS123456789012345678901234567890123\";\n"
    "BA_ \"SystemSignalLongSymbol\" SG_ 100 mux_switch_123456789012345678901 "
    "\"mux_switch_123456789012345678901234567890\";\n"
    "BA_ \"SystemSignalLongSymbol\" SG_ 100 signal_1_12345678901234567890123 "
    "\"signal_1_12345678901234567890123456789013\";\n"
    "BA_ \"SystemEnvVarLongSymbol\" EV_ EnvVar_1234567890123456789012345 "
    "\"EnvVar_123456789012345678901234567890123\";\n"
    "BA_ \"GenSigStartValue\" SG_ 100 signal_1_12345678901234567890123 1;\n"
    "VAL_ EnvVar_1234567890123456789012345 0 \"idle\" ;\n"
    "SIG_GROUP_ 100 Group 1 : signal_1_12345678901234567890123 Other;\n";

TEST(DbcLongNames, LongNamesReplaceTheShortOnesEverywhere) {
  // GIVEN a CANdb++ file whose objects carry System*LongSymbol attributes
  const auto db = load_ok(kCandbFile);
  ASSERT_TRUE(db);
  // THEN every object is known by its long name only
  const Message* m = db->find_message(kLongMessage);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(db->find_message("SSS123456789012345678901234_0000"), nullptr);
  EXPECT_EQ(m->transmitter(), kLongNode);
  EXPECT_EQ(m->extra_transmitters(), (std::vector<std::string>{"ECU", std::string(kLongNode)}));
  const Signal* s = m->find_signal(kLongSignal);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(m->find_signal("signal_1_12345678901234567890123"), nullptr);
  EXPECT_EQ(s->receivers, std::vector<std::string>{std::string(kLongNode)});
  // AND the references by short name, before and after the BA_ lines, reached the renamed objects
  EXPECT_EQ(s->value_descriptions.size(), 2U);
  EXPECT_EQ(s->comment, "the signal");
  ASSERT_TRUE(s->start_value_raw());
  EXPECT_EQ(*s->start_value_raw(), 1.0);
  ASSERT_TRUE(s->multiplexed_by);
  EXPECT_EQ(s->multiplexed_by->switch_name, kLongSwitch);
  ASSERT_EQ(m->signal_groups().size(), 1U);
  EXPECT_EQ(m->signal_groups()[0].signal_names,
            (std::vector<std::string>{std::string(kLongSignal), "Other"}));
  const Node* n = db->find_node(kLongNode);
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->comment, "the gateway");
  const EnvironmentVariable* e = db->find_env_var(kLongEnvVar);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->access_nodes, std::vector<std::string>{std::string(kLongNode)});
  EXPECT_EQ(e->value_descriptions.size(), 1U);
}

TEST(DbcLongNames, TheWriterWritesShortNamesAndTheLongNameAttributes) {
  // GIVEN the loaded CANdb++ file
  const auto db = load_ok(kCandbFile);
  ASSERT_TRUE(db);
  // WHEN it is written
  const std::string text = write_dbc(*db);
  // THEN names are cut to 32 characters as CANdb++ does, the long ones stay in the BA_ lines
  EXPECT_NE(text.find("BO_ 100 SSS12345678901234567890123456789: 8 Gateway_Node_1234567890123456789"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find(" SG_ signal_1_12345678901234567890123 m1 :"), std::string::npos) << text;
  EXPECT_NE(text.find("VAL_ 100 signal_1_12345678901234567890123 "), std::string::npos) << text;
  EXPECT_NE(text.find("SG_ \"SystemSignalLongSymbol\" STRING"), std::string::npos) << text;
  EXPECT_NE(text.find("BA_ \"SystemSignalLongSymbol\" SG_ 100 signal_1_12345678901234567890123 "
                      "\"signal_1_12345678901234567890123456789013\";"),
            std::string::npos)
      << text;
  // AND no statement names an object by its long name
  for (const std::string_view long_name : {kLongMessage, kLongSignal, kLongSwitch, kLongNode, kLongEnvVar}) {
    EXPECT_EQ(text.find(" " + std::string(long_name)), std::string::npos) << long_name << "\n" << text;
    EXPECT_EQ(text.find("," + std::string(long_name)), std::string::npos) << long_name << "\n" << text;
  }
}

TEST(DbcLongNames, ShortNamesAreCutAt27WithACounterWhenTheFirst32Collide) {
  // GIVEN two messages whose long names share the first 32 characters
  const auto db = load_ok(
      "VERSION \"\"\nNS_ :\nBS_:\nBU_:\n"
      "BO_ 1 SSS12345678901234567890123456789: 8 Vector__XXX\n"
      "BO_ 2 SSS123456789012345678901234_0000: 8 Vector__XXX\n"
      "BA_DEF_ BO_ \"SystemMessageLongSymbol\" STRING ;\n"
      "BA_ \"SystemMessageLongSymbol\" BO_ 1 \"SSS1234567890123456789012345678901\";\n"
      "BA_ \"SystemMessageLongSymbol\" BO_ 2 \"SSS1234567890123456789012345678902\";\n");
  ASSERT_TRUE(db);
  // WHEN written THEN the second gets CANdb++'s "_0000" name
  const std::string text = write_dbc(*db);
  EXPECT_NE(text.find("BO_ 1 SSS12345678901234567890123456789:"), std::string::npos) << text;
  EXPECT_NE(text.find("BO_ 2 SSS123456789012345678901234_0000:"), std::string::npos) << text;
}

TEST(DbcLongNames, LintWarnsAboutAShortNameThatIsNotTheTruncation) {
  // GIVEN a short name that is neither the first 32 characters nor <27>_NNNN of its long name
  const DbcParseResult r = parse_dbc(
      "VERSION \"\"\nNS_ :\nBS_:\nBU_:\n"
      "BO_ 1 M: 8 Vector__XXX\n"
      " SG_ signal_1_12345678901234567890124 : 0|8@1+ (1,0) [0|0] \"\" Vector__XXX\n"
      " SG_ signal_1_12345678901234567890123 : 8|8@1+ (1,0) [0|0] \"\" Vector__XXX\n"
      "BA_DEF_ SG_ \"SystemSignalLongSymbol\" STRING ;\n"
      "BA_ \"SystemSignalLongSymbol\" SG_ 1 signal_1_12345678901234567890124 "
      "\"signal_1_12345678901234567890123456789013\";\n"
      "BA_ \"SystemSignalLongSymbol\" SG_ 1 signal_1_12345678901234567890123 "
      "\"signal_1_12345678901234567890123456789013\";\n",
      "test.dbc");
  ASSERT_TRUE(r.ok()) << all_diagnostics(r);
  // THEN one warning for the odd short name and one for the shared long name
  std::vector<DbcDiagnostic> w;
  for (const DbcDiagnostic& d : r.warnings)
    if (d.code == DbcDiagnosticCode::kLongName) w.push_back(d);
  ASSERT_EQ(w.size(), 2U) << all_diagnostics(r);
  EXPECT_EQ(w[0].message,
            "short name 'signal_1_12345678901234567890124' is not how CANdb++ truncates the long name "
            "'signal_1_12345678901234567890123456789013' ('signal_1_12345678901234567890123' or "
            "'signal_1_123456789012345678_NNNN')");
  EXPECT_EQ(w[0].line, 9U);
  EXPECT_EQ(w[1].message,
            "long name 'signal_1_12345678901234567890123456789013' of 'signal_1_12345678901234567890123' is "
            "also the long name of 'signal_1_12345678901234567890124'");
}

TEST(DbcLongNames, FilesWithoutLongNamesKeepTheirNames) {
  // GIVEN an identifier longer than 32 characters and no long-name attribute
  const auto db = load_ok(
      "VERSION \"\"\nNS_ :\nBS_:\nBU_:\n"
      "BO_ 1 A_message_name_longer_than_32_characters: 8 Vector__XXX\n");
  ASSERT_TRUE(db);
  // THEN it is kept and written as it was
  EXPECT_NE(write_dbc(*db).find("BO_ 1 A_message_name_longer_than_32_characters:"), std::string::npos);
}

}  // namespace
}  // namespace navgw::can
