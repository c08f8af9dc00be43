#include "navgw/can/codec.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace navgw::can {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// cantools' encode tolerance: a value may exceed [minimum, maximum] by a millionth of a raw step.
constexpr double kRangeToleranceSteps = 1e-6;

BitOrder bit_order(ByteOrder order) noexcept {
  return order == ByteOrder::kLittleEndian ? BitOrder::kIntel : BitOrder::kMotorola;
}

// The raw value as an int64 if it is one (for label lookups); raw values are already integral.
std::optional<std::int64_t> as_int64(double raw_value) noexcept {
  constexpr double kTwo63 = 9223372036854775808.0;
  if (!(raw_value >= -kTwo63 && raw_value < kTwo63)) return std::nullopt;
  return static_cast<std::int64_t>(raw_value);
}

// Largest double below 2^n, the top of a raw range that must convert back to an n-bit integer exactly.
double below_power_of_two(int n) noexcept {
  return std::nextafter(std::ldexp(1.0, n), 0.0);
}

}  // namespace

std::string_view describe(EncodeIssueKind kind) noexcept {
  switch (kind) {
    case EncodeIssueKind::kSaturated:
      return "value saturated to the signal's range";
    case EncodeIssueKind::kOutOfRange:
      return "value outside the signal's range or bit field";
    case EncodeIssueKind::kNotFinite:
      return "value is not a finite number";
    case EncodeIssueKind::kInactive:
      return "signal is not selected by its multiplexer switch";
    case EncodeIssueKind::kSwitchConflict:
      return "no multiplexer switch value selects all signals given";
    case EncodeIssueKind::kWrongValueCount:
      return "expected one value slot per signal of the message";
  }
  return "unknown encode issue";
}

// ---------------------------------------------------------------------------------------------------------
// Preparation

