#include "navgw/can/bits.hpp"

#include <algorithm>
#include <array>

namespace navgw::can {
namespace {

// Linear big-endian position of a Motorola field's MSB (see the header's numbering).
constexpr std::uint64_t motorola_msb_position(std::uint64_t start_bit) noexcept {
  return 8U * (start_bit / 8U) + 7U - start_bit % 8U;
}

constexpr std::size_t kLastWindowByte = kFdMaxLen - 8U;

}  // namespace

std::optional<std::size_t> bytes_needed(const BitLayout& layout) noexcept {
  if (layout.length < 1 || layout.length > 64) return std::nullopt;
  const std::uint64_t start = layout.start_bit;
  const std::uint64_t last_bit = layout.order == BitOrder::kIntel
                                     ? start + layout.length - 1U
                                     : motorola_msb_position(start) + layout.length - 1U;
  const std::uint64_t needed = last_bit / 8U + 1U;
  if (needed > kFdMaxLen) return std::nullopt;
  return static_cast<std::size_t>(needed);
}

std::optional<PreparedBits> PreparedBits::prepare(const BitLayout& layout) noexcept {
  const std::optional<std::size_t> needed = can::bytes_needed(layout);
  if (!needed) return std::nullopt;
  PreparedBits p;
  p.mask_ = low_bits_mask(layout.length);
  p.length_ = static_cast<std::uint8_t>(layout.length);
  p.order_ = layout.order;
  p.is_signed_ = layout.is_signed;
  p.bytes_needed_ = static_cast<std::uint8_t>(*needed);
  const std::size_t first_byte = layout.start_bit / 8U;
  // Near the end of the buffer the window slides back so that its eight bytes stay inside; a field that
  // needs a ninth byte starts at byte 55 at the latest, so it never slides.
  const std::size_t window = std::min(first_byte, kLastWindowByte);
  p.window_byte_ = static_cast<std::uint8_t>(window);
  const std::size_t slide_bits = 8U * (first_byte - window);
  if (layout.order == BitOrder::kIntel) {
    const std::size_t shift = layout.start_bit % 8U + slide_bits;
    p.shift_ = static_cast<std::uint8_t>(shift);
    p.spill_ = static_cast<std::uint8_t>(shift + layout.length > 64U ? shift + layout.length - 64U : 0U);
  } else {
    // Position of the field's LSB inside the big-endian window word, counted from the word's MSB.
    const std::size_t lsb_in_window =
        motorola_msb_position(layout.start_bit) + layout.length - 1U - 8U * window;
    if (lsb_in_window <= 63U) {
      p.shift_ = static_cast<std::uint8_t>(63U - lsb_in_window);
    } else {
      p.spill_ = static_cast<std::uint8_t>(lsb_in_window - 63U);
    }
  }
  return p;
}

std::optional<std::uint64_t> extract_bits(const BitLayout& layout,
                                          std::span<const std::uint8_t> payload) noexcept {
  const std::optional<PreparedBits> p = PreparedBits::prepare(layout);
  if (!p || p->bytes_needed() > payload.size()) return std::nullopt;
  std::array<std::uint8_t, kFdMaxLen> buffer{};
  std::copy_n(payload.begin(), std::min(payload.size(), kFdMaxLen), buffer.begin());
  return p->extract(buffer);
}

bool insert_bits(const BitLayout& layout, std::span<std::uint8_t> payload, std::uint64_t raw) noexcept {
  const std::optional<PreparedBits> p = PreparedBits::prepare(layout);
  if (!p || p->bytes_needed() > payload.size()) return false;
  std::array<std::uint8_t, kFdMaxLen> buffer{};
  const std::size_t n = std::min(payload.size(), kFdMaxLen);
  std::copy_n(payload.begin(), n, buffer.begin());
  p->insert(buffer, raw);
  std::copy_n(buffer.begin(), n, payload.begin());
  return true;
}

}  // namespace navgw::can
