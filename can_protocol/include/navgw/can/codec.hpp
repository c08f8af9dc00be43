// The signal codec: frames <-> signal values for the messages of a Database (dbc.hpp).
//
// Everything that can be decided once is decided when a Codec is built: each signal's bit field is prepared
// (bits.hpp), its value type, scaling and encode limits resolved, multiplexed signals ordered after their
// switches, value tables indexed, and every message entered in an id lookup (a dense table for 11-bit ids,
// an open-addressing hash for 29-bit ids and J1939 parameter group numbers). The per-frame functions
// (Codec::find / decode, MessageCodec::decode / encode) are then noexcept and never allocate: the caller
// provides the output buffer.
//
// Decoding (MessageCodec::decode) writes one SignalValue per signal of the message, at the signal's index in
// Message::signals():
//   - physical value = raw * factor + offset, where raw is the two's complement or unsigned integer of the
//     field, or for SIG_VALTYPE_ float signals the IEEE 754 value its bits encode;
//   - a signal the frame is too short for is kMissing (value NaN), never zero; a frame shorter than the
//     DBC length decodes every signal that fits;
//   - a multiplexed signal is decoded only when its switch is present and holds a value in the signal's
//     ranges (simple `mN` and extended SG_MUL_VAL_ multiplexing, nested switches included); otherwise it is
//     kInactive (or kMissing if the switch itself is missing).
// Encoding (MessageCodec::encode) rounds (value - offset) / factor to the nearest integer (halves away
// from zero), checks the physical value against [minimum, maximum] (with cantools' tolerance of
// |factor| * 1e-6; [0|0] means "no range"; a value whose raw integer has a VAL_ label is exempt) and always
// checks that the raw value fits the bit field. Out-of-range values are rejected or saturated to the
// nearest value inside both limits, as the caller chooses; saturations are reported. Signals not given take
// their GenSigStartValue (raw) or raw 0. For multiplexed messages the switches not given are set to the
// smallest value that selects every multiplexed signal given.
//
// J1939: a message is looked up by its parameter group number (PGN: bits 8-25 of the 29-bit id; for PDU1
// formats, PF = bits 16-23 below 240, without the destination address in bits 8-15), ignoring the
// priority (bits 26-28) and the source address (bits 0-7), when CodecOptions::j1939 says so. An exact id
// match always wins over a PGN match.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "navgw/can/bits.hpp"
#include "navgw/can/dbc.hpp"
#include "navgw/can/frame.hpp"

namespace navgw::can {

enum class SignalStatus : std::uint8_t {
  kValid,     // decoded from this frame
  kMissing,   // the frame is too short for the signal (or for the switch that selects it)
  kInactive,  // multiplexed, and its switch selects other signals
};

struct SignalValue {
  double value =
      std::numeric_limits<double>::quiet_NaN();  // physical, in the signal's unit; NaN unless kValid
  // Integer signals: the raw integer (unsigned fields of 64 bits above INT64_MAX appear as their two's
  // complement: cast to std::uint64_t). Float signals: the IEEE bit pattern, zero-extended.
  std::int64_t raw = 0;
  SignalStatus status = SignalStatus::kMissing;
  [[nodiscard]] bool valid() const noexcept { return status == SignalStatus::kValid; }
};

// How the frame's length compares with the DBC's.
enum class LengthCheck : std::uint8_t { kExact, kShort, kLong };

struct DecodeResult {
  std::uint16_t valid = 0;     // signals decoded
  std::uint16_t missing = 0;   // signals the frame is too short for
  std::uint16_t inactive = 0;  // multiplexed signals not selected by their switch
  LengthCheck length = LengthCheck::kExact;
};

enum class RangePolicy : std::uint8_t {
  kReject,    // an out-of-range value fails the encode
  kSaturate,  // it is replaced by the nearest allowed value and reported as kSaturated
};

enum class EncodeIssueKind : std::uint8_t {
  kSaturated,        // (kSaturate) the value was clamped into range; the frame is still produced
  kOutOfRange,       // (kReject) outside [minimum, maximum] or beyond what the bit field can hold
  kNotFinite,        // NaN or infinite: rejected under either policy
  kInactive,         // a multiplexed signal given a value that its switch, as given, does not select
  kSwitchConflict,   // multiplexed signals given that no single switch value selects together
  kWrongValueCount,  // the values span does not have one entry per signal
};

[[nodiscard]] std::string_view describe(EncodeIssueKind kind) noexcept;

struct EncodeIssue {
  std::size_t signal = 0;  // index in Message::signals() (0 for kWrongValueCount)
  EncodeIssueKind kind = EncodeIssueKind::kOutOfRange;
};

struct EncodeResult {
  bool ok = false;              // the frame was written (saturations allowed)
  std::size_t issue_count = 0;  // issues found; the first min(issue_count, issues.size()) are stored
};

// The codec of one message. Obtained from a Codec, valid as long as it.
class MessageCodec {
 public:
  [[nodiscard]] const Message& message() const noexcept { return *message_; }
  [[nodiscard]] std::size_t signal_count() const noexcept { return position_.size(); }
  // The frame encode() produces: the message's id, FD if the DBC says so (or its length is above 8).
  [[nodiscard]] bool is_fd() const noexcept { return fd_; }
  [[nodiscard]] bool is_j1939() const noexcept { return j1939_; }

