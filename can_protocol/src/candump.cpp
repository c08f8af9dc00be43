#include "navgw/can/candump.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace navgw::can {
namespace {

constexpr std::int64_t kNsPerSecond = 1'000'000'000;
constexpr std::int64_t kSecondsPerDay = 86'400;
// Largest whole-second count whose nanoseconds fit an int64 (the fraction is checked separately).
constexpr std::int64_t kMaxSeconds = std::numeric_limits<std::int64_t>::max() / kNsPerSecond;
constexpr std::size_t kStreamBufferBytes = std::size_t{1} << 16;
constexpr std::string_view kDropCountPrefix = "DROPCOUNT: dropped ";
constexpr std::string_view kRemoteRequest = "remote request";
constexpr std::string_view kErrorFrameText = "ERRORFRAME";

// Hex digit values, -1 for anything else: one table load per character on the hot path.
constexpr std::array<std::int8_t, 256> kHexValue = [] {
  std::array<std::int8_t, 256> t{};
  for (auto& v : t)
    v = -1;
  for (int c = '0'; c <= '9'; ++c)
    t[static_cast<std::size_t>(c)] = static_cast<std::int8_t>(c - '0');
  for (int c = 'A'; c <= 'F'; ++c)
    t[static_cast<std::size_t>(c)] = static_cast<std::int8_t>(c - 'A' + 10);
  for (int c = 'a'; c <= 'f'; ++c)
    t[static_cast<std::size_t>(c)] = static_cast<std::int8_t>(c - 'a' + 10);
  return t;
}();

constexpr std::array<char, 16> kHexUpper{'0', '1', '2', '3', '4', '5', '6', '7',
                                         '8', '9', 'A', 'B', 'C', 'D', 'E', 'F'};

int hex_value(char c) noexcept {
  return kHexValue[static_cast<unsigned char>(c)];
}
bool is_digit(char c) noexcept {
  return c >= '0' && c <= '9';
}
bool is_blank(char c) noexcept {
  return c == ' ' || c == '\t';
}

std::size_t skip_blanks(std::string_view s, std::size_t pos) noexcept {
  while (pos < s.size() && is_blank(s[pos]))
    ++pos;
  return pos;
}

std::size_t token_end(std::string_view s, std::size_t pos) noexcept {
  while (pos < s.size() && !is_blank(s[pos]))
    ++pos;
  return pos;
}

CandumpParse fail(CandumpError error, std::size_t offset) noexcept {
  CandumpParse r;
  r.error = error;
  r.offset = offset;
  return r;
}

// Reads exactly `count` decimal digits at s[pos..]; false if any is missing.
bool fixed_digits(std::string_view s, std::size_t pos, std::size_t count, unsigned& value) noexcept {
  if (pos + count > s.size()) return false;
  value = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (!is_digit(s[pos + i])) return false;
    value = value * 10U + static_cast<unsigned>(s[pos + i] - '0');
  }
  return true;
}

// ".fraction" (0..9 digits) at s[pos..], if present, as nanoseconds. The digits are scaled, never rounded:
// ".5" is 500'000'000 ns exactly.
CandumpError parse_fraction(std::string_view s, std::size_t& pos, std::int64_t& ns) noexcept {
  ns = 0;
  if (pos >= s.size() || s[pos] != '.') return CandumpError::kNone;
  ++pos;
  int digits = 0;
  while (pos < s.size() && is_digit(s[pos])) {
    if (digits == 9) return CandumpError::kTimestampRange;
    ns = ns * 10 + (s[pos] - '0');
    ++digits;
    ++pos;
  }
  for (int d = digits; d < 9; ++d)
    ns *= 10;
  return CandumpError::kNone;
}

// "[-]seconds[.fraction]" at s[pos..] up to the ')'.
CandumpError parse_seconds(std::string_view s, std::size_t& pos, std::int64_t& t_ns) noexcept {
  const bool negative = pos < s.size() && s[pos] == '-';
  if (negative) ++pos;
  if (pos >= s.size() || !is_digit(s[pos])) return CandumpError::kBadTimestamp;
  std::int64_t seconds = 0;
  while (pos < s.size() && is_digit(s[pos])) {
    seconds = seconds * 10 + (s[pos] - '0');
    if (seconds > kMaxSeconds) return CandumpError::kTimestampRange;
    ++pos;
  }
  std::int64_t fraction_ns = 0;
  const CandumpError e = parse_fraction(s, pos, fraction_ns);
  if (e != CandumpError::kNone) return e;
  if (fraction_ns > std::numeric_limits<std::int64_t>::max() - seconds * kNsPerSecond)
    return CandumpError::kTimestampRange;
  t_ns = seconds * kNsPerSecond + fraction_ns;
  if (negative) t_ns = -t_ns;
  return CandumpError::kNone;
}

