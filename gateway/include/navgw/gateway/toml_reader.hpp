// The reader of navgw's TOML files (the gateway configuration, config.hpp; the simulator's scenario files,
// tools/scenario_file.hpp): typed getters whose errors name the file, the line (and column) and the key
// path, and unknown-key detection: every key a table holds but nobody asked for is an error, so that a typo
// never silently falls back to a default. toml++ stays behind this header.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <ranges>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace navgw::gw {

// A TOML file's syntax or content is wrong: "file:line[:col]: key.path: reason".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The wording of errors: the configuration and the scenario files each have their own, which users (and
// tests) rely on. Syntax errors are "file:line:col: description" in both.
enum class TomlDialect : std::uint8_t {
  // "file:line:col: key: expected a string, found an integer" (the type found is named); an element of an
  // array of tables that is no table: "key: expected [[key]] tables".
  kConfig,
  // "file:line: key: expected a string" (no column, no type found; every non-number, and a non-finite
  // float, is "expected a finite number"); an element that is no table: "key[i]: expected a table".
  kScenario,
};

// The size limit of a TOML file (the gateway configuration, a scenario): the shipped ones are a few KiB.
inline constexpr std::size_t kMaxTomlFileBytes = std::size_t{1} << 20;  // 1 MiB
// The most keys in one dotted key ("a.b.c" has 3), in a table header or before an '=': the deepest key
// navgw reads has 4 (output.messages.NAME.rate_hz). toml++ recurses once per key and would overflow the
// stack on a header of 100,000 keys; the text is checked for this before toml++ sees it.
inline constexpr std::size_t kMaxTomlDottedKeys = 64;

// The text of a TOML file, read within kMaxTomlFileBytes; ConfigError "file: is a directory" etc.
[[nodiscard]] std::string read_toml_file(const std::filesystem::path& file);

struct TomlDocument;  // the parsed file, shared by its tables

// One table of a parsed file. Getters look keys up by name and remember them for finish(). The maybe_*
// getters return nullopt for an absent key, opt_* a fallback, req_* fail with "missing required key".
class TomlTable {
 public:
  template <class E>
  using Choices = std::initializer_list<std::pair<std::string_view, E>>;

  // The top-level table (key path "") of a document.
  [[nodiscard]] static TomlTable parse(std::string_view text, const std::filesystem::path& file,
                                       TomlDialect dialect);
  [[nodiscard]] static TomlTable parse_file(const std::filesystem::path& file, TomlDialect dialect);

  TomlTable(TomlTable&&) noexcept;
  TomlTable& operator=(TomlTable&&) noexcept;
  ~TomlTable();

  // Errors at the table ("(top level)" for the document's) and at the value of `key` (at the table when
  // the key is absent).
  [[noreturn]] void fail_here(std::string_view what) const;
  [[noreturn]] void fail_at(std::string_view key, std::string_view what) const;
  // "file:line[:col]" of the table, of the value of `key`.
  [[nodiscard]] std::string location() const;
  [[nodiscard]] std::string location_of(std::string_view key) const;
  [[nodiscard]] std::string key_path(std::string_view key) const;
  [[nodiscard]] const std::filesystem::path& file() const noexcept;

  [[nodiscard]] bool has(std::string_view key) const;
  [[nodiscard]] bool has_table(std::string_view key) const;
  // The keys present, in the file's key order (sorted).
  [[nodiscard]] std::vector<std::string> keys() const;

  [[nodiscard]] std::optional<std::string> maybe_string(std::string_view key);
  [[nodiscard]] std::string req_string(std::string_view key);
  [[nodiscard]] std::string opt_string(std::string_view key, std::string fallback);
  // A path relative to the file's directory (absolute ones stay).
  [[nodiscard]] std::filesystem::path path_value(std::string_view key);
  [[nodiscard]] std::filesystem::path resolve(std::string_view text) const;
  // A string, or an array of strings and integers (as their decimal text); empty when absent.
  [[nodiscard]] std::vector<std::string> string_list(std::string_view key);

