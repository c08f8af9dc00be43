#include "navgw/can/bits.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <iostream>
#include <random>
#include <vector>

#include "bits_reference.hpp"

namespace navgw::can {
namespace {

using Bytes = std::vector<std::uint8_t>;

constexpr BitLayout intel(std::uint32_t start, std::uint32_t length, bool is_signed = false) {
  return {start, length, BitOrder::kIntel, is_signed};
}
constexpr BitLayout motorola(std::uint32_t start, std::uint32_t length, bool is_signed = false) {
  return {start, length, BitOrder::kMotorola, is_signed};
}

// The field through the fast path on a kFdMaxLen buffer (as the codec uses it), checked against the
// convenience form and the naive reference so that every hand vector exercises all three.
std::uint64_t fast_extract(const BitLayout& layout, const Bytes& payload) {
  const std::optional<PreparedBits> p = PreparedBits::prepare(layout);
  EXPECT_TRUE(p.has_value());
  if (!p) return 0;
  std::array<std::uint8_t, kFdMaxLen> buffer{};
  std::copy(payload.begin(), payload.end(), buffer.begin());
  const std::uint64_t raw = p->extract(buffer);
  EXPECT_EQ(extract_bits(layout, payload), raw);
  EXPECT_EQ(reference::extract(layout, payload), raw);
  return raw;
}

const Bytes kP8{0x01, 0x23, 0x45, 0x67, 0x89, 0xAB, 0xCD, 0xEF};
const Bytes kP9{0x01, 0x23, 0x45, 0x67, 0x89, 0xAB, 0xCD, 0xEF, 0x1A};

TEST(Bits, IntelHandVectors) {
  // GIVEN payload 01 23 45 67 89 AB CD EF, bit k = bit k%8 of byte k/8
  EXPECT_EQ(fast_extract(intel(0, 8), kP8), 0x01U);
  EXPECT_EQ(fast_extract(intel(0, 1), kP8), 1U);
  EXPECT_EQ(fast_extract(intel(3, 1), kP8), 0U);
  EXPECT_EQ(fast_extract(intel(8, 16), kP8), 0x4523U);  // two bytes, little endian
  // Starting mid-nibble: byte 0's high nibble (0) then byte 1's low nibble (3).
  EXPECT_EQ(fast_extract(intel(4, 8), kP8), 0x30U);
  EXPECT_EQ(fast_extract(intel(12, 12), kP8), 0x452U);  // ends exactly at the end of byte 2
  // Three bytes: high nibble of byte 2 (4), byte 3 (67), low nibble of byte 4 (9).
  EXPECT_EQ(fast_extract(intel(20, 16), kP8), 0x9674U);
  EXPECT_EQ(fast_extract(intel(56, 8), kP8), 0xEFU);  // last byte, ends on the frame boundary
  EXPECT_EQ(fast_extract(intel(0, 64), kP8), 0xEFCDAB8967452301U);
  EXPECT_EQ(fast_extract(intel(1, 63), kP8), 0xEFCDAB8967452301U >> 1);
}

TEST(Bits, MotorolaHandVectors) {
  // GIVEN the same payload, start = MSB in sawtooth numbering
  EXPECT_EQ(fast_extract(motorola(7, 8), kP8), 0x01U);
  EXPECT_EQ(fast_extract(motorola(7, 16), kP8), 0x0123U);  // WHEEL_SPEED_FR's layout: 7|16@0
  EXPECT_EQ(fast_extract(motorola(0, 1), kP8), 1U);        // bit 0 of byte 0
  EXPECT_EQ(fast_extract(motorola(0, 9), kP8), 0x123U);    // bit 0 of byte 0, then all of byte 1
  // Mid-nibble start: bits 3..0 of byte 0 (1), then bits 7..4 of byte 1 (2).
  EXPECT_EQ(fast_extract(motorola(3, 8), kP8), 0x12U);
  EXPECT_EQ(fast_extract(motorola(11, 12), kP8), 0x345U);  // ends exactly at the end of byte 2
  // Three bytes ending on a byte boundary: low nibble of byte 0, bytes 1 and 2.
  EXPECT_EQ(fast_extract(motorola(3, 20), kP8), 0x12345U);
  // Three bytes, not aligned: bits 5..0 of byte 1 (0x23), byte 2 (0x45), bits 7..6 of byte 3 (01).
  EXPECT_EQ(fast_extract(motorola(13, 16), kP8), (0x23U << 10) | (0x45U << 2) | 0x1U);
  EXPECT_EQ(fast_extract(motorola(63, 8), kP8), 0xEFU);
  EXPECT_EQ(fast_extract(motorola(56, 1), kP8), 1U);  // bit 0 of the last byte
  EXPECT_EQ(fast_extract(motorola(7, 64), kP8), 0x0123456789ABCDEFU);
  EXPECT_EQ(fast_extract(motorola(6, 63), kP8), 0x0123456789ABCDEFU);  // bit 7 of byte 0 is 0 anyway
}

TEST(Bits, SignedFields) {
  const auto signed_value = [](const BitLayout& layout, const Bytes& payload) {
    const std::optional<PreparedBits> p = PreparedBits::prepare(layout);
    std::array<std::uint8_t, kFdMaxLen> buffer{};
    std::copy(payload.begin(), payload.end(), buffer.begin());
    const std::int64_t v = p->extract_signed(buffer);
    EXPECT_EQ(reference::extract_signed(layout, payload), v);
    return v;
  };
  EXPECT_EQ(signed_value(intel(56, 8, true), kP8), -17);                   // 0xEF
  EXPECT_EQ(signed_value(intel(0, 8, true), kP8), 1);                      // 0x01, positive
  EXPECT_EQ(signed_value(motorola(39, 16, true), kP8), 0x89AB - 0x10000);  // bytes 4, 5
  EXPECT_EQ(signed_value(intel(0, 1, true), kP8), -1);                     // a 1-bit signed field is 0 or -1
  EXPECT_EQ(signed_value(motorola(7, 64, true), Bytes{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE}), -2);
  EXPECT_EQ(signed_value(intel(0, 64, true), Bytes{0, 0, 0, 0, 0, 0, 0, 0x80}), INT64_MIN);
  EXPECT_EQ(sign_extend(0x7FFU, 12), 0x7FF);
  EXPECT_EQ(sign_extend(0x800U, 12), -2048);
}

TEST(Bits, SixtyFourBitFieldsStraddlingNineBytes) {
  // Intel bits 4..67: (LE64 >> 4) with the low nibble of byte 8 (A) as the top four bits.
  EXPECT_EQ(fast_extract(intel(4, 64), kP9), 0xAEFCDAB896745230U);
  // Motorola from bit 3 of byte 0: low nibble of byte 0, bytes 1..7, high nibble of byte 8.
  EXPECT_EQ(fast_extract(motorola(3, 64), kP9), 0x123456789ABCDEF1U);
  // Intel bits 7..65: byte 8 contributes its bits 0 and 1 (0x1A & 3 = 2) above LE64's top 57 bits.
  EXPECT_EQ(fast_extract(intel(7, 59), kP9), (0xEFCDAB8967452301U >> 7) | (std::uint64_t{0x1A & 0x3} << 57));
}

TEST(Bits, FieldsAtTheEndOfA64ByteFdPayload) {
  Bytes p(64, 0x00);
  p[62] = 0xA5;
  p[63] = 0x3C;
  EXPECT_EQ(fast_extract(intel(500, 12), p), 0x3CAU);  // high nibble of byte 62, byte 63
  EXPECT_EQ(fast_extract(intel(504, 8), p), 0x3CU);
  EXPECT_EQ(fast_extract(motorola(503, 16), p), 0xA53CU);
  EXPECT_EQ(fast_extract(motorola(499, 12), p), 0x53CU);
  EXPECT_EQ(fast_extract(motorola(511, 1), p), 0U);  // bit 7 of byte 63
  EXPECT_EQ(bytes_needed(intel(504, 8)), 64U);
  EXPECT_EQ(bytes_needed(intel(505, 8)), std::nullopt);      // bit 512 does not exist
  EXPECT_EQ(bytes_needed(motorola(496, 16)), std::nullopt);  // bit 0 of byte 62, then 15 more bits
}

TEST(Bits, InvalidLayoutsAndShortPayloads) {
  EXPECT_EQ(bytes_needed(intel(0, 0)), std::nullopt);
  EXPECT_EQ(bytes_needed(intel(0, 65)), std::nullopt);
  EXPECT_EQ(bytes_needed(motorola(7, 65)), std::nullopt);
  EXPECT_FALSE(PreparedBits::prepare(intel(0, 0)).has_value());
  EXPECT_EQ(bytes_needed(motorola(7, 16)), 2U);
  EXPECT_EQ(bytes_needed(motorola(0, 2)), 2U);  // bit 0 of byte 0 continues at bit 7 of byte 1
  EXPECT_EQ(bytes_needed(intel(7, 2)), 2U);
  // A 2-byte payload carries byte 1 but not a field reaching into byte 2.
  const Bytes two{0x12, 0x34};
  EXPECT_EQ(extract_bits(intel(8, 8), two), 0x34U);
  EXPECT_EQ(extract_bits(intel(9, 8), two), std::nullopt);
  EXPECT_EQ(extract_bits(motorola(15, 8), two), 0x34U);
  EXPECT_EQ(extract_bits(motorola(8, 2), two), std::nullopt);
  Bytes out = two;
  EXPECT_FALSE(insert_bits(intel(9, 8), out, 0xFF));
  EXPECT_EQ(out, two);
}

TEST(Bits, InsertLeavesNeighbouringBitsAlone) {
  // GIVEN an all-ones payload WHEN a zero is written THEN exactly the field's bits clear.
  const auto cleared = [](const BitLayout& layout, std::size_t len) {
    Bytes p(len, 0xFF);
    EXPECT_TRUE(insert_bits(layout, p, 0));
    Bytes ref(len, 0xFF);
    EXPECT_TRUE(reference::insert(layout, ref, 0));
    EXPECT_EQ(p, ref);
    return p;
  };
  EXPECT_EQ(cleared(motorola(13, 16), 8), (Bytes{0xFF, 0xC0, 0x00, 0x3F, 0xFF, 0xFF, 0xFF, 0xFF}));
  EXPECT_EQ(cleared(intel(20, 16), 8), (Bytes{0xFF, 0xFF, 0x0F, 0x00, 0xF0, 0xFF, 0xFF, 0xFF}));
  EXPECT_EQ(cleared(intel(4, 64), 9), (Bytes{0x0F, 0, 0, 0, 0, 0, 0, 0, 0xF0}));
  EXPECT_EQ(cleared(motorola(3, 64), 9), (Bytes{0xF0, 0, 0, 0, 0, 0, 0, 0, 0x0F}));
  // WHEN a value is written into a zero payload THEN it lands where the hand vectors read it.
  Bytes p(8, 0x00);
  ASSERT_TRUE(insert_bits(motorola(13, 16), p, 0x8D15));
  EXPECT_EQ(p, (Bytes{0x00, 0x23, 0x45, 0x40, 0, 0, 0, 0}));
  // Bits above the field's length are dropped, not spilled into neighbours.
  Bytes q(2, 0x00);
  ASSERT_TRUE(insert_bits(intel(4, 4), q, 0xFF));
  EXPECT_EQ(q, (Bytes{0xF0, 0x00}));
}

// Differential test: the prepared fast path against the bit-by-bit reference over random fields and
// payloads of every classic and FD length, in both byte orders, at every length 1..64.
TEST(Bits, DifferentialAgainstBitByBitReference) {
  constexpr std::uint64_t kSeed = 0x5EED'B175'2024'0001ULL;
  std::cout << "[ seed     ] Bits.DifferentialAgainstBitByBitReference seed = 0x" << std::hex << kSeed
            << std::dec << '\n';
  std::mt19937_64 rng(kSeed);
  constexpr std::array<std::size_t, 15> kLengths{1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  const auto uniform = [&](std::uint64_t lo, std::uint64_t hi) {
    return std::uniform_int_distribution<std::uint64_t>(lo, hi)(rng);
  };
  constexpr int kCases = 200'000;
  int checked = 0;
  for (int i = 0; i < kCases; ++i) {
    const std::size_t payload_len = kLengths[uniform(0, kLengths.size() - 1)];
    const auto length = static_cast<std::uint32_t>(uniform(1, std::min<std::uint64_t>(64, 8 * payload_len)));
    const BitOrder order = uniform(0, 1) == 0 ? BitOrder::kIntel : BitOrder::kMotorola;
    // Place the field anywhere it fits: Intel by its LSB, Motorola by its linear MSB position mapped back to
    // the sawtooth start bit.
    const std::uint64_t first = uniform(0, 8 * payload_len - length);
    const auto start =
        static_cast<std::uint32_t>(order == BitOrder::kIntel ? first : 8 * (first / 8) + 7 - first % 8);
    const BitLayout layout{start, length, order, uniform(0, 1) == 1};
    SCOPED_TRACE(testing::Message() << "case " << i << ": start " << start << " length " << length
                                    << (order == BitOrder::kIntel ? " @1" : " @0") << " payload "
                                    << payload_len);

    // Random payload, and random garbage beyond it in the 64-byte buffer: it must never matter.
    std::array<std::uint8_t, kFdMaxLen> buffer{};
    for (auto& b : buffer)
      b = static_cast<std::uint8_t>(uniform(0, 255));
    const std::span<const std::uint8_t> payload(buffer.data(), payload_len);

    const std::optional<PreparedBits> p = PreparedBits::prepare(layout);
    ASSERT_TRUE(p.has_value());
    ASSERT_LE(p->bytes_needed(), payload_len);
    const std::optional<std::uint64_t> expected = reference::extract(layout, payload);
    ASSERT_TRUE(expected.has_value());
    ASSERT_EQ(p->extract(buffer), *expected);
    ASSERT_EQ(p->extract_signed(buffer), *reference::extract_signed(layout, payload));

    const std::uint64_t value = rng();
    std::array<std::uint8_t, kFdMaxLen> fast = buffer;
    std::array<std::uint8_t, kFdMaxLen> naive = buffer;
    p->insert(fast, value);
    ASSERT_TRUE(reference::insert(layout, std::span<std::uint8_t>(naive.data(), payload_len), value));
    ASSERT_EQ(fast, naive);  // the whole buffer, garbage included, so nothing outside the field moved
    ASSERT_EQ(p->extract(fast), value & low_bits_mask(length));
    ++checked;
  }
  EXPECT_EQ(checked, kCases);
}

// bytes_needed agrees with the reference's own bounds check for arbitrary (also invalid) layouts.
TEST(Bits, BytesNeededMatchesReferenceBounds) {
  constexpr std::uint64_t kSeed = 0xB17E5ULL;
  std::cout << "[ seed     ] Bits.BytesNeededMatchesReferenceBounds seed = 0x" << std::hex << kSeed
            << std::dec << '\n';
  std::mt19937_64 rng(kSeed);
  const Bytes zeros(kFdMaxLen, 0);
  for (int i = 0; i < 50'000; ++i) {
    const BitLayout layout{static_cast<std::uint32_t>(rng() % 600), static_cast<std::uint32_t>(rng() % 66),
                           (rng() & 1U) != 0U ? BitOrder::kIntel : BitOrder::kMotorola, false};
    const std::optional<std::size_t> needed = bytes_needed(layout);
    SCOPED_TRACE(testing::Message() << "start " << layout.start_bit << " length " << layout.length);
    const bool fits_64 = reference::extract(layout, zeros).has_value();
    ASSERT_EQ(needed.has_value(), fits_64);
    if (!needed) continue;
    // The field fits in `needed` bytes and not in one byte less.
    ASSERT_TRUE(reference::extract(layout, std::span(zeros.data(), *needed)).has_value());
    ASSERT_FALSE(reference::extract(layout, std::span(zeros.data(), *needed - 1)).has_value());
  }
}

}  // namespace
}  // namespace navgw::can
