// Parsing of CAN identifier lists given on the command line or in configuration: "123" (11-bit when it
// fits in 3 hex digits), "18FEF100" or "123x" (29-bit; 'x' forces extended), comma separated.
#pragma once

#include <string_view>
#include <vector>

#include "navgw/gateway/socketcan_port.hpp"

namespace navgw::gw {

// Throws CliError naming the offending item ("filter '12G': not a hex CAN identifier").
[[nodiscard]] std::vector<IdFilter> parse_id_list(std::string_view text, std::string_view what);

}  // namespace navgw::gw
