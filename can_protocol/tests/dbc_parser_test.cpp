#include "navgw/can/dbc_parser.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "dbc_test_util.hpp"

namespace navgw::can {
namespace {

using testing::count_code;
using testing::kHeader;
using testing::load_ok;
using testing::parse_ok;

std::string with_header(std::string_view body) {
  return std::string(kHeader) + std::string(body);
}

TEST(DbcParser, HeaderSectionsVersionNewSymbolsBitTimingNodes) {
  // GIVEN the file header sections, NS_ entries tab-indented as CANdb++ writes them
  const auto db = load_ok(
      "VERSION \"1.2.3\"\n\n"
      "NS_ :\n\tCM_\n\tBA_DEF_\n\tSG_MUL_VAL_\n\n"
      "BS_: 500 : 12,34\n\n"
      "BU_: ECU GW\n");
  ASSERT_TRUE(db);
  EXPECT_EQ(db->version(), "1.2.3");
  EXPECT_EQ(db->new_symbols(), (std::vector<std::string>{"CM_", "BA_DEF_", "SG_MUL_VAL_"}));
  ASSERT_TRUE(db->bit_timing());
  EXPECT_EQ(*db->bit_timing(), (BitTiming{500, 12, 34}));
  ASSERT_EQ(db->nodes().size(), 2U);
  EXPECT_EQ(db->nodes()[0].name, "ECU");
  EXPECT_NE(db->find_node("GW"), nullptr);
  EXPECT_EQ(db->find_node("XXX"), nullptr);
}

TEST(DbcParser, EmptyFileAndMissingHeaderSectionsGiveAnEmptyModel) {
  const auto db = load_ok("");
  ASSERT_TRUE(db);
  EXPECT_EQ(db->version(), "");
  EXPECT_TRUE(db->new_symbols().empty());
  EXPECT_FALSE(db->bit_timing());
  EXPECT_TRUE(db->messages().empty());
}

TEST(DbcParser, MessagesStandardExtendedAndFdWithLookups) {
  // 2364540158 = 0x8CF004FE: bit 31 marks the 29-bit id 0x0CF004FE.
  const auto db =
      load_ok(with_header("BO_ 291 STD: 8 ECU\n"
                          "BO_ 2364540158 EXT: 8 GW\n"
                          "BO_ 1 FD: 64 Vector__XXX\n"));
  ASSERT_TRUE(db);
  ASSERT_EQ(db->messages().size(), 3U);
  const Message* std_msg = db->find_message(0x123, false);
  ASSERT_NE(std_msg, nullptr);
  EXPECT_EQ(std_msg->name(), "STD");
  EXPECT_FALSE(std_msg->is_extended());
  EXPECT_EQ(std_msg->length(), 8U);
  EXPECT_EQ(std_msg->transmitter(), "ECU");
  const Message* ext = db->find_message(0x0CF004FE, true);
  ASSERT_NE(ext, nullptr);
  EXPECT_EQ(ext->name(), "EXT");
  EXPECT_TRUE(ext->is_extended());
  EXPECT_EQ(ext->id(), 0x0CF004FEU);
  EXPECT_EQ(ext->dbc_id(), 2364540158U);
  EXPECT_EQ(db->find_message_by_dbc_id(2364540158U), ext);
  EXPECT_EQ(db->find_message(0x123, true), nullptr);        // same number, other id space
  EXPECT_EQ(db->find_message(0x0CF004FE, false), nullptr);  // not an 11-bit id
  const Message* fd = db->find_message("FD");
  ASSERT_NE(fd, nullptr);
  EXPECT_EQ(fd->length(), 64U);
  EXPECT_EQ(fd->transmitter(), "");  // Vector__XXX = no node
  // Without VFrameFormat the format follows the id flag and the length.
  EXPECT_EQ(std_msg->frame_format(), FrameFormat::kStandardCan);
  EXPECT_EQ(ext->frame_format(), FrameFormat::kExtendedCan);
  EXPECT_EQ(fd->frame_format(), FrameFormat::kStandardCanFd);
  EXPECT_TRUE(fd->is_fd());
  EXPECT_EQ(db->find_message("NOPE"), nullptr);
}

TEST(DbcParser, IntelSignalFieldsAndBitHelpers) {
  const auto db =
      load_ok(with_header("BO_ 291 M: 8 ECU\n"
                          " SG_ A : 8|12@1- (0.5,-10) [-1034|1013.5] \"km/h\" ECU,GW\n"
                          " SG_ Wide : 0|64@1+ (1,0) [0|0] \"\" Vector__XXX\n"));
  ASSERT_TRUE(db);
  const Message& m = db->messages()[0];
  const Signal* a = m.find_signal("A");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->start_bit, 8U);
  EXPECT_EQ(a->length, 12U);
  EXPECT_EQ(a->byte_order, ByteOrder::kLittleEndian);
  EXPECT_TRUE(a->is_signed);
  EXPECT_EQ(a->value_type, SignalValueType::kInteger);
  EXPECT_EQ(a->factor, 0.5);
  EXPECT_EQ(a->offset, -10.0);
  EXPECT_EQ(a->minimum, -1034.0);
  EXPECT_EQ(a->maximum, 1013.5);
  EXPECT_EQ(a->unit, "km/h");
  EXPECT_EQ(a->receivers, (std::vector<std::string>{"ECU", "GW"}));
  // Intel: LSB at 8, bits ascend to 19, bytes 1..2.
  EXPECT_EQ(a->lsb_bit(), 8U);
  EXPECT_EQ(a->msb_bit(), 19U);
  EXPECT_EQ(a->first_byte(), 1U);
  EXPECT_EQ(a->last_byte(), 2U);
  EXPECT_EQ(a->required_bytes(), 3U);
  EXPECT_TRUE(a->occupies_bit(8));
  EXPECT_TRUE(a->occupies_bit(19));
  EXPECT_FALSE(a->occupies_bit(7));
  EXPECT_FALSE(a->occupies_bit(20));
  const Signal* wide = m.find_signal("Wide");
  ASSERT_NE(wide, nullptr);
  EXPECT_EQ(wide->length, 64U);
  EXPECT_TRUE(wide->receivers.empty());
  EXPECT_EQ(wide->required_bytes(), 8U);
  EXPECT_EQ(m.signal_index("Wide"), std::optional<std::size_t>(1));
  EXPECT_EQ(m.find_signal("B"), nullptr);
}

TEST(DbcParser, MotorolaSawtoothStartBitsAndHelpers) {
  // Hand-derived with the sawtooth numbering (within a byte 7 -> 0, then bit 7 of the next byte):
  //   7|16  : MSB byte 0 bit 7, LSB byte 1 bit 0 (= 8), ends on a byte boundary
  //   3|12  : MSB byte 0 bit 3 (mid-nibble), LSB byte 1 bit 0 (= 8)
  //   3|20  : spans 3 bytes, LSB byte 2 bit 0 (= 16)
  //   39|8  : one whole byte 4, LSB 32
  //   12|3  : inside byte 1, bits 12, 11, 10
  const auto db =
      load_ok(with_header("BO_ 170 WHEELS: 8 ECU\n"
                          " SG_ W16 : 7|16@0+ (0.01,-67.67) [0|250] \"km/h\" GW\n"
                          " SG_ Nib : 19|12@0- (1.5,0) [-500|500] \"deg\" GW\n"
                          " SG_ Three : 35|20@0+ (1,0) [0|0] \"\" GW\n"));
  ASSERT_TRUE(db);
  const Message& m = db->messages()[0];
  const Signal& w = *m.find_signal("W16");
  EXPECT_EQ(w.byte_order, ByteOrder::kBigEndian);
  EXPECT_EQ(w.start_bit, 7U);  // stored as written
  EXPECT_EQ(w.msb_bit(), 7U);
  EXPECT_EQ(w.lsb_bit(), 8U);
  EXPECT_EQ(w.first_byte(), 0U);
  EXPECT_EQ(w.last_byte(), 1U);
  const Signal& nib = *m.find_signal("Nib");  // MSB byte 2 bit 3 (19), LSB byte 3 bit 0 (24)
  EXPECT_TRUE(nib.is_signed);
  EXPECT_EQ(nib.lsb_bit(), 24U);
  EXPECT_EQ(nib.first_byte(), 2U);
  EXPECT_EQ(nib.last_byte(), 3U);
  EXPECT_TRUE(nib.occupies_bit(19));
  EXPECT_TRUE(nib.occupies_bit(16));
  EXPECT_TRUE(nib.occupies_bit(31));
  EXPECT_FALSE(nib.occupies_bit(20));
  EXPECT_FALSE(nib.occupies_bit(23));
  const Signal& three = *m.find_signal("Three");  // MSB byte 4 bit 3 (35) .. LSB byte 6 bit 0 (48)
  EXPECT_EQ(three.lsb_bit(), 48U);
  EXPECT_EQ(three.last_byte(), 6U);
  EXPECT_EQ(three.required_bytes(), 7U);
  EXPECT_TRUE(three.occupies_bit(32));   // byte 4 bit 0
  EXPECT_TRUE(three.occupies_bit(47));   // byte 5 bit 7
  EXPECT_TRUE(three.occupies_bit(55));   // byte 6 bit 7
  EXPECT_FALSE(three.occupies_bit(36));  // byte 4 bit 4: above the MSB
  EXPECT_FALSE(three.occupies_bit(63));  // byte 7
  // The sawtooth <-> linear mapping is an involution.
  for (std::uint32_t bit = 0; bit < 512; ++bit)
    EXPECT_EQ(linear_to_sawtooth(sawtooth_to_linear(bit)), bit);
  EXPECT_EQ(sawtooth_to_linear(7), 0U);
  EXPECT_EQ(sawtooth_to_linear(0), 7U);
  EXPECT_EQ(sawtooth_to_linear(15), 8U);
}

TEST(DbcParser, SimpleMultiplexing) {
  const DbcParseResult r =
      parse_ok(with_header("BO_ 100 MUX: 8 ECU\n"
                           " SG_ SW M : 0|8@1+ (1,0) [0|0] \"\" GW\n"
                           " SG_ A m0 : 8|16@1+ (1,0) [0|0] \"\" GW\n"
                           " SG_ B m1 : 8|16@1+ (1,0) [0|0] \"\" GW\n"
                           " SG_ C : 24|8@1+ (1,0) [0|0] \"\" GW\n"));
  ASSERT_TRUE(r.ok());
  const Message& m = r.database->messages()[0];
  EXPECT_TRUE(m.is_multiplexed());
  const Signal& sw = *m.find_signal("SW");
  EXPECT_TRUE(sw.is_multiplexer);
  EXPECT_FALSE(sw.multiplexed_by);
  const Signal& a = *m.find_signal("A");
  ASSERT_TRUE(a.multiplexed_by);
  EXPECT_EQ(a.multiplexed_by->switch_name, "SW");
  EXPECT_EQ(a.multiplexed_by->switch_index, 0U);
  EXPECT_EQ(a.multiplexed_by->ranges, (std::vector<MuxValueRange>{{0, 0}}));
  EXPECT_TRUE(a.multiplexed_by->matches(0));
  EXPECT_FALSE(a.multiplexed_by->matches(1));
  EXPECT_EQ(m.find_signal("B")->multiplexed_by->ranges, (std::vector<MuxValueRange>{{1, 1}}));
  EXPECT_FALSE(m.find_signal("C")->multiplexed_by);
  // A and B share bits 8..23 but never appear together: no overlap warning.
  EXPECT_EQ(count_code(r.warnings, DbcDiagnosticCode::kSignalOverlap), 0U);
}

TEST(DbcParser, ExtendedMultiplexingWithRangesAndNestedSwitch) {
  const DbcParseResult r =
      parse_ok(with_header("BO_ 200 EXT_MUX: 8 ECU\n"
                           " SG_ S0 M : 0|4@1+ (1,0) [0|0] \"\" GW\n"
                           " SG_ S1 m1M : 4|4@1+ (1,0) [0|0] \"\" GW\n"
                           " SG_ X m2 : 8|8@1+ (1,0) [0|0] \"\" GW\n"
                           " SG_ Y m0 : 8|8@1+ (1,0) [0|0] \"\" GW\n"
                           "SG_MUL_VAL_ 200 S1 S0 1-1;\n"
                           "SG_MUL_VAL_ 200 X S1 5-5, 2-3;\n"
                           "SG_MUL_VAL_ 200 Y S0 4 - 7,0-0;\n"));
  ASSERT_TRUE(r.ok());
  const Message& m = r.database->messages()[0];
  const Signal& s1 = *m.find_signal("S1");
  EXPECT_TRUE(s1.is_multiplexer);
  ASSERT_TRUE(s1.multiplexed_by);
  EXPECT_EQ(s1.multiplexed_by->switch_name, "S0");
  EXPECT_EQ(s1.multiplexed_by->ranges, (std::vector<MuxValueRange>{{1, 1}}));
  const Signal& x = *m.find_signal("X");
  ASSERT_TRUE(x.multiplexed_by);
  EXPECT_EQ(x.multiplexed_by->switch_name, "S1");
  EXPECT_EQ(x.multiplexed_by->switch_index, 1U);
  EXPECT_EQ(x.multiplexed_by->ranges, (std::vector<MuxValueRange>{{2, 3}, {5, 5}}));  // sorted
  EXPECT_TRUE(x.multiplexed_by->matches(3));
  EXPECT_FALSE(x.multiplexed_by->matches(4));
  const Signal& y = *m.find_signal("Y");
  EXPECT_EQ(y.multiplexed_by->switch_name, "S0");
  EXPECT_EQ(y.multiplexed_by->ranges, (std::vector<MuxValueRange>{{0, 0}, {4, 7}}));
  // X needs S0 = 1 (through S1), Y needs S0 in {0, 4..7}: exclusive, so their shared bits are fine.
  EXPECT_EQ(count_code(r.warnings, DbcDiagnosticCode::kSignalOverlap), 0U);
}

TEST(DbcParser, SignalValueTypesFloat32AndFloat64) {
  const auto db =
      load_ok(with_header("BO_ 300 F: 16 ECU\n"
                          " SG_ P : 0|32@1- (1,0) [0|0] \"hPa\" GW\n"
                          " SG_ D : 64|64@1- (1,0) [0|0] \"\" GW\n"
                          " SG_ I : 32|32@1- (1,0) [0|0] \"\" GW\n"
                          "SIG_VALTYPE_ 300 P : 1;\n"
                          "SIG_VALTYPE_ 300 D 2;\n"
                          "SIG_VALTYPE_ 300 I : 0;\n"));
  ASSERT_TRUE(db);
  const Message& m = db->messages()[0];
  EXPECT_EQ(m.find_signal("P")->value_type, SignalValueType::kFloat32);
  EXPECT_TRUE(m.find_signal("P")->is_float());
  EXPECT_EQ(m.find_signal("D")->value_type, SignalValueType::kFloat64);
  EXPECT_EQ(m.find_signal("I")->value_type, SignalValueType::kInteger);
}

TEST(DbcParser, ValueTablesAndValueDescriptions) {
  const auto db =
      load_ok(with_header("VAL_TABLE_ Gears 3 \"D\" 2 \"N\" 1 \"R\" 0 \"P\" ;\n"
                          "BO_ 295 GEAR: 8 ECU\n"
                          " SG_ GEAR : 7|4@0+ (1,0) [0|15] \"\" GW\n"
                          " SG_ TEMP : 15|8@0- (1,0) [-128|127] \"C\" GW\n"
                          "EV_ Mode: 0 [0|3] \"\" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;\n"
                          "VAL_ 295 GEAR 0 \"P\" 1 \"R\" 2 \"N\" 3 \"D\" 4 \"B\";\n"
                          "VAL_ 295 TEMP -128 \"SNA\" -1 \"below range\" ;\n"
                          "VAL_ Mode 0 \"off\" 1 \"on\" ;\n"));
  ASSERT_TRUE(db);
  ASSERT_EQ(db->value_tables().size(), 1U);
  const ValueTable* t = db->find_value_table("Gears");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->values, (std::vector<ValueDescription>{{3, "D"}, {2, "N"}, {1, "R"}, {0, "P"}}));
  const Signal& gear = *db->messages()[0].find_signal("GEAR");
  ASSERT_EQ(gear.value_descriptions.size(), 5U);
  EXPECT_EQ(gear.value_descriptions[4], (ValueDescription{4, "B"}));
  ASSERT_NE(gear.label_for(3), nullptr);
  EXPECT_EQ(*gear.label_for(3), "D");
  EXPECT_EQ(gear.label_for(9), nullptr);
  const Signal& temp = *db->messages()[0].find_signal("TEMP");
  EXPECT_EQ(temp.value_descriptions, (std::vector<ValueDescription>{{-128, "SNA"}, {-1, "below range"}}));
  EXPECT_EQ(db->find_env_var("Mode")->value_descriptions,
            (std::vector<ValueDescription>{{0, "off"}, {1, "on"}}));
}

