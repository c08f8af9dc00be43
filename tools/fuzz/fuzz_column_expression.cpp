// libFuzzer target: any byte string as a `--map` expression parses or throws std::invalid_argument, and a
// parsed one evaluates without crashing (within its fixed stack) over a window of three rows.
#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "navgw/tools/column_expression.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::array<std::string, 4> kColumns{"t", "x", "y", "speed_mps"};
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const navgw::gw::ColumnExpression e(text, kColumns);
    const std::array<double, 4> previous{0.0, 1.0, -2.0, 0.0};
    const std::array<double, 4> current{0.1, 1.5, -2.5, 3.0};
    const std::array<double, 4> next{0.2, 2.0, -3.0, 1e308};
    for (const std::size_t c : e.columns_used())
      if (c >= kColumns.size()) __builtin_trap();
    (void)e.evaluate({previous, current, next, 0.0, 0.1, 0.2});
    (void)e.evaluate({{}, current, {}, 0.0, 0.1, 0.0});  // a lone row: ddt is NaN
  } catch (const std::invalid_argument&) {
    // the expected outcome of bad input
  }
  return 0;
}
