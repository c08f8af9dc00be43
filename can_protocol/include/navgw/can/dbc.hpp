// The DBC model: an immutable, fully resolved description of a CAN network as read from a DBC file
// (Vector's "CANdb" text format). Produced by parse_dbc() (dbc_parser.hpp), written back by write_dbc()
// (dbc_writer.hpp). Everything a DBC can say that navgw uses is here; what it cannot say in a way that
// matters for decoding (SGTYPE_, CAT_, FILTER, ...) is skipped by the parser with a warning.
//
// Resolution done at load time, so that users never re-derive it:
//   - attribute defaults (BA_DEF_DEF_) are applied to every object of the definition's type that has no
//     BA_ of its own, so an object's attributes() list holds one entry per applicable definition that has
//     a value; `Attribute::is_default` tells the two apart (the writer emits BA_ only for explicit ones);
//   - ENUM attribute values are stored as their index, whether the file wrote the index or the label;
//   - multiplexing is resolved to one condition per multiplexed signal (the switch and its value ranges),
//     whether the file used the simple `mN` form or extended `SG_MUL_VAL_` lines;
//   - the placeholder node name "Vector__XXX" ("no node") is stored as an empty transmitter / no receiver.
//
// Bit numbering: DBC start bits are stored as written. For Intel (@1) signals that is the LSB, counted
// byte * 8 + bit (bit 0 = least significant bit of the byte). For Motorola (@0) it is the MSB in the same
// "sawtooth" numbering: within a byte bits run 7 -> 0, then continue at bit 7 of the next byte. The helpers
// on Signal give both ends and the bytes spanned in one numbering.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace navgw::can {

namespace detail {
class DbcBuilder;  // the parser's model builder (src/dbc_parser.cpp); the only code that fills a model
}  // namespace detail

inline constexpr std::uint32_t kDbcExtendedIdFlag = 0x80000000U;  // bit 31 of a BO_ id: 29-bit identifier
inline constexpr std::string_view kDbcNoNode = "Vector__XXX";     // placeholder for "no node"
// Vector's pseudo message that holds signals not yet assigned to a real message (BO_ 3221225472).
inline constexpr std::string_view kDbcIndependentSignalsMessage = "VECTOR__INDEPENDENT_SIG_MSG";
inline constexpr std::uint32_t kDbcMaxSignalLength = 64;   // bits
inline constexpr std::uint32_t kDbcMaxMessageLength = 64;  // bytes (CAN FD)

// Maps a bit number between the DBC "sawtooth" numbering (byte * 8 + bit, bit 0 = LSB of the byte) and the
// big-endian linear order in which Motorola signals are contiguous (byte 0 bit 7 = 0, byte 0 bit 0 = 7,
// byte 1 bit 7 = 8, ...). The mapping is its own inverse.
[[nodiscard]] constexpr std::uint32_t sawtooth_to_linear(std::uint32_t bit) noexcept {
  return (bit / 8U) * 8U + (7U - bit % 8U);
}
[[nodiscard]] constexpr std::uint32_t linear_to_sawtooth(std::uint32_t linear) noexcept {
  return sawtooth_to_linear(linear);
}

enum class ByteOrder : std::uint8_t {
  kLittleEndian,  // "@1", Intel: start bit is the LSB, bits ascend through the bytes
  kBigEndian,     // "@0", Motorola: start bit is the MSB in sawtooth numbering
};

// SIG_VALTYPE_: how the raw bits are read before factor and offset apply.
enum class SignalValueType : std::uint8_t {
  kInteger,  // signed or unsigned integer of `length` bits (no SIG_VALTYPE_, or SIG_VALTYPE_ 0)
  kFloat32,  // SIG_VALTYPE_ 1: IEEE 754 binary32, length must be 32
  kFloat64,  // SIG_VALTYPE_ 2: IEEE 754 binary64, length must be 64
};

// One entry of a VAL_ / VAL_TABLE_ list: a raw value and its label.
struct ValueDescription {
  std::int64_t value = 0;
  std::string label;
  friend bool operator==(const ValueDescription&, const ValueDescription&) = default;
};

