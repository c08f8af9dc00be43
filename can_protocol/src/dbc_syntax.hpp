// The statements of a DBC file as written, before resolution (internal to the parser). The syntax pass
// (dbc_parser.cpp) fills a DbcSyntax; the builder (dbc_builder.cpp) resolves references, applies
// attribute defaults and multiplexing, and produces the Database.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dbc_lexer.hpp"
#include "navgw/can/dbc.hpp"
#include "navgw/can/dbc_parser.hpp"

namespace navgw::can::detail {

// Collects diagnostics with their locations.
class DbcDiagnostics {
 public:
  explicit DbcDiagnostics(std::string file) : file_(std::move(file)) {}
  void error(DbcDiagnosticCode code, DbcLocation at, std::string message);
  void warning(DbcDiagnosticCode code, DbcLocation at, std::string message);
  [[nodiscard]] std::size_t error_count() const noexcept { return errors_.size(); }
  // Both lists sorted by location (stable, so one location keeps its messages in order).
  void finish_into(DbcParseResult& result);

 private:
  std::string file_;
  std::vector<DbcDiagnostic> errors_;
  std::vector<DbcDiagnostic> warnings_;
};

// An attribute value as written: a number or a string, converted once the definition is known.
struct RawAttributeValue {
  bool is_string = false;
  std::string text;  // the number's characters, or the unescaped string
  DbcLocation location;
};

struct RawSignal {
  DbcLocation location;
  Signal signal;                           // mux fields not yet resolved
  std::optional<std::uint64_t> mux_value;  // the N of "mN" / "mNM"
  std::vector<DbcLocation> receiver_locations;
};

struct RawMessage {
  DbcLocation location;
  std::uint32_t dbc_id = 0;
  std::string name;
  std::uint32_t length = 0;
  std::string transmitter;
  DbcLocation transmitter_location;
  std::vector<RawSignal> signals;
};

struct RawNode {
  DbcLocation location;
  std::string name;
};

struct RawValueTable {
  DbcLocation location;
  ValueTable table;
};

enum class RawObjectKind : std::uint8_t { kNetwork, kNode, kMessage, kSignal, kEnvVar };

// The object a CM_ or BA_ statement is about.
struct RawObjectRef {
  RawObjectKind kind = RawObjectKind::kNetwork;
  std::string name;              // node, env var or signal name
  std::uint32_t message_id = 0;  // kMessage, kSignal
};

struct RawComment {
  DbcLocation location;
  RawObjectRef object;
  std::string text;
};

struct RawValueDescriptions {
  DbcLocation location;
  bool env_var = false;  // VAL_ <env var> ... ;   else VAL_ <message id> <signal> ... ;
  std::uint32_t message_id = 0;
  std::string name;
  std::vector<ValueDescription> values;
};

struct RawAttributeDefinition {
  DbcLocation location;
  AttributeDefinition definition;  // without default_value
};

struct RawAttributeDefault {
  DbcLocation location;
  bool relation = false;  // BA_DEF_DEF_REL_
  std::string name;
  RawAttributeValue value;
};

struct RawAttributeAssignment {
  DbcLocation location;
  std::string name;
  RawObjectRef object;
  RawAttributeValue value;
};

struct RawRelationAssignment {
  DbcLocation location;
  RelationAttribute relation;  // `value` not yet converted
  RawAttributeValue value;
};

struct RawEnvVar {
  DbcLocation location;
  EnvironmentVariable env_var;
};

struct RawEnvVarData {
  DbcLocation location;
  std::string name;
  std::uint32_t size = 0;
};

struct RawSignalGroup {
  DbcLocation location;
  std::uint32_t message_id = 0;
  SignalGroup group;
};

struct RawSignalValueType {
  DbcLocation location;
  std::uint32_t message_id = 0;
  std::string signal;
  std::uint32_t type = 0;
  DbcLocation type_location;
};

struct RawMuxValues {
  DbcLocation location;
  std::uint32_t message_id = 0;
  std::string signal;
  std::string switch_name;
  std::vector<MuxValueRange> ranges;
};

struct RawTransmitters {
  DbcLocation location;
  std::uint32_t message_id = 0;
  std::vector<std::string> nodes;
  std::vector<DbcLocation> node_locations;
};

struct DbcSyntax {
  std::optional<std::string> version;
  std::vector<std::string> new_symbols;
  std::optional<BitTiming> bit_timing;
  std::vector<RawNode> nodes;
  std::vector<RawValueTable> value_tables;
  std::vector<RawMessage> messages;
  std::vector<RawEnvVar> env_vars;
  std::vector<RawEnvVarData> env_var_data;
  std::vector<RawComment> comments;
  std::vector<RawValueDescriptions> value_descriptions;
  std::vector<RawAttributeDefinition> attribute_definitions;
  std::vector<RawAttributeDefault> attribute_defaults;
  std::vector<RawAttributeAssignment> attribute_assignments;
  std::vector<RawRelationAssignment> relation_assignments;
  std::vector<RawSignalGroup> signal_groups;
  std::vector<RawSignalValueType> signal_value_types;
  std::vector<RawMuxValues> mux_values;
  std::vector<RawTransmitters> transmitters;
};

// Where each message, signal and env var of a built Database was defined, for warnings.
struct DbcLocations {
  std::vector<DbcLocation> messages;                             // per Database::messages() index
  std::vector<std::vector<DbcLocation>> signals;                 // per message, per signal
  std::vector<std::vector<std::vector<DbcLocation>>> receivers;  // per message, signal, receiver
  std::vector<DbcLocation> transmitters;                         // per message (BO_ transmitter)
  std::vector<std::vector<DbcLocation>> extra_transmitters;      // per message (BO_TX_BU_ nodes)
  std::vector<DbcLocation> env_vars;                             // per env var
};

// The syntax pass: fills `out`, reporting to `diagnostics`.
void parse_dbc_syntax(std::string_view text, DbcSyntax& out, DbcDiagnostics& diagnostics);

// The builder: resolves `syntax` into a Database, reporting semantic errors and warnings. The Database is
// complete as far as the input allows even when errors were reported (so that lint can still run); the
// caller hands it out only if there were none.
[[nodiscard]] Database build_dbc_database(DbcSyntax&& syntax, DbcDiagnostics& diagnostics,
                                          DbcLocations& locations);

// Lint warnings on a built database: overlaps, lengths, ranges, undeclared nodes, frame formats.
void lint_dbc_database(const Database& database, const DbcLocations& locations, DbcDiagnostics& diagnostics);

// Multiplexing written as plain "mN": the switch is the message's only signal marked "M" that is not
// itself multiplexed. nullopt when there is none or more than one (then SG_MUL_VAL_ is required).
[[nodiscard]] std::optional<std::size_t> implicit_mux_switch(const std::vector<Signal>& signals) noexcept;

// The shortest decimal text that reads back as exactly `value` (std::to_chars), as the writer emits it.
[[nodiscard]] std::string format_dbc_number(double value);

}  // namespace navgw::can::detail