  // Numbers: integers or finite floats.
  [[nodiscard]] std::optional<double> maybe_number(std::string_view key);
  [[nodiscard]] double req_number(std::string_view key);
  [[nodiscard]] double opt_number(std::string_view key, double fallback);
  [[nodiscard]] double req_positive(std::string_view key);
  [[nodiscard]] double opt_positive(std::string_view key, double fallback);
  // An array of exactly N numbers ("expected an array of N numbers").
  template <std::size_t N>
  [[nodiscard]] std::optional<std::array<double, N>> maybe_numbers(std::string_view key) {
    const std::optional<std::vector<double>> v = number_list(key, N);
    if (!v) return std::nullopt;
    std::array<double, N> out{};
    std::copy(v->begin(), v->end(), out.begin());
    return out;
  }
  // An array of R arrays of C numbers ("expected R rows of C numbers"), row-major.
  template <std::size_t R, std::size_t C>
  [[nodiscard]] std::optional<std::array<std::array<double, C>, R>> maybe_number_rows(std::string_view key) {
    const std::optional<std::vector<double>> v = number_rows(key, R, C);
    if (!v) return std::nullopt;
    std::array<std::array<double, C>, R> out{};
    for (std::size_t r = 0; r < R; ++r)
      std::copy_n(v->begin() + static_cast<std::ptrdiff_t>(r * C), C, out[r].begin());
    return out;
  }

  [[nodiscard]] bool opt_bool(std::string_view key, bool fallback);

  // A string that must be one of `options` ("expected one of "a", "b", found "c"").
  template <class E>
  [[nodiscard]] std::optional<E> maybe_choice(std::string_view key, Choices<E> options) {
    std::vector<std::string_view> names;
    for (const auto& option : options)
      names.push_back(option.first);
    const std::optional<std::size_t> i = choice_index(key, names);
    return i ? std::optional<E>(options.begin()[*i].second) : std::nullopt;
  }
  template <class E>
  [[nodiscard]] E opt_choice(std::string_view key, E fallback, Choices<E> options) {
    return maybe_choice(key, options).value_or(fallback);
  }
  template <class E>
  [[nodiscard]] E req_choice(std::string_view key, Choices<E> options) {
    const std::optional<E> v = maybe_choice(key, options);
    if (!v) fail_here(missing(key));
    return *v;
  }
  // A choice among enum `values` spelled by the enum's own name function, so that reading and printing
  // share one table.
  template <class Values, class NameOf>
  [[nodiscard]] std::optional<std::ranges::range_value_t<Values>> maybe_choice_of(std::string_view key,
                                                                                  const Values& values,
                                                                                  NameOf name_of) {
    std::vector<std::string_view> names;
    for (const auto& v : values)
      names.push_back(name_of(v));
    const std::optional<std::size_t> i = choice_index(key, names);
    if (!i) return std::nullopt;
    return *(std::ranges::begin(values) + static_cast<std::ptrdiff_t>(*i));
  }

  [[nodiscard]] std::optional<TomlTable> sub(std::string_view key);
  // Each table of the array of tables `key` ([[key]] sections) in order, named "key[i]", then its finish().
  // Absent: nothing; required_tables: "missing required [[key]] array of tables", and an empty array is an
  // error too.
  void tables(std::string_view key, const std::function<void(TomlTable&)>& each);
  void required_tables(std::string_view key, const std::function<void(TomlTable&)>& each);

  // Every key present but never asked for is an error (a typo, or a key of another table).
  void finish() const;

 private:
  struct Impl;
  explicit TomlTable(std::unique_ptr<Impl> impl);
  [[nodiscard]] static TomlTable top_level(std::shared_ptr<TomlDocument> document);

  [[nodiscard]] static std::string missing(std::string_view key);
  [[nodiscard]] std::optional<std::size_t> choice_index(std::string_view key,
                                                        std::span<const std::string_view> names);
  [[nodiscard]] std::optional<std::vector<double>> number_list(std::string_view key, std::size_t n);
  [[nodiscard]] std::optional<std::vector<double>> number_rows(std::string_view key, std::size_t rows,
                                                               std::size_t columns);
  void each_table(std::string_view key, bool required, const std::function<void(TomlTable&)>& each);

  std::unique_ptr<Impl> impl_;
};

}  // namespace navgw::gw