bool char_at(std::string_view s, std::size_t pos, char c) noexcept {
  return pos < s.size() && s[pos] == c;
}

// "YYYY-MM-DD hh:mm:ss[.fraction]" at s[pos..] (candump -t A), taken as UTC.
CandumpError parse_date(std::string_view s, std::size_t& pos, std::int64_t& t_ns) noexcept {
  unsigned year = 0;
  unsigned month = 0;
  unsigned day = 0;
  unsigned hour = 0;
  unsigned minute = 0;
  unsigned second = 0;
  const std::size_t p = pos;
  if (!fixed_digits(s, p, 4, year) || !char_at(s, p + 4, '-') || !fixed_digits(s, p + 5, 2, month) ||
      !char_at(s, p + 7, '-') || !fixed_digits(s, p + 8, 2, day) || !char_at(s, p + 10, ' ') ||
      !fixed_digits(s, p + 11, 2, hour) || !char_at(s, p + 13, ':') || !fixed_digits(s, p + 14, 2, minute) ||
      !char_at(s, p + 16, ':') || !fixed_digits(s, p + 17, 2, second))
    return CandumpError::kBadTimestamp;
  const std::chrono::year_month_day ymd{std::chrono::year{static_cast<int>(year)}, std::chrono::month{month},
                                        std::chrono::day{day}};
  if (!ymd.ok() || hour > 23 || minute > 59 || second > 59) return CandumpError::kBadDate;
  pos = p + 19;
  std::int64_t fraction_ns = 0;
  const CandumpError e = parse_fraction(s, pos, fraction_ns);
  if (e != CandumpError::kNone) return e;
  const std::int64_t days = std::chrono::sys_days{ymd}.time_since_epoch().count();
  const std::int64_t seconds = days * kSecondsPerDay + hour * 3600 + minute * 60 + second;
  // int64 nanoseconds span the years 1677..2262; four-digit years outside them are out of range.
  if (seconds >= kMaxSeconds || seconds <= -kMaxSeconds) return CandumpError::kTimestampRange;
  t_ns = seconds * kNsPerSecond + fraction_ns;
  return CandumpError::kNone;
}

// "(...)" at s[pos] == '('; leaves pos after the ')'.
CandumpParse parse_timestamp(std::string_view s, std::size_t& pos, CandumpRecord& out) noexcept {
  ++pos;  // '('
  // A date has a '-' after four digits; seconds never do.
  const bool is_date = pos + 4 < s.size() && s[pos + 4] == '-' && is_digit(s[pos]);
  const std::size_t start = pos;
  const CandumpError e = is_date ? parse_date(s, pos, out.t_ns) : parse_seconds(s, pos, out.t_ns);
  if (e != CandumpError::kNone) return fail(e, e == CandumpError::kBadTimestamp ? pos : start);
  if (pos >= s.size() || s[pos] != ')') return fail(CandumpError::kBadTimestamp, pos);
  ++pos;
  out.time = is_date ? CandumpTime::kDate : CandumpTime::kSeconds;
  return {};
}

CandumpParse parse_dropcount(std::string_view line, std::size_t pos, CandumpParse r) noexcept {
  pos += kDropCountPrefix.size();
  if (pos >= line.size() || !is_digit(line[pos])) return fail(CandumpError::kTrailingText, pos);
  std::uint64_t dropped = 0;
  while (pos < line.size() && is_digit(line[pos])) {
    dropped = dropped * 10U + static_cast<std::uint64_t>(line[pos] - '0');
    if (dropped > std::numeric_limits<std::uint32_t>::max()) return fail(CandumpError::kTrailingText, pos);
    ++pos;
  }
  r.kind = CandumpLineKind::kDropCount;
  r.dropped = static_cast<std::uint32_t>(dropped);
  return r;
}

bool standard_id_out_of_range(const Frame& f) noexcept {
  return f.kind != FrameKind::kError && !f.extended && f.id > kStandardIdMask;
}

