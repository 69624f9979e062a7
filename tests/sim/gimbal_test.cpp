// The simulated Modbus gimbal on its own, through a plain libmodbus client: its state machine,
// the read-only feedback block, the sim-only fault registers and its refusal of all interfaces.
#include <stdexcept>

#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include "../modbus/gimbal_fixture.hpp"

namespace rotrax::sim {
namespace {

using modbus::test::tcp_gimbal;

class Gimbal : public ::testing::Test {
 protected:
  void SetUp() override {
    g = std::make_unique<ModbusGimbal>(tcp_gimbal());
    g->start();
    ctx = modbus_new_tcp("127.0.0.1", g->port());
    ASSERT_EQ(modbus_connect(ctx), 0);
    modbus_set_response_timeout(ctx, 2, 0);
  }
  void TearDown() override {
    modbus_close(ctx);
    modbus_free(ctx);
  }
  // controlword, mode, sequence, watchdog [ms]; targets 0.
  int command(std::uint16_t cw, std::uint16_t mode, std::uint16_t seq) {
    std::uint16_t r[16] = {cw, mode, seq, 2000};
    return modbus_write_registers(ctx, 0, 16, r);
  }
  std::uint16_t reg(int address) {
    std::uint16_t v = 0;
    EXPECT_EQ(modbus_read_registers(ctx, address, 1, &v), 1);
    return v;
  }
  std::unique_ptr<ModbusGimbal> g;
  modbus_t* ctx = nullptr;
};

TEST_F(Gimbal, enable_hold_disable_follow_the_controlword) {
  EXPECT_EQ(reg(100), 0);
  ASSERT_EQ(command(modbus::kControlEnable, modbus::kModePosition, 1), 16);
  EXPECT_EQ(reg(100), modbus::kStatusEnabled | modbus::kStatusFollowing);
  EXPECT_EQ(reg(101), modbus::kModePosition);
  EXPECT_EQ(reg(102), 1);
  ASSERT_EQ(command(modbus::kControlHold, modbus::kModePosition, 2), 16);
  EXPECT_EQ(reg(100), modbus::kStatusEnabled | modbus::kStatusHolding);
  ASSERT_EQ(command(modbus::kControlDisable, modbus::kModePosition, 3), 16);
  EXPECT_EQ(reg(100), 0);
  EXPECT_EQ(reg(102), 3);
}

TEST_F(Gimbal, an_unknown_mode_is_a_fault_until_reset) {
  ASSERT_EQ(command(modbus::kControlEnable, 7, 1), 16);
  EXPECT_EQ(reg(100) & modbus::kStatusFault, modbus::kStatusFault);
  EXPECT_EQ(reg(103), modbus::kErrorBadMode);
  ASSERT_EQ(command(modbus::kControlEnable, modbus::kModePosition, 2), 16);
  EXPECT_EQ(reg(100) & modbus::kStatusFault, modbus::kStatusFault);  // latched
  ASSERT_EQ(command(modbus::kControlFaultReset, modbus::kModePosition, 3), 16);
  EXPECT_EQ(reg(100), 0);
  EXPECT_EQ(reg(103), modbus::kErrorNone);
}

TEST_F(Gimbal, the_feedback_block_refuses_writes) {
  EXPECT_EQ(modbus_write_register(ctx, 104, 1), -1);
  EXPECT_EQ(errno, EMBXILADD);
  std::uint16_t w[2] = {1, 2};
  std::uint16_t r[2] = {};
  EXPECT_EQ(modbus_write_and_read_registers(ctx, 99, 2, w, 100, 2, r), -1);  // 99..100 touches it
  EXPECT_EQ(errno, EMBXILADD);
}

TEST_F(Gimbal, fault_registers_inject_and_clear_a_fault) {
  std::uint16_t f[2] = {static_cast<std::uint16_t>(GimbalFault::exception), MODBUS_EXCEPTION_GATEWAY_PATH};
  ASSERT_EQ(modbus_write_registers(ctx, kFaultRegister, 2, f), 2);
  std::uint16_t v = 0;
  EXPECT_EQ(modbus_read_registers(ctx, 100, 1, &v), -1);
  EXPECT_EQ(errno, EMBXGPATH);
  EXPECT_EQ(g->snapshot().fault, GimbalFault::exception);
  ASSERT_EQ(modbus_write_register(ctx, kFaultRegister, 0), 1);  // served despite the fault
  EXPECT_EQ(modbus_read_registers(ctx, 100, 1, &v), 1);
}

TEST_F(Gimbal, fault_names_parse_in_both_spellings) {
  GimbalFault f = GimbalFault::none;
  EXPECT_TRUE(parse_fault("frozen-echo", f));
  EXPECT_EQ(f, GimbalFault::frozen_echo);
  EXPECT_TRUE(parse_fault("wrong_word_order", f));
  EXPECT_EQ(f, GimbalFault::wrong_word_order);
  EXPECT_FALSE(parse_fault("melt", f));
}

TEST(GimbalListen, all_interfaces_only_when_asked) {
  GimbalOptions o = tcp_gimbal();
  o.host = "0.0.0.0";
  EXPECT_THROW(ModbusGimbal{o}, std::runtime_error);
  o.host = "localhost";
  EXPECT_THROW(ModbusGimbal{o}, std::runtime_error);
}

}  // namespace
}  // namespace rotrax::sim