// VAL_TABLE_ name ... ;  a named table that signals may share (the file's VAL_ lines are copied per signal).
struct ValueTable {
  std::string name;
  std::vector<ValueDescription> values;  // in file order
  friend bool operator==(const ValueTable&, const ValueTable&) = default;
};

// ---------------------------------------------------------------------------------------------------------
// Attributes
enum class AttributeObjectType : std::uint8_t {
  kNetwork,      // BA_DEF_ "name" ...          (no object keyword)
  kNode,         // BA_DEF_ BU_ "name" ...
  kMessage,      // BA_DEF_ BO_ "name" ...
  kSignal,       // BA_DEF_ SG_ "name" ...
  kEnvVar,       // BA_DEF_ EV_ "name" ...
  kNodeMessage,  // BA_DEF_REL_ BU_BO_REL_ "name" ...  (a node-message pair)
  kNodeSignal,   // BA_DEF_REL_ BU_SG_REL_ "name" ...  (a node-signal pair)
  kNodeEnvVar,   // BA_DEF_REL_ BU_EV_REL_ "name" ...  (a node-environment variable pair)
};

[[nodiscard]] constexpr bool is_relation(AttributeObjectType t) noexcept {
  return t == AttributeObjectType::kNodeMessage || t == AttributeObjectType::kNodeSignal ||
         t == AttributeObjectType::kNodeEnvVar;
}

enum class AttributeValueType : std::uint8_t { kInt, kHex, kFloat, kString, kEnum };

// INT, HEX and ENUM (the label's index) values are std::int64_t, FLOAT values double, STRING values
// std::string. The parser guarantees that the alternative matches the definition's type.
using AttributeValue = std::variant<std::int64_t, double, std::string>;

struct AttributeDefinition {
  std::string name;
  AttributeObjectType object_type = AttributeObjectType::kNetwork;
  AttributeValueType value_type = AttributeValueType::kInt;
  std::int64_t int_min = 0;  // INT and HEX bounds as written (0 0 = unbounded, the Vector convention)
  std::int64_t int_max = 0;
  double float_min = 0.0;  // FLOAT bounds as written
  double float_max = 0.0;
  std::vector<std::string> enum_labels;         // ENUM
  std::optional<AttributeValue> default_value;  // BA_DEF_DEF_ / BA_DEF_DEF_REL_ (ENUM: the index)
  friend bool operator==(const AttributeDefinition&, const AttributeDefinition&) = default;
};

// The value of one attribute on one object.
struct Attribute {
  std::string name;
  AttributeValue value;
  bool is_default = false;  // true: no BA_ for this object, the value is the definition's default
  friend bool operator==(const Attribute&, const Attribute&) = default;
};

// The entry named `name` in an object's attribute list, or nullptr.
[[nodiscard]] const Attribute* find_attribute(const std::vector<Attribute>& attributes,
                                              std::string_view name) noexcept;

// BA_REL_: an attribute on a node-message, node-signal or node-env-var pair. Defaults of relation
// attributes are not expanded over all pairs (there is no natural set of pairs); use
// Database::relation_attribute(), which falls back to the definition's default.
struct RelationAttribute {
  std::string name;
  AttributeObjectType object_type = AttributeObjectType::kNodeMessage;  // one of the three relations
  std::string node;
  std::uint32_t message_dbc_id = 0;  // kNodeMessage, kNodeSignal: the BO_ id as written
  std::string signal;                // kNodeSignal
  std::string env_var;               // kNodeEnvVar
  AttributeValue value;
  friend bool operator==(const RelationAttribute&, const RelationAttribute&) = default;
};

// ---------------------------------------------------------------------------------------------------------
// Signals and messages

// One closed range [first, last] of multiplexer switch values.
struct MuxValueRange {
  std::uint64_t first = 0;
  std::uint64_t last = 0;
  [[nodiscard]] constexpr bool contains(std::uint64_t v) const noexcept { return v >= first && v <= last; }
  friend bool operator==(const MuxValueRange&, const MuxValueRange&) = default;
};

