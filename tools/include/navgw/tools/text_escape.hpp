// Escaping text for the JSON and XML (GPX, SVG) files navgw writes.
#pragma once

#include <string>
#include <string_view>

namespace navgw::gw {

// A JSON string literal with its quotes (RFC 8259 §7): '"' and '\' escaped, control characters as \n, \t,
// ... or \u00XX, valid UTF-8 passed through, and each byte that is not part of valid UTF-8 (a file name
// in another encoding) replaced by U+FFFD, so that the document stays valid JSON.
[[nodiscard]] std::string json_string(std::string_view text);

// Character data or attribute text for XML 1.0: & < > " ' as entities; control characters that XML 1.0
// cannot carry (all below 0x20 except tab, LF, CR) and invalid UTF-8 replaced by U+FFFD.
[[nodiscard]] std::string xml_text(std::string_view text);

}  // namespace navgw::gw
