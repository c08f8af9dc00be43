// The syntax pass of the DBC parser and the public entry points. Grammar: Vector "DBC File Format
// Documentation" v1.0.5 (2007), sections 4-13, with the relaxations real files need (statement order
// free, optional commas in lists, a missing ';' directly before the next statement tolerated with a
// warning).
#include "navgw/can/dbc_parser.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <limits>
#include <string>
#include <utility>

#include "dbc_lexer.hpp"
#include "dbc_number.hpp"
#include "dbc_syntax.hpp"
#include "navgw/can/file_input.hpp"

namespace navgw::can {
namespace detail {
namespace {

constexpr std::array<std::string_view, 21> kStatementKeywords{
    "VERSION",         "NS_",         "BS_",      "BU_",     "BO_",          "SG_",
    "VAL_TABLE_",      "VAL_",        "CM_",      "BA_DEF_", "BA_DEF_REL_",  "BA_DEF_DEF_",
    "BA_DEF_DEF_REL_", "BA_",         "BA_REL_",  "EV_",     "ENVVAR_DATA_", "SIG_GROUP_",
    "SIG_VALTYPE_",    "SG_MUL_VAL_", "BO_TX_BU_"};

// Sections of the format that describe nothing navgw decodes (signal types, categories, filters).
constexpr std::array<std::string_view, 14> kSkippedKeywords{
    "SGTYPE_",          "SGTYPE_VAL_", "BA_DEF_SGTYPE_", "BA_SGTYPE_", "SIG_TYPE_REF_",
    "SIGTYPE_VALTYPE_", "CAT_DEF_",    "CAT_",           "FILTER",     "NS_DESC_",
    "EV_DATA_",         "BU_SG_REL_",  "BU_EV_REL_",     "BU_BO_REL_"};

template <std::size_t N>
bool contains(const std::array<std::string_view, N>& list, std::string_view word) noexcept {
  return std::find(list.begin(), list.end(), word) != list.end();
}

bool is_keyword(std::string_view word) noexcept {
  return contains(kStatementKeywords, word) || contains(kSkippedKeywords, word);
}

// A statement start for error recovery and list ends: a known keyword, or a word at the start of a line
// shaped like one (upper case, ending in '_'), so that an unknown keyword is reported on its own.
bool starts_statement(const DbcToken& t) noexcept {
  if (t.kind != DbcTokenKind::kIdentifier) return false;
  if (is_keyword(t.text)) return true;
  if (!t.line_start || t.text.size() < 2 || t.text.back() != '_') return false;
  return std::all_of(t.text.begin(), t.text.end(),
                     [](char c) { return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'; });
}

constexpr std::string_view kAccessPrefix = "DUMMY_NODE_VECTOR";
constexpr std::uint32_t kMaxStartBit = kDbcMaxMessageLength * 8U - 1U;

// Thrown after a syntax error has been reported; the statement loop catches it and resynchronises.
struct SyntaxError {};

class SyntaxParser {
 public:
  SyntaxParser(std::string_view text, DbcSyntax& out, DbcDiagnostics& diagnostics)
      : lex_(text), out_(out), diag_(diagnostics) {}

  void run() {
    for (;;) {
      const DbcToken& t = lex_.peek();
      if (t.kind == DbcTokenKind::kEnd) return;
      if (diag_.error_count() >= kMaxDbcErrors) {
        diag_.error(DbcDiagnosticCode::kTooManyErrors, t.location, "too many errors; parsing stopped here");
        return;
      }
      statement_start_ = t.location;
      try {
        statement();
      } catch (const SyntaxError&) {
        recover();
      }
    }
  }

 private:
  // ---- tokens -------------------------------------------------------------------------------------
  [[noreturn]] void fail(const DbcToken& found, std::string_view expected) {
    diag_.error(DbcDiagnosticCode::kSyntax, found.location,
                "expected " + std::string(expected) + ", found " + describe_token(found));
    throw SyntaxError{};
  }

  void value_error(DbcLocation at, std::string message) {
    diag_.error(DbcDiagnosticCode::kInvalidValue, at, std::move(message));
  }

  void expect_keyword(std::string_view keyword) {
    const DbcToken t = lex_.next();
    if (!t.is(DbcTokenKind::kIdentifier, keyword)) fail(t, "'" + std::string(keyword) + "'");
  }

  DbcToken expect_identifier(std::string_view what) {
    if (lex_.peek().kind != DbcTokenKind::kIdentifier) fail(lex_.peek(), what);
    return lex_.next();
  }

  void expect_punct(char c, std::string_view what) {
    if (!lex_.peek().is_punct(c)) fail(lex_.peek(), "'" + std::string(1, c) + "' " + std::string(what));
    lex_.next();
  }

  bool accept_punct(char c) {
    if (!lex_.peek().is_punct(c)) return false;
    lex_.next();
    return true;
  }

  std::string expect_string(std::string_view what) {
    if (lex_.peek().kind != DbcTokenKind::kString) fail(lex_.peek(), what);
    return unescape_dbc_string(lex_.next().text);
  }

  std::uint64_t expect_unsigned(std::string_view what, std::uint64_t max) {
    const DbcToken& t = lex_.peek();
    if (!t.is_integer() || t.text[0] == '-') fail(t, what);
    const std::optional<std::uint64_t> v = parse_dbc_unsigned(t.text);
    if (!v || *v > max) {
      value_error(t.location, std::string(what) + " " + std::string(t.text) + " is out of range (0.." +
                                  std::to_string(max) + ")");
      throw SyntaxError{};
    }
    lex_.next();
    return *v;
  }

  std::uint32_t expect_u32(std::string_view what,
                           std::uint32_t max = std::numeric_limits<std::uint32_t>::max()) {
    return static_cast<std::uint32_t>(expect_unsigned(what, max));
  }

  // An integer in any number form (see dbc_number.hpp), clamped to int64 (the callers decide whether
  // that is an error).
  DbcInteger expect_any_integer(std::string_view what) {
    const DbcToken& t = lex_.peek();
    if (t.kind != DbcTokenKind::kNumber) fail(t, what);
    const std::optional<DbcInteger> v = parse_dbc_integer(t.text);
    if (!v) {
      value_error(t.location, std::string(what) + " " + std::string(t.text) + " is not a whole number");
      throw SyntaxError{};
    }
    lex_.next();
    return *v;
  }

  // VAL_ raw values: integers as written, no exporter writes other forms there.
  std::int64_t expect_signed(std::string_view what) {
    if (!lex_.peek().is_integer()) fail(lex_.peek(), what);
    const DbcLocation at = lex_.peek().location;
    const std::string text(lex_.peek().text);
    const DbcInteger v = expect_any_integer(what);
    if (v.clamped) {
      value_error(at, std::string(what) + " " + text + " does not fit in 64 bits");
      throw SyntaxError{};
    }
    return v.value;
  }

  // An INT/HEX attribute bound: CANdb++ writes the bounds of 64-bit attributes as rounded exponents
  // beyond int64 ("1.84467440737096E+019"); the file stays usable with the nearest int64.
  std::int64_t expect_attribute_bound(std::string_view what) {
    const DbcLocation at = lex_.peek().location;
    const std::string text(lex_.peek().text);
    const DbcInteger v = expect_any_integer(what);
    if (v.clamped) {
      diag_.warning(
          DbcDiagnosticCode::kAttributeRange, at,
          std::string(what) + " " + text + " is beyond 64 bits; clamped to " + std::to_string(v.value));
    }
    return v.value;
  }

  // A number in any form; beyond the double range only where `clamp` allows it (FLOAT attribute bounds).
  double expect_number(std::string_view what, bool clamp = false) {
    const DbcToken& t = lex_.peek();
    if (t.kind != DbcTokenKind::kNumber) fail(t, what);
    const std::optional<DbcDouble> v = parse_dbc_double(t.text);
    if (!v || (v->clamped && !clamp)) {
      value_error(t.location, std::string(what) + " " + std::string(t.text) + " is not a finite double");
      throw SyntaxError{};
    }
    lex_.next();
    return v->value;
  }

  // A node list entry: "Vector__XXX" means none and is dropped.
  void push_node(std::vector<std::string>& nodes, std::vector<DbcLocation>* locations, const DbcToken& t) {
    if (t.text == kDbcNoNode) return;
    nodes.emplace_back(t.text);
    if (locations != nullptr) locations->push_back(t.location);
  }

  // Node names separated by ',' (or just whitespace, as some generators write) on one line, up to a
  // keyword or ';'.
  void node_list(std::vector<std::string>& nodes, std::vector<DbcLocation>* locations,
                 std::string_view what) {
    while (lex_.peek().kind == DbcTokenKind::kIdentifier && !lex_.peek().line_start &&
           !is_keyword(lex_.peek().text)) {
      push_node(nodes, locations, lex_.next());
      if (accept_punct(',')) {
        if (lex_.peek().kind != DbcTokenKind::kIdentifier) fail(lex_.peek(), what);
      }
    }
  }

  void expect_semicolon(std::string_view statement) {
    const DbcToken& t = lex_.peek();
    if (t.is_punct(';')) {
      lex_.next();
      return;
    }
    if (t.kind == DbcTokenKind::kIdentifier && t.line_start && is_keyword(t.text)) {
      diag_.warning(DbcDiagnosticCode::kMissingSemicolon, lex_.end_of_previous(),
                    "missing ';' at the end of " + std::string(statement));
      return;
    }
    fail(t, "';' ending " + std::string(statement));
  }

  RawAttributeValue attribute_value() {
    const DbcToken& t = lex_.peek();
    RawAttributeValue v;
    v.location = t.location;
    if (t.kind == DbcTokenKind::kString) {
      v.is_string = true;
      v.text = unescape_dbc_string(t.text);
    } else if (t.kind == DbcTokenKind::kNumber) {
      v.text = std::string(t.text);
    } else {
      fail(t, "an attribute value (a number or a string)");
    }
    lex_.next();
    return v;
  }

  // Skips to the next statement keyword at the start of a line, always consuming at least one token.
  void recover() {
    if (lex_.peek().kind != DbcTokenKind::kEnd && lex_.peek().location == statement_start_) lex_.next();
    for (;;) {
      const DbcToken& t = lex_.peek();
      if (t.kind == DbcTokenKind::kEnd) return;
      if (t.line_start && starts_statement(t)) return;
      lex_.next();
    }
  }

  // ---- statements ---------------------------------------------------------------------------------
  void statement() {
    const DbcToken& t = lex_.peek();
    if (t.kind != DbcTokenKind::kIdentifier) fail(t, "a DBC keyword (BO_, SG_, CM_, BA_, VAL_, ...)");
    const std::string_view k = t.text;
    if (k == "SG_") {
      if (skipping_signals_) throw SyntaxError{};  // the BO_ above was already reported
      if (!in_message_) fail(t, "a BO_ message before this SG_ signal");
      signal();
      return;
    }
    in_message_ = false;
    skipping_signals_ = false;
    if (k == "VERSION")
      version();
    else if (k == "NS_")
      new_symbols();
    else if (k == "BS_")
      bit_timing();
    else if (k == "BU_")
      nodes();
    else if (k == "BO_")
      message();
    else if (k == "VAL_TABLE_")
      value_table();
    else if (k == "VAL_")
      value_descriptions();
    else if (k == "CM_")
      comment();
    else if (k == "BA_DEF_")
      attribute_definition(false);
    else if (k == "BA_DEF_REL_")
      attribute_definition(true);
    else if (k == "BA_DEF_DEF_")
      attribute_default(false);
    else if (k == "BA_DEF_DEF_REL_")
      attribute_default(true);
    else if (k == "BA_")
      attribute();
    else if (k == "BA_REL_")
      relation_attribute();
    else if (k == "EV_")
      env_var();
    else if (k == "ENVVAR_DATA_")
      env_var_data();
    else if (k == "SIG_GROUP_")
      signal_group();
    else if (k == "SIG_VALTYPE_")
      signal_value_type();
    else if (k == "SG_MUL_VAL_")
      mux_values();
    else if (k == "BO_TX_BU_")
      transmitters();
    else if (contains(kSkippedKeywords, k))
      skipped_section();
    else
      fail(t, "a DBC keyword (BO_, SG_, CM_, BA_, VAL_, ...)");
  }

  void version() {
    const DbcToken keyword = lex_.next();
    std::string v = expect_string("the version string after VERSION");
    if (out_.version) {
      diag_.warning(DbcDiagnosticCode::kDuplicate, keyword.location, "second VERSION ignored");
      return;
    }
    out_.version = std::move(v);
  }

  // NS_ : followed by symbol names, up to BS_/BU_/BO_ or a keyword in the first column (the symbols
  // themselves are keywords, written indented).
  void new_symbols() {
    lex_.next();
    expect_punct(':', "after NS_");
    for (;;) {
      const DbcToken& t = lex_.peek();
      if (t.kind != DbcTokenKind::kIdentifier) return;
      if (t.text == "BS_" || t.text == "BU_" || t.text == "BO_") return;
      if (t.line_start && t.location.column == 1 && is_keyword(t.text)) return;
      out_.new_symbols.emplace_back(lex_.next().text);
    }
  }

  void bit_timing() {
    const DbcToken keyword = lex_.next();
    expect_punct(':', "after BS_");
    if (lex_.peek().kind != DbcTokenKind::kNumber) return;
    BitTiming bt;
    bt.baudrate = expect_u32("the baud rate");
    expect_punct(':', "after the baud rate");
    bt.btr1 = expect_u32("BTR1");
    expect_punct(',', "between BTR1 and BTR2");
    bt.btr2 = expect_u32("BTR2");
    if (out_.bit_timing)
      diag_.warning(DbcDiagnosticCode::kDuplicate, keyword.location, "second BS_ replaces the first");
    out_.bit_timing = bt;
  }

  void nodes() {
    lex_.next();
    expect_punct(':', "after BU_");
    while (lex_.peek().kind == DbcTokenKind::kIdentifier && !starts_statement(lex_.peek())) {
      const DbcToken t = lex_.next();
      out_.nodes.push_back(RawNode{t.location, std::string(t.text)});
    }
  }

  void message() {
    skipping_signals_ = true;  // until the header is complete
    RawMessage m;
    m.location = lex_.next().location;
    const DbcToken id_token = lex_.peek();
    m.dbc_id = expect_u32("the message id");
    m.name = std::string(expect_identifier("the message name").text);
    expect_punct(':', "after the message name");
    const DbcToken length_token = lex_.peek();
    m.length = expect_u32("the message length");
    const DbcToken tx = expect_identifier("the transmitting node (or Vector__XXX)");
    if (tx.text != kDbcNoNode) m.transmitter = std::string(tx.text);
    m.transmitter_location = tx.location;
    if ((m.dbc_id & kDbcExtendedIdFlag) == 0U && m.dbc_id > 0x7FFU) {
      value_error(id_token.location, "message id " + std::to_string(m.dbc_id) +
                                         " is above 0x7FF but bit 31 (29-bit id) is not set");
    } else if ((m.dbc_id & kDbcExtendedIdFlag) != 0U && (m.dbc_id & ~kDbcExtendedIdFlag) > 0x1FFFFFFFU &&
               m.name != kDbcIndependentSignalsMessage) {
      value_error(id_token.location, "message id " + std::to_string(m.dbc_id) + " exceeds 29 bits");
    }
    if (m.length > kDbcMaxMessageLength) {
      value_error(length_token.location, "message length " + std::to_string(m.length) + " exceeds 64 bytes");
    }
    out_.messages.push_back(std::move(m));
    in_message_ = true;
    skipping_signals_ = false;
  }

  // SG_ name [M|mN|mNM] : start|length@order sign (factor,offset) [min|max] "unit" receivers
  void signal() {
    RawSignal rs;
    Signal& s = rs.signal;
    rs.location = lex_.next().location;
    s.name = std::string(expect_identifier("the signal name").text);
    if (lex_.peek().kind == DbcTokenKind::kIdentifier) mux_indicator(rs);
    expect_punct(':', "after the signal name (or a multiplexer indicator M, mN, mNM)");
    const DbcToken start_token = lex_.peek();
    s.start_bit = expect_u32("the start bit");
    expect_punct('|', "between start bit and length");
    const DbcToken length_token = lex_.peek();
    s.length = expect_u32("the signal length");
    expect_punct('@', "before the byte order");
    const DbcToken order = lex_.peek();
    if (!order.is(DbcTokenKind::kNumber, "0") && !order.is(DbcTokenKind::kNumber, "1")) {
      fail(order, "byte order 0 (Motorola) or 1 (Intel)");
    }
    lex_.next();
    s.byte_order = order.text == "1" ? ByteOrder::kLittleEndian : ByteOrder::kBigEndian;
    if (accept_punct('-')) {
      s.is_signed = true;
    } else if (!accept_punct('+')) {
      fail(lex_.peek(), "'+' (unsigned) or '-' (signed)");
    }
    expect_punct('(', "before the factor");
    s.factor = expect_number("the factor");
    expect_punct(',', "between factor and offset");
    s.offset = expect_number("the offset");
    expect_punct(')', "after the offset");
    expect_punct('[', "before the minimum");
    s.minimum = expect_number("the minimum");
    expect_punct('|', "between minimum and maximum");
    s.maximum = expect_number("the maximum");
    expect_punct(']', "after the maximum");
    s.unit = expect_string("the unit string");
    node_list(s.receivers, &rs.receiver_locations, "a receiving node after ','");
    if (s.start_bit > kMaxStartBit) {
      value_error(start_token.location, "start bit " + std::to_string(s.start_bit) +
                                            " is beyond a 64-byte frame (0.." + std::to_string(kMaxStartBit) +
                                            ")");
    }
    if (s.length == 0 || s.length > kDbcMaxSignalLength) {
      value_error(length_token.location, "signal length " + std::to_string(s.length) + " is outside 1..64");
    }
    out_.messages.back().signals.push_back(std::move(rs));
  }

  void mux_indicator(RawSignal& rs) {
    const DbcToken t = lex_.next();
    std::string_view text = t.text;
    if (text == "M") {
      rs.signal.is_multiplexer = true;
      return;
    }
    if (text.size() >= 2 && text[0] == 'm') {
      std::string_view digits = text.substr(1);
      if (digits.back() == 'M') {
        rs.signal.is_multiplexer = true;
        digits.remove_suffix(1);
      }
      if (const std::optional<std::uint64_t> v = parse_dbc_unsigned(digits)) {
        rs.mux_value = *v;
        return;
      }
    }
    fail(t, "':' or a multiplexer indicator (M, mN or mNM)");
  }

  RawObjectRef object_ref(bool allow_network, std::string_view what) {
    RawObjectRef ref;
    const DbcToken& t = lex_.peek();
    if (t.is(DbcTokenKind::kIdentifier, "BU_")) {
      lex_.next();
      ref.kind = RawObjectKind::kNode;
      ref.name = std::string(expect_identifier("the node name").text);
    } else if (t.is(DbcTokenKind::kIdentifier, "BO_")) {
      lex_.next();
      ref.kind = RawObjectKind::kMessage;
      ref.message_id = expect_u32("the message id");
    } else if (t.is(DbcTokenKind::kIdentifier, "SG_")) {
      lex_.next();
      ref.kind = RawObjectKind::kSignal;
      ref.message_id = expect_u32("the message id");
      ref.name = std::string(expect_identifier("the signal name").text);
    } else if (t.is(DbcTokenKind::kIdentifier, "EV_")) {
      lex_.next();
      ref.kind = RawObjectKind::kEnvVar;
      ref.name = std::string(expect_identifier("the environment variable name").text);
    } else if (!allow_network) {
      fail(t, what);
    }
    return ref;
  }

  void comment() {
    RawComment c;
    c.location = lex_.next().location;
    if (lex_.peek().kind != DbcTokenKind::kString) {
      c.object = object_ref(false, "a comment string or BU_, BO_, SG_, EV_");
    }
    c.text = expect_string("the comment string");
    expect_semicolon("CM_");
    out_.comments.push_back(std::move(c));
  }

  void value_pairs(std::vector<ValueDescription>& values) {
    while (lex_.peek().kind == DbcTokenKind::kNumber) {
      ValueDescription v;
      v.value = expect_signed("an integer value");
      v.label = expect_string("the value's label string");
      values.push_back(std::move(v));
    }
  }

  void value_table() {
    RawValueTable t;
    t.location = lex_.next().location;
    t.table.name = std::string(expect_identifier("the value table name").text);
    value_pairs(t.table.values);
    expect_semicolon("VAL_TABLE_");
    out_.value_tables.push_back(std::move(t));
  }

  void value_descriptions() {
    RawValueDescriptions v;
    v.location = lex_.next().location;
    if (lex_.peek().kind == DbcTokenKind::kIdentifier) {
      v.env_var = true;
      v.name = std::string(lex_.next().text);
    } else {
      v.message_id = expect_u32("a message id or an environment variable name");
      v.name = std::string(expect_identifier("the signal name").text);
    }
    value_pairs(v.values);
    expect_semicolon("VAL_");
    out_.value_descriptions.push_back(std::move(v));
  }

  void attribute_type(AttributeDefinition& d) {
    const DbcToken t = expect_identifier("an attribute type (INT, HEX, FLOAT, STRING or ENUM)");
    if (t.text == "INT" || t.text == "HEX") {
      d.value_type = t.text == "INT" ? AttributeValueType::kInt : AttributeValueType::kHex;
      d.int_min = expect_attribute_bound("the minimum");
      d.int_max = expect_attribute_bound("the maximum");
    } else if (t.text == "FLOAT") {
      d.value_type = AttributeValueType::kFloat;
      d.float_min = expect_number("the minimum", true);
      d.float_max = expect_number("the maximum", true);
    } else if (t.text == "STRING") {
      d.value_type = AttributeValueType::kString;
    } else if (t.text == "ENUM") {
      d.value_type = AttributeValueType::kEnum;
      while (lex_.peek().kind == DbcTokenKind::kString) {
        d.enum_labels.push_back(unescape_dbc_string(lex_.next().text));
        if (accept_punct(',') && lex_.peek().kind != DbcTokenKind::kString) {
          fail(lex_.peek(), "an ENUM label string after ','");
        }
      }
    } else {
      fail(t, "an attribute type (INT, HEX, FLOAT, STRING or ENUM)");
    }
  }

  void attribute_definition(bool relation) {
    RawAttributeDefinition r;
    r.location = lex_.next().location;
    AttributeDefinition& d = r.definition;
    const DbcToken& t = lex_.peek();
    if (relation) {
      if (t.is(DbcTokenKind::kIdentifier, "BU_BO_REL_"))
        d.object_type = AttributeObjectType::kNodeMessage;
      else if (t.is(DbcTokenKind::kIdentifier, "BU_SG_REL_"))
        d.object_type = AttributeObjectType::kNodeSignal;
      else if (t.is(DbcTokenKind::kIdentifier, "BU_EV_REL_"))
        d.object_type = AttributeObjectType::kNodeEnvVar;
      else
        fail(t, "BU_BO_REL_, BU_SG_REL_ or BU_EV_REL_");
      lex_.next();
    } else if (t.kind == DbcTokenKind::kIdentifier) {
      if (t.text == "BU_")
        d.object_type = AttributeObjectType::kNode;
      else if (t.text == "BO_")
        d.object_type = AttributeObjectType::kMessage;
      else if (t.text == "SG_")
        d.object_type = AttributeObjectType::kSignal;
      else if (t.text == "EV_")
        d.object_type = AttributeObjectType::kEnvVar;
      else
        fail(t, "the attribute name string or BU_, BO_, SG_, EV_");
      lex_.next();
    }
    d.name = expect_string("the attribute name string");
    attribute_type(d);
    expect_semicolon(relation ? "BA_DEF_REL_" : "BA_DEF_");
    out_.attribute_definitions.push_back(std::move(r));
  }

  void attribute_default(bool relation) {
    RawAttributeDefault r;
    r.location = lex_.next().location;
    r.relation = relation;
    r.name = expect_string("the attribute name string");
    r.value = attribute_value();
    expect_semicolon(relation ? "BA_DEF_DEF_REL_" : "BA_DEF_DEF_");
    out_.attribute_defaults.push_back(std::move(r));
  }

  void attribute() {
    RawAttributeAssignment r;
    r.location = lex_.next().location;
    r.name = expect_string("the attribute name string");
    r.object = object_ref(true, "");
    r.value = attribute_value();
    expect_semicolon("BA_");
    out_.attribute_assignments.push_back(std::move(r));
  }

  void relation_attribute() {
    RawRelationAssignment r;
    r.location = lex_.next().location;
    RelationAttribute& rel = r.relation;
    rel.name = expect_string("the attribute name string");
    const DbcToken t = expect_identifier("BU_BO_REL_, BU_SG_REL_ or BU_EV_REL_");
    if (t.text == "BU_BO_REL_") {
      rel.object_type = AttributeObjectType::kNodeMessage;
      rel.node = std::string(expect_identifier("the node name").text);
      rel.message_dbc_id = expect_u32("the message id");
    } else if (t.text == "BU_SG_REL_") {
      rel.object_type = AttributeObjectType::kNodeSignal;
      rel.node = std::string(expect_identifier("the node name").text);
      expect_keyword("SG_");
      rel.message_dbc_id = expect_u32("the message id");
      rel.signal = std::string(expect_identifier("the signal name").text);
    } else if (t.text == "BU_EV_REL_") {
      rel.object_type = AttributeObjectType::kNodeEnvVar;
      rel.node = std::string(expect_identifier("the node name").text);
      rel.env_var = std::string(expect_identifier("the environment variable name").text);
    } else {
      fail(t, "BU_BO_REL_, BU_SG_REL_ or BU_EV_REL_");
    }
    r.value = attribute_value();
    expect_semicolon("BA_REL_");
    out_.relation_assignments.push_back(std::move(r));
  }

  // EV_ name : type [min|max] "unit" initial id DUMMY_NODE_VECTOR<hex> nodes ;
  void env_var() {
    RawEnvVar r;
    r.location = lex_.next().location;
    EnvironmentVariable& e = r.env_var;
    e.name = std::string(expect_identifier("the environment variable name").text);
    expect_punct(':', "after the environment variable name");
    e.type = static_cast<EnvVarType>(expect_u32("the variable type (0 integer, 1 float, 2 string)", 2));
    expect_punct('[', "before the minimum");
    e.minimum = expect_number("the minimum");
    expect_punct('|', "between minimum and maximum");
    e.maximum = expect_number("the maximum");
    expect_punct(']', "after the maximum");
    e.unit = expect_string("the unit string");
    e.initial_value = expect_number("the initial value");
    e.ev_id = expect_u32("the environment variable id");
    const DbcToken access = expect_identifier("the access type DUMMY_NODE_VECTOR<n>");
    const std::string_view hex = access.text.substr(std::min(access.text.size(), kAccessPrefix.size()));
    std::uint32_t access_type = 0;
    const auto parsed = std::from_chars(hex.data(), hex.data() + hex.size(), access_type, 16);
    if (!access.text.starts_with(kAccessPrefix) || hex.empty() || parsed.ec != std::errc{} ||
        parsed.ptr != hex.data() + hex.size()) {
      fail(access, "the access type DUMMY_NODE_VECTOR<n>");
    }
    e.access_type = access_type;
    node_list(e.access_nodes, nullptr, "an accessing node after ','");
    expect_semicolon("EV_");
    out_.env_vars.push_back(std::move(r));
  }

  void env_var_data() {
    RawEnvVarData r;
    r.location = lex_.next().location;
    r.name = std::string(expect_identifier("the environment variable name").text);
    expect_punct(':', "after the environment variable name");
    r.size = expect_u32("the data size");
    expect_semicolon("ENVVAR_DATA_");
    out_.env_var_data.push_back(std::move(r));
  }

  void signal_group() {
    RawSignalGroup r;
    r.location = lex_.next().location;
    r.message_id = expect_u32("the message id");
    r.group.name = std::string(expect_identifier("the signal group name").text);
    r.group.repetitions = expect_u32("the repetitions");
    expect_punct(':', "before the group's signals");
    while (lex_.peek().kind == DbcTokenKind::kIdentifier && !is_keyword(lex_.peek().text)) {
      r.group.signal_names.emplace_back(lex_.next().text);
      accept_punct(',');
    }
    expect_semicolon("SIG_GROUP_");
    out_.signal_groups.push_back(std::move(r));
  }

  void signal_value_type() {
    RawSignalValueType r;
    r.location = lex_.next().location;
    r.message_id = expect_u32("the message id");
    r.signal = std::string(expect_identifier("the signal name").text);
    accept_punct(':');
    r.type_location = lex_.peek().location;
    r.type = expect_u32("the value type (0 integer, 1 float32, 2 float64)", 2);
    expect_semicolon("SIG_VALTYPE_");
    out_.signal_value_types.push_back(std::move(r));
  }

  // "a-b": the lexer reads "-b" as a negative number when no blank separates it.
  MuxValueRange mux_range() {
    MuxValueRange range;
    range.first =
        expect_unsigned("the first switch value of a range", std::numeric_limits<std::uint64_t>::max());
    const DbcToken& t = lex_.peek();
    if (t.is_integer() && t.text[0] == '-') {
      const std::optional<std::uint64_t> v = parse_dbc_unsigned(t.text.substr(1));
      if (!v) {
        value_error(t.location, "switch value " + std::string(t.text.substr(1)) + " does not fit in 64 bits");
        throw SyntaxError{};
      }
      lex_.next();
      range.last = *v;
    } else {
      expect_punct('-', "between the values of a range");
      range.last =
          expect_unsigned("the last switch value of a range", std::numeric_limits<std::uint64_t>::max());
    }
    return range;
  }

  void mux_values() {
    RawMuxValues r;
    r.location = lex_.next().location;
    r.message_id = expect_u32("the message id");
    r.signal = std::string(expect_identifier("the multiplexed signal name").text);
    r.switch_name = std::string(expect_identifier("the multiplexer switch name").text);
    r.ranges.push_back(mux_range());
    while (accept_punct(','))
      r.ranges.push_back(mux_range());
    expect_semicolon("SG_MUL_VAL_");
    out_.mux_values.push_back(std::move(r));
  }

  void transmitters() {
    RawTransmitters r;
    r.location = lex_.next().location;
    r.message_id = expect_u32("the message id");
    expect_punct(':', "after the message id");
    node_list(r.nodes, &r.node_locations, "a transmitting node after ','");
    expect_semicolon("BO_TX_BU_");
    out_.transmitters.push_back(std::move(r));
  }

  void skipped_section() {
    const DbcToken keyword = lex_.next();
    diag_.warning(DbcDiagnosticCode::kSkippedSection, keyword.location,
                  std::string(keyword.text) + " is not kept in the model; statement skipped");
    while (!lex_.peek().is_punct(';')) {
      if (lex_.peek().kind == DbcTokenKind::kEnd)
        fail(lex_.peek(), "';' ending " + std::string(keyword.text));
      lex_.next();
    }
    lex_.next();
  }

  DbcLexer lex_;
  DbcSyntax& out_;
  DbcDiagnostics& diag_;
  DbcLocation statement_start_;
  bool in_message_ = false;        // an SG_ may follow
  bool skipping_signals_ = false;  // the last BO_ failed: its SG_ lines are skipped without more errors
};

// Longest message a diagnostic keeps: its own words and names (identifiers of the file, excerpts of its
// strings, shortened by describe_token) fit; a name of megabytes does not.
constexpr std::size_t kMaxMessageChars = 400;

// The message as a terminal may show it: printable ASCII as it is, every other byte (control characters,
// DEL, Latin-1 or UTF-8 bytes, binary content) as \xNN, so that no byte of the file can move the cursor,
// change colours or retitle the terminal; cut with "..." after kMaxMessageChars.
std::string displayable(std::string_view message) {
  constexpr std::array<char, 16> kHex{'0', '1', '2', '3', '4', '5', '6', '7',
                                      '8', '9', 'A', 'B', 'C', 'D', 'E', 'F'};
  std::string out;
  out.reserve(std::min(message.size(), kMaxMessageChars) + 3);
  for (const char ch : message) {
    if (out.size() >= kMaxMessageChars) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7F) {
      out.push_back(ch);
    } else {
      out += "\\x";
      out.push_back(kHex[c >> 4U]);
      out.push_back(kHex[c & 0xFU]);
    }
  }
  return out;
}

DbcDiagnostic make_diagnostic(DbcSeverity severity, DbcDiagnosticCode code, const std::string& file,
                              DbcLocation at, std::string_view message) {
  DbcDiagnostic d;
  d.severity = severity;
  d.code = code;
  d.file = file;
  d.line = at.line;
  d.column = at.column;
  d.message = displayable(message);
  return d;
}

}  // namespace

void DbcDiagnostics::error(DbcDiagnosticCode code, DbcLocation at, std::string message) {
  errors_.push_back(make_diagnostic(DbcSeverity::kError, code, file_, at, message));
}

void DbcDiagnostics::warning(DbcDiagnosticCode code, DbcLocation at, std::string message) {
  warnings_.push_back(make_diagnostic(DbcSeverity::kWarning, code, file_, at, message));
}

void DbcDiagnostics::finish_into(DbcParseResult& result) {
  const auto by_location = [](const DbcDiagnostic& a, const DbcDiagnostic& b) {
    return std::pair(a.line, a.column) < std::pair(b.line, b.column);
  };
  std::stable_sort(errors_.begin(), errors_.end(), by_location);
  std::stable_sort(warnings_.begin(), warnings_.end(), by_location);
  result.errors = std::move(errors_);
  result.warnings = std::move(warnings_);
}

void parse_dbc_syntax(std::string_view text, DbcSyntax& out, DbcDiagnostics& diagnostics) {
  SyntaxParser(text, out, diagnostics).run();
}

}  // namespace detail

std::string DbcDiagnostic::to_string() const {
  std::string s = file;
  if (line != 0) s += ":" + std::to_string(line) + ":" + std::to_string(column);
  s += severity == DbcSeverity::kError ? ": error: " : ": warning: ";
  s += message;
  return s;
}

DbcParseResult parse_dbc(std::string_view text, std::string_view file_name) {
  detail::DbcDiagnostics diagnostics{std::string(file_name)};
  detail::DbcSyntax syntax;
  detail::parse_dbc_syntax(text, syntax, diagnostics);
  DbcParseResult result;
  if (diagnostics.error_count() == 0) {
    detail::DbcLocations locations;
    Database database = detail::build_dbc_database(std::move(syntax), diagnostics, locations);
    detail::lint_dbc_database(database, locations, diagnostics);
    if (diagnostics.error_count() == 0)
      result.database = std::make_shared<const Database>(std::move(database));
  }
  diagnostics.finish_into(result);
  return result;
}

DbcParseResult load_dbc(const std::filesystem::path& path) {
  const FileText file = read_file_text(path, kMaxDbcFileBytes);
  if (!file.ok()) {
    DbcParseResult result;
    detail::DbcDiagnostics diagnostics{path.string()};
    diagnostics.error(DbcDiagnosticCode::kIo, detail::DbcLocation{0, 0},
                      "cannot read the file: " + file.error);
    diagnostics.finish_into(result);
    return result;
  }
  return parse_dbc(file.text, path.string());
}

DbcLoad load_dbc_for_use(const std::filesystem::path& path, std::string_view heading) {
  DbcParseResult r = load_dbc(path);
  DbcLoad out{std::move(r.database), std::move(r.warnings), {}};
  if (out.ok()) return out;
  out.error = heading.empty() ? path.string() + ": " + std::to_string(r.errors.size()) + " error(s)"
                              : std::string(heading);
  for (const DbcDiagnostic& e : r.errors)
    out.error += "\n  " + e.to_string();
  return out;
}

}  // namespace navgw::can
