#include "navgw/can/frame_text.hpp"

#include <array>

namespace navgw::can {
namespace {

constexpr int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

constexpr std::array<char, 16> kHexUpper{'0', '1', '2', '3', '4', '5', '6', '7',
                                         '8', '9', 'A', 'B', 'C', 'D', 'E', 'F'};

FrameTextResult fail(FrameTextError e, std::size_t column) noexcept {
  return {e, column};
}

// Parses hex byte pairs (with optional '.' separators between bytes) from text[pos..] into out.data.
FrameTextResult parse_data(std::string_view text, std::size_t pos, std::size_t max_len, Frame& out) noexcept {
  std::size_t n = 0;
  while (pos < text.size()) {
    if (text[pos] == '.') {
      ++pos;
      continue;
    }
    const int hi = hex_value(text[pos]);
    if (hi < 0) return fail(FrameTextError::kBadData, pos);
    if (pos + 1 >= text.size()) return fail(FrameTextError::kBadData, pos);
    const int lo = hex_value(text[pos + 1]);
    if (lo < 0) return fail(FrameTextError::kBadData, pos + 1);
    if (n == max_len) return fail(FrameTextError::kTooLong, pos);
    out.data[n++] = static_cast<std::uint8_t>((hi << 4) | lo);
    pos += 2;
  }
  out.len = static_cast<std::uint8_t>(n);
  return {};
}

}  // namespace

FrameTextResult parse_frame_text(std::string_view text, Frame& out) noexcept {
  out = Frame{};
  std::size_t pos = 0;
  std::uint32_t id = 0;
  while (pos < text.size() && text[pos] != '#') {
    const int v = hex_value(text[pos]);
    if (v < 0 || pos >= 8) return fail(FrameTextError::kBadId, pos);
    id = (id << 4) | static_cast<std::uint32_t>(v);
    ++pos;
  }
  if (pos == text.size()) return fail(pos == 0 ? FrameTextError::kBadId : FrameTextError::kMissingHash, pos);
  if (pos == 3) {
    out.id = id;
  } else if (pos == 8) {
    if ((id & kErrorFrameFlag) != 0U) {
      out.kind = FrameKind::kError;
      out.id = id & kExtendedIdMask;
    } else {
      out.extended = true;
      out.id = id & kExtendedIdMask;
    }
  } else {
    return fail(FrameTextError::kBadId, 0);
  }
  ++pos;  // the '#'

  if (pos < text.size() && text[pos] == '#') {  // CAN FD: "##<flags><data>"
    if (out.kind == FrameKind::kError) return fail(FrameTextError::kBadData, pos);
    ++pos;
    const int flags = pos < text.size() ? hex_value(text[pos]) : -1;
    if (flags < 0) return fail(FrameTextError::kBadFdFlags, pos);
    out.kind = FrameKind::kFd;
    out.brs = (flags & 0x1) != 0;
    out.esi = (flags & 0x2) != 0;
    const FrameTextResult r = parse_data(text, pos + 1, kFdMaxLen, out);
    if (!r.ok()) return r;
    // The kernel only carries valid FD lengths; can-utils pads the payload with zeros the same way.
    out.len = static_cast<std::uint8_t>(fd_length_for(out.len));
    return r;
  }
  if (pos < text.size() && (text[pos] == 'R' || text[pos] == 'r')) {
    if (out.kind == FrameKind::kError) return fail(FrameTextError::kBadData, pos);
    out.kind = FrameKind::kRemote;
    ++pos;
    if (pos == text.size()) return {};
    const int len = hex_value(text[pos]);
    if (len < 0 || len > 8 || pos + 1 != text.size()) return fail(FrameTextError::kBadRemoteLength, pos);
    out.len = static_cast<std::uint8_t>(len);
    return {};
  }
  return parse_data(text, pos, kClassicMaxLen, out);
}

std::string_view describe(FrameTextError error) noexcept {
  switch (error) {
    case FrameTextError::kNone:
      return "no error";
    case FrameTextError::kBadId:
      return "identifier must be 3 (11-bit) or 8 (29-bit) hex digits";
    case FrameTextError::kMissingHash:
      return "expected '#' after the identifier";
    case FrameTextError::kBadData:
      return "data must be pairs of hex digits";
    case FrameTextError::kTooLong:
      return "more data bytes than the frame type allows (8 classic, 64 FD)";
    case FrameTextError::kBadFdFlags:
      return "expected one hex flag digit after '##'";
    case FrameTextError::kBadRemoteLength:
      return "remote request length must be one digit 0..8";
  }
  return "unknown error";
}

std::size_t format_frame_text(const Frame& frame, char* out) noexcept {
  std::size_t n = 0;
  const auto put_hex = [&](std::uint32_t value, int digits) {
    for (int d = digits - 1; d >= 0; --d)
      out[n++] = kHexUpper[(value >> (4 * d)) & 0xFU];
  };
  if (frame.kind == FrameKind::kError) {
    put_hex(frame.id | kErrorFrameFlag, 8);
  } else if (frame.extended) {
    put_hex(frame.id & kExtendedIdMask, 8);
  } else {
    put_hex(frame.id & kStandardIdMask, 3);
  }
  out[n++] = '#';
  if (frame.kind == FrameKind::kRemote) {
    out[n++] = 'R';
    if (frame.len > 0 && frame.len <= kClassicMaxLen) out[n++] = kHexUpper[frame.len];
    return n;
  }
  if (frame.kind == FrameKind::kFd) {
    out[n++] = '#';
    out[n++] = kHexUpper[(frame.brs ? 1U : 0U) | (frame.esi ? 2U : 0U)];
  }
  const std::size_t len = frame.len <= kFdMaxLen ? frame.len : kFdMaxLen;
  for (std::size_t i = 0; i < len; ++i)
    put_hex(frame.data[i], 2);
  return n;
}

std::string format_frame_text(const Frame& frame) {
  std::array<char, kMaxFrameTextLen> buf{};
  return {buf.data(), format_frame_text(frame, buf.data())};
}

}  // namespace navgw::can
