#include "navgw/tools/column_expression.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "navgw/nav/rotation.hpp"

namespace navgw::gw {
namespace {

struct Function1 {
  std::string_view name;
  double (*f)(double);
};

// Lambdas rather than the addresses of <cmath> functions, which the standard does not let us take.
constexpr std::array<Function1, 10> kFunctions1{{
    {"sin", [](double x) { return std::sin(x); }},
    {"cos", [](double x) { return std::cos(x); }},
    {"tan", [](double x) { return std::tan(x); }},
    {"asin", [](double x) { return std::asin(x); }},
    {"acos", [](double x) { return std::acos(x); }},
    {"atan", [](double x) { return std::atan(x); }},
    {"sqrt", [](double x) { return std::sqrt(x); }},
    {"abs", [](double x) { return std::abs(x); }},
    {"deg", [](double x) { return x * nav::kRadToDeg; }},
    {"rad", [](double x) { return x * nav::kDegToRad; }},
}};

bool is_name_start(char c) noexcept {
  return std::isalpha(static_cast<unsigned char>(c)) != 0 || c == '_';
}
bool is_name_char(char c) noexcept {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
}

}  // namespace

// Recursive descent over the grammar in the header, emitting postfix code.
class ColumnExpression::Parser {
 public:
  Parser(std::string_view text, std::span<const std::string> columns, std::vector<Op>& program)
      : text_(text), columns_(columns), program_(program) {}

  void parse() {
    expression();
    skip_spaces();
    if (pos_ < text_.size()) fail(fmt::format("unexpected '{}'", text_[pos_]));
  }

 private:
  [[noreturn]] void fail(const std::string& reason) const {
    throw std::invalid_argument(fmt::format("position {}: {}", pos_ + 1, reason));
  }
  void skip_spaces() noexcept {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t'))
      ++pos_;
  }
  bool accept(char c) noexcept {
    skip_spaces();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!accept(c))
      fail(pos_ < text_.size() ? fmt::format("expected '{}', found '{}'", c, text_[pos_])
                               : fmt::format("expected '{}' at the end", c));
  }
  void emit(OpCode code) { program_.push_back(Op{code}); }

  void expression() {
    term();
    for (;;) {
      if (accept('+')) {
        term();
        emit(OpCode::kAdd);
      } else if (accept('-')) {
        term();
        emit(OpCode::kSubtract);
      } else {
        return;
      }
    }
  }
  void term() {
    factor();
    for (;;) {
      if (accept('*')) {
        factor();
        emit(OpCode::kMultiply);
      } else if (accept('/')) {
        factor();
        emit(OpCode::kDivide);
      } else {
        return;
      }
    }
  }
  // Every nesting (a sign, a parenthesis, a function's argument) passes through factor(): its depth bounds
  // the recursion, so that a deeply nested text is an error instead of a stack overflow.
  void factor() {
    if (++nesting_ > kMaxNesting) fail(fmt::format("nested more than {} levels deep", kMaxNesting));
    signed_primary();
    --nesting_;
  }
  void signed_primary() {
    if (accept('-')) {
      factor();
      emit(OpCode::kNegate);
    } else if (accept('+')) {
      factor();
    } else {
      primary();
    }
  }
  std::string_view name() {
    skip_spaces();
    const std::size_t start = pos_;
    if (pos_ < text_.size() && is_name_start(text_[pos_]))
      while (pos_ < text_.size() && is_name_char(text_[pos_]))
        ++pos_;
    return text_.substr(start, pos_ - start);
  }
  std::size_t column_index(std::string_view column) const {
    const auto it = std::find(columns_.begin(), columns_.end(), column);
    return it == columns_.end() ? columns_.size() : static_cast<std::size_t>(it - columns_.begin());
  }
  void primary() {
    skip_spaces();
    if (pos_ >= text_.size()) fail("expected a number, a column or '(' at the end");
    if (accept('(')) {
      expression();
      expect(')');
      return;
    }
    const char c = text_[pos_];
    if (std::isdigit(static_cast<unsigned char>(c)) != 0 || c == '.') {
      Op op{OpCode::kConstant};
      const auto [end, ec] = std::from_chars(text_.data() + pos_, text_.data() + text_.size(), op.value);
      if (ec != std::errc{}) fail("malformed number");
      pos_ = static_cast<std::size_t>(end - text_.data());
      program_.push_back(op);
      return;
    }
    const std::size_t start = pos_;
    const std::string_view id = name();
    if (id.empty()) fail(fmt::format("unexpected '{}'", c));
    skip_spaces();
    if (pos_ < text_.size() && text_[pos_] == '(') {
      call(id, start);
      return;
    }
    const std::size_t column = column_index(id);
    if (column < columns_.size()) {
      program_.push_back(Op{OpCode::kColumn, 0.0, column});
    } else if (id == "pi") {
      program_.push_back(Op{OpCode::kConstant, nav::kPi});
    } else {
      pos_ = start;
      fail(fmt::format("unknown column '{}'", id));
    }
  }
  void call(std::string_view function, std::size_t start) {
    expect('(');
    if (function == "ddt") {
      const std::size_t arg_start = pos_;
      const std::string_view id = name();
      const std::size_t column = column_index(id);
      if (column >= columns_.size()) {
        pos_ = arg_start;
        fail(id.empty() ? "ddt() takes a column name" : fmt::format("unknown column '{}'", id));
      }
      expect(')');
      program_.push_back(Op{OpCode::kDerivative, 0.0, column});
      return;
    }
    if (function == "atan2") {
      expression();
      expect(',');
      expression();
      expect(')');
      Op op{OpCode::kCall2};
      op.f2 = [](double y, double x) { return std::atan2(y, x); };
      program_.push_back(op);
      return;
    }
    const auto it = std::find_if(kFunctions1.begin(), kFunctions1.end(),
                                 [&](const Function1& f) { return f.name == function; });
    if (it == kFunctions1.end()) {
      pos_ = start;
      fail(fmt::format("unknown function '{}'", function));
    }
    expression();
    expect(')');
    Op op{OpCode::kCall1};
    op.f1 = it->f;
    program_.push_back(op);
  }

