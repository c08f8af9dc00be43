// libFuzzer target: any byte string must parse without crashing, hanging or leaking; whatever loads must
// survive write -> parse unchanged, and no diagnostic may carry a byte that is not printable ASCII (either
// failure aborts, so the fuzzer keeps the input).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "navgw/can/dbc_parser.hpp"
#include "navgw/can/dbc_writer.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const navgw::can::DbcParseResult r = navgw::can::parse_dbc(text, "fuzz.dbc");
  if ((r.database != nullptr) != r.errors.empty()) std::abort();
  // No diagnostic may echo a raw byte of the input (DbcDiagnostic::message).
  for (const auto* list : {&r.errors, &r.warnings})
    for (const navgw::can::DbcDiagnostic& d : *list)
      for (const char c : d.message)
        if (c < 0x20 || c >= 0x7F) std::abort();
  if (r.database) {
    const navgw::can::DbcParseResult again =
        navgw::can::parse_dbc(navgw::can::write_dbc(*r.database), "again.dbc");
    if (!again.database || !(*again.database == *r.database)) std::abort();
  }
  return 0;
}