  // Decodes `frame` (any data frame; its id is not checked) into out[0 .. signal_count()).
  // Precondition: out.size() >= signal_count() (checked: a smaller buffer decodes nothing, all missing).
  DecodeResult decode(const Frame& frame, std::span<SignalValue> out) const noexcept;

  // Encodes physical values, one per signal (`values[i]` for Message::signals()[i]; nullopt = not given),
  // into `out`. On failure `out` is unspecified. Issues beyond issues.size() are counted, not stored.
  EncodeResult encode(std::span<const std::optional<double>> values, Frame& out, RangePolicy policy,
                      std::span<EncodeIssue> issues = {}) const noexcept;

  // The VAL_ label of raw value `raw` of signal `signal`, or nullptr (binary search).
  [[nodiscard]] const std::string* label(std::size_t signal, std::int64_t raw) const noexcept;
  // The raw value labelled `label_text` for signal `signal` (first in file order), or nullopt.
  [[nodiscard]] std::optional<std::int64_t> raw_for_label(std::size_t signal,
                                                          std::string_view label_text) const noexcept;
  // True if a decoded value lies outside the signal's [minimum, maximum] (never for [0|0], for values
  // with a VAL_ label, or for values that are not kValid).
  [[nodiscard]] bool out_of_range(std::size_t signal, const SignalValue& v) const noexcept;

 private:
  friend class Codec;
  enum class Kind : std::uint8_t { kUnsigned, kSigned, kFloat32, kFloat64 };
  struct Prepared {
    // Decode reads only these leading fields (52 bytes).
    PreparedBits bits;
    double factor = 1.0;
    double offset = 0.0;
    std::uint32_t index = 0;         // in Message::signals() and the output span
    std::uint32_t switch_index = 0;  // the signal's switch (if multiplexed)
    std::uint32_t ranges_begin = 0;  // its switch ranges in MessageCodec::ranges_
    std::uint32_t ranges_end = 0;
    Kind kind = Kind::kUnsigned;
    bool multiplexed = false;
    bool is_switch = false;
    bool has_range = false;  // not [0|0]
    // Ranges, labels and encode limits.
    double minimum = 0.0;
    double maximum = 0.0;
    double range_tolerance = 0.0;  // |factor| * 1e-6
    // Encode limits in raw units: the bit field's range intersected with [minimum, maximum].
    double raw_lo = 0.0;
    double raw_hi = 0.0;
    double field_lo = 0.0;  // the bit field's own range (raw)
    double field_hi = 0.0;
    double start_raw = 0.0;          // GenSigStartValue or 0
    std::uint32_t labels_begin = 0;  // its labels in MessageCodec::labels_ (sorted by raw)
    std::uint32_t labels_end = 0;
    std::uint32_t switch_slot = 0;     // is_switch: its slot in the encoder's switch table
    std::uint32_t children_begin = 0;  // is_switch: the signals it selects, positions in order_
    std::uint32_t children_end = 0;
  };
  struct Label {
    std::int64_t raw = 0;
    const std::string* text = nullptr;
  };

  MessageCodec(const Message& message, bool j1939);
  [[nodiscard]] bool selected(const Prepared& s, std::uint64_t switch_raw) const noexcept;
  [[nodiscard]] bool has_label(const Prepared& s, std::int64_t raw) const noexcept;