TEST(DbcParser, CommentsOfEveryKindMultiLineEscapedAndLatin1) {
  // GIVEN comments with a line break inside, an escaped quote and Latin-1 bytes (0xB0 degree sign,
  // 0xE4 a-umlaut) that are not valid UTF-8
  const std::string latin1 =
      "Temperatur in \xB0"
      "C, gem\xE4\xDF Norm";
  const auto db =
      load_ok(with_header("BO_ 10 MSG: 8 ECU\n"
                          " SG_ SIG : 0|8@1+ (1,0) [0|0] \"\" GW\n"
                          "EV_ EnvA: 0 [0|1] \"\" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;\n"
                          "CM_ \"first network comment\";\n"
                          "CM_ BU_ ECU \"the engine \\\"controller\\\"\";\n"
                          "CM_ BO_ 10 \"line one\nline two\";\n"
                          "CM_ SG_ 10 SIG \"" +
                          latin1 +
                          "\";\n"
                          "CM_ EV_ EnvA \"env comment\";\n"
                          "CM_ \"second network comment\";\n"));
  ASSERT_TRUE(db);
  EXPECT_EQ(db->comments(), (std::vector<std::string>{"first network comment", "second network comment"}));
  EXPECT_EQ(db->find_node("ECU")->comment, "the engine \"controller\"");
  EXPECT_EQ(db->messages()[0].comment(), "line one\nline two");
  EXPECT_EQ(db->messages()[0].find_signal("SIG")->comment, latin1);
  EXPECT_EQ(db->find_env_var("EnvA")->comment, "env comment");
}

