// The resolution pass of the DBC parser: references, multiplexing, attribute definitions and defaults.
#include <algorithm>
#include <array>
#include <map>
#include <tuple>
#include <unordered_map>

#include "dbc_number.hpp"
#include "dbc_syntax.hpp"

namespace navgw::can {
namespace detail {
namespace {

std::string hex_id(std::uint32_t dbc_id) {
  constexpr std::string_view kDigits = "0123456789ABCDEF";
  const bool extended = (dbc_id & kDbcExtendedIdFlag) != 0U;
  std::uint32_t id = extended ? dbc_id & ~kDbcExtendedIdFlag : dbc_id;
  std::string digits;
  do {
    digits.insert(digits.begin(), kDigits[id & 0xFU]);
    id >>= 4U;
  } while (id != 0U);
  return "0x" + digits + (extended ? "x" : "");
}

std::string_view object_type_keyword(AttributeObjectType t) noexcept {
  switch (t) {
    case AttributeObjectType::kNetwork:
      return "the network";
    case AttributeObjectType::kNode:
      return "BU_";
    case AttributeObjectType::kMessage:
      return "BO_";
    case AttributeObjectType::kSignal:
      return "SG_";
    case AttributeObjectType::kEnvVar:
      return "EV_";
    case AttributeObjectType::kNodeMessage:
      return "BU_BO_REL_";
    case AttributeObjectType::kNodeSignal:
      return "BU_SG_REL_";
    case AttributeObjectType::kNodeEnvVar:
      return "BU_EV_REL_";
  }
  return "";
}

AttributeObjectType object_type_of(RawObjectKind k) noexcept {
  switch (k) {
    case RawObjectKind::kNetwork:
      return AttributeObjectType::kNetwork;
    case RawObjectKind::kNode:
      return AttributeObjectType::kNode;
    case RawObjectKind::kMessage:
      return AttributeObjectType::kMessage;
    case RawObjectKind::kSignal:
      return AttributeObjectType::kSignal;
    case RawObjectKind::kEnvVar:
      return AttributeObjectType::kEnvVar;
  }
  return AttributeObjectType::kNetwork;
}

// Which object an explicit attribute value belongs to: (object type, message or node/env index, signal).
using ObjectKey = std::tuple<AttributeObjectType, std::size_t, std::size_t>;

}  // namespace

class DbcBuilder {
 public:
  DbcBuilder(DbcSyntax&& syntax, DbcDiagnostics& diagnostics, DbcLocations& locations)
      : syntax_(std::move(syntax)), diag_(diagnostics), locations_(locations) {}

  Database build() {
    db_.version_ = syntax_.version.value_or("");
    db_.new_symbols_ = std::move(syntax_.new_symbols);
    db_.bit_timing_ = syntax_.bit_timing;
    build_nodes();
    build_value_tables();
    build_messages();
    build_env_vars();
    apply_signal_value_types();
    apply_multiplexing();
    apply_value_descriptions();
    apply_comments();
    apply_transmitters();
    apply_signal_groups();
    build_attributes();
    resolve_frame_formats();
    return std::move(db_);
  }

 private:
  // ---- lookups ------------------------------------------------------------------------------------
  std::optional<std::size_t> message_index(std::uint32_t dbc_id) const {
    const auto it = first_message_by_id_.find(dbc_id);
    if (it == first_message_by_id_.end()) return std::nullopt;
    return it->second;
  }

  std::optional<std::size_t> node_index(std::string_view name) const {
    for (std::size_t i = 0; i < db_.nodes_.size(); ++i)
      if (db_.nodes_[i].name == name) return i;
    return std::nullopt;
  }

  std::optional<std::size_t> env_var_index(std::string_view name) const {
    for (std::size_t i = 0; i < db_.env_vars_.size(); ++i)
      if (db_.env_vars_[i].name == name) return i;
    return std::nullopt;
  }

  void unknown(DbcLocation at, std::string_view statement, const std::string& what) {
    diag_.warning(DbcDiagnosticCode::kUnknownReference, at,
                  std::string(statement) + " refers to " + what + "; statement ignored");
  }

  // The message `dbc_id`, or a kUnknownReference warning for `statement`.
  std::optional<std::size_t> require_message(std::uint32_t dbc_id, DbcLocation at,
                                             std::string_view statement) {
    const std::optional<std::size_t> i = message_index(dbc_id);
    if (!i) unknown(at, statement, "unknown message " + std::to_string(dbc_id) + " (" + hex_id(dbc_id) + ")");
    return i;
  }

