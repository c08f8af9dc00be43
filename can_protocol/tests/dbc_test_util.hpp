// Helpers shared by the DBC tests: parse a snippet expecting success, and check that every successfully
// parsed snippet survives write -> parse unchanged.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <string_view>

#include "navgw/can/dbc.hpp"
#include "navgw/can/dbc_parser.hpp"
#include "navgw/can/dbc_writer.hpp"

namespace navgw::can::testing {

inline std::string all_diagnostics(const DbcParseResult& r) {
  std::string s;
  for (const DbcDiagnostic& d : r.errors)
    s += d.to_string() + "\n";
  for (const DbcDiagnostic& d : r.warnings)
    s += d.to_string() + "\n";
  return s;
}

// THEN parse(write(db)) == db, with no errors.
inline void expect_round_trip(const Database& db) {
  const std::string text = write_dbc(db);
  const DbcParseResult again = parse_dbc(text, "rewritten.dbc");
  ASSERT_TRUE(again.ok()) << all_diagnostics(again) << "---- written text:\n" << text;
  EXPECT_TRUE(*again.database == db) << "round trip changed the model; written text:\n" << text;
}

// Parses `text`, which must load without errors, and checks its round trip.
inline DbcParseResult parse_ok(std::string_view text) {
  DbcParseResult r = parse_dbc(text, "test.dbc");
  EXPECT_TRUE(r.ok()) << all_diagnostics(r);
  if (r.ok()) expect_round_trip(*r.database);
  return r;
}

inline std::shared_ptr<const Database> load_ok(std::string_view text) {
  return parse_ok(text).database;
}

// The number of diagnostics with `code`.
inline std::size_t count_code(const std::vector<DbcDiagnostic>& list, DbcDiagnosticCode code) {
  return static_cast<std::size_t>(
      std::count_if(list.begin(), list.end(), [code](const DbcDiagnostic& d) { return d.code == code; }));
}

// A minimal file header, so that snippets only carry the statements under test.
inline constexpr std::string_view kHeader = "VERSION \"\"\nNS_ :\nBS_:\nBU_: ECU GW\n";

}  // namespace navgw::can::testing
