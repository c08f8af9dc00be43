#include "navgw/gateway/toml_reader.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <cctype>
#include <cmath>
#include <set>

#include "navgw/can/file_input.hpp"

namespace navgw::gw {

// Its tables point into the parsed document and share it, so that it lives as long as any of them.
struct TomlDocument {
  toml::table root;
  std::filesystem::path file;
  TomlDialect dialect;
};

struct TomlTable::Impl {
  std::shared_ptr<const TomlDocument> document;
  const toml::table* table;
  std::string path;
  std::set<std::string, std::less<>> used;

  [[nodiscard]] bool config() const noexcept { return document->dialect == TomlDialect::kConfig; }

  [[nodiscard]] std::string location(const toml::source_region& r) const {
    return config() ? fmt::format("{}:{}:{}", document->file.string(), r.begin.line, r.begin.column)
                    : fmt::format("{}:{}", document->file.string(), r.begin.line);
  }
  [[nodiscard]] std::string key_path(std::string_view key) const {
    return path.empty() ? std::string(key) : fmt::format("{}.{}", path, key);
  }
  [[noreturn]] void fail(const toml::node& node, std::string_view key, std::string_view what) const {
    throw ConfigError(fmt::format("{}: {}: {}", location(node.source()), key_path(key), what));
  }
  // "expected <expected>", with the type found in the configuration's wording.
  [[noreturn]] void type_error(const toml::node& node, std::string_view key,
                               std::string_view expected) const {
    fail(node, key,
         config() ? fmt::format("expected {}, found {}", expected, type_name(node))
                  : fmt::format("expected {}", expected));
  }

  const toml::node* get(std::string_view key) {
    used.emplace(key);
    return table->get(key);
  }

  [[nodiscard]] std::string string(const toml::node& n, std::string_view key) const {
    const auto* s = n.as_string();
    if (s == nullptr) type_error(n, key, "a string");
    return s->get();
  }
  [[nodiscard]] double number(const toml::node& n, std::string_view key) const {
    if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
    const auto* f = n.as_floating_point();
    if (f != nullptr && std::isfinite(f->get())) return f->get();
    if (f != nullptr || !config()) fail(n, key, "expected a finite number");
    type_error(n, key, "a number");
  }

  static std::string_view type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::table:
        return "a table";
      case toml::node_type::array:
        return "an array";
      case toml::node_type::string:
        return "a string";
      case toml::node_type::integer:
        return "an integer";
      case toml::node_type::floating_point:
        return "a float";
      case toml::node_type::boolean:
        return "a boolean";
      default:
        return "a date/time";
    }
  }
};

