// Raw bit fields of a CAN payload as a DBC describes them (`start|length@order sign`), read and written
// with one unaligned 64-bit load (plus one byte for fields that straddle nine bytes) and precomputed
// shifts and masks. A field is validated and "prepared" once; extract/insert are then branch-light,
// noexcept and never allocate.
//
// Bit numbering (DBC / Vector convention): bit k of the payload is bit (k % 8) of byte (k / 8), bit 0 being
// the least significant bit of the byte.
//   Intel (`@1`, little endian): `start_bit` is the field's LSB; the field's bits ascend k, k+1, ... through
//     the bytes.
//   Motorola (`@0`, big endian): `start_bit` is the field's MSB in the "sawtooth" numbering: within a byte
//     the bits descend 7 -> 0, then continue at bit 7 of the next byte. In a linear big-endian numbering
//     (position 0 = MSB of byte 0, position 8b+7-j = bit j of byte b) the field is contiguous: it occupies
//     positions msb .. msb+length-1, with msb = 8*(start_bit/8) + 7 - start_bit%8.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>

#include "navgw/can/frame.hpp"

namespace navgw::can {

enum class BitOrder : std::uint8_t {
  kIntel,     // DBC `@1`, little endian
  kMotorola,  // DBC `@0`, big endian, sawtooth start bit
};

// A bit field as written in a DBC `SG_` line (the signal's value type is the codec's business).
struct BitLayout {
  std::uint32_t start_bit = 0;
  std::uint32_t length = 1;  // 1..64
  BitOrder order = BitOrder::kIntel;
  bool is_signed = false;  // two's complement
};

// Bytes of payload the field needs (index of its last byte + 1), or nullopt if the layout is invalid:
// length outside 1..64, or a field that would extend beyond kFdMaxLen bytes.
[[nodiscard]] std::optional<std::size_t> bytes_needed(const BitLayout& layout) noexcept;

// Sign-extends the low `length` bits of `raw` (1..64) as a two's complement number.
[[nodiscard]] constexpr std::int64_t sign_extend(std::uint64_t raw, std::uint32_t length) noexcept {
  if (length >= 64) return static_cast<std::int64_t>(raw);
  const std::uint64_t sign = std::uint64_t{1} << (length - 1);
  return static_cast<std::int64_t>((raw ^ sign) - sign);
}

// Mask of the low `length` bits (1..64).
[[nodiscard]] constexpr std::uint64_t low_bits_mask(std::uint32_t length) noexcept {
  return length >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << length) - 1U;
}

// A validated field, prepared for payload buffers of kFdMaxLen bytes (Frame::data): the 8-byte load window
// is placed so that it never leaves such a buffer, whatever the frame's actual length. Bytes of the
// buffer outside the field never influence extract() and are written back unchanged by insert().
class PreparedBits {
 public:
  using Buffer = std::span<const std::uint8_t, kFdMaxLen>;
  using MutableBuffer = std::span<std::uint8_t, kFdMaxLen>;

  // nullopt if bytes_needed(layout) is nullopt.
  [[nodiscard]] static std::optional<PreparedBits> prepare(const BitLayout& layout) noexcept;

  [[nodiscard]] std::uint32_t length() const noexcept { return length_; }
  [[nodiscard]] bool is_signed() const noexcept { return is_signed_; }
  [[nodiscard]] std::uint64_t mask() const noexcept { return mask_; }
  // Payload bytes the field needs: a frame with fewer bytes does not carry it.
  [[nodiscard]] std::size_t bytes_needed() const noexcept { return bytes_needed_; }

  // The field's raw bits, zero-extended (bit 0 = the field's LSB).
  [[nodiscard]] std::uint64_t extract(Buffer buffer) const noexcept {
    const std::uint8_t* window = buffer.data() + window_byte_;
    std::uint64_t raw = 0;
    if (order_ == BitOrder::kIntel) {
      raw = load_le(window) >> shift_;
      if (spill_ != 0) raw |= std::uint64_t{window[8]} << (64U - shift_);
    } else if (spill_ == 0) {
      raw = load_be(window) >> shift_;
    } else {
      raw = (load_be(window) << spill_) | (std::uint64_t{window[8]} >> (8U - spill_));
    }
    return raw & mask_;
  }

