// Raw-frame profile: integer fields at configured offsets, sizes and byte order.
#include "rotrax/can/raw_profile.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

namespace rotrax::can {
namespace {

RawLayout two_int16(bool big_endian) {
  RawLayout l;
  l.id = 0x120;
  l.len = 4;
  l.big_endian = big_endian;
  l.count = 2;
  l.fields[0] = {0, 2, true, 100.0 * 180.0 / std::numbers::pi};  // centidegrees
  l.fields[1] = {2, 2, true, 100.0 * 180.0 / std::numbers::pi};
  return l;
}

TEST(RawProfile, fields_are_rounded_scaled_integers_in_the_configured_byte_order) {
  const std::array<double, 2> v{std::numbers::pi / 2,
                                -std::numbers::pi / 180};  // 90 deg -> 9000 = 0x2328; -1 deg -> -100 = 0xFF9C
  const Frame le = encode_raw(two_int16(false), v);
  EXPECT_EQ(le.id, 0x120u);
  EXPECT_EQ(le.len, 4);
  EXPECT_EQ(le.data[0], 0x28);
  EXPECT_EQ(le.data[1], 0x23);
  EXPECT_EQ(le.data[2], 0x9C);
  EXPECT_EQ(le.data[3], 0xFF);
  const Frame be = encode_raw(two_int16(true), v);
  EXPECT_EQ(be.data[0], 0x23);
  EXPECT_EQ(be.data[1], 0x28);
  EXPECT_EQ(be.data[2], 0xFF);
  EXPECT_EQ(be.data[3], 0x9C);
  std::array<double, 2> back{};
  ASSERT_TRUE(decode_raw(two_int16(true), be, back));
  EXPECT_NEAR(back[0], std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(back[1], -std::numbers::pi / 180, 1e-12);
}

TEST(RawProfile, values_beyond_the_field_saturate) {
  RawLayout l = two_int16(false);
  l.fields[0].is_signed = false;
  const std::array<double, 2> v{-1.0, 1e9};
  const Frame f = encode_raw(l, v);
  EXPECT_EQ(f.data[0], 0x00);  // unsigned: negative -> 0
  EXPECT_EQ(f.data[1], 0x00);
  EXPECT_EQ(f.data[2], 0xFF);  // int16 max 0x7FFF
  EXPECT_EQ(f.data[3], 0x7F);
}

TEST(RawProfile, bad_layouts_are_refused_with_the_field) {
  RawLayout overlap = two_int16(false);
  overlap.fields[1].offset = 1;
  EXPECT_THROW(validate(overlap), std::invalid_argument);
  RawLayout too_long = two_int16(false);
  too_long.fields[1].offset = 3;
  try {
    validate(too_long);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("raw field 1"), std::string::npos) << e.what();
  }
  RawLayout bad_id = two_int16(false);
  bad_id.id = 0x800;
  EXPECT_THROW(validate(bad_id), std::invalid_argument);
  EXPECT_NO_THROW(validate(two_int16(true)));
}

TEST(RawProfile, frames_with_another_id_or_length_do_not_decode) {
  std::array<double, 2> v{};
  Frame f = encode_raw(two_int16(false), v);
  f.len = 3;
  EXPECT_FALSE(decode_raw(two_int16(false), f, v));
  f.len = 4;
  f.id = 0x121;
  EXPECT_FALSE(decode_raw(two_int16(false), f, v));
}

}  // namespace
}  // namespace rotrax::can
