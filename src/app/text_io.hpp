// The one owner of rotrax's text forms: numbers with 17 significant digits (exact round trip),
// quaternions as w,x,y,z, and a reader for rows of numbers (comma and/or white space separated,
// '#' comments and blank lines skipped) whose errors name source, line and column.
#pragma once

#include <cstddef>
#include <istream>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "rotrax/io/input.hpp"

namespace rotrax::app {

// 17 significant digits, shortest exponent form (printf "%.17g"): parsing the text gives back
// the same double. -0 is written as 0.
[[nodiscard]] std::string format_double(double v);
// v with `decimals` digits after the point (printf's %.*f), for the summaries.
[[nodiscard]] std::string fixed(double v, int decimals);
// Values joined by ',' (no trailing separator).
[[nodiscard]] std::string format_row(std::span<const double> values);
// "w,x,y,z": the only place that decides the text order of a quaternion.
[[nodiscard]] std::string format_quaternion(const Eigen::Quaterniond& q);

// The whole text must be one finite decimal number (a leading '+' is allowed); nullopt otherwise.
[[nodiscard]] std::optional<double> parse_double(std::string_view text) noexcept;

// Bad text input; what() is "<source>:<line>:<column>: <message>" (line and column 1-based).
class TextError : public std::runtime_error {
 public:
  TextError(const std::string& source, std::size_t line, std::size_t column, const std::string& message);
  [[nodiscard]] std::size_t line() const noexcept { return line_; }
  [[nodiscard]] std::size_t column() const noexcept { return column_; }

 private:
  std::size_t line_;
  std::size_t column_;
};

struct Field {
  std::string text;
  std::size_t column = 0;  // 1-based column of the first character
};

// Reads data rows from a stream. Separators are commas and white space; white space around a
// single comma is one separator, two commas with nothing between them are an empty field (an
// error). '#' starts a comment up to the end of the line; lines with no fields are skipped.
class RowReader {
 public:
  // `source` names the input in error messages ("<stdin>", a path).
  RowReader(std::istream& in, std::string source);
  // Reads a capped input (rotrax/io/input.hpp): a line past its cap, a read error or an input
  // past its size cap ends next() with io::InputError.
  explicit RowReader(io::Input& in);

  // Advances to the next data row; false at the end of the input. Throws TextError on an
  // empty field.
  bool next();

  [[nodiscard]] std::size_t line() const noexcept { return line_; }
  [[nodiscard]] std::size_t size() const noexcept { return fields_.size(); }
  [[nodiscard]] const Field& field(std::size_t i) const { return fields_.at(i); }
  // Field i as a finite number; throws TextError at its column otherwise.
  [[nodiscard]] double number(std::size_t i) const;
  // All fields as numbers; throws TextError unless there are exactly `count`. `what` describes
  // them in the message ("4 values (w,x,y,z)").
  [[nodiscard]] std::vector<double> numbers(std::size_t count, std::string_view what) const;
  // Throws TextError at the column of field i (or just past the row's end for i == size()).
  [[noreturn]] void fail(std::size_t i, const std::string& message) const;

 private:
  void split(std::string_view text);

  std::istream* in_ = nullptr;
  io::Input* input_ = nullptr;
  std::string source_;
  std::size_t line_ = 0;
  std::size_t end_column_ = 1;  // column just past the last field of the row
  std::vector<Field> fields_;
};

}  // namespace rotrax::app
