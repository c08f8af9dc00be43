// Escaping text for the JSON and XML (GPX, SVG) files navgw writes.
#pragma once

#include <string>
#include <string_view>

namespace navgw::gw {

// Invalid UTF-8 (one rule for every file navgw writes): text is read as UTF-8 (RFC 3629 §4: no overlong
// forms, no surrogates, nothing above U+10FFFF), and each byte that is not part of a valid sequence — a
// file name in another encoding, a Latin-1 string of a DBC — becomes one U+FFFD REPLACEMENT CHARACTER (in
// UTF-8), so that the output is always valid UTF-8 and, for JSON, valid JSON (RFC 8259 §8.1).

// A JSON string literal with its quotes (RFC 8259 §7): '"' and '\' escaped, control characters as \b, \f,
// \n, \r, \t or \u00XX, everything else (DEL and valid UTF-8 included) as it is, invalid UTF-8 as above.
[[nodiscard]] std::string json_string(std::string_view text);
// The same literal appended to `out`, for writers that build their lines in one buffer.
void append_json_string(std::string& out, std::string_view text);

// Character data or attribute text for XML 1.0: & < > " ' as entities; control characters that XML 1.0
// cannot carry (all below 0x20 except tab, LF, CR) replaced by U+FFFD, invalid UTF-8 as above.
[[nodiscard]] std::string xml_text(std::string_view text);

}  // namespace navgw::gw