  // (message index, signal index) of `signal` in message `dbc_id`, or a warning.
  std::optional<std::pair<std::size_t, std::size_t>> require_signal(std::uint32_t dbc_id,
                                                                    std::string_view signal, DbcLocation at,
                                                                    std::string_view statement) {
    const std::optional<std::size_t> m = require_message(dbc_id, at, statement);
    if (!m) return std::nullopt;
    const std::optional<std::size_t> s = db_.messages_[*m].signal_index(signal);
    if (!s) {
      unknown(at, statement,
              "unknown signal '" + std::string(signal) + "' of message '" + db_.messages_[*m].name_ + "'");
      return std::nullopt;
    }
    return std::pair{*m, *s};
  }

  Signal& signal_at(std::pair<std::size_t, std::size_t> ms) {
    return db_.messages_[ms.first].signals_[ms.second];
  }

  // ---- objects ------------------------------------------------------------------------------------
  void build_nodes() {
    for (RawNode& n : syntax_.nodes) {
      if (node_index(n.name)) {
        diag_.warning(DbcDiagnosticCode::kDuplicate, n.location,
                      "node '" + n.name + "' is listed twice in BU_");
        continue;
      }
      db_.nodes_.push_back(Node{std::move(n.name), {}, {}});
    }
  }

  void build_value_tables() {
    for (RawValueTable& t : syntax_.value_tables) {
      if (db_.find_value_table(t.table.name) != nullptr) {
        diag_.warning(DbcDiagnosticCode::kDuplicate, t.location,
                      "second VAL_TABLE_ '" + t.table.name + "' ignored");
        continue;
      }
      db_.value_tables_.push_back(std::move(t.table));
    }
  }