MessageCodec::MessageCodec(const Message& message, bool j1939)
    : message_(&message), fd_(message.is_fd() || message.length() > kClassicMaxLen), j1939_(j1939) {
  const std::vector<Signal>& signals = message.signals();
  const std::size_t n = signals.size();

  // Decode order: by multiplexing depth, so that every switch is decoded before the signals it selects.
  std::vector<std::size_t> depth(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t d = 0;
    for (const Signal* s = &signals[i]; s->multiplexed_by; s = &signals[s->multiplexed_by->switch_index]) {
      if (s->multiplexed_by->switch_index >= n || ++d > n) {
        throw std::invalid_argument("message " + message.name() + ": unresolvable multiplexer of signal " +
                                    signals[i].name);
      }
    }
    depth[i] = d;
  }
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i)
    order[i] = static_cast<std::uint32_t>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return depth[a] < depth[b]; });

  position_.resize(n);
  order_.reserve(n);
  for (std::uint32_t i : order) {
    const Signal& sig = signals[i];
    const BitLayout layout{sig.start_bit, sig.length, bit_order(sig.byte_order), sig.is_signed};
    const std::optional<PreparedBits> bits = PreparedBits::prepare(layout);
    if (!bits) {
      throw std::invalid_argument("message " + message.name() + ": signal " + sig.name +
                                  " does not fit a 64-byte frame");
    }
    Prepared p{*bits};
    p.index = i;
    p.factor = sig.factor;
    p.offset = sig.offset;
    p.minimum = sig.minimum;
    p.maximum = sig.maximum;
    p.has_range = !(sig.minimum == 0.0 && sig.maximum == 0.0);
    p.range_tolerance = std::abs(sig.factor) * kRangeToleranceSteps;
    switch (sig.value_type) {
      case SignalValueType::kInteger:
        p.kind = sig.is_signed ? Kind::kSigned : Kind::kUnsigned;
        break;
      case SignalValueType::kFloat32:
        p.kind = Kind::kFloat32;
        break;
      case SignalValueType::kFloat64:
        p.kind = Kind::kFloat64;
        break;
    }
    const int len = static_cast<int>(sig.length);
    if (p.kind == Kind::kUnsigned) {
      p.field_lo = 0.0;
      p.field_hi = len == 64 ? below_power_of_two(64) : std::ldexp(1.0, len) - 1.0;
    } else if (p.kind == Kind::kSigned) {
      p.field_lo = -std::ldexp(1.0, len - 1);
      p.field_hi = len == 64 ? below_power_of_two(63) : std::ldexp(1.0, len - 1) - 1.0;
    } else {
      const double max = p.kind == Kind::kFloat32 ? static_cast<double>(std::numeric_limits<float>::max())
                                                  : std::numeric_limits<double>::max();
      p.field_lo = -max;
      p.field_hi = max;
    }
    p.raw_lo = p.field_lo;
    p.raw_hi = p.field_hi;
    if (p.has_range && sig.factor != 0.0) {
      double lo = (sig.minimum - sig.offset) / sig.factor;
      double hi = (sig.maximum - sig.offset) / sig.factor;
      if (lo > hi) std::swap(lo, hi);
      if (p.kind == Kind::kUnsigned || p.kind == Kind::kSigned) {
        lo = std::ceil(lo - kRangeToleranceSteps);
        hi = std::floor(hi + kRangeToleranceSteps);
      }
      // A [minimum, maximum] the field cannot represent (the parser warns) leaves the field's own limits.
      if (std::max(lo, p.field_lo) <= std::min(hi, p.field_hi)) {
        p.raw_lo = std::max(lo, p.field_lo);
        p.raw_hi = std::min(hi, p.field_hi);
      }
    }
    p.start_raw = sig.start_value_raw().value_or(0.0);
    if (sig.multiplexed_by) {
      p.multiplexed = true;
      p.switch_index = static_cast<std::uint32_t>(sig.multiplexed_by->switch_index);
      p.ranges_begin = static_cast<std::uint32_t>(ranges_.size());
      ranges_.insert(ranges_.end(), sig.multiplexed_by->ranges.begin(), sig.multiplexed_by->ranges.end());
      p.ranges_end = static_cast<std::uint32_t>(ranges_.size());
    }
    p.labels_begin = static_cast<std::uint32_t>(labels_.size());
    for (const ValueDescription& vd : sig.value_descriptions)
      labels_.push_back({vd.value, &vd.label});
    p.labels_end = static_cast<std::uint32_t>(labels_.size());
    // Sorted by raw value; stable, so that the first label in file order wins for a repeated value.
    std::stable_sort(labels_.begin() + p.labels_begin, labels_.end(),
                     [](const Label& a, const Label& b) { return a.raw < b.raw; });
    position_[i] = static_cast<std::uint32_t>(order_.size());
    order_.push_back(p);
  }

  // Switches: a slot each for the encoder, and the list of the signals each one selects.
  for (Prepared& p : order_) {
    if (!signals[p.index].is_multiplexer) continue;
    if (switch_count_ == kMaxMuxSwitchesPerMessage) {
      throw std::invalid_argument("message " + message.name() + ": more than " +
                                  std::to_string(kMaxMuxSwitchesPerMessage) + " multiplexer switches");
    }
    p.is_switch = true;
    p.switch_slot = static_cast<std::uint32_t>(switch_count_++);
    p.children_begin = static_cast<std::uint32_t>(children_.size());
    for (std::uint32_t k = 0; k < order_.size(); ++k) {
      if (order_[k].multiplexed && order_[k].switch_index == p.index) children_.push_back(k);
    }
    p.children_end = static_cast<std::uint32_t>(children_.size());
  }
  multiplexed_ = std::any_of(order_.begin(), order_.end(), [](const Prepared& p) { return p.multiplexed; });
}

bool MessageCodec::selected(const Prepared& s, std::uint64_t switch_raw) const noexcept {
  for (std::uint32_t r = s.ranges_begin; r < s.ranges_end; ++r) {
    if (ranges_[r].contains(switch_raw)) return true;
  }
  return false;
}