TEST(DbcParser, BackslashesInStringsRoundTrip) {
  const auto db = load_ok(with_header("CM_ BU_ GW \"path C:\\\\dbc\\\\ and \\n stays\";\n"));
  ASSERT_TRUE(db);
  EXPECT_EQ(db->find_node("GW")->comment, "path C:\\dbc\\ and \\n stays");
}

constexpr std::string_view kAttributes =
    "BO_ 291 STD: 8 ECU\n"
    " SG_ A : 0|8@1+ (1,0) [0|0] \"\" GW\n"
    " SG_ B : 8|8@1+ (1,0) [0|0] \"\" GW\n"
    "BO_ 2364540158 EXT: 8 GW\n"
    "BO_ 1 FD: 64 ECU\n"
    "EV_ EnvA: 0 [0|1] \"\" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;\n"
    "BA_DEF_  \"BusType\" STRING ;\n"
    "BA_DEF_ BU_ \"NodeLayer\" INT 0 10;\n"
    "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\n"
    "BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"reserved\",\"J1939PG\",\"reserved\","
    "\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\","
    "\"reserved\",\"StandardCAN_FD\",\"ExtendedCAN_FD\";\n"
    "BA_DEF_ BO_ \"CANFD_BRS\" ENUM \"0\",\"1\";\n"
    "BA_DEF_ BO_ \"NoDefault\" INT 0 0;\n"
    "BA_DEF_ SG_ \"GenSigStartValue\" FLOAT -1e6 1e6;\n"
    "BA_DEF_ SG_ \"SigId\" HEX 0 255;\n"
    "BA_DEF_ EV_ \"EvFlag\" INT 0 1;\n"
    "BA_DEF_DEF_ \"BusType\" \"CAN FD\";\n"
    "BA_DEF_DEF_ \"NodeLayer\" 2;\n"
    "BA_DEF_DEF_ \"GenMsgCycleTime\" 100;\n"
    "BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN\";\n"
    "BA_DEF_DEF_ \"CANFD_BRS\" \"1\";\n"
    "BA_DEF_DEF_ \"GenSigStartValue\" 0;\n"
    "BA_DEF_DEF_ \"SigId\" 0;\n"
    "BA_DEF_DEF_ \"EvFlag\" 0;\n"
    "BA_ \"BusType\" \"CAN\";\n"
    "BA_ \"NodeLayer\" BU_ GW 7;\n"
    "BA_ \"GenMsgCycleTime\" BO_ 291 20;\n"
    "BA_ \"NoDefault\" BO_ 291 3;\n"
    "BA_ \"VFrameFormat\" BO_ 2364540158 \"ExtendedCAN\";\n"
    "BA_ \"VFrameFormat\" BO_ 1 14;\n"
    "BA_ \"CANFD_BRS\" BO_ 1 0;\n"
    "BA_ \"GenSigStartValue\" SG_ 291 A 12.5;\n"
    "BA_ \"SigId\" SG_ 291 A 17;\n"
    "BA_ \"EvFlag\" EV_ EnvA 1;\n";