// The rest of a log line from the frame text token [pos, end).
CandumpParse parse_log_frame(std::string_view line, std::size_t pos, std::size_t end,
                             CandumpRecord& out) noexcept {
  out.format = CandumpFormat::kLog;
  const FrameTextResult fr = parse_frame_text(line.substr(pos, end - pos), out.frame);
  if (!fr.ok()) {
    CandumpParse r = fail(CandumpError::kBadFrame, pos + fr.column);
    r.frame_error = fr.error;
    return r;
  }
  if (standard_id_out_of_range(out.frame)) return fail(CandumpError::kBadId, pos);
  pos = skip_blanks(line, end);
  if (pos == line.size()) return {};
  const char c = line[pos];
  const bool marker = c == 'R' || c == 'r' || c == 'T' || c == 't';
  if (!marker || skip_blanks(line, pos + 1) != line.size()) return fail(CandumpError::kTrailingText, pos);
  out.direction = (c == 'R' || c == 'r') ? FrameDirection::kRx : FrameDirection::kTx;
  return {};
}

// candump -x columns "RX|TX B|- E|-" starting at the token [pos, end); leaves pos after them.
CandumpParse parse_extra_info(std::string_view line, std::size_t& pos, std::size_t end, CandumpRecord& out,
                              bool& brs, bool& esi) noexcept {
  out.direction = line[pos] == 'R' ? FrameDirection::kRx : FrameDirection::kTx;
  pos = skip_blanks(line, end);
  const auto flag = [&](char set, bool& value) {
    if (pos >= line.size() || token_end(line, pos) != pos + 1 || (line[pos] != set && line[pos] != '-'))
      return false;
    value = line[pos] == set;
    pos = skip_blanks(line, pos + 1);
    return true;
  };
  if (!flag('B', brs)) return fail(CandumpError::kBadFlags, pos);
  if (!flag('E', esi)) return fail(CandumpError::kBadFlags, pos);
  return {};
}

// "[n]" (classic), "[nn]" (FD) or "{D}" (classic with raw DLC) at line[pos]; leaves pos after it.
CandumpParse parse_screen_length(std::string_view line, std::size_t& pos, Frame& frame) noexcept {
  const std::size_t start = pos;
  if (pos + 2 < line.size() && line[pos] == '{' && line[pos + 2] == '}' && hex_value(line[pos + 1]) >= 0) {
    // candump -8: a DLC of 9..15 on an 8-byte classic frame.
    frame.len = static_cast<std::uint8_t>(std::min(hex_value(line[pos + 1]), 8));
    pos += 3;
    return {};
  }
  if (line[pos] != '[') return fail(CandumpError::kBadLength, start);
  ++pos;
  unsigned len = 0;
  std::size_t digits = 0;
  while (pos < line.size() && is_digit(line[pos]) && digits < 3) {
    len = len * 10U + static_cast<unsigned>(line[pos] - '0');
    ++digits;
    ++pos;
  }
  if (pos >= line.size() || line[pos] != ']') return fail(CandumpError::kBadLength, start);
  ++pos;
  if (digits == 1 && len <= kClassicMaxLen) {
    frame.len = static_cast<std::uint8_t>(len);
    return {};
  }
  if (digits == 2 && is_valid_fd_length(len) && frame.kind != FrameKind::kError) {
    frame.kind = FrameKind::kFd;
    frame.len = static_cast<std::uint8_t>(len);
    return {};
  }
  return fail(CandumpError::kBadLength, start);
}

bool is_hex_byte_token(std::string_view line, std::size_t pos) noexcept {
  return pos + 1 < line.size() && hex_value(line[pos]) >= 0 && hex_value(line[pos + 1]) >= 0 &&
         token_end(line, pos) == pos + 2;
}

// candump -a: `'text'` with one character per data byte, '.' for the unprintable ones.
bool ascii_column_matches(std::string_view text, const Frame& frame) noexcept {
  if (text.size() != std::size_t{frame.len} + 2U || text.front() != '\'' || text.back() != '\'') return false;
  for (std::size_t i = 0; i < frame.len; ++i) {
    const std::uint8_t b = frame.data[i];
    const char shown = (b > 0x1F && b < 0x7F) ? static_cast<char>(b) : '.';
    if (text[i + 1] != shown) return false;
  }
  return true;
}

