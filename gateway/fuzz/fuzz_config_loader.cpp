// libFuzzer target: any byte string as a configuration file gives a Config or a ConfigError, never a crash,
// a hang, a leak or another exception (which libFuzzer reports as a crash).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "navgw/gateway/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)navgw::gw::parse_config(text, "/fuzz/config.toml");
  } catch (const navgw::gw::ConfigError&) {
    // the expected outcome of bad input
  }
  return 0;
}
