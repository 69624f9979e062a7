// The register-map codec: int32 word order, scaling, the default map's addresses (DESIGN.md),
// layout validation, and the RTU link budget (Modbus over serial line V1.02).
#include "rotrax/modbus/register_map.hpp"

#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <modbus/modbus.h>

namespace rotrax::modbus {
namespace {

using ::testing::HasSubstr;

std::vector<AxisScaling> defaults(std::size_t n) { return std::vector<AxisScaling>(n); }

TEST(RegisterMap, high_first_matches_libmodbus_int32_macros) {
  for (const std::int32_t v : {0, 1, -1, 0x12345678, std::numeric_limits<std::int32_t>::min(),
                               std::numeric_limits<std::int32_t>::max(), -100000}) {
    std::uint16_t ref[2] = {};
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"  // inside libmodbus' macro
    MODBUS_SET_INT32_TO_INT16(ref, 0, v);      // libmodbus: high word first
#pragma GCC diagnostic pop
    const auto ours = encode_i32(v, WordOrder::high_first);
    EXPECT_EQ(ours[0], ref[0]) << v;
    EXPECT_EQ(ours[1], ref[1]) << v;
    EXPECT_EQ(static_cast<std::int32_t>(MODBUS_GET_INT32_FROM_INT16(ref, 0)),
              decode_i32(ref[0], ref[1], WordOrder::high_first));
  }
}

TEST(RegisterMap, low_first_swaps_the_two_words) {
  const auto w = encode_i32(0x12345678, WordOrder::low_first);
  EXPECT_EQ(w[0], 0x5678);
  EXPECT_EQ(w[1], 0x1234);
  EXPECT_EQ(decode_i32(0x5678, 0x1234, WordOrder::low_first), 0x12345678);
  // Reading low-first data as high-first gives a different number: the fault a mismatch causes.
  EXPECT_NE(decode_i32(w[0], w[1], WordOrder::high_first), 0x12345678);
}

TEST(RegisterMap, int32_round_trips_in_both_word_orders) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::int32_t> dist(std::numeric_limits<std::int32_t>::min(),
                                                   std::numeric_limits<std::int32_t>::max());
  for (int i = 0; i < 10000; ++i) {
    const std::int32_t v = dist(rng);
    for (const WordOrder o : {WordOrder::high_first, WordOrder::low_first}) {
      const auto w = encode_i32(v, o);
      ASSERT_EQ(decode_i32(w[0], w[1], o), v);
    }
  }
}

TEST(RegisterMap, counts_round_half_away_from_zero_and_saturate) {
  bool sat = false;
  EXPECT_EQ(to_counts(0.00005, 1e4, sat), 1);  // 0.5 count
  EXPECT_EQ(to_counts(-0.00005, 1e4, sat), -1);
  EXPECT_EQ(to_counts(0.123456, 1e4, sat), 1235);
  EXPECT_FALSE(sat);
  EXPECT_EQ(to_counts(1e6, 1e4, sat), std::numeric_limits<std::int32_t>::max());
  EXPECT_TRUE(sat);
  sat = false;
  EXPECT_EQ(to_counts(-1e6, 1e4, sat), std::numeric_limits<std::int32_t>::min());
  EXPECT_TRUE(sat);
  sat = false;
  (void)to_counts(std::numeric_limits<double>::quiet_NaN(), 1e4, sat);
  EXPECT_TRUE(sat);
}

TEST(RegisterMap, default_map_has_the_documented_blocks) {
  // DESIGN.md: 0 controlword, 1 mode, 2 sequence, 3 watchdog, 4.. per axis target + velocity
  // (2 x int32 = 4 registers); 100 statusword .. 103 error code, 104.. per axis position +
  // velocity, then the limit flags.
  const RegisterCodec c(RegisterMap{}, defaults(3), WordOrder::high_first);
  EXPECT_EQ(c.command_block().start, 0);
  EXPECT_EQ(c.command_block().count, 4 + 4 * 3);
  EXPECT_EQ(c.feedback_block().start, 100);
  EXPECT_EQ(c.feedback_block().count, 4 + 4 * 3 + 1);
}

TEST(RegisterMap, command_lands_at_the_default_addresses_in_1e4_units) {
  const RegisterCodec c(RegisterMap{}, defaults(3), WordOrder::high_first);
  Command cmd;
  cmd.controlword = kControlEnable;
  cmd.mode = kModePosition;
  cmd.sequence = 42;
  cmd.watchdog_ms = 100;
  cmd.position = {0.1, -0.5, 3.0};     // -> 1000, -5000, 30000 counts
  cmd.velocity = {0.0, 2.0, -0.0001};  // -> 0, 20000, -1 counts
  std::vector<std::uint16_t> r(c.command_block().count);
  ASSERT_TRUE(c.encode(cmd, r));
  EXPECT_EQ(r[0], kControlEnable);
  EXPECT_EQ(r[1], kModePosition);
  EXPECT_EQ(r[2], 42);
  EXPECT_EQ(r[3], 100);
  EXPECT_EQ(MODBUS_GET_INT32_FROM_INT16(r.data(), 4), 1000);
  EXPECT_EQ(static_cast<std::int32_t>(MODBUS_GET_INT32_FROM_INT16(r.data(), 8)), -5000);
  EXPECT_EQ(MODBUS_GET_INT32_FROM_INT16(r.data(), 10), 20000);
  EXPECT_EQ(MODBUS_GET_INT32_FROM_INT16(r.data(), 12), 30000);
  EXPECT_EQ(static_cast<std::int32_t>(MODBUS_GET_INT32_FROM_INT16(r.data(), 14)), -1);
}

TEST(RegisterMap, scale_offset_and_sign_apply_in_that_order_and_invert) {
  // device = sign * value + offset; counts = round(device * scale).
  // value 0.25, sign -1, offset 0.1: device -0.15 rad -> -150 counts at 1000 counts/rad.
  const std::vector<AxisScaling> axes{{1000.0, 100.0, 0.1, -1.0}};
  const RegisterCodec c(RegisterMap{}, axes, WordOrder::low_first);
  Command cmd;
  cmd.position[0] = 0.25;
  cmd.velocity[0] = 0.5;  // -> -0.5 rad/s -> -50 counts
  std::vector<std::uint16_t> r(c.command_block().count);
  ASSERT_TRUE(c.encode(cmd, r));
  EXPECT_EQ(decode_i32(r[4], r[5], WordOrder::low_first), -150);
  EXPECT_EQ(decode_i32(r[6], r[7], WordOrder::low_first), -50);
  const Command back = c.decode_command(r);
  EXPECT_DOUBLE_EQ(back.position[0], 0.25);
  EXPECT_DOUBLE_EQ(back.velocity[0], 0.5);
}

TEST(RegisterMap, feedback_round_trips_within_one_count) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-3.2, 3.2);
  const std::vector<AxisScaling> axes{{1e4, 1e4, 0.0, 1.0}, {2e4, 5e3, -0.3, -1.0}, {1e4, 1e4, 1.0, 1.0}};
  for (const WordOrder o : {WordOrder::high_first, WordOrder::low_first}) {
    const RegisterCodec c(RegisterMap{}, axes, o);
    for (int k = 0; k < 1000; ++k) {
      DeviceState st;
      st.statusword = static_cast<std::uint16_t>(k);
      st.echo = static_cast<std::uint16_t>(k * 7);
      st.error_code = 3;
      st.limit_flags = 0x21;
      for (std::size_t i = 0; i < 3; ++i) {
        st.position[i] = pos(rng);
        st.velocity[i] = pos(rng);
      }
      std::vector<std::uint16_t> r(c.feedback_block().count);
      ASSERT_TRUE(c.encode_state(st, r));
      const DeviceState back = c.decode(r);
      EXPECT_EQ(back.statusword, st.statusword);
      EXPECT_EQ(back.echo, st.echo);
      EXPECT_EQ(back.error_code, 3);
      EXPECT_EQ(back.limit_flags, 0x21);
      for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_NEAR(back.position[i], st.position[i], 0.5 / axes[i].scale + 1e-12);
        EXPECT_NEAR(back.velocity[i], st.velocity[i], 0.5 / axes[i].velocity_scale + 1e-12);
      }
    }
  }
}