// When a multiplexed signal is present: its switch signal (in the same message) holds a raw value inside
// one of `ranges`, and the switch itself is present (switches may be nested: "m3M").
struct MuxCondition {
  std::string switch_name;
  std::size_t switch_index = 0;       // index of the switch in Message::signals()
  std::vector<MuxValueRange> ranges;  // sorted, non-empty
  [[nodiscard]] bool matches(std::uint64_t switch_raw) const noexcept;
  friend bool operator==(const MuxCondition&, const MuxCondition&) = default;
};

struct Signal {
  std::string name;
  std::uint32_t start_bit = 0;  // as written in the DBC (see the file comment for the numbering)
  std::uint32_t length = 1;     // bits, 1..64
  ByteOrder byte_order = ByteOrder::kLittleEndian;
  bool is_signed = false;  // "-" (two's complement); irrelevant for float signals
  SignalValueType value_type = SignalValueType::kInteger;
  double factor = 1.0;  // physical = raw * factor + offset
  double offset = 0.0;
  double minimum = 0.0;  // physical range as written; [0|0] means "not specified"
  double maximum = 0.0;
  std::string unit;
  std::vector<std::string> receivers;                // node names; empty for "Vector__XXX"
  bool is_multiplexer = false;                       // "M" (or the M of "mNM"): this signal is a switch
  std::optional<MuxCondition> multiplexed_by;        // set for "mN" / "mNM" / SG_MUL_VAL_ signals
  std::vector<ValueDescription> value_descriptions;  // VAL_, in file order
  std::string comment;                               // CM_ SG_
  std::vector<Attribute> attributes;                 // with defaults applied

  [[nodiscard]] bool is_float() const noexcept { return value_type != SignalValueType::kInteger; }
  // Sawtooth (DBC) bit number of the least and the most significant bit.
  [[nodiscard]] std::uint32_t lsb_bit() const noexcept;
  [[nodiscard]] std::uint32_t msb_bit() const noexcept;
  // First and last byte (0-based, inclusive) the signal touches; the frame must hold last_byte() + 1 bytes.
  [[nodiscard]] std::uint32_t first_byte() const noexcept;
  [[nodiscard]] std::uint32_t last_byte() const noexcept;
  [[nodiscard]] std::uint32_t required_bytes() const noexcept { return last_byte() + 1U; }
  // True if the sawtooth bit `bit` (byte * 8 + bit-in-byte) belongs to the signal.
  [[nodiscard]] bool occupies_bit(std::uint32_t bit) const noexcept;
  [[nodiscard]] const Attribute* find_attribute(std::string_view attribute_name) const noexcept {
    return ::navgw::can::find_attribute(attributes, attribute_name);
  }
  // GenSigStartValue (INT, HEX or FLOAT), a raw value; nullopt if the DBC defines none.
  [[nodiscard]] std::optional<double> start_value_raw() const noexcept;
  // The label of `raw` in value_descriptions, or nullptr.
  [[nodiscard]] const std::string* label_for(std::int64_t raw) const noexcept;

  friend bool operator==(const Signal&, const Signal&) = default;
};

// SIG_GROUP_ message_id name repetitions : signal ... ;
struct SignalGroup {
  std::string name;
  std::uint32_t repetitions = 1;
  std::vector<std::string> signal_names;
  friend bool operator==(const SignalGroup&, const SignalGroup&) = default;
};

// VFrameFormat, with the indices of Vector's standard ENUM.
enum class FrameFormat : std::uint8_t {
  kStandardCan = 0,
  kExtendedCan = 1,
  kJ1939Pg = 3,
  kStandardCanFd = 14,
  kExtendedCanFd = 15,
};