TEST(DbcParser, AttributeDefinitionsOfEveryTypeAndObject) {
  const auto db = load_ok(with_header(kAttributes));
  ASSERT_TRUE(db);
  ASSERT_EQ(db->attribute_definitions().size(), 9U);
  const AttributeDefinition* bus = db->find_attribute_definition("BusType", AttributeObjectType::kNetwork);
  ASSERT_NE(bus, nullptr);
  EXPECT_EQ(bus->value_type, AttributeValueType::kString);
  EXPECT_EQ(bus->default_value, AttributeValue{std::string("CAN FD")});
  const AttributeDefinition* layer = db->find_attribute_definition("NodeLayer", AttributeObjectType::kNode);
  ASSERT_NE(layer, nullptr);
  EXPECT_EQ(layer->value_type, AttributeValueType::kInt);
  EXPECT_EQ(layer->int_max, 10);
  const AttributeDefinition* vff =
      db->find_attribute_definition("VFrameFormat", AttributeObjectType::kMessage);
  ASSERT_NE(vff, nullptr);
  EXPECT_EQ(vff->value_type, AttributeValueType::kEnum);
  EXPECT_EQ(vff->enum_labels.size(), 16U);
  EXPECT_EQ(vff->default_value, AttributeValue{std::int64_t{0}});  // the label "StandardCAN" as its index
  const AttributeDefinition* start =
      db->find_attribute_definition("GenSigStartValue", AttributeObjectType::kSignal);
  ASSERT_NE(start, nullptr);
  EXPECT_EQ(start->value_type, AttributeValueType::kFloat);
  EXPECT_EQ(start->float_min, -1e6);
  const AttributeDefinition* id = db->find_attribute_definition("SigId", AttributeObjectType::kSignal);
  ASSERT_NE(id, nullptr);
  EXPECT_EQ(id->value_type, AttributeValueType::kHex);
  EXPECT_NE(db->find_attribute_definition("EvFlag", AttributeObjectType::kEnvVar), nullptr);
  EXPECT_EQ(db->find_attribute_definition("EvFlag", AttributeObjectType::kMessage), nullptr);
}