  const Message* message_ = nullptr;
  std::vector<Prepared> order_;          // decode order: every switch before the signals it selects
  std::vector<std::uint32_t> position_;  // signal index -> its position in order_
  std::vector<MuxValueRange> ranges_;
  std::vector<Label> labels_;
  std::vector<std::uint32_t> children_;
  std::size_t switch_count_ = 0;
  bool multiplexed_ = false;
  bool fd_ = false;
  bool j1939_ = false;
};

enum class J1939Lookup : std::uint8_t {
  kAuto,         // messages the DBC marks: VFrameFormat J1939PG, or network attribute ProtocolType "J1939"
  kAllExtended,  // every message with a 29-bit id
  kOff,          // exact ids only
};
inline constexpr std::array<J1939Lookup, 3> kJ1939Lookups{J1939Lookup::kAuto, J1939Lookup::kAllExtended,
                                                          J1939Lookup::kOff};
// "auto", "all", "off": the words of the configuration ([[bus]] j1939) and of `navgw dbc decode --j1939`.
[[nodiscard]] std::string_view to_string(J1939Lookup lookup) noexcept;

struct CodecOptions {
  J1939Lookup j1939 = J1939Lookup::kAuto;
};

// The J1939 lookup key of a 29-bit id: its PGN, with the destination address cleared for PDU1 (PF < 240).
[[nodiscard]] constexpr std::uint32_t j1939_pgn(std::uint32_t id) noexcept {
  const std::uint32_t pgn = (id >> 8U) & 0x3FFFFU;
  const std::uint32_t pf = (pgn >> 8U) & 0xFFU;
  return pf < 240U ? (pgn & 0x3FF00U) : pgn;
}

inline constexpr std::size_t kMaxMuxSwitchesPerMessage = 64;

struct DecodedFrame {
  const MessageCodec* message = nullptr;  // nullptr: not a data frame, or no message with this id
  DecodeResult result;
};

class Codec {
 public:
  // Prepares every message of `database` (which must be non-null). Throws std::invalid_argument for what
  // a parsed Database cannot contain (a signal whose field does not fit 64 bytes, a cycle of switches),
  // for a message with more than kMaxMuxSwitchesPerMessage switch signals and for a database of more than
  // 65534 messages.
  explicit Codec(std::shared_ptr<const Database> database, CodecOptions options = {});

  [[nodiscard]] const Database& database() const noexcept { return *database_; }
  [[nodiscard]] std::span<const MessageCodec> messages() const noexcept { return messages_; }
  // The largest signal_count() of any message: a decode buffer of this size fits every frame.
  [[nodiscard]] std::size_t max_signal_count() const noexcept { return max_signal_count_; }

  // The message for a data frame's id (exact, then J1939 PGN), or nullptr.
  [[nodiscard]] const MessageCodec* find(std::uint32_t id, bool extended) const noexcept;
  [[nodiscard]] const MessageCodec* find(const Frame& frame) const noexcept {
    return frame.is_data() ? find(frame.id, frame.extended) : nullptr;
  }
  [[nodiscard]] const MessageCodec* find(std::string_view message_name) const noexcept;

  // find() + MessageCodec::decode(); out.size() >= max_signal_count() always suffices.
  DecodedFrame decode(const Frame& frame, std::span<SignalValue> out) const noexcept {
    DecodedFrame d;
    d.message = find(frame);
    if (d.message != nullptr) d.result = d.message->decode(frame, out);
    return d;
  }

 private:
  struct HashSlot {
    std::uint32_t key = kEmptyKey;
    std::uint32_t message = 0;
  };
  static constexpr std::uint32_t kEmptyKey = 0xFFFFFFFFU;
  static constexpr std::uint16_t kNoMessage = 0xFFFFU;

  static std::vector<HashSlot> build_hash(
      const std::vector<std::pair<std::uint32_t, std::uint32_t>>& entries);
  [[nodiscard]] static const HashSlot* probe(const std::vector<HashSlot>& table, std::uint32_t key) noexcept;

  std::shared_ptr<const Database> database_;
  std::vector<MessageCodec> messages_;
  std::array<std::uint16_t, kStandardIdMask + 1U> standard_{};  // 11-bit id -> message index
  std::vector<HashSlot> extended_;                              // 29-bit id -> message index
  std::vector<HashSlot> pgn_;                                   // J1939 PGN key -> message index
  std::vector<std::uint32_t> by_database_index_;                // Database::messages() index -> message index
  std::size_t max_signal_count_ = 0;
};

}  // namespace navgw::can