TomlTable::TomlTable(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TomlTable::TomlTable(TomlTable&&) noexcept = default;
TomlTable& TomlTable::operator=(TomlTable&&) noexcept = default;
TomlTable::~TomlTable() = default;

TomlTable TomlTable::top_level(std::shared_ptr<TomlDocument> document) {
  const toml::table* root = &document->root;
  return TomlTable(std::make_unique<Impl>(Impl{std::move(document), root, "", {}}));
}

namespace {

// The document `parse` returns; its syntax errors become ConfigError "file:line:col: description".
template <class Parse>
std::shared_ptr<TomlDocument> document_of(const std::filesystem::path& file, TomlDialect dialect,
                                          Parse parse) {
  try {
    return std::make_shared<TomlDocument>(TomlDocument{parse(), file, dialect});
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: {}", file.string(), e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
}

bool is_key_run_char(char c) noexcept {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == ' ' || c == '\t';
}

// Refuses a dotted key of more than kMaxTomlDottedKeys keys before toml++ recurses into it. A lexical scan:
// a "run" is a stretch of bare-key characters, blanks, quoted strings and dots (a key, or a value such as
// 1.5 with at most one dot); anything else ends it. Strings and comments are skipped (their dots are text),
// so the check needs no TOML grammar, and every valid file with short keys passes.
void check_dotted_keys(std::string_view text, const std::filesystem::path& file) {
  std::size_t line = 1;
  std::size_t line_start = 0;
  std::size_t dots = 0;
  std::size_t run_line = 1;
  std::size_t run_column = 1;
  bool in_run = false;
  std::size_t i = 0;
  const auto advance = [&] {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
    ++i;
  };
  // Skips a string from its opening quote: `delimiter` (1 or 3 quote characters), escapes in basic ones.
  const auto skip_string = [&](char quote, std::size_t delimiter) {
    for (std::size_t k = 0; k < delimiter; ++k)
      advance();
    while (i < text.size()) {
      if (quote == '"' && text[i] == '\\' && i + 1 < text.size()) {
        advance();
        advance();
      } else if (text.compare(i, delimiter, std::string(delimiter, quote)) == 0) {
        for (std::size_t k = 0; k < delimiter; ++k)
          advance();
        return;
      } else if (delimiter == 1 && text[i] == '\n') {
        return;  // an unterminated string: toml++ reports it
      } else {
        advance();
      }
    }
  };
  while (i < text.size()) {
    const char c = text[i];
    const bool string = c == '"' || c == '\'';
    if (string || c == '.' || is_key_run_char(c)) {
      if (!in_run) {
        in_run = true;
        dots = 0;
        run_line = line;
        run_column = i - line_start + 1;
      }
      if (c == '.' && ++dots >= kMaxTomlDottedKeys) {
        throw ConfigError(fmt::format("{}:{}:{}: a dotted key of more than {} keys (navgw's limit)",
                                      file.string(), run_line, run_column, kMaxTomlDottedKeys));
      }
      if (string) {
        skip_string(c, text.compare(i, 3, std::string(3, c)) == 0 ? 3 : 1);
      } else {
        advance();
      }
      continue;
    }
    in_run = false;
    if (c == '#') {
      while (i < text.size() && text[i] != '\n')
        advance();
      continue;
    }
    advance();
  }
}

}  // namespace

std::string read_toml_file(const std::filesystem::path& file) {
  can::FileText read = can::read_file_text(file, kMaxTomlFileBytes);
  if (!read.ok()) throw ConfigError(fmt::format("{}: {}", file.string(), read.error));
  return std::move(read.text);
}

TomlTable TomlTable::parse(std::string_view text, const std::filesystem::path& file, TomlDialect dialect) {
  check_dotted_keys(text, file);
  return top_level(document_of(file, dialect, [&] { return toml::parse(text, file.string()); }));
}

TomlTable TomlTable::parse_file(const std::filesystem::path& file, TomlDialect dialect) {
  return parse(read_toml_file(file), file, dialect);
}

void TomlTable::fail_here(std::string_view what) const {
  throw ConfigError(
      fmt::format("{}: {}: {}", location(), impl_->path.empty() ? "(top level)" : impl_->path, what));
}

void TomlTable::fail_at(std::string_view key, std::string_view what) const {
  const toml::node* n = impl_->table->get(key);
  impl_->fail(n != nullptr ? *n : *impl_->table, key, what);
}

std::string TomlTable::location() const {
  return impl_->location(impl_->table->source());
}

std::string TomlTable::location_of(std::string_view key) const {
  const toml::node* n = impl_->table->get(key);
  return impl_->location(n != nullptr ? n->source() : impl_->table->source());
}

std::string TomlTable::key_path(std::string_view key) const {
  return impl_->key_path(key);
}

const std::filesystem::path& TomlTable::file() const noexcept {
  return impl_->document->file;
}

bool TomlTable::has(std::string_view key) const {
  return impl_->table->contains(key);
}

bool TomlTable::has_table(std::string_view key) const {
  const toml::node* n = impl_->table->get(key);
  return n != nullptr && n->is_table();
}

std::vector<std::string> TomlTable::keys() const {
  std::vector<std::string> out;
  for (const auto& [key, node] : *impl_->table)
    out.emplace_back(key.str());
  return out;
}

std::string TomlTable::missing(std::string_view key) {
  return fmt::format("missing required key '{}'", key);
}

std::optional<std::string> TomlTable::maybe_string(std::string_view key) {
  const toml::node* n = impl_->get(key);
  return n != nullptr ? std::optional<std::string>(impl_->string(*n, key)) : std::nullopt;
}

std::string TomlTable::req_string(std::string_view key) {
  std::optional<std::string> s = maybe_string(key);
  if (!s) fail_here(missing(key));
  return std::move(*s);
}

std::string TomlTable::opt_string(std::string_view key, std::string fallback) {
  return maybe_string(key).value_or(std::move(fallback));
}

std::filesystem::path TomlTable::path_value(std::string_view key) {
  return resolve(req_string(key));
}

std::filesystem::path TomlTable::resolve(std::string_view text) const {
  std::filesystem::path p(text);
  return p.is_absolute() ? p : (file().parent_path() / p).lexically_normal();
}

std::vector<std::string> TomlTable::string_list(std::string_view key) {
  const toml::node* n = impl_->get(key);
  std::vector<std::string> out;
  if (n == nullptr) return out;
  if (n->is_string()) return {impl_->string(*n, key)};
  const auto* a = n->as_array();
  if (a == nullptr) impl_->fail(*n, key, "expected a string or an array of strings");
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    if (const auto* integer = e.as_integer()) {
      out.push_back(std::to_string(integer->get()));
    } else {
      out.push_back(impl_->string(e, fmt::format("{}[{}]", key, i)));
    }
  }
  return out;
}

std::optional<double> TomlTable::maybe_number(std::string_view key) {
  const toml::node* n = impl_->get(key);
  return n != nullptr ? std::optional<double>(impl_->number(*n, key)) : std::nullopt;
}

double TomlTable::req_number(std::string_view key) {
  const std::optional<double> v = maybe_number(key);
  if (!v) fail_here(missing(key));
  return *v;
}

double TomlTable::opt_number(std::string_view key, double fallback) {
  return maybe_number(key).value_or(fallback);
}

double TomlTable::req_positive(std::string_view key) {
  const double v = req_number(key);
  if (!(v > 0)) fail_at(key, fmt::format("must be positive, found {}", v));
  return v;
}

double TomlTable::opt_positive(std::string_view key, double fallback) {
  return has(key) ? req_positive(key) : fallback;
}

std::optional<std::vector<double>> TomlTable::number_list(std::string_view key, std::size_t n) {
  const toml::node* node = impl_->get(key);
  if (node == nullptr) return std::nullopt;
  const auto* a = node->as_array();
  if (a == nullptr || a->size() != n)
    impl_->fail(*node, key, fmt::format("expected an array of {} numbers", n));
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i)
    out.push_back(impl_->number(*a->get(i), fmt::format("{}[{}]", key, i)));
  return out;
}