// The rest of a screen line from the token [pos, end) after the interface name.
CandumpParse parse_screen_frame(std::string_view line, std::size_t pos, std::size_t end,
                                CandumpRecord& out) noexcept {
  out.format = CandumpFormat::kScreen;
  Frame& f = out.frame;
  f = Frame{};
  bool brs = false;
  bool esi = false;
  const std::string_view first = line.substr(pos, end - pos);
  if (first == "RX" || first == "TX") {
    const CandumpParse r = parse_extra_info(line, pos, end, out, brs, esi);
    if (!r.ok()) return r;
    end = token_end(line, pos);
    if (pos == line.size()) return fail(CandumpError::kMissingFrame, pos);
  }

  const std::size_t id_start = pos;
  std::uint32_t id = 0;
  for (; pos < end; ++pos) {
    const int v = hex_value(line[pos]);
    if (v < 0 || pos - id_start >= 8) return fail(CandumpError::kBadId, pos);
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  const std::size_t id_digits = pos - id_start;
  if (id_digits == 3) {
    if (id > kStandardIdMask) return fail(CandumpError::kBadId, id_start);
    f.id = id;
  } else if (id_digits == 8) {
    f.kind = (id & kErrorFrameFlag) != 0U ? FrameKind::kError : FrameKind::kClassic;
    f.extended = f.kind != FrameKind::kError;
    f.id = id & kExtendedIdMask;
  } else {
    return fail(CandumpError::kBadId, id_start);
  }

  pos = skip_blanks(line, pos);
  if (pos == line.size()) return fail(CandumpError::kBadLength, pos);
  const CandumpParse lr = parse_screen_length(line, pos, f);
  if (!lr.ok()) return lr;
  if (f.kind == FrameKind::kFd) {
    f.brs = brs;
    f.esi = esi;
  }

  if (f.kind == FrameKind::kClassic && line.substr(skip_blanks(line, pos)).starts_with(kRemoteRequest)) {
    pos = skip_blanks(line, pos) + kRemoteRequest.size();
    if (skip_blanks(line, pos) != line.size()) return fail(CandumpError::kTrailingText, pos);
    f.kind = FrameKind::kRemote;
    return {};
  }

  for (std::size_t i = 0; i < f.len; ++i) {
    if (pos == line.size() || !is_blank(line[pos])) return fail(CandumpError::kLengthMismatch, pos);
    pos = skip_blanks(line, pos);
    if (pos == line.size()) return fail(CandumpError::kLengthMismatch, pos);
    if (!is_hex_byte_token(line, pos)) return fail(CandumpError::kBadDataByte, pos);
    f.data[i] = static_cast<std::uint8_t>((hex_value(line[pos]) << 4) | hex_value(line[pos + 1]));
    pos += 2;
  }

  pos = skip_blanks(line, pos);
  if (pos == line.size()) return {};
  std::size_t rest_end = line.size();
  while (rest_end > pos && is_blank(line[rest_end - 1]))
    --rest_end;
  const std::string_view rest = line.substr(pos, rest_end - pos);
  if (f.kind == FrameKind::kError && rest == kErrorFrameText) return {};
  if (f.kind != FrameKind::kError && f.len <= kClassicMaxLen && ascii_column_matches(rest, f)) return {};
  return fail(is_hex_byte_token(line, pos) ? CandumpError::kLengthMismatch : CandumpError::kTrailingText,
              pos);
}

// ---- writing ----

class LineBuilder {
 public:
  explicit LineBuilder(char* out) noexcept : out_(out) {}
  void put(char c) noexcept { out_[n_++] = c; }
  void put(std::string_view s) noexcept {
    std::memcpy(out_ + n_, s.data(), s.size());
    n_ += s.size();
  }
  void spaces(std::size_t count) noexcept {
    for (std::size_t i = 0; i < count; ++i)
      put(' ');
  }
  void hex(std::uint32_t value, int digits) noexcept {
    for (int d = digits - 1; d >= 0; --d)
      put(kHexUpper[(value >> (4 * d)) & 0xFU]);
  }
  // Decimal, zero-padded to at least `min_digits`.
  void decimal(std::uint64_t value, int min_digits) noexcept {
    std::array<char, 20> digits{};
    int count = 0;
    do {
      digits[static_cast<std::size_t>(count++)] = static_cast<char>('0' + value % 10U);
      value /= 10U;
    } while (value != 0);
    for (int i = count; i < min_digits; ++i)
      put('0');
    while (count > 0)
      put(digits[static_cast<std::size_t>(--count)]);
  }
  // ".ffffff" of a nanosecond fraction, truncated to `digits` (0 writes nothing).
  void fraction(std::uint64_t fraction_ns, int digits) noexcept {
    if (digits == 0) return;
    put('.');
    std::uint64_t scale = 1;
    for (int d = digits; d < 9; ++d)
      scale *= 10U;
    decimal(fraction_ns / scale, digits);
  }
  void append_frame_text(const Frame& f) noexcept { n_ += format_frame_text(f, out_ + n_); }
  [[nodiscard]] std::size_t size() const noexcept { return n_; }

 private:
  char* out_;
  std::size_t n_ = 0;
};

void put_seconds(LineBuilder& b, std::int64_t t_ns, int min_int_digits, int subsecond_digits) noexcept {
  // Sign and magnitude, so that the text parses back to the same value; candump never writes negatives.
  const std::uint64_t magnitude =
      t_ns < 0 ? std::uint64_t{0} - static_cast<std::uint64_t>(t_ns) : static_cast<std::uint64_t>(t_ns);
  b.put('(');
  if (t_ns < 0) b.put('-');
  b.decimal(magnitude / static_cast<std::uint64_t>(kNsPerSecond), min_int_digits);
  b.fraction(magnitude % static_cast<std::uint64_t>(kNsPerSecond), subsecond_digits);
  b.put(')');
}

void put_date(LineBuilder& b, std::int64_t t_ns, int subsecond_digits) noexcept {
  // Floor division: a time before 1970 belongs to the previous day, with a positive time of day.
  std::int64_t seconds = t_ns / kNsPerSecond;
  std::int64_t fraction_ns = t_ns % kNsPerSecond;
  if (fraction_ns < 0) {
    fraction_ns += kNsPerSecond;
    --seconds;
  }
  std::int64_t days = seconds / kSecondsPerDay;
  std::int64_t second_of_day = seconds % kSecondsPerDay;
  if (second_of_day < 0) {
    second_of_day += kSecondsPerDay;
    --days;
  }
  const std::chrono::year_month_day ymd{std::chrono::sys_days{std::chrono::days{days}}};
  const int year = static_cast<int>(ymd.year());  // 1677..2262: the int64 nanosecond range
  const auto u = [](auto v) { return static_cast<std::uint64_t>(v); };
  b.put('(');
  b.decimal(u(year), 4);
  b.put('-');
  b.decimal(u(static_cast<unsigned>(ymd.month())), 2);
  b.put('-');
  b.decimal(u(static_cast<unsigned>(ymd.day())), 2);
  b.put(' ');
  b.decimal(u(second_of_day / 3600), 2);
  b.put(':');
  b.decimal(u(second_of_day / 60 % 60), 2);
  b.put(':');
  b.decimal(u(second_of_day % 60), 2);
  b.fraction(u(fraction_ns), subsecond_digits);
  b.put(')');
}

bool writable_length(const Frame& f) noexcept {
  return f.kind == FrameKind::kFd ? is_valid_fd_length(f.len) : f.len <= kClassicMaxLen;
}

void put_iface(LineBuilder& b, std::string_view iface, std::size_t width) noexcept {
  const std::size_t w = std::min(width, kMaxInterfaceNameLen);
  if (w > iface.size()) b.spaces(w - iface.size());
  b.put(iface);
}

// candump.c's screen line: " " [timestamp " "] " " iface [extra] "  " then lib.c's long frame form.
void put_screen_line(LineBuilder& b, const CandumpRecord& r, const CandumpWriteOptions& o) noexcept {
  const Frame& f = r.frame;
  b.put(' ');
  switch (o.screen_time) {
    case ScreenTime::kNone:
      break;
    case ScreenTime::kAbsolute:
      put_seconds(b, r.t_ns, 10, o.subsecond_digits);
      break;
    case ScreenTime::kRelative:
      put_seconds(b, r.t_ns, 3, o.subsecond_digits);
      break;
    case ScreenTime::kDate:
      put_date(b, r.t_ns, o.subsecond_digits);
      break;
  }
  if (o.screen_time != ScreenTime::kNone) b.put(' ');
  b.put(' ');
  put_iface(b, r.iface, o.iface_width);
  if (o.direction) {
    b.put(r.direction == FrameDirection::kTx ? "  TX " : "  RX ");
    const bool fd = f.kind == FrameKind::kFd;
    b.put(fd && f.brs ? 'B' : '-');
    b.put(' ');
    b.put(fd && f.esi ? 'E' : '-');
  }
  b.put("  ");
  if (f.kind == FrameKind::kError) {
    b.hex(f.id | kErrorFrameFlag, 8);
  } else if (f.extended) {
    b.hex(f.id & kExtendedIdMask, 8);
  } else {
    if (o.indent_sff) b.spaces(5);
    b.hex(f.id & kStandardIdMask, 3);
  }
  b.put("  ");
  if (f.kind == FrameKind::kFd) {
    b.put('[');
    b.decimal(f.len, 2);
    b.put("] ");
  } else {
    b.put(" [");
    b.decimal(f.len, 1);
    b.put("] ");
    if (f.kind == FrameKind::kRemote) {
      b.put(' ');
      b.put(kRemoteRequest);
      return;
    }
  }
  for (std::size_t i = 0; i < f.len; ++i) {
    b.put(' ');
    b.hex(f.data[i], 2);
  }
  if (f.kind == FrameKind::kError) {
    // lib.c right-aligns the marker in a field of 3 * (8 - len) + 13 characters.
    b.spaces(3U * (kClassicMaxLen - f.len) + 13U - kErrorFrameText.size());
    b.put(kErrorFrameText);
  }
}

}  // namespace

