// Arithmetic over the columns of a CSV row: what `navgw log encode-csv --map SIGNAL=EXPRESSION` computes
// for each signal.
//
// Grammar (spaces allowed between tokens):
//   expression := term { ("+" | "-") term }
//   term       := factor { ("*" | "/") factor }
//   factor     := ("-" | "+") factor | primary
//   primary    := number | name | function "(" expression { "," expression } ")" | "ddt(" column ")"
//               | "(" expression ")"
//   number     := decimal with optional fraction and exponent: 3, 0.5, 1e-3, 57.29577951308232
//   name       := a column of the CSV header, or the constant "pi" (if no column is called so)
// Functions (radians): sin cos tan asin acos atan atan2(y, x) sqrt abs, and deg(x) = x * 180/pi,
// rad(x) = x * pi/180.
// ddt(column): the column's time derivative by the central difference over the neighbouring rows,
//   (next - previous) / (t_next - t_previous), one-sided at the first and last row, NaN for a lone row.
//   Examples: "deg(wx)" (rad/s -> deg/s), "speed_mps * cos(rad(bearing_deg))", "-ddt(alt_m)", "3".
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navgw::gw {

// The rows around the one being evaluated; `previous`/`next` are empty at the ends of the file.
struct CsvRowWindow {
  std::span<const double> previous;
  std::span<const double> current;
  std::span<const double> next;
  double t_previous_s = 0.0;
  double t_current_s = 0.0;
  double t_next_s = 0.0;
};

class ColumnExpression {
 public:
  // Parses `text` against the header's column names. Throws std::invalid_argument with the 1-based
  // character position and the reason ("position 7: unknown column 'x'").
  ColumnExpression(std::string_view text, std::span<const std::string> columns);

  // The value for the window's current row; NaN or infinity propagate (division by zero, ddt of a lone
  // row). Never allocates.
  [[nodiscard]] double evaluate(const CsvRowWindow& rows) const noexcept;

  [[nodiscard]] const std::string& text() const noexcept { return text_; }
  // Indices of the columns the expression reads (sorted, unique).
  [[nodiscard]] const std::vector<std::size_t>& columns_used() const noexcept { return columns_used_; }

  static constexpr std::size_t kMaxStack = 32;
  // The deepest nesting of signs, parentheses and function calls the parser accepts (each level is a
  // few stack frames of the recursive descent).
  static constexpr std::size_t kMaxNesting = 256;

 private:
  enum class OpCode : std::uint8_t {
    kConstant,
    kColumn,
    kDerivative,
    kNegate,
    kAdd,
    kSubtract,
    kMultiply,
    kDivide,
    kCall1,
    kCall2
  };
  struct Op {
    OpCode code = OpCode::kConstant;
    double value = 0.0;                      // kConstant
    std::size_t column = 0;                  // kColumn, kDerivative
    double (*f1)(double) = nullptr;          // kCall1
    double (*f2)(double, double) = nullptr;  // kCall2
  };
  class Parser;

  std::string text_;
  std::vector<Op> program_;  // postfix
  std::vector<std::size_t> columns_used_;
};

}  // namespace navgw::gw