  std::string_view text_;
  std::span<const std::string> columns_;
  std::vector<Op>& program_;
  std::size_t pos_ = 0;
  std::size_t nesting_ = 0;
};

ColumnExpression::ColumnExpression(std::string_view text, std::span<const std::string> columns)
    : text_(text) {
  Parser(text, columns, program_).parse();
  // The stack depth the program reaches, so that evaluate() can use a fixed array.
  std::size_t depth = 0;
  std::size_t max_depth = 0;
  for (const Op& op : program_) {
    switch (op.code) {
      case OpCode::kConstant:
      case OpCode::kColumn:
      case OpCode::kDerivative:
        ++depth;
        if (op.code != OpCode::kConstant) columns_used_.push_back(op.column);
        break;
      case OpCode::kAdd:
      case OpCode::kSubtract:
      case OpCode::kMultiply:
      case OpCode::kDivide:
      case OpCode::kCall2:
        --depth;
        break;
      case OpCode::kNegate:
      case OpCode::kCall1:
        break;
    }
    max_depth = std::max(max_depth, depth);
  }
  if (max_depth > kMaxStack)
    throw std::invalid_argument(fmt::format("nested more than {} levels deep", kMaxStack));
  std::sort(columns_used_.begin(), columns_used_.end());
  columns_used_.erase(std::unique(columns_used_.begin(), columns_used_.end()), columns_used_.end());
}

double ColumnExpression::evaluate(const CsvRowWindow& rows) const noexcept {
  std::array<double, kMaxStack> stack{};
  std::size_t n = 0;
  for (const Op& op : program_) {
    switch (op.code) {
      case OpCode::kConstant:
        stack[n++] = op.value;
        break;
      case OpCode::kColumn:
        stack[n++] = rows.current[op.column];
        break;
      case OpCode::kDerivative: {
        const bool has_previous = !rows.previous.empty();
        const bool has_next = !rows.next.empty();
        const double x0 = has_previous ? rows.previous[op.column] : rows.current[op.column];
        const double x1 = has_next ? rows.next[op.column] : rows.current[op.column];
        const double t0 = has_previous ? rows.t_previous_s : rows.t_current_s;
        const double t1 = has_next ? rows.t_next_s : rows.t_current_s;
        stack[n++] =
            has_previous || has_next ? (x1 - x0) / (t1 - t0) : std::numeric_limits<double>::quiet_NaN();
        break;
      }
      case OpCode::kNegate:
        stack[n - 1] = -stack[n - 1];
        break;
      case OpCode::kAdd:
        --n;
        stack[n - 1] += stack[n];
        break;
      case OpCode::kSubtract:
        --n;
        stack[n - 1] -= stack[n];
        break;
      case OpCode::kMultiply:
        --n;
        stack[n - 1] *= stack[n];
        break;
      case OpCode::kDivide:
        --n;
        stack[n - 1] /= stack[n];
        break;
      case OpCode::kCall1:
        stack[n - 1] = op.f1(stack[n - 1]);
        break;
      case OpCode::kCall2:
        --n;
        stack[n - 1] = op.f2(stack[n - 1], stack[n]);
        break;
    }
  }
  return stack[0];
}

}  // namespace navgw::gw