std::string_view describe(CandumpError error) noexcept {
  switch (error) {
    case CandumpError::kNone:
      return "no error";
    case CandumpError::kBadTimestamp:
      return "expected (seconds.fraction) or (YYYY-MM-DD hh:mm:ss.fraction)";
    case CandumpError::kTimestampRange:
      return "timestamp has more than 9 fraction digits or is beyond the 64-bit nanosecond range";
    case CandumpError::kBadDate:
      return "date or time of day out of range";
    case CandumpError::kMissingInterface:
      return "expected an interface name";
    case CandumpError::kInterfaceTooLong:
      return "interface name longer than 32 characters";
    case CandumpError::kTooManyInterfaces:
      return "more than 256 distinct interface names";
    case CandumpError::kMissingFrame:
      return "expected a frame after the interface name";
    case CandumpError::kBadFrame:
      return "invalid frame text";
    case CandumpError::kBadId:
      return "identifier must be 3 hex digits up to 7FF or 8 hex digits";
    case CandumpError::kBadFlags:
      return "expected RX|TX followed by B|- and E|-";
    case CandumpError::kBadLength:
      return "expected [0..8], [NN] with a CAN FD length, or {0..F}";
    case CandumpError::kBadDataByte:
      return "data byte must be two hex digits";
    case CandumpError::kLengthMismatch:
      return "number of data bytes differs from the length in brackets";
    case CandumpError::kTrailingText:
      return "unexpected text after the frame";
    case CandumpError::kLineTooLong:
      return "line too long";
    case CandumpError::kUnexpectedDetail:
      return "indented error-frame detail not following an error frame";
  }
  return "unknown error";
}

