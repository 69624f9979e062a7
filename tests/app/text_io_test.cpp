// Tests of the text forms: 17-digit round trip of doubles, w,x,y,z order, and the row reader's
// splitting rules and error positions (line and column counted by hand in each input below).
#include "text_io.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

namespace rotrax::app {
namespace {

TEST(TextIo, format_double_uses_17_significant_digits) {
  EXPECT_EQ(format_double(0.1), "0.10000000000000001");
  EXPECT_EQ(format_double(1.0), "1");
  EXPECT_EQ(format_double(-2.5e-10), "-2.5000000000000002e-10");
  EXPECT_EQ(format_double(-0.0), "0");
  EXPECT_EQ(format_double(3.141592653589793), "3.1415926535897931");
}

TEST(TextIo, format_double_round_trips_exactly) {
  std::mt19937_64 gen(12345);
  std::uniform_int_distribution<std::uint64_t> bits;
  int checked = 0;
  while (checked < 20000) {
    const std::uint64_t b = bits(gen);
    double v = 0.0;
    std::memcpy(&v, &b, sizeof v);
    if (!std::isfinite(v)) {
      continue;
    }
    ++checked;
    const std::optional<double> back = parse_double(format_double(v));
    ASSERT_TRUE(back.has_value()) << format_double(v);
    EXPECT_EQ(*back, v == 0.0 ? 0.0 : v) << format_double(v);
  }
  EXPECT_EQ(*parse_double(format_double(std::numeric_limits<double>::denorm_min())),
            std::numeric_limits<double>::denorm_min());
}

TEST(TextIo, quaternion_text_is_w_x_y_z) {
  EXPECT_EQ(format_quaternion(Eigen::Quaterniond(0.5, -0.5, 0.25, 1.0)), "0.5,-0.5,0.25,1");
}

TEST(TextIo, parse_double_accepts_only_one_whole_finite_number) {
  EXPECT_EQ(parse_double("+1.5"), 1.5);
  EXPECT_EQ(parse_double("-1e-3"), -1e-3);
  EXPECT_EQ(parse_double(".5"), 0.5);
  for (const char* bad : {"", "+", "abc", "1.5x", "1,5", "nan", "inf", "-inf", "1e999", "+-1", "0x10"}) {
    EXPECT_FALSE(parse_double(bad).has_value()) << bad;
  }
}

TEST(TextIo, reader_splits_on_commas_and_white_space_and_skips_comments) {
  std::istringstream in("# header comment\n\n1,2 ,3\n  4\t5 , 6  # trailing\r\n   \n7,8,9\r\n");
  RowReader r(in, "<test>");
  ASSERT_TRUE(r.next());
  EXPECT_EQ(r.line(), 3U);
  EXPECT_EQ(r.numbers(3, "3 values"), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(r.field(2).column, 6U);
  ASSERT_TRUE(r.next());
  EXPECT_EQ(r.line(), 4U);
  EXPECT_EQ(r.numbers(3, "3 values"), (std::vector<double>{4, 5, 6}));
  EXPECT_EQ(r.field(0).column, 3U);
  EXPECT_EQ(r.field(2).column, 9U);
  ASSERT_TRUE(r.next());
  EXPECT_EQ(r.line(), 6U);
  EXPECT_EQ(r.numbers(3, "3 values"), (std::vector<double>{7, 8, 9}));
  EXPECT_FALSE(r.next());
}

// Returns the TextError thrown while reading all of `text` as rows of `count` numbers.
TextError first_error(const std::string& text, std::size_t count) {
  std::istringstream in(text);
  RowReader r(in, "in.csv");
  try {
    while (r.next()) {
      (void)r.numbers(count, std::to_string(count) + " values");
    }
  } catch (const TextError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for: " << text;
  return TextError("", 0, 0, "");
}

TEST(TextIo, errors_name_the_line_and_column_of_the_bad_field) {
  const TextError bad = first_error("1,2,3\n\n4, x5, 6\n", 3);
  EXPECT_EQ(bad.line(), 3U);
  EXPECT_EQ(bad.column(), 4U);
  EXPECT_STREQ(bad.what(), "in.csv:3:4: expected a finite number, got 'x5'");

  const TextError too_few = first_error("1 2\n", 3);
  EXPECT_EQ(too_few.line(), 1U);
  EXPECT_EQ(too_few.column(), 4U);  // just past the last field
  EXPECT_STREQ(too_few.what(), "in.csv:1:4: expected 3 values, got 2 values");

  const TextError too_many = first_error("# c\n1 2 3 4\n", 3);
  EXPECT_EQ(too_many.line(), 2U);
  EXPECT_EQ(too_many.column(), 7U);  // the first extra field

  const TextError empty_field = first_error("1,,3\n", 3);
  EXPECT_EQ(empty_field.column(), 3U);
  const TextError leading_comma = first_error(" ,1,2,3\n", 3);
  EXPECT_EQ(leading_comma.column(), 2U);
  const TextError trailing_comma = first_error("1,2,3,\n", 3);
  EXPECT_EQ(trailing_comma.column(), 7U);
  const TextError nan = first_error("1,nan,3\n", 3);
  EXPECT_EQ(nan.column(), 3U);
}

}  // namespace
}  // namespace rotrax::app
