// Text forms of numbers, quaternions and rows of numbers (see text_io.hpp).
#include "text_io.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <utility>

namespace rotrax::app {

namespace {

bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

}  // namespace

std::string format_double(double v) {
  if (v == 0.0) {
    return "0";  // also for -0
  }
  std::array<char, 32> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::general, 17);
  return std::string(buf.data(), res.ptr);
}

std::string format_row(std::span<const double> values) {
  std::string out;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) {
      out += ',';
    }
    out += format_double(values[i]);
  }
  return out;
}

std::string format_quaternion(const Eigen::Quaterniond& q) {
  const std::array<double, 4> wxyz{q.w(), q.x(), q.y(), q.z()};
  return format_row(wxyz);
}

std::optional<double> parse_double(std::string_view text) noexcept {
  if (text.size() > 1 && text.front() == '+' && text[1] != '-' && text[1] != '+') {
    text.remove_prefix(1);  // from_chars does not take a '+' sign
  }
  double v = 0.0;
  const auto res = std::from_chars(text.data(), text.data() + text.size(), v, std::chars_format::general);
  if (res.ec != std::errc() || res.ptr != text.data() + text.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

TextError::TextError(const std::string& source, std::size_t line, std::size_t column, const std::string& message)
    : std::runtime_error(source + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message),
      line_(line),
      column_(column) {}

RowReader::RowReader(std::istream& in, std::string source) : in_(&in), source_(std::move(source)) {}

RowReader::RowReader(io::Input& in) : input_(&in), source_(in.name()) {}

bool RowReader::next() {
  std::string text;
  while (input_ ? input_->getline(text) : static_cast<bool>(std::getline(*in_, text))) {
    ++line_;
    split(text);
    if (!fields_.empty()) {
      return true;
    }
  }
  fields_.clear();
  if (input_) input_->check();
  return false;
}

void RowReader::split(std::string_view text) {
  fields_.clear();
  if (const std::size_t hash = text.find('#'); hash != std::string_view::npos) {
    text = text.substr(0, hash);
  }
  std::size_t i = 0;
  const auto skip_space = [&] {
    while (i < text.size() && is_space(text[i])) {
      ++i;
    }
  };
  skip_space();
  while (i < text.size()) {
    if (text[i] == ',') {
      throw TextError(source_, line_, i + 1, "empty field (expected a value before ',')");
    }
    const std::size_t start = i;
    while (i < text.size() && text[i] != ',' && !is_space(text[i])) {
      ++i;
    }
    fields_.push_back(Field{std::string(text.substr(start, i - start)), start + 1});
    end_column_ = i + 1;
    skip_space();
    if (i < text.size() && text[i] == ',') {
      ++i;
      skip_space();
      if (i == text.size()) {
        throw TextError(source_, line_, i + 1, "empty field (expected a value after ',')");
      }
    }
  }
}

double RowReader::number(std::size_t i) const {
  const Field& f = field(i);
  if (const std::optional<double> v = parse_double(f.text)) {
    return *v;
  }
  fail(i, "expected a finite number, got " + io::excerpt(f.text));
}

std::vector<double> RowReader::numbers(std::size_t count, std::string_view what) const {
  if (fields_.size() != count) {
    fail(std::min(count, fields_.size()), "expected " + std::string(what) + ", got " + std::to_string(fields_.size()) +
                                              " value" + (fields_.size() == 1 ? "" : "s"));
  }
  std::vector<double> out(count);
  for (std::size_t i = 0; i < count; ++i) {
    out[i] = number(i);
  }
  return out;
}

void RowReader::fail(std::size_t i, const std::string& message) const {
  const std::size_t column = i < fields_.size() ? fields_[i].column : end_column_;
  throw TextError(source_, line_, column, message);
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace rotrax::app