CandumpParse parse_candump_line(std::string_view line, CandumpRecord& out) noexcept {
  CandumpParse result;
  if (!line.empty() && line.front() == '\t') {
    result.kind = CandumpLineKind::kErrorDetail;
    return result;
  }
  std::size_t pos = skip_blanks(line, 0);
  if (pos == line.size()) {
    result.kind = CandumpLineKind::kBlank;
    return result;
  }
  if (line.substr(pos).starts_with(kDropCountPrefix)) return parse_dropcount(line, pos, result);

  out.t_ns = 0;
  out.time = CandumpTime::kNone;
  out.direction = FrameDirection::kUnknown;
  if (line[pos] == '(') {
    const CandumpParse tr = parse_timestamp(line, pos, out);
    if (!tr.ok()) return tr;
    if (pos < line.size() && !is_blank(line[pos])) return fail(CandumpError::kBadTimestamp, pos);
    pos = skip_blanks(line, pos);
  }

  const std::size_t iface_start = pos;
  pos = token_end(line, pos);
  if (pos == iface_start) return fail(CandumpError::kMissingInterface, pos);
  if (pos - iface_start > kMaxInterfaceNameLen) return fail(CandumpError::kInterfaceTooLong, iface_start);
  out.iface = line.substr(iface_start, pos - iface_start);

  pos = skip_blanks(line, pos);
  if (pos == line.size()) return fail(CandumpError::kMissingFrame, pos);
  const std::size_t end = token_end(line, pos);
  if (std::memchr(line.data() + pos, '#', end - pos) != nullptr) return parse_log_frame(line, pos, end, out);
  return parse_screen_frame(line, pos, end, out);
}

// ---- reader ----

namespace {
const CandumpReaderOptions& checked(const CandumpReaderOptions& options) {
  if (options.max_line_length > kMaxLineLengthLimit)
    throw std::invalid_argument("candump reader: max_line_length above 16 MiB");
  return options;
}
}  // namespace

CandumpReader::CandumpReader(std::istream& in, CandumpReaderOptions options)
    : options_(checked(options)),
      in_(&in),
      buffer_(std::max(kStreamBufferBytes, options.max_line_length + 2)),
      name_chars_(kMaxInterfaces * kMaxInterfaceNameLen) {
  names_.reserve(kMaxInterfaces);
}

CandumpReader::CandumpReader(std::string_view text, CandumpReaderOptions options)
    : options_(checked(options)),
      text_(text.data()),
      fill_(text.size()),
      eof_(true),
      name_chars_(kMaxInterfaces * kMaxInterfaceNameLen) {
  names_.reserve(kMaxInterfaces);
}

