#include "navgw/can/dbc_writer.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <string_view>

#include "dbc_syntax.hpp"

namespace navgw::can {
namespace detail {

std::string format_dbc_number(double value) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return {buf.data(), r.ptr};
}

}  // namespace detail

namespace {

class Writer {
 public:
  explicit Writer(const Database& db) : db_(db) {}

  std::string run() {
    header();
    for (const Message& m : db_.messages())
      message(m);
    for (const Message& m : db_.messages())
      transmitters(m);
    env_vars();
    comments();
    attribute_definitions();
    attribute_values();
    value_descriptions();
    signal_groups();
    value_types();
    mux_values();
    return std::move(out_);
  }

 private:
  void put(std::string_view s) { out_ += s; }
  void num(double v) { out_ += detail::format_dbc_number(v); }
  template <typename Int>
  void integer(Int v) {
    std::array<char, 24> buf{};
    const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    out_.append(buf.data(), r.ptr);
  }
  // A quoted string; '"' and '\' are escaped so that the parser reads back the same bytes.
  void str(std::string_view s) {
    out_ += '"';
    for (const char c : s) {
      if (c == '"' || c == '\\') out_ += '\\';
      out_ += c;
    }
    out_ += '"';
  }
  void node_or_none(const std::string& node) { put(node.empty() ? kDbcNoNode : std::string_view(node)); }
  void node_list(const std::vector<std::string>& nodes) {
    if (nodes.empty()) {
      put(kDbcNoNode);
      return;
    }
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (i > 0) put(",");
      put(nodes[i]);
    }
  }
  void values(const std::vector<ValueDescription>& list) {
    for (const ValueDescription& v : list) {
      put(" ");
      integer(v.value);
      put(" ");
      str(v.label);
    }
    put(" ;\n");
  }

  void header() {
    put("VERSION ");
    str(db_.version());
    put("\n\n\nNS_ :\n");
    for (const std::string& s : db_.new_symbols()) {
      put("\t");
      put(s);
      put("\n");
    }
    put("\nBS_:");
    if (const std::optional<BitTiming>& bt = db_.bit_timing()) {
      put(" ");
      integer(bt->baudrate);
      put(" : ");
      integer(bt->btr1);
      put(",");
      integer(bt->btr2);
    }
    put("\n\nBU_:");
    for (const Node& n : db_.nodes()) {
      put(" ");
      put(n.name);
    }
    put("\n\n");
    for (const ValueTable& t : db_.value_tables()) {
      put("VAL_TABLE_ ");
      put(t.name);
      values(t.values);
    }
    put("\n");
  }

  static std::string mux_indicator(const Signal& s) {
    std::string ind;
    if (s.multiplexed_by) ind = "m" + std::to_string(s.multiplexed_by->ranges.front().first);
    if (s.is_multiplexer) ind += "M";
    return ind;
  }

  void message(const Message& m) {
    put("BO_ ");
    integer(m.dbc_id());
    put(" ");
    put(m.name());
    put(": ");
    integer(m.length());
    put(" ");
    node_or_none(m.transmitter());
    put("\n");
    for (const Signal& s : m.signals()) {
      put(" SG_ ");
      put(s.name);
      put(" ");
      if (const std::string ind = mux_indicator(s); !ind.empty()) {
        put(ind);
        put(" ");
      }
      put(": ");
      integer(s.start_bit);
      put("|");
      integer(s.length);
      put(s.byte_order == ByteOrder::kLittleEndian ? "@1" : "@0");
      put(s.is_signed ? "- (" : "+ (");
      num(s.factor);
      put(",");
      num(s.offset);
      put(") [");
      num(s.minimum);
      put("|");
      num(s.maximum);
      put("] ");
      str(s.unit);
      put(" ");
      node_list(s.receivers);
      put("\n");
    }
    put("\n");
  }

  void transmitters(const Message& m) {
    if (m.extra_transmitters().empty()) return;
    put("BO_TX_BU_ ");
    integer(m.dbc_id());
    put(" : ");
    node_list(m.extra_transmitters());
    put(";\n");
  }

