#include "navgw/can/dbc.hpp"

#include <algorithm>
#include <cmath>

namespace navgw::can {
namespace {

// Binary search in a (key, index) vector sorted by key; the first entry with `key`.
template <typename Key, typename Probe>
std::optional<std::size_t> find_in_index(const std::vector<std::pair<Key, std::size_t>>& index,
                                         const Probe& key) noexcept {
  const auto it = std::lower_bound(index.begin(), index.end(), key,
                                   [](const auto& entry, const Probe& k) { return entry.first < k; });
  if (it == index.end() || it->first != key) return std::nullopt;
  return it->second;
}

template <typename T>
const T* find_by_name(const std::vector<T>& items, std::string_view name) noexcept {
  const auto it = std::find_if(items.begin(), items.end(), [&](const T& item) { return item.name == name; });
  return it == items.end() ? nullptr : &*it;
}

}  // namespace

const Attribute* find_attribute(const std::vector<Attribute>& attributes, std::string_view name) noexcept {
  return find_by_name(attributes, name);
}

bool MuxCondition::matches(std::uint64_t switch_raw) const noexcept {
  return std::any_of(ranges.begin(), ranges.end(),
                     [switch_raw](const MuxValueRange& r) { return r.contains(switch_raw); });
}

std::uint32_t Signal::lsb_bit() const noexcept {
  if (byte_order == ByteOrder::kLittleEndian) return start_bit;
  return linear_to_sawtooth(sawtooth_to_linear(start_bit) + length - 1U);
}

std::uint32_t Signal::msb_bit() const noexcept {
  if (byte_order == ByteOrder::kLittleEndian) return start_bit + length - 1U;
  return start_bit;
}

std::uint32_t Signal::first_byte() const noexcept {
  return start_bit / 8U;
}

std::uint32_t Signal::last_byte() const noexcept {
  if (byte_order == ByteOrder::kLittleEndian) return (start_bit + length - 1U) / 8U;
  return (sawtooth_to_linear(start_bit) + length - 1U) / 8U;
}

bool Signal::occupies_bit(std::uint32_t bit) const noexcept {
  if (byte_order == ByteOrder::kLittleEndian) return bit >= start_bit && bit - start_bit < length;
  const std::uint32_t first = sawtooth_to_linear(start_bit);
  const std::uint32_t linear = sawtooth_to_linear(bit);
  return linear >= first && linear - first < length;
}

std::optional<double> Signal::start_value_raw() const noexcept {
  const Attribute* a = find_attribute("GenSigStartValue");
  if (a == nullptr) return std::nullopt;
  if (const auto* i = std::get_if<std::int64_t>(&a->value)) return static_cast<double>(*i);
  if (const auto* d = std::get_if<double>(&a->value)) return *d;
  return std::nullopt;
}

const std::string* Signal::label_for(std::int64_t raw) const noexcept {
  const auto it = std::find_if(value_descriptions.begin(), value_descriptions.end(),
                               [raw](const ValueDescription& v) { return v.value == raw; });
  return it == value_descriptions.end() ? nullptr : &it->label;
}

const Signal* Message::find_signal(std::string_view signal_name) const noexcept {
  const std::optional<std::size_t> i = signal_index(signal_name);
  return i ? &signals_[*i] : nullptr;
}

std::optional<std::size_t> Message::signal_index(std::string_view signal_name) const noexcept {
  return find_in_index(signal_index_, signal_name);
}

bool Message::is_multiplexed() const noexcept {
  return std::any_of(signals_.begin(), signals_.end(), [](const Signal& s) { return s.is_multiplexer; });
}

std::optional<std::int64_t> Message::cycle_time_ms() const noexcept {
  const Attribute* a = find_attribute("GenMsgCycleTime");
  if (a == nullptr) return std::nullopt;
  if (const auto* i = std::get_if<std::int64_t>(&a->value)) return *i;
  if (const auto* d = std::get_if<double>(&a->value)) return std::llround(*d);
  return std::nullopt;
}

const Node* Database::find_node(std::string_view name) const noexcept {
  return find_by_name(nodes_, name);
}

const ValueTable* Database::find_value_table(std::string_view name) const noexcept {
  return find_by_name(value_tables_, name);
}

const Message* Database::find_message(std::uint32_t id, bool extended) const noexcept {
  if (extended ? id > 0x1FFFFFFFU : id > 0x7FFU) return nullptr;
  return find_message_by_dbc_id(extended ? (id | kDbcExtendedIdFlag) : id);
}

const Message* Database::find_message_by_dbc_id(std::uint32_t dbc_id) const noexcept {
  const std::optional<std::size_t> i = find_in_index(id_index_, dbc_id);
  return i ? &messages_[*i] : nullptr;
}

const Message* Database::find_message(std::string_view name) const noexcept {
  const std::optional<std::size_t> i = find_in_index(name_index_, name);
  return i ? &messages_[*i] : nullptr;
}

const EnvironmentVariable* Database::find_env_var(std::string_view name) const noexcept {
  return find_by_name(env_vars_, name);
}

const AttributeDefinition* Database::find_attribute_definition(std::string_view name,
                                                               AttributeObjectType type) const noexcept {
  const auto it =
      std::find_if(attribute_definitions_.begin(), attribute_definitions_.end(),
                   [&](const AttributeDefinition& d) { return d.name == name && d.object_type == type; });
  return it == attribute_definitions_.end() ? nullptr : &*it;
}

const AttributeValue* Database::relation_attribute(std::string_view name, AttributeObjectType type,
                                                   std::string_view node, std::uint32_t message_dbc_id,
                                                   std::string_view signal,
                                                   std::string_view env_var) const noexcept {
  const bool has_message =
      type == AttributeObjectType::kNodeMessage || type == AttributeObjectType::kNodeSignal;
  const auto it =
      std::find_if(relation_attributes_.begin(), relation_attributes_.end(), [&](const RelationAttribute& r) {
        return r.name == name && r.object_type == type && r.node == node &&
               (!has_message || r.message_dbc_id == message_dbc_id) &&
               (type != AttributeObjectType::kNodeSignal || r.signal == signal) &&
               (type != AttributeObjectType::kNodeEnvVar || r.env_var == env_var);
      });
  if (it != relation_attributes_.end()) return &it->value;
  const AttributeDefinition* def = find_attribute_definition(name, type);
  return def != nullptr && def->default_value ? &*def->default_value : nullptr;
}

}  // namespace navgw::can