TEST(DbcParser, AttributeDefaultsAreAppliedToObjectsWithoutBa) {
  const auto db = load_ok(with_header(kAttributes));
  ASSERT_TRUE(db);
  // Network: explicit.
  ASSERT_NE(db->find_attribute("BusType"), nullptr);
  EXPECT_EQ(db->find_attribute("BusType")->value, AttributeValue{std::string("CAN")});
  EXPECT_FALSE(db->find_attribute("BusType")->is_default);
  // Nodes: ECU has the default, GW its own value.
  const Attribute* ecu_layer = db->find_node("ECU")->find_attribute("NodeLayer");
  ASSERT_NE(ecu_layer, nullptr);
  EXPECT_EQ(ecu_layer->value, AttributeValue{std::int64_t{2}});
  EXPECT_TRUE(ecu_layer->is_default);
  EXPECT_EQ(db->find_node("GW")->find_attribute("NodeLayer")->value, AttributeValue{std::int64_t{7}});
  // Messages.
  const Message& std_msg = *db->find_message("STD");
  const Message& ext = *db->find_message("EXT");
  const Message& fd = *db->find_message("FD");
  EXPECT_EQ(std_msg.cycle_time_ms(), std::optional<std::int64_t>(20));
  EXPECT_EQ(ext.cycle_time_ms(), std::optional<std::int64_t>(100));  // default
  EXPECT_TRUE(ext.find_attribute("GenMsgCycleTime")->is_default);
  EXPECT_EQ(std_msg.frame_format(), FrameFormat::kStandardCan);  // default "StandardCAN"
  EXPECT_EQ(ext.frame_format(), FrameFormat::kExtendedCan);      // BA_ by label
  EXPECT_EQ(ext.find_attribute("VFrameFormat")->value, AttributeValue{std::int64_t{1}});
  EXPECT_EQ(fd.frame_format(), FrameFormat::kStandardCanFd);  // BA_ by index 14
  EXPECT_TRUE(fd.is_fd());
  EXPECT_TRUE(std_msg.brs());  // default label "1"
  EXPECT_FALSE(fd.brs());      // index 0 = label "0"
  EXPECT_NE(std_msg.find_attribute("NoDefault"), nullptr);
  EXPECT_EQ(ext.find_attribute("NoDefault"), nullptr);  // no BA_ and no default: absent
  // Attribute lists follow the definition order.
  ASSERT_EQ(std_msg.attributes().size(), 4U);
  EXPECT_EQ(std_msg.attributes()[0].name, "GenMsgCycleTime");
  EXPECT_EQ(std_msg.attributes()[3].name, "NoDefault");
  // Signals: GenSigStartValue as the raw start value, default 0 elsewhere.
  EXPECT_EQ(std_msg.find_signal("A")->start_value_raw(), std::optional<double>(12.5));
  EXPECT_EQ(std_msg.find_signal("B")->start_value_raw(), std::optional<double>(0.0));
  EXPECT_EQ(std_msg.find_signal("A")->find_attribute("SigId")->value, AttributeValue{std::int64_t{17}});
  EXPECT_EQ(db->find_env_var("EnvA")->find_attribute("EvFlag")->value, AttributeValue{std::int64_t{1}});
}