bool MessageCodec::has_label(const Prepared& s, std::int64_t raw) const noexcept {
  const auto first = labels_.begin() + s.labels_begin;
  const auto last = labels_.begin() + s.labels_end;
  const auto it =
      std::lower_bound(first, last, raw, [](const Label& l, std::int64_t v) { return l.raw < v; });
  return it != last && it->raw == raw;
}

// ---------------------------------------------------------------------------------------------------------
// Decode

DecodeResult MessageCodec::decode(const Frame& frame, std::span<SignalValue> out) const noexcept {
  DecodeResult r;
  const std::size_t len = std::min<std::size_t>(frame.len, kFdMaxLen);
  const std::size_t dbc_len = message_->length();
  r.length = len < dbc_len ? LengthCheck::kShort : (len > dbc_len ? LengthCheck::kLong : LengthCheck::kExact);
  if (out.size() < position_.size()) {
    r.missing = static_cast<std::uint16_t>(position_.size());
    return r;
  }
  const PreparedBits::Buffer data(frame.data);
  for (const Prepared& s : order_) {
    SignalValue& v = out[s.index];
    if (s.multiplexed) {
      const SignalValue& sw = out[s.switch_index];
      if (!sw.valid() || !selected(s, static_cast<std::uint64_t>(sw.raw))) {
        v.value = kNaN;
        v.raw = 0;
        if (sw.status == SignalStatus::kMissing) {
          v.status = SignalStatus::kMissing;
          ++r.missing;
        } else {
          v.status = SignalStatus::kInactive;
          ++r.inactive;
        }
        continue;
      }
    }
    if (s.bits.bytes_needed() > len) {
      v.value = kNaN;
      v.raw = 0;
      v.status = SignalStatus::kMissing;
      ++r.missing;
      continue;
    }
    const std::uint64_t bits = s.bits.extract(data);
    double raw_value = 0.0;
    switch (s.kind) {
      case Kind::kUnsigned:
        v.raw = static_cast<std::int64_t>(bits);
        raw_value = static_cast<double>(bits);
        break;
      case Kind::kSigned:
        v.raw = sign_extend(bits, s.bits.length());
        raw_value = static_cast<double>(v.raw);
        break;
      case Kind::kFloat32:
        v.raw = static_cast<std::int64_t>(bits);
        raw_value = static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(bits)));
        break;
      case Kind::kFloat64:
        v.raw = static_cast<std::int64_t>(bits);
        raw_value = std::bit_cast<double>(bits);
        break;
    }
    v.value = raw_value * s.factor + s.offset;
    v.status = SignalStatus::kValid;
    ++r.valid;
  }
  return r;
}

const std::string* MessageCodec::label(std::size_t signal, std::int64_t raw) const noexcept {
  if (signal >= position_.size()) return nullptr;
  const Prepared& s = order_[position_[signal]];
  const auto first = labels_.begin() + s.labels_begin;
  const auto last = labels_.begin() + s.labels_end;
  const auto it =
      std::lower_bound(first, last, raw, [](const Label& l, std::int64_t v) { return l.raw < v; });
  return it != last && it->raw == raw ? it->text : nullptr;
}

std::optional<std::int64_t> MessageCodec::raw_for_label(std::size_t signal,
                                                        std::string_view label_text) const noexcept {
  if (signal >= position_.size()) return std::nullopt;
  for (const ValueDescription& vd : message_->signals()[signal].value_descriptions) {
    if (vd.label == label_text) return vd.value;
  }
  return std::nullopt;
}

bool MessageCodec::out_of_range(std::size_t signal, const SignalValue& v) const noexcept {
  if (signal >= position_.size() || !v.valid()) return false;
  const Prepared& s = order_[position_[signal]];
  if (!s.has_range) return false;
  if ((s.kind == Kind::kUnsigned || s.kind == Kind::kSigned) && has_label(s, v.raw)) return false;
  return v.value < s.minimum - s.range_tolerance || v.value > s.maximum + s.range_tolerance;
}

