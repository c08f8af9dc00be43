// Replays the DBC fuzz corpus (seeds and every crash the fuzzer ever found) through the parser: no input
// may crash, a model is returned exactly when there are no errors, every model round-trips, and no
// diagnostic carries a byte that is not printable ASCII.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "dbc_test_util.hpp"
#include "navgw/can/dbc_parser.hpp"

namespace navgw::can {
namespace {

TEST(DbcFuzzCorpus, EveryInputParsesWithoutCrashing) {
  const std::filesystem::path dir = std::filesystem::path(NAVGW_SOURCE_DIR) / "can_protocol/fuzz/corpus/dbc";
  std::size_t files = 0;
  std::size_t loaded = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    SCOPED_TRACE(entry.path().string());
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    const DbcParseResult r = parse_dbc(text, entry.path().filename().string());
    EXPECT_EQ(r.ok(), r.errors.empty());
    for (const auto* list : {&r.errors, &r.warnings})
      for (const DbcDiagnostic& d : *list)
        EXPECT_TRUE(std::all_of(d.message.begin(), d.message.end(), [](char c) {
          return c >= 0x20 && c < 0x7F;
        })) << d.message;
    if (r.ok()) {
      ++loaded;
      testing::expect_round_trip(*r.database);
    }
    ++files;
  }
  EXPECT_GE(files, 6U);   // the seeds committed with the target
  EXPECT_GE(loaded, 5U);  // all seeds but malformed.dbc load
}

}  // namespace
}  // namespace navgw::can