  // The field as a two's complement number if the layout is signed, else zero-extended.
  [[nodiscard]] std::int64_t extract_signed(Buffer buffer) const noexcept {
    const std::uint64_t raw = extract(buffer);
    return is_signed_ ? sign_extend(raw, length_) : static_cast<std::int64_t>(raw);
  }

  // Writes the low length() bits of `raw` into the field; other bits of the buffer are unchanged.
  void insert(MutableBuffer buffer, std::uint64_t raw) const noexcept {
    std::uint8_t* window = buffer.data() + window_byte_;
    raw &= mask_;
    if (order_ == BitOrder::kIntel) {
      const std::uint64_t word = load_le(window);
      store_le(window, (word & ~(mask_ << shift_)) | (raw << shift_));
      if (spill_ != 0) {
        const auto high_mask = static_cast<std::uint8_t>(mask_ >> (64U - shift_));
        window[8] = static_cast<std::uint8_t>((window[8] & ~high_mask) | (raw >> (64U - shift_)));
      }
    } else if (spill_ == 0) {
      const std::uint64_t word = load_be(window);
      store_be(window, (word & ~(mask_ << shift_)) | (raw << shift_));
    } else {
      // The field's top (length - spill) bits end the window; its low `spill` bits open the ninth byte.
      const std::uint64_t word = load_be(window);
      const std::uint64_t window_mask = mask_ >> spill_;
      store_be(window, (word & ~window_mask) | (raw >> spill_));
      const auto low_mask = static_cast<std::uint8_t>(((1U << spill_) - 1U) << (8U - spill_));
      const auto low_bits = static_cast<std::uint8_t>((raw << (8U - spill_)) & low_mask);
      window[8] = static_cast<std::uint8_t>((window[8] & ~low_mask) | low_bits);
    }
  }

 private:
  PreparedBits() = default;

  static std::uint64_t load_le(const std::uint8_t* p) noexcept {
    std::uint64_t v = 0;
    std::memcpy(&v, p, sizeof v);
    if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap64(v);
    return v;
  }
  static std::uint64_t load_be(const std::uint8_t* p) noexcept {
    std::uint64_t v = 0;
    std::memcpy(&v, p, sizeof v);
    if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap64(v);
    return v;
  }
  static void store_le(std::uint8_t* p, std::uint64_t v) noexcept {
    if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap64(v);
    std::memcpy(p, &v, sizeof v);
  }
  static void store_be(std::uint8_t* p, std::uint64_t v) noexcept {
    if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap64(v);
    std::memcpy(p, &v, sizeof v);
  }

  std::uint64_t mask_ = 0;
  std::uint8_t window_byte_ = 0;  // first byte of the 8-byte load window
  std::uint8_t shift_ = 0;        // right shift of the window word that aligns the field's LSB to bit 0
  std::uint8_t spill_ = 0;        // field bits in the ninth byte (window_byte_ + 8), 0..7
  std::uint8_t bytes_needed_ = 0;
  std::uint8_t length_ = 0;
  BitOrder order_ = BitOrder::kIntel;
  bool is_signed_ = false;
};

// Convenience forms over a payload of any length (e.g. a received frame's `payload()`): nullopt if the
// layout is invalid or the payload is too short to carry the field. They copy the payload into a
// kFdMaxLen-byte buffer first; the codec uses PreparedBits directly on Frame::data instead.
[[nodiscard]] std::optional<std::uint64_t> extract_bits(const BitLayout& layout,
                                                        std::span<const std::uint8_t> payload) noexcept;
// Writes the low `length` bits of `raw`; false (payload unchanged) if the field does not fit.
[[nodiscard]] bool insert_bits(const BitLayout& layout, std::span<std::uint8_t> payload,
                               std::uint64_t raw) noexcept;

}  // namespace navgw::can
