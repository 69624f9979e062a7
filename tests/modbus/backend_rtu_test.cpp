// The Modbus backend over RTU: libmodbus on one end of a pseudo-terminal, the simulated gimbal
// on the other (real RTU framing and CRCs, no hardware), and the configure-time rate check.
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include "gimbal_fixture.hpp"

namespace rotrax::modbus {
namespace {

using ::testing::HasSubstr;
using namespace rotrax::modbus::test;
using hal::Status;

constexpr double kPeriod = 0.02;  // [s] 50 Hz: within the 115200 baud budget of 3 axes (15.3 ms)

class BackendRtu : public ::testing::Test {
 protected:
  void SetUp() override {
    gimbal = std::make_unique<sim::ModbusGimbal>(rtu_gimbal());
    gimbal->start();
    cfg = config_for(*gimbal, true);
  }
  ModbusBackend& up() {
    backend = std::make_unique<ModbusBackend>(cfg);
    backend->configure(joints_setup(3, kPeriod));
    backend->activate();
    return *backend;
  }
  double counter(const std::string& name) const {
    for (const auto& [k, v] : backend->counters()) {
      if (k == name) return v;
    }
    return -1;
  }
  std::unique_ptr<sim::ModbusGimbal> gimbal;
  ModbusConfig cfg;
  std::unique_ptr<ModbusBackend> backend;
};

TEST_F(BackendRtu, targets_stream_over_the_pty_and_the_gimbal_follows) {
  ModbusBackend& b = up();
  const Setpoint sp = joints({-0.3, 0.25, 0.125});
  ASSERT_TRUE(cycle_until(b, sp, [&](Status r, Status w) {
    EXPECT_EQ(w, Status::ok);
    return r == Status::ok && std::abs(b.device_state().position[0] + 0.3) < 0.5e-4 &&
           std::abs(b.device_state().position[2] - 0.125) < 0.5e-4;
  }));
  EXPECT_NEAR(gimbal->snapshot().target[1], 0.25, 0.5e-4);
  EXPECT_EQ(counter("crc_errors"), 0.0);
}

TEST_F(BackendRtu, write_and_read_works_over_rtu) {
  cfg.write_and_read = true;
  ModbusBackend& b = up();
  hal::Feedback fb;
  ASSERT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.1, 0.0, 0.0})), Status::ok);
  ASSERT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::ok);
  EXPECT_EQ(b.device_state().echo, gimbal->snapshot().echo);
  EXPECT_NEAR(gimbal->snapshot().target[0], 0.1, 0.5e-4);
}

TEST_F(BackendRtu, a_corrupted_crc_is_a_counted_comm_error) {
  ModbusBackend& b = up();
  gimbal->inject(sim::GimbalFault::bad_crc);
  hal::Feedback fb;
  EXPECT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::comm_error);
  EXPECT_THAT(b.last_error(), HasSubstr("CRC"));
  EXPECT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.0, 0.0, 0.0})), Status::comm_error);
  EXPECT_EQ(counter("crc_errors"), 2.0);
  gimbal->inject(sim::GimbalFault::none);
  EXPECT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::ok);
}

TEST_F(BackendRtu, exceptions_are_named_over_rtu) {
  ModbusBackend& b = up();
  gimbal->inject(sim::GimbalFault::exception, MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE);
  EXPECT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.0, 0.0, 0.0})), Status::device_fault);
  EXPECT_THAT(b.last_error(), HasSubstr("0x03 (illegal data value)"));
}

TEST_F(BackendRtu, without_a_response_timeout_it_is_derived_from_the_cycle_budget) {
  cfg.response_timeout_s = 0.0;
  backend = std::make_unique<ModbusBackend>(cfg);
  backend->configure(joints_setup(3, kPeriod));
  EXPECT_DOUBLE_EQ(counter("response_timeout_us"), 0.8 * 20e3 / 2);  // write + read: two transactions
  cfg.write_and_read = true;
  backend = std::make_unique<ModbusBackend>(cfg);
  backend->configure(joints_setup(3, kPeriod));
  EXPECT_DOUBLE_EQ(counter("response_timeout_us"), 0.8 * 20e3);  // FC23: one transaction per cycle
}

TEST_F(BackendRtu, another_unit_id_gets_no_answer) {
  cfg.unit_id = 7;  // the gimbal is unit 1: it ignores the frames
  cfg.enable_timeout_s = 0.05;
  cfg.response_timeout_s = 0.02;
  backend = std::make_unique<ModbusBackend>(cfg);
  backend->configure(joints_setup(3, kPeriod));
  try {
    backend->activate();
    FAIL();
  } catch (const hal::BackendError& e) {
    EXPECT_THAT(e.what(), HasSubstr("timeout"));
    EXPECT_THAT(e.what(), HasSubstr(gimbal->pty_path()));
  }
}

TEST(RtuRateCheck, a_rate_the_link_cannot_carry_is_refused_with_the_numbers) {
  ModbusConfig c;
  c.transport = Transport::rtu;
  c.device = "/dev/ttyUSB0";  // configure() does not open it
  ModbusBackend b(c);
  // 3 axes at 115200 8N1, FC16 (41 + 8 bytes) + FC03 (8 + 39 bytes): 96 x 86.8 us + 4 x 1.75 ms
  // = 15.33 ms per cycle > 10 ms.
  try {
    b.configure(joints_setup(3, 0.01));
    FAIL() << "100 Hz accepted";
  } catch (const hal::BackendError& e) {
    EXPECT_THAT(e.what(), HasSubstr("100 Hz"));
    EXPECT_THAT(e.what(), HasSubstr("15.33 ms"));
    EXPECT_THAT(e.what(), HasSubstr("49 request + 47 response bytes"));
    EXPECT_THAT(e.what(), HasSubstr("65.22 Hz"));
  }
  EXPECT_NO_THROW(b.configure(joints_setup(3, 0.016)));  // 62.5 Hz fits
}

TEST(RtuRateCheck, write_and_read_and_baud_rate_move_the_limit) {
  ModbusConfig c;
  c.transport = Transport::rtu;
  c.device = "/dev/ttyUSB0";
  c.write_and_read = true;  // 84 bytes + 2 silences = 10.79 ms
  EXPECT_THROW(ModbusBackend(c).configure(joints_setup(3, 0.010)), hal::BackendError);
  EXPECT_NO_THROW(ModbusBackend(c).configure(joints_setup(3, 0.011)));
  c.serial.baud = 9600;  // 84 x 1.042 ms + 2 x 3.65 ms = 94.8 ms
  EXPECT_THROW(ModbusBackend(c).configure(joints_setup(3, 0.09)), hal::BackendError);
  EXPECT_NO_THROW(ModbusBackend(c).configure(joints_setup(3, 0.1)));
  EXPECT_NEAR(rtu_cycle_time(c, 3), 84.0 * 10.0 / 9600.0 + 2.0 * 3.5 * 10.0 / 9600.0, 1e-12);
}

}  // namespace
}  // namespace rotrax::modbus
