// Test-only reference for DBC bit fields: walks a field one bit at a time, following the DBC definition
// literally (Intel: LSB at start_bit, bits ascend; Motorola: MSB at start_bit, sawtooth descent 7 -> 0 then
// bit 7 of the next byte). Deliberately naive and independent of PreparedBits' window arithmetic, so that
// the differential tests compare two derivations of the same definition.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "navgw/can/bits.hpp"

namespace navgw::can::reference {

// Calls visit(bit_index_from_lsb, payload_bit_number) for every bit of the field, payload bit numbers being
// 8*byte + bit; false (and no call at all) if the layout is invalid or any bit falls beyond `payload_len`.
template <typename Visit>
bool for_each_bit_lsb_first(const BitLayout& layout, std::size_t payload_len, Visit&& visit) {
  if (layout.length < 1 || layout.length > 64) return false;
  std::uint64_t positions[64];
  std::uint64_t pos = layout.start_bit;
  for (std::uint32_t i = 0; i < layout.length; ++i) {
    if (pos >= 8U * payload_len) return false;
    positions[i] = pos;
    if (layout.order == BitOrder::kIntel) {
      ++pos;
    } else if (pos % 8U == 0U) {
      pos += 15U;  // from bit 0 of byte b to bit 7 of byte b+1
    } else {
      --pos;
    }
  }
  // Intel lists LSB first; Motorola walked from the MSB.
  for (std::uint32_t i = 0; i < layout.length; ++i) {
    const std::uint32_t from_lsb = layout.order == BitOrder::kIntel ? i : layout.length - 1U - i;
    visit(from_lsb, positions[i]);
  }
  return true;
}

inline std::optional<std::uint64_t> extract(const BitLayout& layout, std::span<const std::uint8_t> payload) {
  std::uint64_t raw = 0;
  const bool ok = for_each_bit_lsb_first(layout, payload.size(), [&](std::uint32_t bit, std::uint64_t pos) {
    const std::uint64_t value = (payload[pos / 8U] >> (pos % 8U)) & 1U;
    raw |= value << bit;
  });
  if (!ok) return std::nullopt;
  return raw;
}

inline std::optional<std::int64_t> extract_signed(const BitLayout& layout,
                                                  std::span<const std::uint8_t> payload) {
  const std::optional<std::uint64_t> raw = extract(layout, payload);
  if (!raw) return std::nullopt;
  if (!layout.is_signed || layout.length == 64) return static_cast<std::int64_t>(*raw);
  // Two's complement by arithmetic, not by bit tricks: values with the sign bit set are raw - 2^length.
  const bool negative = ((*raw >> (layout.length - 1U)) & 1U) != 0U;
  if (!negative) return static_cast<std::int64_t>(*raw);
  return static_cast<std::int64_t>(*raw) - (std::int64_t{1} << (layout.length - 1U)) -
         (std::int64_t{1} << (layout.length - 1U));
}

inline bool insert(const BitLayout& layout, std::span<std::uint8_t> payload, std::uint64_t raw) {
  return for_each_bit_lsb_first(layout, payload.size(), [&](std::uint32_t bit, std::uint64_t pos) {
    const auto byte_bit = static_cast<std::uint8_t>(1U << (pos % 8U));
    if (((raw >> bit) & 1U) != 0U) {
      payload[pos / 8U] = static_cast<std::uint8_t>(payload[pos / 8U] | byte_bit);
    } else {
      payload[pos / 8U] = static_cast<std::uint8_t>(payload[pos / 8U] & ~byte_bit);
    }
  });
}

}  // namespace navgw::can::reference
