#include "navgw/tools/text_escape.hpp"

#include <cstddef>
#include <cstdint>

namespace navgw::gw {
namespace {

constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD in UTF-8

// Length of the valid UTF-8 sequence starting at text[i] (RFC 3629 §4: no overlong forms, no surrogates,
// nothing above U+10FFFF), or 0 if the bytes there are not one.
std::size_t utf8_sequence_length(std::string_view text, std::size_t i) noexcept {
  const auto byte = [&](std::size_t k) { return static_cast<std::uint8_t>(text[k]); };
  const std::uint8_t b0 = byte(i);
  if (b0 < 0x80U) return 1;
  std::size_t n = 0;
  std::uint8_t lo = 0x80U;  // the allowed range of the second byte
  std::uint8_t hi = 0xBFU;
  if (b0 >= 0xC2U && b0 <= 0xDFU) {
    n = 2;
  } else if (b0 >= 0xE0U && b0 <= 0xEFU) {
    n = 3;
    if (b0 == 0xE0U) lo = 0xA0U;  // overlong
    if (b0 == 0xEDU) hi = 0x9FU;  // surrogates U+D800..DFFF
  } else if (b0 >= 0xF0U && b0 <= 0xF4U) {
    n = 4;
    if (b0 == 0xF0U) lo = 0x90U;  // overlong
    if (b0 == 0xF4U) hi = 0x8FU;  // above U+10FFFF
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (byte(i + k) < 0x80U || byte(i + k) > 0xBFU) return 0;
  return n;
}

// Appends text to out: valid UTF-8 sequences copied, each byte that is not part of one replaced by U+FFFD,
// each ASCII character handed to `escape_ascii(c, out)`.
template <typename EscapeAscii>
void append_escaped_utf8(std::string& out, std::string_view text, EscapeAscii escape_ascii) {
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<std::uint8_t>(text[i]);
    if (c < 0x80U) {
      escape_ascii(c, out);
      ++i;
      continue;
    }
    const std::size_t n = utf8_sequence_length(text, i);
    if (n == 0) {
      out += kReplacement;
      ++i;
    } else {
      out.append(text.substr(i, n));
      i += n;
    }
  }
}

}  // namespace

void append_json_string(std::string& out, std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  out += '"';
  append_escaped_utf8(out, text, [](std::uint8_t c, std::string& o) {
    switch (c) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\b':
        o += "\\b";
        break;
      case '\f':
        o += "\\f";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\r':
        o += "\\r";
        break;
      case '\t':
        o += "\\t";
        break;
      default:
        if (c < 0x20U) {
          o += "\\u00";
          o.push_back(kHex[c >> 4U]);
          o.push_back(kHex[c & 0xFU]);
        } else {
          o.push_back(static_cast<char>(c));
        }
    }
  });
  out += '"';
}

std::string json_string(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  append_json_string(out, text);
  return out;
}

std::string xml_text(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  append_escaped_utf8(out, text, [](std::uint8_t c, std::string& o) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&apos;";
        break;
      case '\t':
      case '\n':
      case '\r':
        o.push_back(static_cast<char>(c));
        break;
      default:
        if (c < 0x20U) {
          o += kReplacement;
        } else {
          o.push_back(static_cast<char>(c));
        }
    }
  });
  return out;
}

}  // namespace navgw::gw
