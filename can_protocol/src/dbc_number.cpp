#include "dbc_number.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

namespace navgw::can::detail {
namespace {

// The text without a leading '+'; nullopt for a second sign ("+-1", "++1").
std::optional<std::string_view> without_plus(std::string_view text) noexcept {
  if (text.empty() || text[0] != '+') return text;
  text.remove_prefix(1);
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) return std::nullopt;
  return text;
}

// True if all of `text` (after an optional '-') is decimal digits.
bool is_plain_integer(std::string_view text) noexcept {
  if (!text.empty() && text[0] == '-') text.remove_prefix(1);
  if (text.empty()) return false;
  for (const char c : text)
    if (c < '0' || c > '9') return false;
  return true;
}

}  // namespace

std::optional<DbcInteger> parse_dbc_integer(std::string_view text) noexcept {
  const std::optional<std::string_view> unsigned_text = without_plus(text);
  if (!unsigned_text) return std::nullopt;
  const std::string_view t = *unsigned_text;
  if (is_plain_integer(t)) {
    std::int64_t v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec == std::errc{}) return DbcInteger{v, false};
    // Only out-of-range remains for an all-digit text.
    const bool negative = t[0] == '-';
    return DbcInteger{
        negative ? std::numeric_limits<std::int64_t>::min() : std::numeric_limits<std::int64_t>::max(), true};
  }
  const std::optional<DbcDouble> parsed = parse_dbc_double(text);
  if (!parsed || std::trunc(parsed->value) != parsed->value) return std::nullopt;
  const double d = parsed->value;
  // 2^63 is the first double above int64; -2^63 itself is representable. Comparing before the cast keeps
  // it defined behaviour.
  constexpr double kTwoTo63 = 9223372036854775808.0;
  if (d >= kTwoTo63) return DbcInteger{std::numeric_limits<std::int64_t>::max(), true};
  if (d < -kTwoTo63) return DbcInteger{std::numeric_limits<std::int64_t>::min(), true};
  return DbcInteger{static_cast<std::int64_t>(d), false};
}

std::optional<std::uint64_t> parse_dbc_unsigned(std::string_view text) noexcept {
  const std::optional<std::string_view> t = without_plus(text);
  if (!t || t->empty() || (*t)[0] == '-' || !is_plain_integer(*t)) return std::nullopt;
  std::uint64_t v = 0;
  const auto r = std::from_chars(t->data(), t->data() + t->size(), v);
  if (r.ec != std::errc{}) return std::nullopt;
  return v;
}

std::optional<DbcDouble> parse_dbc_double(std::string_view text) noexcept {
  const std::optional<std::string_view> t = without_plus(text);
  if (!t) return std::nullopt;
  double v = 0.0;
  const auto r = std::from_chars(t->data(), t->data() + t->size(), v);
  if (r.ptr != t->data() + t->size()) return std::nullopt;
  if (r.ec == std::errc::result_out_of_range) {
    // Beyond the largest double, unless the exponent is negative or the mantissa starts "0." / "." (then
    // below the smallest subnormal).
    const bool negative = (*t)[0] == '-';
    const std::size_t e = t->find_first_of("eE");
    const std::string_view mantissa =
        t->substr(negative ? 1U : 0U, e == std::string_view::npos ? e : e - (negative ? 1U : 0U));
    const bool underflow = e != std::string_view::npos
                               ? t->substr(e + 1).starts_with('-')
                               : mantissa.starts_with("0.") || mantissa.starts_with('.');
    const double magnitude = underflow ? 0.0 : std::numeric_limits<double>::max();
    return DbcDouble{negative ? -magnitude : magnitude, true};
  }
  if (r.ec != std::errc{} || !std::isfinite(v)) return std::nullopt;
  return DbcDouble{v, false};
}

}  // namespace navgw::can::detail