std::optional<std::vector<double>> TomlTable::number_rows(std::string_view key, std::size_t rows,
                                                          std::size_t columns) {
  const toml::node* node = impl_->get(key);
  if (node == nullptr) return std::nullopt;
  const auto fail = [&] {
    impl_->fail(*node, key, fmt::format("expected {} rows of {} numbers", rows, columns));
  };
  const auto* a = node->as_array();
  if (a == nullptr || a->size() != rows) fail();
  std::vector<double> out;
  for (std::size_t r = 0; r < rows; ++r) {
    const auto* row = a->get(r)->as_array();
    if (row == nullptr || row->size() != columns) fail();
    for (std::size_t k = 0; k < columns; ++k) {
      const std::optional<double> v = row->get(k)->value<double>();
      if (!v || !std::isfinite(*v)) fail();
      out.push_back(*v);
    }
  }
  return out;
}

bool TomlTable::opt_bool(std::string_view key, bool fallback) {
  const toml::node* n = impl_->get(key);
  if (n == nullptr) return fallback;
  const auto* b = n->as_boolean();
  if (b == nullptr) impl_->type_error(*n, key, "true or false");
  return b->get();
}

std::optional<std::size_t> TomlTable::choice_index(std::string_view key,
                                                   std::span<const std::string_view> names) {
  const std::optional<std::string> v = maybe_string(key);
  if (!v) return std::nullopt;
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (*v == names[i]) return i;
    list += fmt::format("{}\"{}\"", list.empty() ? "" : ", ", names[i]);
  }
  fail_at(key, fmt::format("expected one of {}, found \"{}\"", list, *v));
}

std::optional<TomlTable> TomlTable::sub(std::string_view key) {
  const toml::node* n = impl_->get(key);
  if (n == nullptr) return std::nullopt;
  const auto* t = n->as_table();
  if (t == nullptr) impl_->type_error(*n, key, "a table");
  return TomlTable(std::make_unique<Impl>(Impl{impl_->document, t, key_path(key), {}}));
}

void TomlTable::tables(std::string_view key, const std::function<void(TomlTable&)>& each) {
  each_table(key, false, each);
}

void TomlTable::required_tables(std::string_view key, const std::function<void(TomlTable&)>& each) {
  each_table(key, true, each);
}

void TomlTable::each_table(std::string_view key, bool required, const std::function<void(TomlTable&)>& each) {
  const toml::node* n = impl_->get(key);
  if (n == nullptr) {
    if (required) fail_here(fmt::format("missing required [[{}]] array of tables", key));
    return;
  }
  const auto* a = n->as_array();
  if (a == nullptr || (required && a->empty())) {
    impl_->fail(*n, key,
                required ? fmt::format("expected one or more [[{}]] tables", key)
                         : fmt::format("expected [[{}]] tables", key));
  }
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    const auto* t = e.as_table();
    const std::string item = fmt::format("{}[{}]", key, i);
    if (t == nullptr) {
      if (impl_->config()) impl_->fail(e, key, fmt::format("expected [[{}]] tables", key));
      impl_->fail(e, item, "expected a table");
    }
    TomlTable table(std::make_unique<Impl>(Impl{impl_->document, t, key_path(item), {}}));
    each(table);
    table.finish();
  }
}

void TomlTable::finish() const {
  for (const auto& [key, node] : *impl_->table) {
    if (!impl_->used.contains(key.str())) {
      throw ConfigError(
          fmt::format("{}: {}: unknown key", impl_->location(key.source()), key_path(key.str())));
    }
  }
}

}  // namespace navgw::gw