  void build_messages() {
    std::unordered_map<std::string, std::size_t> first_by_name;
    for (RawMessage& rm : syntax_.messages) {
      Message m;
      m.dbc_id_ = rm.dbc_id;
      m.name_ = std::move(rm.name);
      m.length_ = rm.length;
      m.transmitter_ = std::move(rm.transmitter);
      const std::size_t index = db_.messages_.size();
      std::vector<DbcLocation> signal_locations;
      std::vector<std::vector<DbcLocation>> receiver_locations;
      std::vector<std::optional<std::uint64_t>> mux_values;
      for (RawSignal& rs : rm.signals) {
        signal_locations.push_back(rs.location);
        receiver_locations.push_back(std::move(rs.receiver_locations));
        mux_values.push_back(rs.mux_value);
        m.signals_.push_back(std::move(rs.signal));
      }
      for (std::size_t s = 0; s < m.signals_.size(); ++s)
        m.signal_index_.emplace_back(m.signals_[s].name, s);
      std::stable_sort(m.signal_index_.begin(), m.signal_index_.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      for (std::size_t k = 1; k < m.signal_index_.size(); ++k) {
        if (m.signal_index_[k].first == m.signal_index_[k - 1].first) {
          diag_.warning(DbcDiagnosticCode::kDuplicate, signal_locations[m.signal_index_[k].second],
                        "signal '" + m.signal_index_[k].first + "' is defined twice in message '" + m.name_ +
                            "'; references name the first");
        }
      }
      m.signal_index_.erase(std::unique(m.signal_index_.begin(), m.signal_index_.end(),
                                        [](const auto& a, const auto& b) { return a.first == b.first; }),
                            m.signal_index_.end());
      // The pseudo message keeps its id for CM_/BA_/VAL_ references but is no frame: it stays out of
      // the public id index.
      const auto [it, inserted] = first_message_by_id_.emplace(m.dbc_id_, index);
      if (!inserted) {
        diag_.warning(DbcDiagnosticCode::kDuplicate, rm.location,
                      "message id " + hex_id(m.dbc_id_) + " of '" + m.name_ + "' is already used by '" +
                          db_.messages_[it->second].name_ + "'; lookups by id find the first");
      } else if (!m.is_independent_signals()) {
        db_.id_index_.emplace_back(m.dbc_id_, index);
      }
      const auto [name_it, name_inserted] = first_by_name.emplace(m.name_, index);
      if (!name_inserted) {
        diag_.warning(DbcDiagnosticCode::kDuplicate, rm.location,
                      "message name '" + m.name_ + "' is already used; lookups by name find the first");
      } else {
        db_.name_index_.emplace_back(m.name_, index);
      }
      mux_values_.push_back(std::move(mux_values));
      locations_.messages.push_back(rm.location);
      locations_.signals.push_back(std::move(signal_locations));
      locations_.receivers.push_back(std::move(receiver_locations));
      locations_.transmitters.push_back(rm.transmitter_location);
      locations_.extra_transmitters.emplace_back();
      db_.messages_.push_back(std::move(m));
    }
    std::sort(db_.id_index_.begin(), db_.id_index_.end());
    std::sort(db_.name_index_.begin(), db_.name_index_.end());
  }

  void build_env_vars() {
    for (RawEnvVar& e : syntax_.env_vars) {
      if (env_var_index(e.env_var.name)) {
        diag_.warning(DbcDiagnosticCode::kDuplicate, e.location,
                      "second EV_ '" + e.env_var.name + "' ignored");
        continue;
      }
      db_.env_vars_.push_back(std::move(e.env_var));
      locations_.env_vars.push_back(e.location);
    }
    for (const RawEnvVarData& d : syntax_.env_var_data) {
      const std::optional<std::size_t> e = env_var_index(d.name);
      if (!e) {
        unknown(d.location, "ENVVAR_DATA_", "unknown environment variable '" + d.name + "'");
        continue;
      }
      EnvironmentVariable& ev = db_.env_vars_[*e];
      if (ev.data_size) {
        diag_.warning(DbcDiagnosticCode::kDuplicate, d.location,
                      "second ENVVAR_DATA_ for '" + d.name + "' replaces the first");
      }
      ev.data_size = d.size;
    }
  }

  void apply_signal_value_types() {
    for (const RawSignalValueType& v : syntax_.signal_value_types) {
      const auto ms = require_signal(v.message_id, v.signal, v.location, "SIG_VALTYPE_");
      if (!ms) continue;
      Signal& s = signal_at(*ms);
      constexpr std::array<SignalValueType, 3> kTypes{SignalValueType::kInteger, SignalValueType::kFloat32,
                                                      SignalValueType::kFloat64};
      s.value_type = kTypes[v.type];
      const std::uint32_t needed = v.type == 1 ? 32U : 64U;
      if (v.type != 0 && s.length != needed) {
        diag_.error(DbcDiagnosticCode::kInvalidValue, v.type_location,
                    "SIG_VALTYPE_ " + std::to_string(v.type) + " (float" + std::to_string(needed) +
                        ") needs a " + std::to_string(needed) + "-bit signal, but '" + s.name + "' has " +
                        std::to_string(s.length) + " bits");
      }
    }
  }

  void apply_multiplexing() {
    for (RawMuxValues& v : syntax_.mux_values) {
      const auto ms = require_signal(v.message_id, v.signal, v.location, "SG_MUL_VAL_");
      if (!ms) continue;
      Message& m = db_.messages_[ms->first];
      const std::optional<std::size_t> sw = m.signal_index(v.switch_name);
      if (!sw) {
        unknown(v.location, "SG_MUL_VAL_",
                "unknown switch signal '" + v.switch_name + "' of message '" + m.name_ + "'");
        continue;
      }
      Signal& s = m.signals_[ms->second];
      if (*sw == ms->second || !m.signals_[*sw].is_multiplexer) {
        diag_.error(DbcDiagnosticCode::kInvalidMultiplexing, v.location,
                    "SG_MUL_VAL_ switch '" + v.switch_name + "' of '" + s.name +
                        "' is not another signal marked as multiplexer (M or mNM)");
        continue;
      }
      if (s.multiplexed_by) {
        diag_.warning(DbcDiagnosticCode::kDuplicate, v.location,
                      "second SG_MUL_VAL_ for '" + s.name + "' ignored");
        continue;
      }
      bool ranges_ok = true;
      for (const MuxValueRange& r : v.ranges) {
        if (r.first > r.last) {
          diag_.error(DbcDiagnosticCode::kInvalidMultiplexing, v.location,
                      "SG_MUL_VAL_ range " + std::to_string(r.first) + "-" + std::to_string(r.last) +
                          " of '" + s.name + "' is empty (first above last)");
          ranges_ok = false;
        }
      }
      if (!ranges_ok) continue;
      std::sort(v.ranges.begin(), v.ranges.end(), [](const MuxValueRange& a, const MuxValueRange& b) {
        return std::pair(a.first, a.last) < std::pair(b.first, b.last);
      });
      s.multiplexed_by = MuxCondition{v.switch_name, *sw, std::move(v.ranges)};
    }
    // Plain "mN" signals: the implicit switch is the only "M" that has neither an N nor an SG_MUL_VAL_
    // (the same rule as implicit_mux_switch() on the resolved model, which the writer relies on).
    for (std::size_t mi = 0; mi < db_.messages_.size(); ++mi) {
      Message& m = db_.messages_[mi];
      const std::vector<std::optional<std::uint64_t>>& values = mux_values_[mi];
      std::optional<std::size_t> sw;
      std::size_t switches = 0;
      for (std::size_t si = 0; si < m.signals_.size(); ++si) {
        if (m.signals_[si].is_multiplexer && !m.signals_[si].multiplexed_by && !values[si]) {
          sw = si;
          ++switches;
        }
      }
      for (std::size_t si = 0; si < m.signals_.size(); ++si) {
        Signal& s = m.signals_[si];
        if (!values[si] || s.multiplexed_by) continue;
        if (switches != 1) {
          diag_.error(DbcDiagnosticCode::kInvalidMultiplexing, locations_.signals[mi][si],
                      "signal '" + s.name + "' is multiplexed (m" + std::to_string(*values[si]) +
                          ") but message '" + m.name_ + "' has " + (switches == 0 ? "no" : "more than one") +
                          " plain 'M' switch and no SG_MUL_VAL_ names its switch");
          continue;
        }
        s.multiplexed_by = MuxCondition{m.signals_[*sw].name, *sw, {MuxValueRange{*values[si], *values[si]}}};
      }
    }
    for (std::size_t mi = 0; mi < db_.messages_.size(); ++mi) {
      const std::vector<Signal>& signals = db_.messages_[mi].signals_;
      for (std::size_t si = 0; si < signals.size(); ++si) {
        std::size_t at = si;
        std::size_t steps = 0;
        while (signals[at].multiplexed_by && steps <= signals.size()) {
          at = signals[at].multiplexed_by->switch_index;
          ++steps;
          if (at == si) break;
        }
        if (at == si && steps > 0) {
          diag_.error(DbcDiagnosticCode::kInvalidMultiplexing, locations_.signals[mi][si],
                      "the multiplexer switches of '" + signals[si].name + "' form a cycle");
        }
      }
    }
  }

  void apply_value_descriptions() {
    for (RawValueDescriptions& v : syntax_.value_descriptions) {
      std::vector<ValueDescription>* target = nullptr;
      std::string what;
      if (v.env_var) {
        const std::optional<std::size_t> e = env_var_index(v.name);
        if (!e) {
          unknown(v.location, "VAL_", "unknown environment variable '" + v.name + "'");
          continue;
        }
        target = &db_.env_vars_[*e].value_descriptions;
        what = "environment variable '" + v.name + "'";
      } else {
        const auto ms = require_signal(v.message_id, v.name, v.location, "VAL_");
        if (!ms) continue;
        target = &signal_at(*ms).value_descriptions;
        what = "signal '" + v.name + "'";
      }
      if (!target->empty()) {
        diag_.warning(DbcDiagnosticCode::kDuplicate, v.location,
                      "second VAL_ for " + what + " replaces the first");
      }
      *target = std::move(v.values);
    }
  }

  void set_comment(std::string& target, std::string text, DbcLocation at, const std::string& what) {
    if (!target.empty()) {
      diag_.warning(DbcDiagnosticCode::kDuplicate, at, "second comment for " + what + " replaces the first");
    }
    target = std::move(text);
  }

  void apply_comments() {
    for (RawComment& c : syntax_.comments) {
      const RawObjectRef& o = c.object;
      switch (o.kind) {
        case RawObjectKind::kNetwork:
          db_.comments_.push_back(std::move(c.text));
          break;
        case RawObjectKind::kNode:
          if (const auto n = node_index(o.name)) {
            set_comment(db_.nodes_[*n].comment, std::move(c.text), c.location, "node '" + o.name + "'");
          } else {
            unknown(c.location, "CM_", "unknown node '" + o.name + "'");
          }
          break;
        case RawObjectKind::kMessage:
          if (const auto m = require_message(o.message_id, c.location, "CM_")) {
            set_comment(db_.messages_[*m].comment_, std::move(c.text), c.location,
                        "message '" + db_.messages_[*m].name_ + "'");
          }
          break;
        case RawObjectKind::kSignal:
          if (const auto ms = require_signal(o.message_id, o.name, c.location, "CM_")) {
            set_comment(signal_at(*ms).comment, std::move(c.text), c.location, "signal '" + o.name + "'");
          }
          break;
        case RawObjectKind::kEnvVar:
          if (const auto e = env_var_index(o.name)) {
            set_comment(db_.env_vars_[*e].comment, std::move(c.text), c.location,
                        "environment variable '" + o.name + "'");
          } else {
            unknown(c.location, "CM_", "unknown environment variable '" + o.name + "'");
          }
          break;
      }
    }
  }

  void apply_transmitters() {
    for (RawTransmitters& t : syntax_.transmitters) {
      const auto m = require_message(t.message_id, t.location, "BO_TX_BU_");
      if (!m) continue;
      std::vector<std::string>& nodes = db_.messages_[*m].extra_transmitters_;
      nodes.insert(nodes.end(), std::make_move_iterator(t.nodes.begin()),
                   std::make_move_iterator(t.nodes.end()));
      std::vector<DbcLocation>& at = locations_.extra_transmitters[*m];
      at.insert(at.end(), t.node_locations.begin(), t.node_locations.end());
    }
  }

  void apply_signal_groups() {
    for (RawSignalGroup& g : syntax_.signal_groups) {
      const auto m = require_message(g.message_id, g.location, "SIG_GROUP_");
      if (!m) continue;
      Message& msg = db_.messages_[*m];
      std::vector<std::string> known;
      for (std::string& name : g.group.signal_names) {
        if (msg.signal_index(name)) {
          known.push_back(std::move(name));
        } else {
          diag_.warning(DbcDiagnosticCode::kUnknownReference, g.location,
                        "SIG_GROUP_ '" + g.group.name + "' names unknown signal '" + name + "' of message '" +
                            msg.name_ + "'; dropped from the group");
        }
      }
      g.group.signal_names = std::move(known);
      msg.signal_groups_.push_back(std::move(g.group));
    }
  }

  // ---- attributes ---------------------------------------------------------------------------------
  // The value of `raw` under definition `def`, or an error (nullopt).
  std::optional<AttributeValue> convert(const AttributeDefinition& def, const RawAttributeValue& raw) {
    const auto type_error = [&](std::string_view expected) {
      diag_.error(DbcDiagnosticCode::kAttributeType, raw.location,
                  "attribute '" + def.name + "': expected " + std::string(expected) + ", found " +
                      (raw.is_string ? "string \"" + raw.text + "\"" : "'" + raw.text + "'"));
      return std::nullopt;
    };
    // Values beyond int64 are clamped like the definition's bounds (dbc_parser.cpp), with a warning.
    const auto parse_int = [&](std::int64_t& out) {
      const std::optional<DbcInteger> v = parse_dbc_integer(raw.text);
      if (!v) return false;
      if (v->clamped) {
        diag_.warning(DbcDiagnosticCode::kAttributeRange, raw.location,
                      "attribute '" + def.name + "' value " + raw.text + " is beyond 64 bits; clamped to " +
                          std::to_string(v->value));
      }
      out = v->value;
      return true;
    };
    switch (def.value_type) {
      case AttributeValueType::kInt:
      case AttributeValueType::kHex: {
        std::int64_t v = 0;
        if (raw.is_string || !parse_int(v)) return type_error("an integer");
        if ((def.int_min != 0 || def.int_max != 0) && (v < def.int_min || v > def.int_max)) {
          diag_.warning(DbcDiagnosticCode::kAttributeRange, raw.location,
                        "attribute '" + def.name + "' value " + raw.text + " is outside [" +
                            std::to_string(def.int_min) + ", " + std::to_string(def.int_max) + "]");
        }
        return AttributeValue{v};
      }
      case AttributeValueType::kFloat: {
        if (raw.is_string) return type_error("a number");
        const std::optional<DbcDouble> parsed = parse_dbc_double(raw.text);
        if (!parsed) return type_error("a finite number");
        const double v = parsed->value;
        if ((def.float_min != 0.0 || def.float_max != 0.0) && (v < def.float_min || v > def.float_max)) {
          diag_.warning(DbcDiagnosticCode::kAttributeRange, raw.location,
                        "attribute '" + def.name + "' value " + raw.text + " is outside [" +
                            format_dbc_number(def.float_min) + ", " + format_dbc_number(def.float_max) + "]");
        }
        return AttributeValue{v};
      }
      case AttributeValueType::kString:
        if (!raw.is_string) return type_error("a string");
        return AttributeValue{raw.text};
      case AttributeValueType::kEnum: {
        std::int64_t index = 0;
        if (raw.is_string) {
          const auto it = std::find(def.enum_labels.begin(), def.enum_labels.end(), raw.text);
          if (it == def.enum_labels.end()) return type_error("one of the ENUM labels");
          index = it - def.enum_labels.begin();
        } else if (!parse_int(index)) {
          return type_error("an ENUM index or label");
        } else if (index < 0 || static_cast<std::size_t>(index) >= def.enum_labels.size()) {
          diag_.warning(DbcDiagnosticCode::kAttributeRange, raw.location,
                        "attribute '" + def.name + "' ENUM index " + raw.text + " has no label (" +
                            std::to_string(def.enum_labels.size()) + " labels)");
        }
        return AttributeValue{index};
      }
    }
    return std::nullopt;
  }

  void build_definitions() {
    for (RawAttributeDefinition& r : syntax_.attribute_definitions) {
      const AttributeDefinition& d = r.definition;
      if (db_.find_attribute_definition(d.name, d.object_type) != nullptr) {
        diag_.warning(DbcDiagnosticCode::kDuplicate, r.location,
                      "attribute '" + d.name + "' for " + std::string(object_type_keyword(d.object_type)) +
                          " is defined twice; the second definition is ignored");
        continue;
      }
      db_.attribute_definitions_.push_back(std::move(r.definition));
    }
    for (const RawAttributeDefault& r : syntax_.attribute_defaults) {
      bool found = false;
      for (AttributeDefinition& d : db_.attribute_definitions_) {
        if (d.name != r.name || is_relation(d.object_type) != r.relation) continue;
        found = true;
        // An empty ENUM default is what several generators write for "no default".
        if (d.value_type == AttributeValueType::kEnum && r.value.is_string && r.value.text.empty() &&
            std::find(d.enum_labels.begin(), d.enum_labels.end(), "") == d.enum_labels.end()) {
          diag_.warning(
              DbcDiagnosticCode::kAttributeRange, r.value.location,
              "empty default for ENUM attribute '" + d.name + "' is not a label; no default applied");
          continue;
        }
        std::optional<AttributeValue> v = convert(d, r.value);
        if (!v) continue;
        if (d.default_value) {
          diag_.warning(DbcDiagnosticCode::kDuplicate, r.location,
                        "second default for attribute '" + d.name + "' replaces the first");
        }
        d.default_value = std::move(v);
      }
      if (!found) {
        unknown(r.location, r.relation ? "BA_DEF_DEF_REL_" : "BA_DEF_DEF_",
                "undefined attribute '" + r.name + "'");
      }
    }
  }

  // The object `ref` names as an ObjectKey, or a warning.
  std::optional<ObjectKey> object_key(const RawObjectRef& ref, DbcLocation at) {
    const AttributeObjectType type = object_type_of(ref.kind);
    switch (ref.kind) {
      case RawObjectKind::kNetwork:
        return ObjectKey{type, 0, 0};
      case RawObjectKind::kNode:
        if (const auto n = node_index(ref.name)) return ObjectKey{type, *n, 0};
        unknown(at, "BA_", "unknown node '" + ref.name + "'");
        return std::nullopt;
      case RawObjectKind::kMessage:
        if (const auto m = require_message(ref.message_id, at, "BA_")) return ObjectKey{type, *m, 0};
        return std::nullopt;
      case RawObjectKind::kSignal:
        if (const auto ms = require_signal(ref.message_id, ref.name, at, "BA_")) {
          return ObjectKey{type, ms->first, ms->second};
        }
        return std::nullopt;
      case RawObjectKind::kEnvVar:
        if (const auto e = env_var_index(ref.name)) return ObjectKey{type, *e, 0};
        unknown(at, "BA_", "unknown environment variable '" + ref.name + "'");
        return std::nullopt;
    }
    return std::nullopt;
  }

  // One attribute list: for each definition of `type`, in definition order, the explicit value or else
  // the default.
  std::vector<Attribute> attributes_for(AttributeObjectType type, std::size_t first, std::size_t second,
                                        std::map<std::pair<ObjectKey, std::size_t>, AttributeValue>& values) {
    std::vector<Attribute> out;
    for (std::size_t d = 0; d < db_.attribute_definitions_.size(); ++d) {
      const AttributeDefinition& def = db_.attribute_definitions_[d];
      if (def.object_type != type) continue;
      const auto it = values.find({ObjectKey{type, first, second}, d});
      if (it != values.end()) {
        out.push_back(Attribute{def.name, std::move(it->second), false});
      } else if (def.default_value) {
        out.push_back(Attribute{def.name, *def.default_value, true});
      }
    }
    return out;
  }

  void build_attributes() {
    build_definitions();
    std::map<std::pair<ObjectKey, std::size_t>, AttributeValue> values;  // explicit BA_ values
    for (const RawAttributeAssignment& r : syntax_.attribute_assignments) {
      const AttributeObjectType type = object_type_of(r.object.kind);
      const AttributeDefinition* def = db_.find_attribute_definition(r.name, type);
      if (def == nullptr) {
        unknown(r.location, "BA_",
                "attribute '" + r.name + "' not defined for " + std::string(object_type_keyword(type)));
        continue;
      }
      const std::optional<ObjectKey> key = object_key(r.object, r.location);
      if (!key) continue;
      std::optional<AttributeValue> v = convert(*def, r.value);
      if (!v) continue;
      const std::size_t d = static_cast<std::size_t>(def - db_.attribute_definitions_.data());
      const auto [it, inserted] = values.insert_or_assign({*key, d}, std::move(*v));
      if (!inserted) {
        diag_.warning(DbcDiagnosticCode::kDuplicate, r.location,
                      "second BA_ \"" + r.name + "\" for the same object replaces the first");
      }
    }
    db_.attributes_ = attributes_for(AttributeObjectType::kNetwork, 0, 0, values);
    for (std::size_t n = 0; n < db_.nodes_.size(); ++n) {
      db_.nodes_[n].attributes = attributes_for(AttributeObjectType::kNode, n, 0, values);
    }
    for (std::size_t m = 0; m < db_.messages_.size(); ++m) {
      Message& msg = db_.messages_[m];
      msg.attributes_ = attributes_for(AttributeObjectType::kMessage, m, 0, values);
      for (std::size_t s = 0; s < msg.signals_.size(); ++s) {
        msg.signals_[s].attributes = attributes_for(AttributeObjectType::kSignal, m, s, values);
      }
    }
    for (std::size_t e = 0; e < db_.env_vars_.size(); ++e) {
      db_.env_vars_[e].attributes = attributes_for(AttributeObjectType::kEnvVar, e, 0, values);
    }
    build_relation_attributes();
  }

  void build_relation_attributes() {
    for (RawRelationAssignment& r : syntax_.relation_assignments) {
      RelationAttribute& rel = r.relation;
      const AttributeDefinition* def = db_.find_attribute_definition(rel.name, rel.object_type);
      if (def == nullptr) {
        unknown(r.location, "BA_REL_",
                "attribute '" + rel.name + "' not defined for " +
                    std::string(object_type_keyword(rel.object_type)));
        continue;
      }
      if (!node_index(rel.node)) {
        unknown(r.location, "BA_REL_", "unknown node '" + rel.node + "'");
        continue;
      }
      if (rel.object_type == AttributeObjectType::kNodeMessage &&
          !require_message(rel.message_dbc_id, r.location, "BA_REL_")) {
        continue;
      }
      if (rel.object_type == AttributeObjectType::kNodeSignal &&
          !require_signal(rel.message_dbc_id, rel.signal, r.location, "BA_REL_")) {
        continue;
      }
      if (rel.object_type == AttributeObjectType::kNodeEnvVar && !env_var_index(rel.env_var)) {
        unknown(r.location, "BA_REL_", "unknown environment variable '" + rel.env_var + "'");
        continue;
      }
      std::optional<AttributeValue> v = convert(*def, r.value);
      if (!v) continue;
      rel.value = std::move(*v);
      const auto same_pair = [&](const RelationAttribute& o) {
        return o.name == rel.name && o.object_type == rel.object_type && o.node == rel.node &&
               o.message_dbc_id == rel.message_dbc_id && o.signal == rel.signal && o.env_var == rel.env_var;
      };
      const auto it =
          std::find_if(db_.relation_attributes_.begin(), db_.relation_attributes_.end(), same_pair);
      if (it != db_.relation_attributes_.end()) {
        diag_.warning(DbcDiagnosticCode::kDuplicate, r.location,
                      "second BA_REL_ \"" + rel.name + "\" for the same pair replaces the first");
        *it = std::move(rel);
      } else {
        db_.relation_attributes_.push_back(std::move(rel));
      }
    }
  }

  // VFrameFormat and CANFD_BRS, once attributes are applied.
  void resolve_frame_formats() {
    const AttributeDefinition* format_def =
        db_.find_attribute_definition("VFrameFormat", AttributeObjectType::kMessage);
    const AttributeDefinition* brs_def =
        db_.find_attribute_definition("CANFD_BRS", AttributeObjectType::kMessage);
    for (Message& m : db_.messages_) {
      const bool fd_length = m.length_ > 8U;
      m.frame_format_ = m.is_extended()
                            ? (fd_length ? FrameFormat::kExtendedCanFd : FrameFormat::kExtendedCan)
                            : (fd_length ? FrameFormat::kStandardCanFd : FrameFormat::kStandardCan);
      if (const Attribute* a = m.find_attribute("VFrameFormat")) {
        if (const auto* index = std::get_if<std::int64_t>(&a->value)) {
          if (const std::optional<FrameFormat> f = frame_format_from(*format_def, *index))
            m.frame_format_ = *f;
        }
      }
      if (const Attribute* a = m.find_attribute("CANFD_BRS")) {
        if (const auto* v = std::get_if<std::int64_t>(&a->value)) {
          const bool labelled = brs_def->value_type == AttributeValueType::kEnum && *v >= 0 &&
                                static_cast<std::size_t>(*v) < brs_def->enum_labels.size();
          m.brs_ = labelled ? brs_def->enum_labels[static_cast<std::size_t>(*v)] == "1" : *v != 0;
        }
      }
    }
  }

  static std::optional<FrameFormat> frame_format_from(const AttributeDefinition& def, std::int64_t index) {
    constexpr std::array<std::pair<std::string_view, FrameFormat>, 5> kLabels{{
        {"StandardCAN", FrameFormat::kStandardCan},
        {"ExtendedCAN", FrameFormat::kExtendedCan},
        {"J1939PG", FrameFormat::kJ1939Pg},
        {"StandardCAN_FD", FrameFormat::kStandardCanFd},
        {"ExtendedCAN_FD", FrameFormat::kExtendedCanFd},
    }};
    if (def.value_type == AttributeValueType::kEnum && index >= 0 &&
        static_cast<std::size_t>(index) < def.enum_labels.size()) {
      const std::string& label = def.enum_labels[static_cast<std::size_t>(index)];
      for (const auto& [name, format] : kLabels)
        if (label == name) return format;
    }
    for (const auto& [name, format] : kLabels)
      if (index == static_cast<std::int64_t>(format)) return format;
    return std::nullopt;
  }

  DbcSyntax syntax_;
  DbcDiagnostics& diag_;
  DbcLocations& locations_;
  Database db_;
  std::unordered_map<std::uint32_t, std::size_t> first_message_by_id_;
  std::vector<std::vector<std::optional<std::uint64_t>>> mux_values_;  // the N of "mN", per message, signal
};

std::optional<std::size_t> implicit_mux_switch(const std::vector<Signal>& signals) noexcept {
  std::optional<std::size_t> found;
  for (std::size_t i = 0; i < signals.size(); ++i) {
    if (!signals[i].is_multiplexer || signals[i].multiplexed_by) continue;
    if (found) return std::nullopt;
    found = i;
  }
  return found;
}

Database build_dbc_database(DbcSyntax&& syntax, DbcDiagnostics& diagnostics, DbcLocations& locations) {
  return DbcBuilder(std::move(syntax), diagnostics, locations).build();
}

}  // namespace detail
}  // namespace navgw::can