  void env_vars() {
    for (const EnvironmentVariable& e : db_.env_vars()) {
      put("\nEV_ ");
      put(e.name);
      put(": ");
      integer(static_cast<unsigned>(e.type));
      put(" [");
      num(e.minimum);
      put("|");
      num(e.maximum);
      put("] ");
      str(e.unit);
      put(" ");
      num(e.initial_value);
      put(" ");
      integer(e.ev_id);
      put(" DUMMY_NODE_VECTOR");
      std::array<char, 16> buf{};
      const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), e.access_type, 16);
      out_.append(buf.data(), r.ptr);
      put(" ");
      node_list(e.access_nodes);
      put(";\n");
    }
    for (const EnvironmentVariable& e : db_.env_vars()) {
      if (!e.data_size) continue;
      put("ENVVAR_DATA_ ");
      put(e.name);
      put(": ");
      integer(*e.data_size);
      put(";\n");
    }
    put("\n");
  }

  void comments() {
    for (const std::string& c : db_.comments()) {
      put("CM_ ");
      str(c);
      put(";\n");
    }
    for (const Node& n : db_.nodes()) {
      if (n.comment.empty()) continue;
      put("CM_ BU_ ");
      put(n.name);
      put(" ");
      str(n.comment);
      put(";\n");
    }
    for (const Message& m : db_.messages()) {
      if (!m.comment().empty()) {
        put("CM_ BO_ ");
        integer(m.dbc_id());
        put(" ");
        str(m.comment());
        put(";\n");
      }
      for (const Signal& s : m.signals()) {
        if (s.comment.empty()) continue;
        put("CM_ SG_ ");
        integer(m.dbc_id());
        put(" ");
        put(s.name);
        put(" ");
        str(s.comment);
        put(";\n");
      }
    }
    for (const EnvironmentVariable& e : db_.env_vars()) {
      if (e.comment.empty()) continue;
      put("CM_ EV_ ");
      put(e.name);
      put(" ");
      str(e.comment);
      put(";\n");
    }
  }

  static std::string_view object_keyword(AttributeObjectType t) {
    switch (t) {
      case AttributeObjectType::kNetwork:
        return "";
      case AttributeObjectType::kNode:
        return "BU_ ";
      case AttributeObjectType::kMessage:
        return "BO_ ";
      case AttributeObjectType::kSignal:
        return "SG_ ";
      case AttributeObjectType::kEnvVar:
        return "EV_ ";
      case AttributeObjectType::kNodeMessage:
        return "BU_BO_REL_ ";
      case AttributeObjectType::kNodeSignal:
        return "BU_SG_REL_ ";
      case AttributeObjectType::kNodeEnvVar:
        return "BU_EV_REL_ ";
    }
    return "";
  }

  // A BA_ value: ENUM indices as integers, except in BA_DEF_DEF_ where Vector writes the label (when the
  // label reads back as the same index: labels such as "reserved" repeat, and the parser takes the first).
  void value(const AttributeDefinition& def, const AttributeValue& v, bool as_label) {
    if (const auto* i = std::get_if<std::int64_t>(&v)) {
      const std::vector<std::string>& labels = def.enum_labels;
      const bool labelled =
          def.value_type == AttributeValueType::kEnum && *i >= 0 &&
          static_cast<std::size_t>(*i) < labels.size() &&
          std::find(labels.begin(), labels.end(), labels[static_cast<std::size_t>(*i)]) - labels.begin() ==
              *i;
      if (as_label && labelled) {
        str(labels[static_cast<std::size_t>(*i)]);
      } else {
        integer(*i);
      }
    } else if (const auto* d = std::get_if<double>(&v)) {
      num(*d);
    } else {
      str(std::get<std::string>(v));
    }
  }

  void attribute_definitions() {
    for (const bool relation : {false, true}) {
      for (const AttributeDefinition& d : db_.attribute_definitions()) {
        if (is_relation(d.object_type) != relation) continue;
        put(relation ? "BA_DEF_REL_ " : "BA_DEF_ ");
        put(object_keyword(d.object_type));
        str(d.name);
        switch (d.value_type) {
          case AttributeValueType::kInt:
          case AttributeValueType::kHex:
            put(d.value_type == AttributeValueType::kInt ? " INT " : " HEX ");
            integer(d.int_min);
            put(" ");
            integer(d.int_max);
            break;
          case AttributeValueType::kFloat:
            put(" FLOAT ");
            num(d.float_min);
            put(" ");
            num(d.float_max);
            break;
          case AttributeValueType::kString:
            put(" STRING ");
            break;
          case AttributeValueType::kEnum:
            put(" ENUM ");
            for (std::size_t i = 0; i < d.enum_labels.size(); ++i) {
              if (i > 0) put(",");
              str(d.enum_labels[i]);
            }
            break;
        }
        put(";\n");
      }
    }
    for (const bool relation : {false, true}) {
      for (const AttributeDefinition& d : db_.attribute_definitions()) {
        if (is_relation(d.object_type) != relation || !d.default_value) continue;
        put(relation ? "BA_DEF_DEF_REL_ " : "BA_DEF_DEF_ ");
        str(d.name);
        put(" ");
        value(d, *d.default_value, true);
        put(";\n");
      }
    }
  }

  // BA_ lines for the explicit values of one object; `target` is what follows the attribute name.
  void explicit_values(const std::vector<Attribute>& attributes, AttributeObjectType type,
                       std::string_view target) {
    for (const Attribute& a : attributes) {
      if (a.is_default) continue;
      const AttributeDefinition* def = db_.find_attribute_definition(a.name, type);
      put("BA_ ");
      str(a.name);
      put(" ");
      put(target);
      value(*def, a.value, false);
      put(";\n");
    }
  }

  void attribute_values() {
    explicit_values(db_.attributes(), AttributeObjectType::kNetwork, "");
    for (const Node& n : db_.nodes())
      explicit_values(n.attributes, AttributeObjectType::kNode, "BU_ " + n.name + " ");
    for (const Message& m : db_.messages()) {
      const std::string id = std::to_string(m.dbc_id());
      explicit_values(m.attributes(), AttributeObjectType::kMessage, "BO_ " + id + " ");
      for (const Signal& s : m.signals()) {
        explicit_values(s.attributes, AttributeObjectType::kSignal, "SG_ " + id + " " + s.name + " ");
      }
    }
    for (const EnvironmentVariable& e : db_.env_vars()) {
      explicit_values(e.attributes, AttributeObjectType::kEnvVar, "EV_ " + e.name + " ");
    }
    for (const RelationAttribute& r : db_.relation_attributes()) {
      put("BA_REL_ ");
      str(r.name);
      put(" ");
      put(object_keyword(r.object_type));
      put(r.node);
      put(" ");
      switch (r.object_type) {
        case AttributeObjectType::kNodeSignal:
          put("SG_ ");
          integer(r.message_dbc_id);
          put(" ");
          put(r.signal);
          break;
        case AttributeObjectType::kNodeEnvVar:
          put(r.env_var);
          break;
        default:
          integer(r.message_dbc_id);
          break;
      }
      put(" ");
      value(*db_.find_attribute_definition(r.name, r.object_type), r.value, false);
      put(";\n");
    }
  }

  void value_descriptions() {
    for (const Message& m : db_.messages()) {
      for (const Signal& s : m.signals()) {
        if (s.value_descriptions.empty()) continue;
        put("VAL_ ");
        integer(m.dbc_id());
        put(" ");
        put(s.name);
        values(s.value_descriptions);
      }
    }
    for (const EnvironmentVariable& e : db_.env_vars()) {
      if (e.value_descriptions.empty()) continue;
      put("VAL_ ");
      put(e.name);
      values(e.value_descriptions);
    }
  }

  void signal_groups() {
    for (const Message& m : db_.messages()) {
      for (const SignalGroup& g : m.signal_groups()) {
        put("SIG_GROUP_ ");
        integer(m.dbc_id());
        put(" ");
        put(g.name);
        put(" ");
        integer(g.repetitions);
        put(" :");
        for (const std::string& s : g.signal_names) {
          put(" ");
          put(s);
        }
        put(";\n");
      }
    }
  }

  void value_types() {
    for (const Message& m : db_.messages()) {
      for (const Signal& s : m.signals()) {
        if (!s.is_float()) continue;
        put("SIG_VALTYPE_ ");
        integer(m.dbc_id());
        put(" ");
        put(s.name);
        put(s.value_type == SignalValueType::kFloat32 ? " : 1;\n" : " : 2;\n");
      }
    }
  }

  // SG_MUL_VAL_ for each multiplexed signal whose condition the "mN" indicator alone does not give.
  void mux_values() {
    for (const Message& m : db_.messages()) {
      const std::optional<std::size_t> implicit = detail::implicit_mux_switch(m.signals());
      for (const Signal& s : m.signals()) {
        if (!s.multiplexed_by) continue;
        const MuxCondition& c = *s.multiplexed_by;
        const bool simple =
            implicit == c.switch_index && c.ranges.size() == 1 && c.ranges[0].first == c.ranges[0].last;
        if (simple) continue;
        put("SG_MUL_VAL_ ");
        integer(m.dbc_id());
        put(" ");
        put(s.name);
        put(" ");
        put(c.switch_name);
        for (std::size_t i = 0; i < c.ranges.size(); ++i) {
          put(i == 0 ? " " : ", ");
          integer(c.ranges[i].first);
          put("-");
          integer(c.ranges[i].last);
        }
        put(";\n");
      }
    }
  }

  const Database& db_;
  std::string out_;
};

}  // namespace

std::string write_dbc(const Database& database) {
  return Writer(database).run();
}

}  // namespace navgw::can