// ---------------------------------------------------------------------------------------------------------
// Encode

namespace {

// Raw bits of a float signal's value (before the bit field's mask).
std::uint64_t float_bits(bool is_float32, double raw_value) noexcept {
  if (is_float32) return std::bit_cast<std::uint32_t>(static_cast<float>(raw_value));
  return std::bit_cast<std::uint64_t>(raw_value);
}

// Raw bits of an integer signal's raw value, which lies inside the field's range.
std::uint64_t integer_bits(bool is_signed, double raw_value) noexcept {
  if (is_signed) return static_cast<std::uint64_t>(static_cast<std::int64_t>(raw_value));
  return static_cast<std::uint64_t>(raw_value);
}

}  // namespace

EncodeResult MessageCodec::encode(std::span<const std::optional<double>> values, Frame& out,
                                  RangePolicy policy, std::span<EncodeIssue> issues) const noexcept {
  EncodeResult result;
  bool failed = false;
  const auto report = [&](std::size_t signal, EncodeIssueKind kind) {
    if (result.issue_count < issues.size()) issues[result.issue_count] = {signal, kind};
    ++result.issue_count;
    if (kind != EncodeIssueKind::kSaturated) failed = true;
  };
  if (values.size() != position_.size()) {
    report(0, EncodeIssueKind::kWrongValueCount);
    return result;
  }

  out = Frame{};
  out.id = message_->id();
  out.extended = message_->is_extended();
  out.kind = fd_ ? FrameKind::kFd : FrameKind::kClassic;
  out.brs = fd_ && message_->brs();
  const std::size_t dbc_len = std::min<std::size_t>(message_->length(), kFdMaxLen);
  out.len = static_cast<std::uint8_t>(fd_ ? fd_length_for(dbc_len) : dbc_len);
  const PreparedBits::MutableBuffer data(out.data);

  // Multiplexer switches: which ones are needed (a signal they select was given, directly or through a
  // nested switch), the value derived for those not given, and, while encoding, the raw value written and
  // whether the switch itself is present.
  std::array<std::uint64_t, kMaxMuxSwitchesPerMessage> switch_raw{};
  std::uint64_t needed = 0;
  std::uint64_t derived = 0;
  std::uint64_t active = 0;
  const auto bit = [](std::uint32_t slot) { return std::uint64_t{1} << slot; };
  if (multiplexed_) {
    // Children come after their switch in order_, so a reverse walk sees every signal a switch selects
    // before the switch itself (and marks nested switches needed before their parent is reached).
    for (auto it = order_.rbegin(); it != order_.rend(); ++it) {
      const bool given = values[it->index].has_value();
      if (it->multiplexed && (given || (it->is_switch && (needed & bit(it->switch_slot)) != 0U))) {
        needed |= bit(order_[position_[it->switch_index]].switch_slot);
      }
    }
    for (const Prepared& w : order_) {
      if (!w.is_switch || (needed & bit(w.switch_slot)) == 0U || values[w.index].has_value()) continue;
      // The smallest value in the intersection of the children's range sets is one of their range starts.
      const auto child_needed = [&](const Prepared& c) {
        return values[c.index].has_value() || (c.is_switch && (needed & bit(c.switch_slot)) != 0U);
      };
      std::optional<std::uint64_t> best;
      for (std::uint32_t k = w.children_begin; k < w.children_end; ++k) {
        const Prepared& c = order_[children_[k]];
        if (!child_needed(c)) continue;
        for (std::uint32_t r = c.ranges_begin; r < c.ranges_end; ++r) {
          const std::uint64_t candidate = ranges_[r].first;
          if (best && candidate >= *best) continue;
          bool all = true;
          for (std::uint32_t j = w.children_begin; j < w.children_end && all; ++j) {
            const Prepared& other = order_[children_[j]];
            all = !child_needed(other) || selected(other, candidate);
          }
          if (all) best = candidate;
        }
      }
      if (!best) {
        report(w.index, EncodeIssueKind::kSwitchConflict);
        continue;
      }
      if (*best > w.bits.mask()) {
        report(w.index, EncodeIssueKind::kOutOfRange);  // a DBC switch value the field cannot hold
        continue;
      }
      switch_raw[w.switch_slot] = *best;
      derived |= bit(w.switch_slot);
    }
  }

  for (const Prepared& s : order_) {
    const std::optional<double>& given = values[s.index];
    if (s.multiplexed) {
      const Prepared& w = order_[position_[s.switch_index]];
      if ((active & bit(w.switch_slot)) == 0U || !selected(s, switch_raw[w.switch_slot])) {
        if (given) report(s.index, EncodeIssueKind::kInactive);
        continue;
      }
    }
    const bool is_float = s.kind == Kind::kFloat32 || s.kind == Kind::kFloat64;
    std::uint64_t raw_bits = 0;
    if (s.is_switch && (derived & bit(s.switch_slot)) != 0U) {
      raw_bits = switch_raw[s.switch_slot];
    } else if (!given) {
      // GenSigStartValue (or 0) is a raw value; kept inside the field, never reported.
      const double start =
          std::clamp(is_float ? s.start_raw : std::round(s.start_raw), s.field_lo, s.field_hi);
      raw_bits = is_float ? float_bits(s.kind == Kind::kFloat32, start)
                          : integer_bits(s.kind == Kind::kSigned, start);
    } else {
      const double physical = *given;
      if (!std::isfinite(physical)) {
        report(s.index, EncodeIssueKind::kNotFinite);
        continue;
      }
      double raw_value = s.factor != 0.0 ? (physical - s.offset) / s.factor : 0.0;
      if (!is_float) raw_value = std::round(raw_value);
      const std::optional<std::int64_t> raw_integer = is_float ? std::nullopt : as_int64(raw_value);
      const bool labelled = raw_integer && s.labels_begin != s.labels_end && has_label(s, *raw_integer);
      const bool outside_range =
          s.has_range && !labelled &&
          (physical < s.minimum - s.range_tolerance || physical > s.maximum + s.range_tolerance);
      const bool outside_field = raw_value < s.field_lo || raw_value > s.field_hi;
      if (outside_range || outside_field) {
        if (policy == RangePolicy::kReject) {
          report(s.index, EncodeIssueKind::kOutOfRange);
          continue;
        }
        report(s.index, EncodeIssueKind::kSaturated);
      }
      // Saturation, and for in-range values the rounding: the nearest raw value inside both limits.
      const double lo = labelled ? s.field_lo : s.raw_lo;
      const double hi = labelled ? s.field_hi : s.raw_hi;
      raw_value = std::clamp(raw_value, lo, hi);
      raw_bits = is_float ? float_bits(s.kind == Kind::kFloat32, raw_value)
                          : integer_bits(s.kind == Kind::kSigned, raw_value);
    }
    s.bits.insert(data, raw_bits);
    if (s.is_switch) {
      // The switch's value as decode will read it back (sign-extended for a signed field).
      const std::uint64_t field = raw_bits & s.bits.mask();
      switch_raw[s.switch_slot] =
          s.kind == Kind::kSigned ? static_cast<std::uint64_t>(sign_extend(field, s.bits.length())) : field;
      active |= bit(s.switch_slot);
    }
  }
  result.ok = !failed;
  return result;
}

