// Lint warnings on a built DBC model: content that is valid syntax but likely wrong.
#include <algorithm>
#include <bitset>
#include <cmath>
#include <map>

#include "dbc_syntax.hpp"
#include "navgw/can/frame.hpp"

namespace navgw::can::detail {
namespace {

// Bits a signal can touch: a Motorola signal starting in the last byte of a 64-byte frame may run up to
// 63 bits further (such a signal is reported as beyond the message).
constexpr std::size_t kMaxBits = (kDbcMaxMessageLength + 8U) * 8U;
using BitMask = std::bitset<kMaxBits>;

BitMask bit_mask(const Signal& s) {
  BitMask mask;
  for (std::uint32_t k = 0; k < s.length; ++k) {
    const std::uint32_t bit = s.byte_order == ByteOrder::kLittleEndian
                                  ? s.start_bit + k
                                  : linear_to_sawtooth(sawtooth_to_linear(s.start_bit) + k);
    if (bit < kMaxBits) mask.set(bit);
  }
  return mask;
}

// The switches (and the values they must hold) for signal `index` to be present, nearest first.
std::vector<const MuxCondition*> mux_chain(const std::vector<Signal>& signals, std::size_t index) {
  std::vector<const MuxCondition*> chain;
  for (std::size_t at = index; signals[at].multiplexed_by && chain.size() < signals.size();) {
    chain.push_back(&*signals[at].multiplexed_by);
    at = signals[at].multiplexed_by->switch_index;
  }
  return chain;
}

bool ranges_intersect(const std::vector<MuxValueRange>& a, const std::vector<MuxValueRange>& b) {
  for (const MuxValueRange& x : a)
    for (const MuxValueRange& y : b)
      if (x.first <= y.last && y.first <= x.last) return true;
  return false;
}

// Two signals can be in the same frame unless some switch must hold disjoint values for them.
bool can_coexist(const std::vector<const MuxCondition*>& a, const std::vector<const MuxCondition*>& b) {
  for (const MuxCondition* x : a)
    for (const MuxCondition* y : b)
      if (x->switch_index == y->switch_index && !ranges_intersect(x->ranges, y->ranges)) return false;
  return true;
}

std::string signal_label(const Message& m, const Signal& s) {
  return "'" + s.name + "' of '" + m.name() + "'";
}

class Linter {
 public:
  Linter(const Database& db, const DbcLocations& locations, DbcDiagnostics& diagnostics)
      : db_(db), at_(locations), diag_(diagnostics) {}

  void run() {
    for (std::size_t mi = 0; mi < db_.messages().size(); ++mi)
      message(mi);
    for (std::size_t e = 0; e < db_.env_vars().size(); ++e)
      for (const std::string& n : db_.env_vars()[e].access_nodes)
        use_node(n, at_.env_vars[e]);
    for (const auto& [name, use] : node_uses_) {
      diag_.warning(DbcDiagnosticCode::kUnknownReference, use.first,
                    "node '" + name + "' is not declared in BU_ (used " + std::to_string(use.count) +
                        (use.count == 1 ? " time)" : " times)"));
    }
  }

 private:
  struct NodeUse {
    DbcLocation first;
    std::size_t count = 0;
  };

  void use_node(const std::string& name, DbcLocation at) {
    if (db_.find_node(name) != nullptr) return;
    NodeUse& use = node_uses_[name];
    if (use.count == 0 || at < use.first) use.first = at;
    ++use.count;
  }

  void message(std::size_t mi) {
    const Message& m = db_.messages()[mi];
    const DbcLocation at = at_.messages[mi];
    if (!m.transmitter().empty()) use_node(m.transmitter(), at_.transmitters[mi]);
    for (std::size_t k = 0; k < m.extra_transmitters().size(); ++k) {
      use_node(m.extra_transmitters()[k], at_.extra_transmitters[mi][k]);
    }
    for (std::size_t si = 0; si < m.signals().size(); ++si) {
      const std::vector<std::string>& receivers = m.signals()[si].receivers;
      for (std::size_t r = 0; r < receivers.size(); ++r)
        use_node(receivers[r], at_.receivers[mi][si][r]);
    }
    if (m.is_independent_signals()) return;  // not a frame: lengths and layout do not apply
    frame_format(m, at);
    std::vector<BitMask> masks;
    std::vector<std::vector<const MuxCondition*>> chains;
    for (std::size_t si = 0; si < m.signals().size(); ++si) {
      const Signal& s = m.signals()[si];
      const DbcLocation sat = at_.signals[mi][si];
      if (s.required_bytes() > m.length()) {
        diag_.warning(DbcDiagnosticCode::kSignalBeyondMessage, sat,
                      "signal " + signal_label(m, s) + " needs " + std::to_string(s.required_bytes()) +
                          " bytes but the message has " + std::to_string(m.length()));
      }
      range(m, s, sat);
      masks.push_back(bit_mask(s));
      chains.push_back(mux_chain(m.signals(), si));
      for (std::size_t sj = 0; sj < si; ++sj) {
        if ((masks[sj] & masks[si]).none() || !can_coexist(chains[sj], chains[si])) continue;
        diag_.warning(DbcDiagnosticCode::kSignalOverlap, sat,
                      "signal " + signal_label(m, s) + " overlaps '" + m.signals()[sj].name + "'");
      }
    }
  }

