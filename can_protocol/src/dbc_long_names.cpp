// CANdb++ long names: names are limited to 32 characters in BO_/SG_/BU_/EV_ lines, the real name is kept
// in the attributes SystemMessageLongSymbol, SystemSignalLongSymbol, SystemNodeLongSymbol and
// SystemEnvVarLongSymbol. The long names are applied to the syntax before the builder resolves anything,
// so that every later stage (and every user of the Database) sees one name per object, while the file's
// other statements, which refer to objects by their short names, still resolve wherever they stand.
#include <map>
#include <set>
#include <tuple>

#include "dbc_syntax.hpp"

namespace navgw::can::detail {
namespace {

constexpr std::size_t kCut = kDbcMaxShortNameLength - 5;  // the prefix kept before "_NNNN"

bool is_digit(char c) noexcept {
  return c >= '0' && c <= '9';
}

// Where each short name is renamed to its long name; signals by (BO_ id, short name).
struct LongNames {
  std::map<std::string, std::string, std::less<>> nodes;
  std::map<std::uint32_t, std::string> messages;
  std::map<std::pair<std::uint32_t, std::string>, std::string, std::less<>> signals;
  std::map<std::string, std::string, std::less<>> env_vars;

  void node(std::string& name) const { rename(nodes, name); }
  void env_var(std::string& name) const { rename(env_vars, name); }
  void signal(std::uint32_t message_id, std::string& name) const {
    const auto it = signals.find(std::pair{message_id, name});
    if (it != signals.end()) name = it->second;
  }
  void nodes_in(std::vector<std::string>& names) const {
    for (std::string& n : names)
      node(n);
  }

