// The number grammar of DBC files, as exporters write it (internal to the parser). Every number the
// parser and the builder read goes through these functions, so that all statements accept the same forms:
// a sign or a leading '+', decimals and exponents ("-9.22337203685478E+018", which CANdb++ writes for the
// bounds of 64-bit INT attributes).
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace navgw::can::detail {

// An integer read from any number form.
struct DbcInteger {
  std::int64_t value = 0;
  bool clamped = false;  // the text lies beyond the int64 range; `value` is the nearest bound
};

// "[+-]digits" exactly, or a decimal / exponent form whose value is a whole number ("1.0E+002", the
// rounded 64-bit bounds CANdb++ writes). Values beyond int64 are clamped, not rejected: exporters write
// unsigned 64-bit bounds such as 18446744073709551615. nullopt for a fraction or a malformed text.
[[nodiscard]] std::optional<DbcInteger> parse_dbc_integer(std::string_view text) noexcept;

// "[+]digits" only, exactly (ids, bit positions, lengths: places where no exporter writes other forms).
[[nodiscard]] std::optional<std::uint64_t> parse_dbc_unsigned(std::string_view text) noexcept;

struct DbcDouble {
  double value = 0.0;
  bool clamped = false;  // beyond the double range (`value` is the largest finite double) or below it (0)
};

// Any number form as a double. CANdb++ writes the limits of FLOAT attributes as DBL_MAX rounded up to 15
// digits ("1.79769313486232E+308"), one step beyond the range, so such texts are clamped rather than
// rejected. nullopt for a malformed text.
[[nodiscard]] std::optional<DbcDouble> parse_dbc_double(std::string_view text) noexcept;

}  // namespace navgw::can::detail