  void frame_format(const Message& m, DbcLocation at) {
    if (m.length() > kClassicMaxLen && !is_valid_fd_length(m.length())) {
      diag_.warning(DbcDiagnosticCode::kFrameFormat, at,
                    "message '" + m.name() + "' length " + std::to_string(m.length()) +
                        " is not a CAN FD length (0-8, 12, 16, 20, 24, 32, 48, 64)");
    }
    if (m.find_attribute("VFrameFormat") == nullptr) return;
    const FrameFormat f = m.frame_format();
    const bool extended_format =
        f == FrameFormat::kExtendedCan || f == FrameFormat::kExtendedCanFd || f == FrameFormat::kJ1939Pg;
    if (extended_format != m.is_extended()) {
      diag_.warning(DbcDiagnosticCode::kFrameFormat, at,
                    "message '" + m.name() + "' has VFrameFormat " +
                        (extended_format ? "for 29-bit ids" : "for 11-bit ids") + " but " +
                        (m.is_extended() ? "a 29-bit" : "an 11-bit") + " id");
    }
    if (m.length() > kClassicMaxLen && !m.is_fd()) {
      diag_.warning(DbcDiagnosticCode::kFrameFormat, at,
                    "message '" + m.name() + "' is " + std::to_string(m.length()) +
                        " bytes long but its VFrameFormat is not a CAN FD format");
    }
  }

  // [min|max] against the physical values the raw bits can express; [0|0] means "unspecified".
  void range(const Message& m, const Signal& s, DbcLocation at) {
    if (s.minimum == 0.0 && s.maximum == 0.0) return;
    if (s.minimum > s.maximum) {
      diag_.warning(DbcDiagnosticCode::kRangeOutsideRaw, at,
                    "signal " + signal_label(m, s) + " has minimum " + format_dbc_number(s.minimum) +
                        " above maximum " + format_dbc_number(s.maximum));
      return;
    }
    if (s.is_float()) return;  // IEEE values span beyond any written range
    const int n = static_cast<int>(s.length);
    const double raw_lo = s.is_signed ? -std::ldexp(1.0, n - 1) : 0.0;
    const double raw_hi = s.is_signed ? std::ldexp(1.0, n - 1) - 1.0 : std::ldexp(1.0, n) - 1.0;
    const double a = raw_lo * s.factor + s.offset;
    const double b = raw_hi * s.factor + s.offset;
    const double lo = std::min(a, b);
    const double hi = std::max(a, b);
    // Written bounds are decimal roundings of the exact ones: allow a millionth of a step plus rounding.
    const double tolerance = std::abs(s.factor) * 1e-6 + 1e-12 * std::max(std::abs(lo), std::abs(hi));
    if (s.minimum < lo - tolerance || s.maximum > hi + tolerance) {
      diag_.warning(DbcDiagnosticCode::kRangeOutsideRaw, at,
                    "signal " + signal_label(m, s) + " range [" + format_dbc_number(s.minimum) + "|" +
                        format_dbc_number(s.maximum) + "] is outside what its " + std::to_string(s.length) +
                        "-bit " + (s.is_signed ? "signed" : "unsigned") + " raw value can express [" +
                        format_dbc_number(lo) + "|" + format_dbc_number(hi) + "]");
    }
  }

  const Database& db_;
  const DbcLocations& at_;
  DbcDiagnostics& diag_;
  std::map<std::string, NodeUse> node_uses_;
};

}  // namespace

void lint_dbc_database(const Database& database, const DbcLocations& locations, DbcDiagnostics& diagnostics) {
  Linter(database, locations, diagnostics).run();
}

}  // namespace navgw::can::detail
