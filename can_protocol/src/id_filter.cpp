#include "navgw/can/id_filter.hpp"

#include <charconv>
#include <stdexcept>
#include <string>

#include "navgw/can/frame.hpp"

namespace navgw::can {

std::vector<IdFilter> parse_id_list(std::string_view text, std::string_view what) {
  std::vector<IdFilter> ids;
  while (!text.empty()) {
    const std::size_t comma = text.find(',');
    std::string_view item = text.substr(0, comma);
    text = comma == std::string_view::npos ? std::string_view{} : text.substr(comma + 1);
    const std::string original(item);
    bool force_extended = false;
    if (!item.empty() && (item.back() == 'x' || item.back() == 'X')) {
      force_extended = true;
      item.remove_suffix(1);
    }
    if (item.size() > 2 && item[0] == '0' && (item[1] == 'x' || item[1] == 'X')) item.remove_prefix(2);
    std::uint32_t id = 0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), id, 16);
    if (item.empty() || ec != std::errc{} || end != item.data() + item.size()) {
      throw std::invalid_argument(std::string(what) + " '" + original + "': not a hex CAN identifier");
    }
    const bool extended = force_extended || item.size() > 3 || id > kStandardIdMask;
    if (id > kExtendedIdMask) {
      throw std::invalid_argument(std::string(what) + " '" + original + "': more than 29 bits");
    }
    ids.push_back({id, extended});
  }
  return ids;
}

}  // namespace navgw::can
