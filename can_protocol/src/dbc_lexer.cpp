#include "dbc_lexer.hpp"

#include <array>

namespace navgw::can::detail {
namespace {

constexpr bool is_digit(char c) noexcept {
  return c >= '0' && c <= '9';
}
constexpr bool is_ident_start(char c) noexcept {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
}
constexpr bool is_ident_char(char c) noexcept {
  return is_ident_start(c) || is_digit(c);
}
constexpr bool is_space(char c) noexcept {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}
constexpr std::string_view kPunctuation = ":;|@()[],+-";

constexpr std::size_t kMaxShownChars = 24;

std::string shorten(std::string_view text) {
  if (text.size() <= kMaxShownChars) return std::string(text);
  return std::string(text.substr(0, kMaxShownChars)) + "...";
}

}  // namespace

bool DbcToken::is_integer() const noexcept {
  return kind == DbcTokenKind::kNumber && text.find_first_of(".eE") == std::string_view::npos;
}

std::string describe_token(const DbcToken& token) {
  switch (token.kind) {
    case DbcTokenKind::kEnd:
      return "end of file";
    case DbcTokenKind::kIdentifier:
    case DbcTokenKind::kNumber:
    case DbcTokenKind::kPunctuation:
      return "'" + shorten(token.text) + "'";
    case DbcTokenKind::kString:
      return "string \"" + shorten(token.text) + "\"";
    case DbcTokenKind::kUnterminatedString:
      return "a string without its closing '\"'";
    case DbcTokenKind::kBadCharacter: {
      const auto byte = static_cast<unsigned char>(token.text.empty() ? '\0' : token.text[0]);
      if (byte >= 0x21 && byte < 0x7F) return "'" + std::string(token.text) + "'";
      constexpr std::array<char, 16> kHex{'0', '1', '2', '3', '4', '5', '6', '7',
                                          '8', '9', 'A', 'B', 'C', 'D', 'E', 'F'};
      return std::string("byte 0x") + kHex[byte >> 4U] + kHex[byte & 0xFU];
    }
  }
  return "token";
}

std::string unescape_dbc_string(std::string_view raw) {
  std::string out;
  out.reserve(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] == '\\' && i + 1 < raw.size() && (raw[i + 1] == '"' || raw[i + 1] == '\\')) ++i;
    out.push_back(raw[i]);
  }
  return out;
}

DbcLexer::DbcLexer(std::string_view text) noexcept : text_(text) {
  if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
}

void DbcLexer::advance() noexcept {
  if (text_[pos_] == '\n') {
    ++location_.line;
    location_.column = 1;
    line_start_ = true;
  } else {
    ++location_.column;
  }
  ++pos_;
}

const DbcToken& DbcLexer::peek() {
  if (!ahead_) {
    ahead_ = scan();
    ahead_end_ = location_;
  }
  return *ahead_;
}

DbcToken DbcLexer::next() {
  DbcToken t = peek();
  ahead_.reset();
  previous_end_ = ahead_end_;
  return t;
}

DbcToken DbcLexer::scan() {
  for (;;) {
    while (more() && is_space(at(0)))
      advance();
    if (at(0) == '/' && at(1) == '/') {
      while (more() && at(0) != '\n')
        advance();
      continue;
    }
    break;
  }
  DbcToken t;
  t.location = location_;
  t.line_start = line_start_;
  line_start_ = false;
  const std::size_t begin = pos_;
  if (!more()) {
    t.kind = DbcTokenKind::kEnd;
    return t;
  }
  const char c = at(0);
  const bool signed_number = (c == '-' || c == '+') && (is_digit(at(1)) || (at(1) == '.' && is_digit(at(2))));
  if (is_ident_start(c)) {
    t.kind = DbcTokenKind::kIdentifier;
    while (more() && is_ident_char(at(0)))
      advance();
  } else if (is_digit(c) || (c == '.' && is_digit(at(1))) || signed_number) {
    t.kind = DbcTokenKind::kNumber;
    if (signed_number) advance();
    while (is_digit(at(0)))
      advance();
    if (at(0) == '.') {
      advance();
      while (is_digit(at(0)))
        advance();
    }
    const bool exponent_sign = at(1) == '-' || at(1) == '+';
    if ((at(0) == 'e' || at(0) == 'E') && is_digit(at(exponent_sign ? 2 : 1))) {
      advance();
      if (exponent_sign) advance();
      while (is_digit(at(0)))
        advance();
    }
  } else if (c == '"') {
    advance();
    const std::size_t content = pos_;
    while (more() && at(0) != '"') {
      if (at(0) == '\\' && more(1)) advance();
      advance();
    }
    if (!more()) {
      t.kind = DbcTokenKind::kUnterminatedString;
      t.text = text_.substr(content);
      return t;
    }
    t.kind = DbcTokenKind::kString;
    t.text = text_.substr(content, pos_ - content);
    advance();            // the closing quote
    line_start_ = false;  // a line break inside the string does not start a line for the next token
    return t;
  } else if (kPunctuation.find(c) != std::string_view::npos) {
    t.kind = DbcTokenKind::kPunctuation;
    advance();
  } else {
    t.kind = DbcTokenKind::kBadCharacter;
    advance();
  }
  t.text = text_.substr(begin, pos_ - begin);
  return t;
}

}  // namespace navgw::can::detail