TEST(DbcParser, EnumDefaultByIndexOnARepeatedLabelKeepsItsIndex) {
  // "reserved" appears twice; the default is the second one, so it must not be written back as the label
  // (which would read as index 1). parse_ok() checks the round trip.
  const auto db =
      load_ok(with_header("BO_ 1 M: 8 ECU\n"
                          "BA_DEF_ BO_ \"E\" ENUM \"a\",\"reserved\",\"reserved\";\n"
                          "BA_DEF_DEF_ \"E\" 2;\n"));
  ASSERT_TRUE(db);
  EXPECT_EQ(db->messages()[0].find_attribute("E")->value, AttributeValue{std::int64_t{2}});
}

TEST(DbcParser, MessagesWithoutAttributeDefinitionsHaveNoCycleTime) {
  const auto db = load_ok(with_header("BO_ 1 M: 8 ECU\n"));
  ASSERT_TRUE(db);
  EXPECT_EQ(db->messages()[0].cycle_time_ms(), std::nullopt);
  EXPECT_FALSE(db->messages()[0].brs());
  EXPECT_TRUE(db->messages()[0].attributes().empty());
}

TEST(DbcParser, RelationAttributesWithDefaults) {
  const auto db =
      load_ok(with_header("BO_ 291 STD: 8 ECU\n"
                          " SG_ A : 0|8@1+ (1,0) [0|0] \"\" GW\n"
                          "EV_ EnvA: 0 [0|1] \"\" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;\n"
                          "BA_DEF_REL_ BU_SG_REL_ \"SigTimeout\" INT 0 1000;\n"
                          "BA_DEF_REL_ BU_BO_REL_ \"MsgSend\" ENUM \"No\",\"Yes\";\n"
                          "BA_DEF_REL_ BU_EV_REL_ \"EvRel\" STRING ;\n"
                          "BA_DEF_DEF_REL_ \"SigTimeout\" 50;\n"
                          "BA_DEF_DEF_REL_ \"MsgSend\" \"No\";\n"
                          "BA_REL_ \"SigTimeout\" BU_SG_REL_ GW SG_ 291 A 200;\n"
                          "BA_REL_ \"MsgSend\" BU_BO_REL_ ECU 291 1;\n"
                          "BA_REL_ \"EvRel\" BU_EV_REL_ GW EnvA \"x\";\n"));
  ASSERT_TRUE(db);
  ASSERT_EQ(db->relation_attributes().size(), 3U);
  const AttributeValue* v =
      db->relation_attribute("SigTimeout", AttributeObjectType::kNodeSignal, "GW", 291, "A", "");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(*v, AttributeValue{std::int64_t{200}});
  const AttributeValue* d =
      db->relation_attribute("SigTimeout", AttributeObjectType::kNodeSignal, "ECU", 291, "A", "");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(*d, AttributeValue{std::int64_t{50}});  // no BA_REL_ for this pair: the default
  EXPECT_EQ(*db->relation_attribute("MsgSend", AttributeObjectType::kNodeMessage, "ECU", 291, "", ""),
            AttributeValue{std::int64_t{1}});
  EXPECT_EQ(*db->relation_attribute("EvRel", AttributeObjectType::kNodeEnvVar, "GW", 0, "", "EnvA"),
            AttributeValue{std::string("x")});
  EXPECT_EQ(db->relation_attribute("EvRel", AttributeObjectType::kNodeEnvVar, "ECU", 0, "", "EnvA"), nullptr);
}