class Message {
 public:
  // The BO_ id as written: bit 31 set for a 29-bit identifier.
  [[nodiscard]] std::uint32_t dbc_id() const noexcept { return dbc_id_; }
  [[nodiscard]] bool is_extended() const noexcept { return (dbc_id_ & kDbcExtendedIdFlag) != 0U; }
  // The 11- or 29-bit identifier without the flag.
  [[nodiscard]] std::uint32_t id() const noexcept { return is_extended() ? dbc_id_ & 0x1FFFFFFFU : dbc_id_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] std::uint32_t length() const noexcept { return length_; }                 // bytes, 0..64
  [[nodiscard]] const std::string& transmitter() const noexcept { return transmitter_; }  // "" = none
  // BO_TX_BU_: further transmitters, in file order.
  [[nodiscard]] const std::vector<std::string>& extra_transmitters() const noexcept {
    return extra_transmitters_;
  }
  [[nodiscard]] const std::vector<Signal>& signals() const noexcept { return signals_; }
  // The first signal called `signal_name` (binary search over a name index), or nullptr.
  [[nodiscard]] const Signal* find_signal(std::string_view signal_name) const noexcept;
  [[nodiscard]] std::optional<std::size_t> signal_index(std::string_view signal_name) const noexcept;
  [[nodiscard]] const std::string& comment() const noexcept { return comment_; }
  [[nodiscard]] const std::vector<Attribute>& attributes() const noexcept { return attributes_; }
  [[nodiscard]] const Attribute* find_attribute(std::string_view attribute_name) const noexcept {
    return ::navgw::can::find_attribute(attributes_, attribute_name);
  }
  [[nodiscard]] const std::vector<SignalGroup>& signal_groups() const noexcept { return signal_groups_; }

  [[nodiscard]] bool is_multiplexed() const noexcept;  // has at least one switch signal
  // The pseudo message VECTOR__INDEPENDENT_SIG_MSG: not a frame on any bus, never found by id.
  [[nodiscard]] bool is_independent_signals() const noexcept {
    return name_ == kDbcIndependentSignalsMessage;
  }
  // GenMsgCycleTime in milliseconds (0 conventionally means "not cyclic"); nullopt if undefined.
  [[nodiscard]] std::optional<std::int64_t> cycle_time_ms() const noexcept;
  // VFrameFormat (by label when the ENUM uses Vector's labels, else by index), resolved at load; without
  // the attribute, or with a value outside the known set: derived from the id flag and a length above 8.
  [[nodiscard]] FrameFormat frame_format() const noexcept { return frame_format_; }
  [[nodiscard]] bool is_fd() const noexcept {
    return frame_format_ == FrameFormat::kStandardCanFd || frame_format_ == FrameFormat::kExtendedCanFd;
  }
  // CANFD_BRS (ENUM "0","1" or INT), resolved at load: bit-rate switch for FD frames; false if undefined.
  [[nodiscard]] bool brs() const noexcept { return brs_; }

  friend bool operator==(const Message&, const Message&) = default;

 private:
  friend class detail::DbcBuilder;
  std::uint32_t dbc_id_ = 0;
  std::string name_;
  std::uint32_t length_ = 0;
  std::string transmitter_;
  std::vector<std::string> extra_transmitters_;
  std::vector<Signal> signals_;
  std::vector<std::pair<std::string, std::size_t>> signal_index_;  // sorted by name, first occurrence
  std::string comment_;
  std::vector<Attribute> attributes_;
  std::vector<SignalGroup> signal_groups_;
  FrameFormat frame_format_ = FrameFormat::kStandardCan;
  bool brs_ = false;
};

struct Node {
  std::string name;
  std::string comment;
  std::vector<Attribute> attributes;
  [[nodiscard]] const Attribute* find_attribute(std::string_view attribute_name) const noexcept {
    return ::navgw::can::find_attribute(attributes, attribute_name);
  }
  friend bool operator==(const Node&, const Node&) = default;
};

enum class EnvVarType : std::uint8_t { kInteger = 0, kFloat = 1, kString = 2 };

// EV_ name : type [min|max] "unit" initial id DUMMY_NODE_VECTOR<access> nodes ;
struct EnvironmentVariable {
  std::string name;
  EnvVarType type = EnvVarType::kInteger;
  double minimum = 0.0;
  double maximum = 0.0;
  std::string unit;
  double initial_value = 0.0;
  std::uint32_t ev_id = 0;
  // The hex suffix of DUMMY_NODE_VECTOR: 0 unrestricted, 1 read, 2 write, 3 read/write; bit 0x8000
  // marks a string-typed data variable.
  std::uint32_t access_type = 0;
  std::vector<std::string> access_nodes;             // empty for "Vector__XXX"
  std::optional<std::uint32_t> data_size;            // ENVVAR_DATA_ name : size ;  (bytes)
  std::vector<ValueDescription> value_descriptions;  // VAL_ name ... ;
  std::string comment;
  std::vector<Attribute> attributes;
  [[nodiscard]] const Attribute* find_attribute(std::string_view attribute_name) const noexcept {
    return ::navgw::can::find_attribute(attributes, attribute_name);
  }
  friend bool operator==(const EnvironmentVariable&, const EnvironmentVariable&) = default;
};