TEST(RegisterMap, one_based_and_4xxxx_addresses_give_the_same_wire_layout) {
  RegisterMap one;
  one.base = 1;
  one.controlword = 1, one.mode = 2, one.sequence = 3, one.watchdog = 4, one.axis_command = 5;
  one.statusword = 101, one.mode_display = 102, one.echo = 103, one.error_code = 104, one.axis_feedback = 105;
  RegisterMap four = one;
  four.base = 40001;
  for (std::uint32_t* a : {&four.controlword, &four.mode, &four.sequence, &four.watchdog, &four.axis_command,
                           &four.statusword, &four.mode_display, &four.echo, &four.error_code, &four.axis_feedback}) {
    *a += 40000;
  }
  const RegisterCodec ref(RegisterMap{}, defaults(2), WordOrder::high_first);
  for (const RegisterMap& m : {one, four}) {
    const RegisterCodec c(m, defaults(2), WordOrder::high_first);
    EXPECT_EQ(c.command_block().start, ref.command_block().start);
    EXPECT_EQ(c.command_block().count, ref.command_block().count);
    EXPECT_EQ(c.feedback_block().start, ref.feedback_block().start);
    EXPECT_EQ(c.feedback_block().count, ref.feedback_block().count);
  }
}

TEST(RegisterMap, reordered_command_registers_are_encoded_where_the_map_says) {
  RegisterMap m;
  m.axis_command = 10;  // axes first at 10.., then the four words at 18..21 (2 axes)
  m.controlword = 18, m.mode = 19, m.sequence = 20, m.watchdog = 21;
  const RegisterCodec c(m, defaults(2), WordOrder::high_first);
  EXPECT_EQ(c.command_block().start, 10);
  EXPECT_EQ(c.command_block().count, 12);
  Command cmd;
  cmd.controlword = 0x55;
  cmd.sequence = 9;
  cmd.position[1] = 0.0002;
  std::vector<std::uint16_t> r(12);
  ASSERT_TRUE(c.encode(cmd, r));
  EXPECT_EQ(r[8], 0x55);
  EXPECT_EQ(r[10], 9);
  EXPECT_EQ(MODBUS_GET_INT32_FROM_INT16(r.data(), 4), 2);
}