TEST(DbcParser, EnvironmentVariablesAndData) {
  const auto db =
      load_ok(with_header("EV_ EnvA: 1 [-1.5|100] \"V\" 5.25 3 DUMMY_NODE_VECTOR1 ECU,GW;\n"
                          "EV_ EnvData: 2 [0|0] \"\" 0 4 DUMMY_NODE_VECTOR8003 Vector__XXX;\n"
                          "ENVVAR_DATA_ EnvData: 12;\n"));
  ASSERT_TRUE(db);
  ASSERT_EQ(db->env_vars().size(), 2U);
  const EnvironmentVariable& a = db->env_vars()[0];
  EXPECT_EQ(a.name, "EnvA");
  EXPECT_EQ(a.type, EnvVarType::kFloat);
  EXPECT_EQ(a.minimum, -1.5);
  EXPECT_EQ(a.maximum, 100.0);
  EXPECT_EQ(a.unit, "V");
  EXPECT_EQ(a.initial_value, 5.25);
  EXPECT_EQ(a.ev_id, 3U);
  EXPECT_EQ(a.access_type, 1U);
  EXPECT_EQ(a.access_nodes, (std::vector<std::string>{"ECU", "GW"}));
  EXPECT_FALSE(a.data_size);
  const EnvironmentVariable& d = *db->find_env_var("EnvData");
  EXPECT_EQ(d.type, EnvVarType::kString);
  EXPECT_EQ(d.access_type, 0x8003U);
  EXPECT_TRUE(d.access_nodes.empty());
  EXPECT_EQ(d.data_size, std::optional<std::uint32_t>(12));
}

TEST(DbcParser, SignalGroupsAndExtraTransmitters) {
  const auto db =
      load_ok(with_header("BO_ 291 STD: 8 ECU\n"
                          " SG_ A : 0|8@1+ (1,0) [0|0] \"\" GW\n"
                          " SG_ B : 8|8@1+ (1,0) [0|0] \"\" GW\n"
                          "BO_TX_BU_ 291 : GW,ECU;\n"
                          "SIG_GROUP_ 291 Pair 1 : A B;\n"
                          "SIG_GROUP_ 291 Single 2 : B;\n"));
  ASSERT_TRUE(db);
  const Message& m = db->messages()[0];
  EXPECT_EQ(m.extra_transmitters(), (std::vector<std::string>{"GW", "ECU"}));
  ASSERT_EQ(m.signal_groups().size(), 2U);
  EXPECT_EQ(m.signal_groups()[0], (SignalGroup{"Pair", 1, {"A", "B"}}));
  EXPECT_EQ(m.signal_groups()[1], (SignalGroup{"Single", 2, {"B"}}));
}

TEST(DbcParser, ByteOrderMarkCrlfTabsAndLineComments) {
  // GIVEN a Windows-style file: UTF-8 BOM, CRLF line ends, tabs as separators, a // comment
  const std::string text =
      "\xEF\xBB\xBFVERSION \"\"\r\n\r\nNS_ :\r\n\tCM_\r\n\r\nBS_:\r\n\r\nBU_:\tECU\tGW\r\n\r\n"
      "// generated by hand\r\n"
      "BO_ 291 STD:\t8\tECU\r\n"
      "\tSG_ A : 0|8@1+ (1,0) [0|255] \"\" GW\r\n"
      "CM_ BO_ 291 \"two\r\nlines\";\r\n";
  const auto db = load_ok(text);
  ASSERT_TRUE(db);
  EXPECT_EQ(db->new_symbols(), (std::vector<std::string>{"CM_"}));
  EXPECT_EQ(db->nodes().size(), 2U);
  ASSERT_EQ(db->messages().size(), 1U);
  EXPECT_EQ(db->messages()[0].signals().size(), 1U);
  EXPECT_EQ(db->messages()[0].comment(), "two\r\nlines");  // string bytes are kept as written
}

TEST(DbcParser, StatementsInAnyOrder) {
  // Comments before VERSION (as in merged opendbc files), attributes before their definitions, VAL_
  // before the message.
  const auto db = load_ok(
      "CM_ \"Imported file starts here\";\n"
      "VERSION \"\"\nNS_ :\nBS_:\nBU_: ECU\n"
      "VAL_ 5 S 1 \"on\" ;\n"
      "BA_ \"GenMsgCycleTime\" BO_ 5 10;\n"
      "BO_ 5 LATE: 1 ECU\n"
      " SG_ S : 0|1@1+ (1,0) [0|1] \"\" ECU\n"
      "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 1000;\n");
  ASSERT_TRUE(db);
  EXPECT_EQ(db->comments().size(), 1U);
  EXPECT_EQ(db->messages()[0].cycle_time_ms(), std::optional<std::int64_t>(10));
  EXPECT_EQ(db->messages()[0].signals()[0].value_descriptions.size(), 1U);
}

TEST(DbcParser, IndependentSignalsPseudoMessage) {
  const DbcParseResult r =
      parse_ok(with_header("BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX\n"
                           " SG_ Orphan : 0|8@1+ (1,0) [0|0] \"\" Vector__XXX\n"));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.warnings.empty()) << testing::all_diagnostics(r);  // not a frame: no length warning
  const Message* m = r.database->find_message("VECTOR__INDEPENDENT_SIG_MSG");
  ASSERT_NE(m, nullptr);
  EXPECT_TRUE(m->is_independent_signals());
  EXPECT_EQ(r.database->find_message_by_dbc_id(3221225472U), nullptr);
  EXPECT_EQ(r.database->find_message(0, true), nullptr);
}