// BS_: baudrate : BTR1 , BTR2   (obsolete, usually empty)
struct BitTiming {
  std::uint32_t baudrate = 0;
  std::uint32_t btr1 = 0;
  std::uint32_t btr2 = 0;
  friend bool operator==(const BitTiming&, const BitTiming&) = default;
};

class Database {
 public:
  [[nodiscard]] const std::string& version() const noexcept { return version_; }
  [[nodiscard]] const std::vector<std::string>& new_symbols() const noexcept { return new_symbols_; }  // NS_
  [[nodiscard]] const std::optional<BitTiming>& bit_timing() const noexcept { return bit_timing_; }
  [[nodiscard]] const std::vector<Node>& nodes() const noexcept { return nodes_; }
  [[nodiscard]] const Node* find_node(std::string_view name) const noexcept;
  [[nodiscard]] const std::vector<ValueTable>& value_tables() const noexcept { return value_tables_; }
  [[nodiscard]] const ValueTable* find_value_table(std::string_view name) const noexcept;

  [[nodiscard]] const std::vector<Message>& messages() const noexcept { return messages_; }
  // By identifier (11-bit if !extended, else 29-bit); the first message with that id; binary search.
  [[nodiscard]] const Message* find_message(std::uint32_t id, bool extended) const noexcept;
  // By the BO_ id as written (bit 31 = extended).
  [[nodiscard]] const Message* find_message_by_dbc_id(std::uint32_t dbc_id) const noexcept;
  [[nodiscard]] const Message* find_message(std::string_view name) const noexcept;

  [[nodiscard]] const std::vector<EnvironmentVariable>& env_vars() const noexcept { return env_vars_; }
  [[nodiscard]] const EnvironmentVariable* find_env_var(std::string_view name) const noexcept;

  [[nodiscard]] const std::vector<AttributeDefinition>& attribute_definitions() const noexcept {
    return attribute_definitions_;
  }
  [[nodiscard]] const AttributeDefinition* find_attribute_definition(std::string_view name,
                                                                     AttributeObjectType type) const noexcept;
  [[nodiscard]] const std::vector<Attribute>& attributes() const noexcept { return attributes_; }  // network
  [[nodiscard]] const Attribute* find_attribute(std::string_view name) const noexcept {
    return ::navgw::can::find_attribute(attributes_, name);
  }
  // Network comments (CM_ "..."), in file order: merged files often carry several.
  [[nodiscard]] const std::vector<std::string>& comments() const noexcept { return comments_; }
  [[nodiscard]] const std::vector<RelationAttribute>& relation_attributes() const noexcept {
    return relation_attributes_;
  }
  // The value of relation attribute `name` for a pair (BA_REL_ or else the definition's default);
  // `message_dbc_id` / `signal` / `env_var` are ignored where the relation type has no such part.
  [[nodiscard]] const AttributeValue* relation_attribute(std::string_view name, AttributeObjectType type,
                                                         std::string_view node, std::uint32_t message_dbc_id,
                                                         std::string_view signal,
                                                         std::string_view env_var) const noexcept;

  friend bool operator==(const Database&, const Database&) = default;

 private:
  friend class detail::DbcBuilder;
  std::string version_;
  std::vector<std::string> new_symbols_;
  std::optional<BitTiming> bit_timing_;
  std::vector<Node> nodes_;
  std::vector<ValueTable> value_tables_;
  std::vector<Message> messages_;
  std::vector<std::pair<std::uint32_t, std::size_t>> id_index_;  // (dbc id, index) sorted by id
  std::vector<std::pair<std::string, std::size_t>> name_index_;  // (name, index) sorted by name
  std::vector<EnvironmentVariable> env_vars_;
  std::vector<AttributeDefinition> attribute_definitions_;
  std::vector<Attribute> attributes_;
  std::vector<std::string> comments_;
  std::vector<RelationAttribute> relation_attributes_;
};

}  // namespace navgw::can
