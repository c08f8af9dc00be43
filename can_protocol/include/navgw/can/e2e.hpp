// End-to-end protection of CAN messages: checksums and alive counters, validated on reception and generated
// on transmission, with a validity hysteresis.
//
// A profile says where a message carries its checksum (one payload byte) and counter (a bit field in the
// DBC's numbering, see bits.hpp) and which algorithm guards it:
//   CRC-8 (MSB first, table driven; SAE J1850 and AUTOSAR's 8H2F presets or any polynomial/init/xorout),
//   XOR of the bytes, Toyota's byte sum, or a caller-supplied function.
// The checksum covers every payload byte except its own, in order. For CRCs a data id can be mixed in the
// way AUTOSAR E2E does it (profile 1: the id's low then high byte before the payload; profile 2: a byte of
// a 16-entry list, chosen by the counter, after it); choose the CRC parameters of the profile you follow.
// Profiles are checked when a codec is built (exceptions there only); the per-frame functions are noexcept
// and never allocate.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "navgw/can/bits.hpp"
#include "navgw/can/frame.hpp"

namespace navgw::can {

// CRC-8 parameters, most significant bit first (neither input nor output reflected).
struct Crc8Params {
  std::uint8_t poly = 0;
  std::uint8_t init = 0;
  std::uint8_t xorout = 0;
};
// SAE J1850 (AUTOSAR Crc_CalculateCRC8): check value ("123456789") 0x4B.
inline constexpr Crc8Params kCrc8SaeJ1850{0x1D, 0xFF, 0xFF};
// AUTOSAR CRC-8H2F (Crc_CalculateCRC8H2F, E2E profile 2): check value 0xDF.
inline constexpr Crc8Params kCrc8H2F{0x2F, 0xFF, 0xFF};

class Crc8 {
 public:
  constexpr explicit Crc8(Crc8Params params) noexcept : params_(params) {
    for (std::size_t i = 0; i < table_.size(); ++i) {
      auto reg = static_cast<std::uint8_t>(i);
      for (int bit = 0; bit < 8; ++bit)
        reg = static_cast<std::uint8_t>((reg & 0x80U) != 0 ? (reg << 1) ^ params.poly : reg << 1);
      table_[i] = reg;
    }
  }

  // Streaming use: reg = init(); reg = update(reg, part)...; crc = finish(reg).
  [[nodiscard]] constexpr std::uint8_t init() const noexcept { return params_.init; }
  [[nodiscard]] constexpr std::uint8_t update(std::uint8_t reg,
                                              std::span<const std::uint8_t> bytes) const noexcept {
    for (std::uint8_t b : bytes)
      reg = table_[static_cast<std::uint8_t>(reg ^ b)];
    return reg;
  }
  [[nodiscard]] constexpr std::uint8_t update(std::uint8_t reg, std::uint8_t byte) const noexcept {
    return table_[static_cast<std::uint8_t>(reg ^ byte)];
  }
  [[nodiscard]] constexpr std::uint8_t finish(std::uint8_t reg) const noexcept {
    return static_cast<std::uint8_t>(reg ^ params_.xorout);
  }
  [[nodiscard]] constexpr std::uint8_t compute(std::span<const std::uint8_t> bytes) const noexcept {
    return finish(update(init(), bytes));
  }
  [[nodiscard]] constexpr const Crc8Params& params() const noexcept { return params_; }

 private:
  Crc8Params params_;
  std::array<std::uint8_t, 256> table_{};
};

// One-shot CRCs with the presets' tables built at compile time.
[[nodiscard]] std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes) noexcept;
[[nodiscard]] std::uint8_t crc8_h2f(std::span<const std::uint8_t> bytes) noexcept;

// Toyota (openpilot's toyota_checksum): (id high byte + id low byte + payload length + every payload byte
// except the checksum's) & 0xFF. Precondition: checksum_byte < frame.len.
[[nodiscard]] std::uint8_t toyota_checksum(const Frame& frame, std::size_t checksum_byte) noexcept;
// XOR of every payload byte except the checksum's. Precondition: checksum_byte < frame.len.
[[nodiscard]] std::uint8_t xor_checksum(const Frame& frame, std::size_t checksum_byte) noexcept;

// A caller's checksum: the value for `frame`'s byte `checksum_byte` (< frame.len), ignoring that byte.
using ChecksumFunction = std::uint8_t (*)(const Frame& frame, std::size_t checksum_byte) noexcept;

enum class ChecksumAlgorithm : std::uint8_t { kNone, kCrc8, kXor, kToyotaSum, kCustom };

enum class DataIdMode : std::uint8_t {
  kNone,
  kPrependLowHigh,  // CRC over data_id's low byte, high byte, then the payload (AUTOSAR E2E profile 1)
  kAppendFromList,  // CRC over the payload, then data_id_list[counter % 16] (AUTOSAR E2E profile 2)
};

struct ChecksumSpec {
  ChecksumAlgorithm algorithm = ChecksumAlgorithm::kNone;
  std::size_t byte = 0;                         // payload byte carrying the checksum
  Crc8Params crc = kCrc8SaeJ1850;               // kCrc8 only
  DataIdMode data_id_mode = DataIdMode::kNone;  // kCrc8 only
  std::uint16_t data_id = 0;                    // kPrependLowHigh
  std::array<std::uint8_t, 16> data_id_list{};  // kAppendFromList
  ChecksumFunction custom = nullptr;            // kCustom only
};

