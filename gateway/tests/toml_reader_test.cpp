#include "navgw/gateway/toml_reader.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace navgw::gw {
namespace {

// The message of the ConfigError that reading `text` as `dialect` with `read` throws ("" if none).
std::string error_of(const std::string& text, TomlDialect dialect,
                     const std::function<void(TomlTable&)>& read) {
  try {
    TomlTable t = TomlTable::parse(text, "/d/f.toml", dialect);
    read(t);
    t.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TomlReader, ConfigDialectNamesTheColumnAndTheTypeFound) {
  const auto number = [](TomlTable& t) { (void)t.sub("a")->req_number("x"); };
  EXPECT_EQ(error_of("[a]\nx = \"one\"\n", TomlDialect::kConfig, number),
            "/d/f.toml:2:5: a.x: expected a number, found a string");
  EXPECT_EQ(error_of("[a]\nx = inf\n", TomlDialect::kConfig, number),
            "/d/f.toml:2:5: a.x: expected a finite number");
  EXPECT_EQ(error_of("a = 1\n", TomlDialect::kConfig, number),
            "/d/f.toml:1:5: a: expected a table, found an integer");
  EXPECT_EQ(error_of("[a]\n", TomlDialect::kConfig, number), "/d/f.toml:1:1: a: missing required key 'x'");
  EXPECT_EQ(error_of("y = 2\n", TomlDialect::kConfig, [](TomlTable& t) { (void)t.opt_bool("x", false); }),
            "/d/f.toml:1:1: y: unknown key");
  EXPECT_EQ(error_of("x = 2\n", TomlDialect::kConfig, [](TomlTable& t) { (void)t.opt_bool("x", false); }),
            "/d/f.toml:1:5: x: expected true or false, found an integer");
}

TEST(TomlReader, ScenarioDialectIsTerseAndLineOnly) {
  const auto number = [](TomlTable& t) { (void)t.sub("a")->req_number("x"); };
  EXPECT_EQ(error_of("[a]\nx = \"one\"\n", TomlDialect::kScenario, number),
            "/d/f.toml:2: a.x: expected a finite number");
  EXPECT_EQ(error_of("a = 1\n", TomlDialect::kScenario, number), "/d/f.toml:1: a: expected a table");
  EXPECT_EQ(error_of("x = 2\n", TomlDialect::kScenario, [](TomlTable& t) { (void)t.maybe_string("x"); }),
            "/d/f.toml:1: x: expected a string");
  // Syntax errors carry the column in both.
  EXPECT_EQ(error_of("x = = 2\n", TomlDialect::kScenario, [](TomlTable&) {}).rfind("/d/f.toml:1:5: ", 0), 0U);
}

TEST(TomlReader, ArraysOfTablesAreReadInOrderAndEachIsFinished) {
  std::string seen;
  const auto read = [&](TomlTable& t) { t.tables("s", [&](TomlTable& s) { seen += s.req_string("n"); }); };
  EXPECT_EQ(error_of("[[s]]\nn = \"a\"\n[[s]]\nn = \"b\"\n", TomlDialect::kScenario, read), "");
  EXPECT_EQ(seen, "ab");
  EXPECT_EQ(error_of("[[s]]\nn = \"a\"\nm = 1\n", TomlDialect::kScenario, read),
            "/d/f.toml:3: s[0].m: unknown key");
  EXPECT_EQ(error_of("s = 1\n", TomlDialect::kScenario, read), "/d/f.toml:1: s: expected [[s]] tables");
  EXPECT_EQ(error_of("s = [1]\n", TomlDialect::kScenario, read), "/d/f.toml:1: s[0]: expected a table");
  EXPECT_EQ(error_of("", TomlDialect::kScenario, read), "");
  const auto required = [&](TomlTable& t) {
    t.required_tables("s", [&](TomlTable& s) { (void)s.has("n"); });
  };
  EXPECT_EQ(error_of("", TomlDialect::kConfig, required),
            "/d/f.toml:1:1: (top level): missing required [[s]] array of tables");
}

TEST(TomlReader, ChoicesListTheirNames) {
  enum class Fruit { kApple, kPear };
  Fruit f = Fruit::kApple;
  const auto read = [&](TomlTable& t) {
    f = t.opt_choice("f", Fruit::kApple, {{"apple", Fruit::kApple}, {"pear", Fruit::kPear}});
  };
  EXPECT_EQ(error_of("f = \"pear\"\n", TomlDialect::kConfig, read), "");
  EXPECT_EQ(f, Fruit::kPear);
  EXPECT_EQ(error_of("f = \"fig\"\n", TomlDialect::kConfig, read),
            "/d/f.toml:1:5: f: expected one of \"apple\", \"pear\", found \"fig\"");
}

TEST(TomlReader, NumberRowsAreAMatrix) {
  std::array<std::array<double, 2>, 2> m{};
  const auto read = [&](TomlTable& t) { m = *t.maybe_number_rows<2, 2>("m"); };
  EXPECT_EQ(error_of("m = [[1, 2.5], [3, 4]]\n", TomlDialect::kScenario, read), "");
  EXPECT_EQ(m[0][1], 2.5);
  EXPECT_EQ(m[1][0], 3.0);
  EXPECT_EQ(error_of("m = [[1, 2], [3]]\n", TomlDialect::kScenario, read),
            "/d/f.toml:1: m: expected 2 rows of 2 numbers");
}

}  // namespace
}  // namespace navgw::gw