std::string_view CandumpReader::bus_name(std::size_t bus) const noexcept {
  if (bus >= names_.size()) return {};
  return {name_chars_.data() + names_[bus].offset, names_[bus].size};
}

ReadResult CandumpReader::reject(std::size_t column, CandumpError error,
                                 FrameTextError frame_error) noexcept {
  ++stats_.bad_lines;
  after_error_frame_ = false;
  error_ = CandumpLineError{stats_.lines, column, error, frame_error};
  return ReadResult::kBadLine;
}

bool CandumpReader::intern(std::string_view name, std::uint16_t& bus, std::string_view& stored) noexcept {
  // Logs interleave a few buses: the previous line's bus is the likeliest match.
  if (last_bus_ < names_.size() && bus_name(last_bus_) == name) {
    bus = static_cast<std::uint16_t>(last_bus_);
    stored = bus_name(last_bus_);
    return true;
  }
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (bus_name(i) == name) {
      last_bus_ = i;
      bus = static_cast<std::uint16_t>(i);
      stored = bus_name(i);
      return true;
    }
  }
  if (names_.size() == kMaxInterfaces) return false;
  const std::size_t offset = names_.size() * kMaxInterfaceNameLen;
  std::memcpy(name_chars_.data() + offset, name.data(), name.size());
  names_.push_back({static_cast<std::uint32_t>(offset), static_cast<std::uint32_t>(name.size())});
  last_bus_ = names_.size() - 1;
  bus = static_cast<std::uint16_t>(last_bus_);
  stored = bus_name(last_bus_);
  return true;
}

ReadResult CandumpReader::next(CandumpRecord& out) noexcept {
  for (;;) {
    std::string_view line;
    const Fetch fetched = fetch_line(line);
    if (fetched == Fetch::kEnd) return ReadResult::kEnd;
    ++stats_.lines;
    if (fetched == Fetch::kTooLong) return reject(1, CandumpError::kLineTooLong, FrameTextError::kNone);

    const CandumpParse p = parse_candump_line(line, out);
    if (!p.ok()) return reject(p.offset + 1, p.error, p.frame_error);
    switch (p.kind) {
      case CandumpLineKind::kBlank:
        ++stats_.blank_lines;
        after_error_frame_ = false;
        continue;
      case CandumpLineKind::kDropCount:
        ++stats_.dropcount_lines;
        stats_.dropped_frames += p.dropped;
        after_error_frame_ = false;
        continue;
      case CandumpLineKind::kErrorDetail:
        if (!after_error_frame_) return reject(1, CandumpError::kUnexpectedDetail, FrameTextError::kNone);
        ++stats_.detail_lines;
        continue;
      case CandumpLineKind::kFrame:
        break;
    }

    const std::size_t iface_column = static_cast<std::size_t>(out.iface.data() - line.data()) + 1;
    if (!intern(out.iface, out.bus, out.iface))
      return reject(iface_column, CandumpError::kTooManyInterfaces, FrameTextError::kNone);
    if (options_.accumulate_deltas && out.time == CandumpTime::kSeconds) {
      std::int64_t sum = 0;
      // Sums stay within +-(2^63 - 1) ns, the range a single timestamp can have.
      if (__builtin_add_overflow(delta_sum_ns_, out.t_ns, &sum) ||
          sum == std::numeric_limits<std::int64_t>::min())
        return reject(1, CandumpError::kTimestampRange, FrameTextError::kNone);
      delta_sum_ns_ = sum;
      out.t_ns = sum;
    }
    out.line = stats_.lines;
    after_error_frame_ = out.frame.kind == FrameKind::kError;
    ++stats_.records;
    return ReadResult::kRecord;
  }
}

CandumpReader::Fetch CandumpReader::fetch_line(std::string_view& line) noexcept {
  if (in_ != nullptr) return fetch_from_stream(line);
  if (begin_ >= fill_) return Fetch::kEnd;
  const char* start = text_ + begin_;
  const std::size_t avail = fill_ - begin_;
  const void* nl = std::memchr(start, '\n', avail);
  std::size_t len = nl != nullptr ? static_cast<std::size_t>(static_cast<const char*>(nl) - start) : avail;
  const std::size_t consumed = nl != nullptr ? len + 1 : len;
  begin_ += consumed;
  stats_.bytes += consumed;
  if (len > options_.max_line_length) return Fetch::kTooLong;
  if (len > 0 && start[len - 1] == '\r') --len;
  line = {start, len};
  return Fetch::kLine;
}