// ---------------------------------------------------------------------------------------------------------
// Lookup

Codec::Codec(std::shared_ptr<const Database> database, CodecOptions options)
    : database_(std::move(database)) {
  if (!database_) throw std::invalid_argument("Codec: null database");
  const std::vector<Message>& messages = database_->messages();
  if (messages.size() >= kNoMessage) throw std::invalid_argument("Codec: more than 65534 messages");
  const Attribute* protocol = database_->find_attribute("ProtocolType");
  const auto* protocol_name = protocol != nullptr ? std::get_if<std::string>(&protocol->value) : nullptr;
  const bool network_j1939 = protocol_name != nullptr && *protocol_name == "J1939";

  standard_.fill(kNoMessage);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> extended;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pgn;
  messages_.reserve(messages.size());
  by_database_index_.assign(messages.size(), kNoMessage);
  for (std::size_t i = 0; i < messages.size(); ++i) {
    const Message& m = messages[i];
    if (m.is_independent_signals()) continue;
    const bool j1939 = m.is_extended() && (options.j1939 == J1939Lookup::kAllExtended ||
                                           (options.j1939 == J1939Lookup::kAuto &&
                                            (m.frame_format() == FrameFormat::kJ1939Pg || network_j1939)));
    const auto index = static_cast<std::uint32_t>(messages_.size());
    messages_.push_back(MessageCodec(m, j1939));
    by_database_index_[i] = index;
    max_signal_count_ = std::max(max_signal_count_, m.signals().size());
    if (!m.is_extended()) {
      if (m.id() > kStandardIdMask)
        throw std::invalid_argument("message " + m.name() + ": 11-bit id above 0x7FF");
      if (standard_[m.id()] == kNoMessage) standard_[m.id()] = static_cast<std::uint16_t>(index);
    } else {
      extended.emplace_back(m.id(), index);
      if (j1939) pgn.emplace_back(j1939_pgn(m.id()), index);
    }
  }
  extended_ = build_hash(extended);
  pgn_ = build_hash(pgn);
}