TEST(DbcParser, IndependentSignalsCarryCommentsAndValues) {
  const DbcParseResult r =
      parse_ok(with_header("BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX\n"
                           " SG_ Orphan : 0|8@1+ (1,0) [0|0] \"\" Vector__XXX\n"
                           "CM_ SG_ 3221225472 Orphan \"not yet mapped\";\n"
                           "VAL_ 3221225472 Orphan 0 \"off\" ;\n"));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.warnings.empty()) << testing::all_diagnostics(r);
  const Signal& s = r.database->messages()[0].signals()[0];
  EXPECT_EQ(s.comment, "not yet mapped");
  EXPECT_EQ(s.value_descriptions.size(), 1U);
}

TEST(DbcParser, VendorSectionsAreSkippedWithWarnings) {
  const DbcParseResult r =
      parse_ok(with_header("BO_ 291 STD: 8 ECU\n"
                           " SG_ A : 0|8@1+ (1,0) [0|0] \"\" GW\n"
                           "SGTYPE_ T1 : 8@1+ (1,0) [0|0] \"\" 0, Gears;\n"
                           "SIG_TYPE_REF_ 291 A : T1;\n"
                           "CAT_DEF_ 1 Cat 0;\n"
                           "CAT_ BO_ 291 1;\n"
                           "FILTER 0 BO_ 291;\n"
                           "SGTYPE_VAL_ T1 0 \"x\";\n"));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(count_code(r.warnings, DbcDiagnosticCode::kSkippedSection), 6U);
  EXPECT_EQ(r.warnings[0].line, 7U);  // SGTYPE_
  EXPECT_EQ(r.warnings[0].column, 1U);
  EXPECT_EQ(r.database->messages()[0].signals().size(), 1U);
}

TEST(DbcParser, MissingSemicolonBeforeNextStatementIsAWarning) {
  // As in opendbc's Toyota DBC: a VAL_ line without its ';'.
  const DbcParseResult r =
      parse_ok(with_header("BO_ 865 M: 8 ECU\n"
                           " SG_ C : 0|1@1+ (1,0) [0|1] \"\" GW\n"
                           "VAL_ 865 C 0 \"pressed\" 1 \"released\"\n"
                           "VAL_ 865 C 0 \"pressed\" 1 \"released\";\n"));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(count_code(r.warnings, DbcDiagnosticCode::kMissingSemicolon), 1U);
  const DbcDiagnostic& w = r.warnings[0];
  EXPECT_EQ(w.line, 7U);
  EXPECT_EQ(w.column, 36U);  // just after the closing quote of the last label (columns 26..35)
}

TEST(DbcParser, DiagnosticToStringHasFileLineColumn) {
  const DbcParseResult r = parse_dbc("BO_ x", "cars/a.dbc");
  ASSERT_EQ(r.errors.size(), 1U);
  EXPECT_EQ(r.errors[0].to_string(), "cars/a.dbc:1:5: error: expected the message id, found 'x'");
}

TEST(DbcParser, LoadFromPathAndUnreadablePath) {
  const DbcParseResult ok = load_dbc(NAVGW_TESTDATA "/css_canmod_gps/canmod-gps.dbc");
  EXPECT_TRUE(ok.ok());
  const DbcParseResult missing = load_dbc(NAVGW_TEST_OUTPUT_DIR "/does-not-exist.dbc");
  EXPECT_FALSE(missing.ok());
  ASSERT_EQ(missing.errors.size(), 1U);
  EXPECT_EQ(missing.errors[0].code, DbcDiagnosticCode::kIo);
  EXPECT_EQ(missing.errors[0].line, 0U);
}

TEST(DbcParser, LoadForUseListsEveryErrorBelowTheCallersHeading) {
  // GIVEN a DBC with two errors (the parser recovers at the next statement)
  const std::string path = NAVGW_TEST_OUTPUT_DIR "/two_errors.dbc";
  std::filesystem::create_directories(NAVGW_TEST_OUTPUT_DIR);
  std::ofstream(path) << "VERSION \"\"\nBO_ x\nBO_ 1 M: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0 \"\" X\n";
  // WHEN it is loaded for use, THEN the error text is the heading and one indented line per error
  const DbcParseResult parsed = load_dbc(path);
  ASSERT_EQ(parsed.errors.size(), 2U);
  const DbcLoad named = load_dbc_for_use(path, "bus can0: cannot load it:");
  EXPECT_FALSE(named.ok());
  EXPECT_EQ(named.error, "bus can0: cannot load it:\n  " + parsed.errors[0].to_string() + "\n  " +
                             parsed.errors[1].to_string());
  // AND without a heading it counts the errors
  EXPECT_EQ(load_dbc_for_use(path).error.substr(0, path.size() + 12), path + ": 2 error(s)");
  // AND a good file gives its database and warnings, no error text
  const DbcLoad good = load_dbc_for_use(NAVGW_TESTDATA "/css_canmod_gps/canmod-gps.dbc", "unused");
  EXPECT_TRUE(good.ok());
  EXPECT_EQ(good.warnings.size(), load_dbc(NAVGW_TESTDATA "/css_canmod_gps/canmod-gps.dbc").warnings.size());
  EXPECT_EQ(good.error, "");
}

}  // namespace
}  // namespace navgw::can