CandumpReader::Fetch CandumpReader::fetch_from_stream(std::string_view& line) noexcept {
  for (;;) {
    const char* start = buffer_.data() + begin_;
    const std::size_t avail = fill_ - begin_;
    const void* nl = std::memchr(start, '\n', avail);
    if (nl != nullptr) {
      std::size_t len = static_cast<std::size_t>(static_cast<const char*>(nl) - start);
      begin_ += len + 1;
      stats_.bytes += len + 1;
      if (len > options_.max_line_length) return Fetch::kTooLong;
      if (len > 0 && start[len - 1] == '\r') --len;
      line = {start, len};
      return Fetch::kLine;
    }
    if (avail > options_.max_line_length) {
      // Too long and still no newline: drop bytes up to and including the next one, in buffer-sized steps.
      stats_.bytes += avail;
      begin_ = fill_ = 0;
      for (;;) {
        refill();
        if (fill_ == 0) return Fetch::kTooLong;
        const void* end = std::memchr(buffer_.data(), '\n', fill_);
        if (end != nullptr) {
          begin_ = static_cast<std::size_t>(static_cast<const char*>(end) - buffer_.data()) + 1;
          stats_.bytes += begin_;
          return Fetch::kTooLong;
        }
        stats_.bytes += fill_;
        fill_ = 0;
      }
    }
    if (eof_) {
      if (avail == 0) return Fetch::kEnd;
      begin_ = fill_;
      stats_.bytes += avail;
      std::size_t len = avail;
      if (start[len - 1] == '\r') --len;
      line = {start, len};
      return Fetch::kLine;
    }
    refill();
  }
}

void CandumpReader::refill() noexcept {
  if (eof_) return;
  if (begin_ > 0) {
    std::memmove(buffer_.data(), buffer_.data() + begin_, fill_ - begin_);
    fill_ -= begin_;
    begin_ = 0;
  }
  std::streambuf* sb = in_->rdbuf();
  if (sb == nullptr) {
    eof_ = true;
    return;
  }
  char* dst = buffer_.data() + fill_;
  const std::size_t space = buffer_.size() - fill_;
  std::size_t got = 0;
  try {
    std::streamsize avail = sb->in_avail();
    if (avail <= 0) {
      // Nothing buffered: wait for one character, which makes the buffer fetch whatever has arrived.
      const auto c = sb->sbumpc();
      if (std::char_traits<char>::eq_int_type(c, std::char_traits<char>::eof())) {
        eof_ = true;
        return;
      }
      dst[got++] = std::char_traits<char>::to_char_type(c);
      avail = sb->in_avail();
    }
    if (avail > 0) {
      const auto want = static_cast<std::streamsize>(std::min(static_cast<std::size_t>(avail), space - got));
      got += static_cast<std::size_t>(sb->sgetn(dst + got, want));
    }
  } catch (...) {
    // A stream buffer may throw (a custom one, or an ifstream with exceptions enabled on I/O errors):
    // the reader ends as at end of input and reports it through stream_failed().
    stream_failed_ = true;
    eof_ = true;
  }
  fill_ += got;
}

// ---- writer ----

std::size_t format_candump_line(const CandumpRecord& record, const CandumpWriteOptions& options,
                                char* out) noexcept {
  if (record.iface.empty() || record.iface.size() > kMaxInterfaceNameLen) return 0;
  if (options.subsecond_digits < 0 || options.subsecond_digits > 9) return 0;
  if (!writable_length(record.frame)) return 0;
  LineBuilder b(out);
  if (options.format == CandumpFormat::kScreen) {
    put_screen_line(b, record, options);
    return b.size();
  }
  // candump.c: "(%010ld.%06ld) " "%*s " then lib.c's frame text.
  put_seconds(b, record.t_ns, 10, options.subsecond_digits);
  b.put(' ');
  put_iface(b, record.iface, options.iface_width);
  b.put(' ');
  b.append_frame_text(record.frame);
  if (options.direction && record.direction != FrameDirection::kUnknown)
    b.put(record.direction == FrameDirection::kRx ? " R" : " T");
  return b.size();
}

bool CandumpWriter::write(const CandumpRecord& record) {
  std::array<char, kMaxCandumpLineLen + 1> line{};
  const std::size_t n = format_candump_line(record, options_, line.data());
  if (n == 0) return false;
  line[n] = '\n';
  out_.write(line.data(), static_cast<std::streamsize>(n + 1));
  return static_cast<bool>(out_);
}

}  // namespace navgw::can
