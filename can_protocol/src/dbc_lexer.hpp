// Tokens of the DBC text format (internal to the parser).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace navgw::can::detail {

struct DbcLocation {
  std::uint32_t line = 1;
  std::uint32_t column = 1;
  friend bool operator==(const DbcLocation&, const DbcLocation&) = default;
  friend auto operator<=>(const DbcLocation&, const DbcLocation&) = default;
};

enum class DbcTokenKind : std::uint8_t {
  kEnd,
  kIdentifier,          // [A-Za-z_][A-Za-z0-9_]*
  kNumber,              // [+-]? (digits [. digits*] | . digits) ([eE] [+-]? digits)?
  kString,              // "..." with \" and \\ escapes; `text` is the raw content between the quotes
  kPunctuation,         // one of : ; | @ ( ) [ ] , + -
  kUnterminatedString,  // a '"' without its closing quote; `text` runs to the end of the input
  kBadCharacter,        // any other byte
};

struct DbcToken {
  DbcTokenKind kind = DbcTokenKind::kEnd;
  std::string_view text;
  DbcLocation location;
  bool line_start = false;  // the first token on its line
  [[nodiscard]] bool is(DbcTokenKind k, std::string_view t) const noexcept { return kind == k && text == t; }
  [[nodiscard]] bool is_punct(char c) const noexcept {
    return kind == DbcTokenKind::kPunctuation && text.size() == 1 && text[0] == c;
  }
  [[nodiscard]] bool is_integer() const noexcept;  // a kNumber without '.' or exponent
};

// How a token is named in "expected X, found Y" messages: 'BO_', ':', string "abc", end of file, ...
[[nodiscard]] std::string describe_token(const DbcToken& token);

// The bytes of a string token with \" and \\ resolved; other backslashes are kept as they are.
[[nodiscard]] std::string unescape_dbc_string(std::string_view raw);

class DbcLexer {
 public:
  // Skips a UTF-8 byte order mark; columns on line 1 count from the byte after it.
  explicit DbcLexer(std::string_view text) noexcept;

  [[nodiscard]] const DbcToken& peek();
  DbcToken next();
  // The location just after the last consumed token (where a missing ';' belongs).
  [[nodiscard]] DbcLocation end_of_previous() const noexcept { return previous_end_; }

 private:
  DbcToken scan();
  void advance() noexcept;
  [[nodiscard]] char at(std::size_t offset) const noexcept {
    return pos_ + offset < text_.size() ? text_[pos_ + offset] : '\0';
  }
  [[nodiscard]] bool more(std::size_t offset = 0) const noexcept { return pos_ + offset < text_.size(); }

  std::string_view text_;
  std::size_t pos_ = 0;
  DbcLocation location_;
  bool line_start_ = true;
  DbcLocation previous_end_;
  std::optional<DbcToken> ahead_;
  DbcLocation ahead_end_;
};

}  // namespace navgw::can::detail