 private:
  static void rename(const std::map<std::string, std::string, std::less<>>& map, std::string& name) {
    const auto it = map.find(name);
    if (it != map.end()) name = it->second;
  }
};

// The name the object has in its BO_/SG_/BU_/EV_ line (messages are referred to by id); empty for an
// unknown message.
std::string name_in_file(const DbcSyntax& syntax, const RawObjectRef& ref) {
  if (ref.kind != RawObjectKind::kMessage) return ref.name;
  for (const RawMessage& m : syntax.messages)
    if (m.dbc_id == ref.message_id) return m.name;
  return {};
}

// Reads the long-name BA_ lines into `names`, warning where the short name is not CANdb++'s truncation of
// the long name or where two objects get the same long name.
LongNames collect(const DbcSyntax& syntax, DbcDiagnostics& diagnostics) {
  LongNames names;
  // (kind, message id for signals, long name) -> first short name, to find collisions.
  std::map<std::tuple<RawObjectKind, std::uint32_t, std::string>, std::string> seen;
  for (const RawAttributeAssignment& a : syntax.attribute_assignments) {
    const RawObjectKind kind = a.object.kind;
    if (!a.value.is_string || a.value.text.empty() || a.name != dbc_long_name_attribute(kind)) continue;
    const std::string& long_name = a.value.text;
    const std::string short_name = name_in_file(syntax, a.object);
    if (!short_name.empty() && !is_dbc_short_name_of(short_name, long_name)) {
      diagnostics.warning(DbcDiagnosticCode::kLongName, a.value.location,
                          "short name '" + short_name + "' is not how CANdb++ truncates the long name '" +
                              long_name + "' ('" + long_name.substr(0, kDbcMaxShortNameLength) + "' or '" +
                              long_name.substr(0, kCut) + "_NNNN')");
    }
    const std::uint32_t scope = kind == RawObjectKind::kSignal ? a.object.message_id : 0U;
    const auto [it, inserted] = seen.try_emplace({kind, scope, long_name}, short_name);
    if (!inserted && it->second != short_name) {
      diagnostics.warning(DbcDiagnosticCode::kLongName, a.value.location,
                          "long name '" + long_name + "' of '" + short_name + "' is also the long name of '" +
                              it->second + "'");
    }
    switch (kind) {
      case RawObjectKind::kNode:
        names.nodes.insert_or_assign(a.object.name, long_name);
        break;
      case RawObjectKind::kMessage:
        names.messages.insert_or_assign(a.object.message_id, long_name);
        break;
      case RawObjectKind::kSignal:
        names.signals.insert_or_assign(std::pair{a.object.message_id, a.object.name}, long_name);
        break;
      case RawObjectKind::kEnvVar:
        names.env_vars.insert_or_assign(a.object.name, long_name);
        break;
      case RawObjectKind::kNetwork:
        break;
    }
  }
  return names;
}

void rename_ref(const LongNames& names, RawObjectRef& ref) {
  switch (ref.kind) {
    case RawObjectKind::kNode:
      names.node(ref.name);
      break;
    case RawObjectKind::kSignal:
      names.signal(ref.message_id, ref.name);
      break;
    case RawObjectKind::kEnvVar:
      names.env_var(ref.name);
      break;
    case RawObjectKind::kNetwork:
    case RawObjectKind::kMessage:  // referred to by id
      break;
  }
}

}  // namespace

std::string_view dbc_long_name_attribute(RawObjectKind kind) noexcept {
  switch (kind) {
    case RawObjectKind::kNode:
      return "SystemNodeLongSymbol";
    case RawObjectKind::kMessage:
      return "SystemMessageLongSymbol";
    case RawObjectKind::kSignal:
      return "SystemSignalLongSymbol";
    case RawObjectKind::kEnvVar:
      return "SystemEnvVarLongSymbol";
    case RawObjectKind::kNetwork:
      break;
  }
  return {};
}

bool is_dbc_short_name_of(std::string_view short_name, std::string_view long_name) noexcept {
  if (short_name == long_name.substr(0, kDbcMaxShortNameLength)) return true;
  return long_name.size() > kDbcMaxShortNameLength && short_name.size() == kDbcMaxShortNameLength &&
         short_name.substr(0, kCut) == long_name.substr(0, kCut) && short_name[kCut] == '_' &&
         is_digit(short_name[kCut + 1]) && is_digit(short_name[kCut + 2]) && is_digit(short_name[kCut + 3]) &&
         is_digit(short_name[kCut + 4]);
}

std::string DbcShortNames::shorten(const std::string& long_name) {
  if (long_name.size() <= kDbcMaxShortNameLength) {
    used_.insert(long_name);
    return long_name;
  }
  std::string short_name = long_name.substr(0, kDbcMaxShortNameLength);
  if (used_.insert(short_name).second) return short_name;
  // CANdb++ numbers the collisions per 27-character prefix: <prefix>_0000, <prefix>_0001, ...
  const std::string cut = long_name.substr(0, kCut);
  do {
    const unsigned index = next_index_[cut]++;
    std::string digits = std::to_string(index);
    short_name = cut + "_" + std::string(4U - std::min<std::size_t>(4U, digits.size()), '0') + digits;
  } while (!used_.insert(short_name).second);
  return short_name;
}

void apply_dbc_long_names(DbcSyntax& syntax, DbcDiagnostics& diagnostics) {
  const LongNames names = collect(syntax, diagnostics);
  if (names.nodes.empty() && names.messages.empty() && names.signals.empty() && names.env_vars.empty())
    return;
  for (RawNode& n : syntax.nodes)
    names.node(n.name);
  for (RawMessage& m : syntax.messages) {
    if (const auto it = names.messages.find(m.dbc_id); it != names.messages.end()) m.name = it->second;
    names.node(m.transmitter);
    for (RawSignal& s : m.signals) {
      names.signal(m.dbc_id, s.signal.name);
      names.nodes_in(s.signal.receivers);
    }
  }
  for (RawEnvVar& e : syntax.env_vars) {
    names.env_var(e.env_var.name);
    names.nodes_in(e.env_var.access_nodes);
  }
  for (RawEnvVarData& d : syntax.env_var_data)
    names.env_var(d.name);
  for (RawComment& c : syntax.comments)
    rename_ref(names, c.object);
  for (RawAttributeAssignment& a : syntax.attribute_assignments)
    rename_ref(names, a.object);
  for (RawValueDescriptions& v : syntax.value_descriptions) {
    if (v.env_var)
      names.env_var(v.name);
    else
      names.signal(v.message_id, v.name);
  }
  for (RawRelationAssignment& r : syntax.relation_assignments) {
    names.node(r.relation.node);
    names.signal(r.relation.message_dbc_id, r.relation.signal);
    names.env_var(r.relation.env_var);
  }
  for (RawSignalGroup& g : syntax.signal_groups)
    for (std::string& s : g.group.signal_names)
      names.signal(g.message_id, s);
  for (RawSignalValueType& t : syntax.signal_value_types)
    names.signal(t.message_id, t.signal);
  for (RawMuxValues& m : syntax.mux_values) {
    names.signal(m.message_id, m.signal);
    names.signal(m.message_id, m.switch_name);
  }
  for (RawTransmitters& t : syntax.transmitters)
    names.nodes_in(t.nodes);
}

}  // namespace navgw::can::detail
