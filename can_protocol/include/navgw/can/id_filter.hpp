// Exact-identifier receive filters and their text form. A filter list is what a port subscribes to (the
// gateway's SocketCAN port turns it into CAN_RAW_FILTER entries); the text form is the one the command
// line and the configuration use: "123" (11-bit when it fits in 3 hex digits), "18FEF100" or "123x"
// (29-bit; 'x' forces extended), "0x" prefixes allowed, comma separated.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

namespace navgw::can {

// Receive exactly this identifier (data frames only; remote requests are filtered out).
struct IdFilter {
  std::uint32_t id = 0;
  bool extended = false;
  friend bool operator==(const IdFilter&, const IdFilter&) = default;
};

// Throws std::invalid_argument naming the offending item, prefixed by `what`
// ("filter '12G': not a hex CAN identifier", "filter '1FFFFFFFF': more than 29 bits").
[[nodiscard]] std::vector<IdFilter> parse_id_list(std::string_view text, std::string_view what);

}  // namespace navgw::can