TEST(RegisterMap, a_gap_in_the_command_block_is_refused) {
  RegisterMap m;
  m.axis_command = 5;
  try {
    const RegisterCodec c(m, defaults(3), WordOrder::high_first);
    FAIL() << "accepted a gap";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("contiguous"));
    EXPECT_THAT(e.what(), HasSubstr("axis_command"));
  }
}

TEST(RegisterMap, overlapping_or_out_of_range_layouts_are_refused) {
  RegisterMap overlap;
  overlap.mode = 0;
  EXPECT_THROW(RegisterCodec(overlap, defaults(1), WordOrder::high_first), std::invalid_argument);
  RegisterMap below;
  below.base = 1;  // controlword 0 is below a 1-based map
  EXPECT_THROW(RegisterCodec(below, defaults(1), WordOrder::high_first), std::invalid_argument);
  RegisterMap clash;
  clash.statusword = 8;  // inside the command block of 3 axes (0..15)
  try {
    const RegisterCodec c(clash, defaults(3), WordOrder::high_first);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("overlaps"));
  }
  EXPECT_THROW(RegisterCodec(RegisterMap{}, defaults(0), WordOrder::high_first), std::invalid_argument);
  EXPECT_THROW(RegisterCodec(RegisterMap{}, defaults(kMaxAxes + 1), WordOrder::high_first), std::invalid_argument);
  const std::vector<AxisScaling> bad_sign{{1e4, 1e4, 0.0, 0.5}};
  EXPECT_THROW(RegisterCodec(RegisterMap{}, bad_sign, WordOrder::high_first), std::invalid_argument);
}

TEST(RegisterMap, a_feedback_block_wider_than_one_read_is_refused) {
  RegisterMap m;
  m.statusword = 300;  // 300 .. 116: far more than 125 registers
  try {
    const RegisterCodec c(m, defaults(3), WordOrder::high_first);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("125"));
  }
}

TEST(RtuBudget, character_time_counts_start_data_parity_and_stop_bits) {
  EXPECT_DOUBLE_EQ(rtu_char_time({115200, 'N', 8, 1}), 10.0 / 115200.0);
  EXPECT_DOUBLE_EQ(rtu_char_time({115200, 'E', 8, 1}), 11.0 / 115200.0);
  EXPECT_DOUBLE_EQ(rtu_char_time({9600, 'N', 8, 2}), 11.0 / 9600.0);
}

TEST(RtuBudget, silent_interval_is_fixed_above_19200_baud) {
  EXPECT_DOUBLE_EQ(rtu_silent_interval({115200, 'N', 8, 1}), 1.75e-3);
  EXPECT_DOUBLE_EQ(rtu_silent_interval({38400, 'E', 8, 1}), 1.75e-3);
  EXPECT_DOUBLE_EQ(rtu_silent_interval({19200, 'E', 8, 1}), 3.5 * 11.0 / 19200.0);
  EXPECT_DOUBLE_EQ(rtu_silent_interval({9600, 'N', 8, 1}), 3.5 * 10.0 / 9600.0);
}

TEST(RtuBudget, frame_sizes_follow_the_function_codes) {
  // FC16 of 16 registers: addr, fc, start(2), qty(2), count(1), 32 data, crc(2) = 41; reply 8.
  // FC03 of 17: request 8; reply addr, fc, count(1), 34 data, crc(2) = 39.
  const RtuCycleFrames two = rtu_cycle_frames(16, 17, false);
  EXPECT_EQ(two.request_bytes, 41u + 8u);
  EXPECT_EQ(two.response_bytes, 8u + 39u);
  EXPECT_EQ(two.transactions, 2u);
  // FC23: addr, fc, rstart(2), rqty(2), wstart(2), wqty(2), count(1), 32 data, crc(2) = 45; reply 39.
  const RtuCycleFrames one = rtu_cycle_frames(16, 17, true);
  EXPECT_EQ(one.request_bytes, 45u);
  EXPECT_EQ(one.response_bytes, 39u);
  EXPECT_EQ(one.transactions, 1u);
}

TEST(RtuBudget, cycle_time_adds_bytes_silences_and_turnaround) {
  const SerialFormat f{115200, 'N', 8, 1};
  // 96 bytes x 10 bits / 115200 + 4 frames x 1.75 ms + 2 x 0.5 ms turnaround.
  EXPECT_NEAR(rtu_cycle_time(f, rtu_cycle_frames(16, 17, false), 0.5e-3), 960.0 / 115200.0 + 7e-3 + 1e-3, 1e-15);
  EXPECT_NEAR(rtu_cycle_time(f, rtu_cycle_frames(16, 17, true), 0.0), 840.0 / 115200.0 + 3.5e-3, 1e-15);
}

}  // namespace
}  // namespace rotrax::modbus