struct E2eProfile {
  ChecksumSpec checksum;
  // Alive counter: an unsigned field of 1..32 bits counting up by one per frame, modulo 2^length.
  std::optional<BitLayout> counter;
  // A counter that advanced by 1..max_counter_step is accepted (step - 1 frames were lost); 0 (a repeat)
  // or more is an error. 1 accepts only the next value.
  std::uint32_t max_counter_step = 1;
  // Validity hysteresis. Bad frames in a row before the message is declared invalid: 5, the count openpilot
  // uses for counters. Good frames in a row before it is (again) declared valid: 2, so that validity
  // needs at least one frame whose counter was checked against its predecessor.
  std::uint32_t invalid_after = 5;
  std::uint32_t valid_after = 2;
};

// A profile validated and prepared: reads and writes a message's checksum and counter.
class E2eCodec {
 public:
  // Throws std::invalid_argument if the profile is inconsistent: a custom algorithm without a function
  // (or a function without kCustom), a data id without kCrc8, kAppendFromList without a counter, a checksum
  // byte beyond kFdMaxLen, a counter that is invalid, signed, longer than 32 bits or overlaps the checksum
  // byte, max_counter_step outside 1..2^length-1, or a hysteresis count of 0.
  explicit E2eCodec(const E2eProfile& profile);

  [[nodiscard]] const E2eProfile& profile() const noexcept { return profile_; }
  [[nodiscard]] bool has_checksum() const noexcept {
    return profile_.checksum.algorithm != ChecksumAlgorithm::kNone;
  }
  [[nodiscard]] bool has_counter() const noexcept { return counter_.has_value(); }
  // Payload bytes a frame needs to carry the checksum and the counter.
  [[nodiscard]] std::size_t bytes_needed() const noexcept { return bytes_needed_; }
  // A data frame long enough for both fields.
  [[nodiscard]] bool carries_fields(const Frame& frame) const noexcept {
    return frame.is_data() && frame.len >= bytes_needed_;
  }
  // 2^counter length (0 without a counter).
  [[nodiscard]] std::uint64_t counter_modulus() const noexcept { return counter_modulus_; }

  // Preconditions for the rest: carries_fields(frame).
  [[nodiscard]] std::uint8_t compute_checksum(const Frame& frame) const noexcept;
  [[nodiscard]] bool checksum_ok(const Frame& frame) const noexcept;
  [[nodiscard]] std::uint32_t counter(const Frame& frame) const noexcept;
  void set_counter(Frame& frame, std::uint32_t value) const noexcept;
  void set_checksum(Frame& frame) const noexcept;

 private:
  E2eProfile profile_;
  Crc8 crc_;
  std::optional<PreparedBits> counter_;
  std::uint64_t counter_modulus_ = 0;
  std::size_t bytes_needed_ = 0;
};

// A run-length hysteresis: invalid until `valid_after` good updates in a row, then valid until
// `invalid_after` bad updates in a row, and so on.
class ValidityHysteresis {
 public:
  ValidityHysteresis(std::uint32_t invalid_after, std::uint32_t valid_after) noexcept
      : invalid_after_(invalid_after), valid_after_(valid_after) {}
  // Feeds one outcome; returns valid().
  bool update(bool good) noexcept;
  [[nodiscard]] bool valid() const noexcept { return valid_; }
  void reset() noexcept;

 private:
  std::uint32_t invalid_after_;
  std::uint32_t valid_after_;
  std::uint32_t run_ = 0;  // consecutive outcomes that argue against the current state
  bool valid_ = false;
};

enum class E2eStatus : std::uint8_t {
  kOk,
  kTooShort,  // not a data frame, or too short for the checksum or counter
  kBadChecksum,
  kCounterRepeated,  // same counter as the previous frame
  kCounterJump,      // counter advanced by more than max_counter_step (or went back)
};

[[nodiscard]] std::string_view describe(E2eStatus status) noexcept;

struct E2eResult {
  E2eStatus status = E2eStatus::kOk;
  std::uint32_t lost = 0;      // frames missing before this one, from a counter step of 2..max_counter_step
  bool message_valid = false;  // the message's state after this frame (hysteresis)
  [[nodiscard]] bool frame_ok() const noexcept { return status == E2eStatus::kOk; }
};

// Receiver side, one per message. A frame's signals should be used only if frame_ok(); message_valid says
// whether the message as a whole is trusted.
class E2eChecker {
 public:
  explicit E2eChecker(const E2eProfile& profile)
      : codec_(profile), validity_(profile.invalid_after, profile.valid_after) {}

  // Checks length, then checksum, then counter. A frame with a bad checksum leaves the counter reference
  // unchanged; a repeated or jumping counter becomes the new reference (so one glitch costs one frame).
  E2eResult check(const Frame& frame) noexcept;
  [[nodiscard]] bool valid() const noexcept { return validity_.valid(); }
  // Forgets the counter reference and the validity (e.g. after a timeout).
  void reset() noexcept;
  [[nodiscard]] const E2eCodec& codec() const noexcept { return codec_; }

 private:
  E2eCodec codec_;
  ValidityHysteresis validity_;
  std::uint32_t last_counter_ = 0;
  bool have_counter_ = false;
};

// Transmitter side, one per message: fills in the counter (0, 1, ... wrapping) and then the checksum.
class E2eProtector {
 public:
  explicit E2eProtector(const E2eProfile& profile, std::uint32_t first_counter = 0);
  // False (frame unchanged) if !codec().carries_fields(frame).
  bool protect(Frame& frame) noexcept;
  [[nodiscard]] const E2eCodec& codec() const noexcept { return codec_; }

 private:
  E2eCodec codec_;
  std::uint32_t next_counter_;
};

}  // namespace navgw::can