std::vector<Codec::HashSlot> Codec::build_hash(
    const std::vector<std::pair<std::uint32_t, std::uint32_t>>& entries) {
  if (entries.empty()) return {};
  // At most half full, so that a miss ends after about two probes.
  std::size_t size = 8;
  while (size < 2 * entries.size())
    size *= 2;
  std::vector<HashSlot> table(size);
  for (const auto& [key, message] : entries) {
    if (probe(table, key) != nullptr) continue;  // the first message with a key wins, as in the Database
    std::size_t slot = (static_cast<std::uint64_t>(key) * 0x9E3779B97F4A7C15ULL >> 32U) & (size - 1U);
    while (table[slot].key != kEmptyKey)
      slot = (slot + 1U) & (size - 1U);
    table[slot] = {key, message};
  }
  return table;
}

const Codec::HashSlot* Codec::probe(const std::vector<HashSlot>& table, std::uint32_t key) noexcept {
  if (table.empty()) return nullptr;
  const std::size_t mask = table.size() - 1U;
  for (std::size_t slot = (static_cast<std::uint64_t>(key) * 0x9E3779B97F4A7C15ULL >> 32U) & mask;;
       slot = (slot + 1U) & mask) {
    if (table[slot].key == key) return &table[slot];
    if (table[slot].key == kEmptyKey) return nullptr;
  }
}

const MessageCodec* Codec::find(std::uint32_t id, bool extended) const noexcept {
  if (!extended) {
    if (id > kStandardIdMask) return nullptr;
    const std::uint16_t i = standard_[id];
    return i == kNoMessage ? nullptr : &messages_[i];
  }
  if (id > kExtendedIdMask) return nullptr;
  if (const HashSlot* s = probe(extended_, id)) return &messages_[s->message];
  if (const HashSlot* s = probe(pgn_, j1939_pgn(id))) return &messages_[s->message];
  return nullptr;
}

const MessageCodec* Codec::find(std::string_view message_name) const noexcept {
  const Message* m = database_->find_message(message_name);
  if (m == nullptr) return nullptr;
  const auto i = static_cast<std::size_t>(m - database_->messages().data());
  return by_database_index_[i] == kNoMessage ? nullptr : &messages_[by_database_index_[i]];
}

std::string_view to_string(J1939Lookup lookup) noexcept {
  switch (lookup) {
    case J1939Lookup::kAuto:
      return "auto";
    case J1939Lookup::kAllExtended:
      return "all";
    case J1939Lookup::kOff:
      return "off";
  }
  return "auto";
}

}  // namespace navgw::can
