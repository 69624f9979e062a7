// The Modbus backend against the simulated gimbal over TCP loopback: the normal path, each
// transaction flavour, and each fault the gimbal can inject.
#include <cmath>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include "gimbal_fixture.hpp"

namespace rotrax::modbus {
namespace {

using ::testing::HasSubstr;
using namespace rotrax::modbus::test;
using hal::Status;

class BackendTcp : public ::testing::Test {
 protected:
  void start(sim::GimbalOptions o = tcp_gimbal()) {
    gimbal = std::make_unique<sim::ModbusGimbal>(o);
    gimbal->start();
    cfg = config_for(*gimbal, o.rtu);
  }
  ModbusBackend& up(std::size_t axes = 3) {
    backend = std::make_unique<ModbusBackend>(cfg);
    backend->configure(joints_setup(axes));
    backend->activate();
    return *backend;
  }
  std::unique_ptr<sim::ModbusGimbal> gimbal;
  ModbusConfig cfg;
  std::unique_ptr<ModbusBackend> backend;
};

TEST_F(BackendTcp, activation_enables_the_gimbal_holding_its_measured_position) {
  start();
  up();
  const sim::GimbalSnapshot s = gimbal->snapshot();
  EXPECT_EQ(s.statusword & (kStatusEnabled | kStatusFollowing), kStatusEnabled | kStatusFollowing);
  for (double t : s.target) EXPECT_EQ(t, 0.0);
  EXPECT_GT(s.watchdog_ms, 0);
}

TEST_F(BackendTcp, streamed_joint_targets_arrive_scaled_and_the_gimbal_follows) {
  start();
  ModbusBackend& b = up();
  const Setpoint sp = joints({0.1234, -0.2, 0.05});
  hal::Feedback fb;
  ASSERT_TRUE(cycle_until(b, sp, [&](Status r, Status w) {
    EXPECT_EQ(r, Status::ok);
    EXPECT_EQ(w, Status::ok);
    return b.read(rotrax::test::monotonic_now(), fb) == Status::ok && std::abs(fb.position[0] - 0.1234) < 2e-4 &&
           std::abs(fb.position[1] + 0.2) < 2e-4 && std::abs(fb.position[2] - 0.05) < 2e-4;
  }));
  const sim::GimbalSnapshot s = gimbal->snapshot();
  // 1e-4 rad per count: the gimbal holds the targets to the count.
  EXPECT_NEAR(s.target[0], 0.1234, 0.5e-4);
  EXPECT_NEAR(s.target[1], -0.2, 0.5e-4);
  EXPECT_NEAR(s.target[2], 0.05, 0.5e-4);
  EXPECT_TRUE(fb.fresh);
  EXPECT_EQ(fb.axis_count, 3);
  EXPECT_EQ(b.device_state().echo, s.echo);
}

TEST_F(BackendTcp, write_and_read_returns_the_echo_of_the_same_transaction) {
  start();
  cfg.write_and_read = true;
  ModbusBackend& b = up();
  hal::Feedback fb;
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.01 * i, 0.0, 0.0})), Status::ok);
    ASSERT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::ok);
    EXPECT_EQ(b.device_state().echo, gimbal->snapshot().echo);
  }
  double reads = -1;
  for (const auto& [k, v] : b.counters()) {
    if (k == "feedback_reads") reads = v;
  }
  EXPECT_LT(reads, 5.0);  // the five reads came with the writes (only activation read alone)
}

TEST_F(BackendTcp, input_registers_carry_the_same_feedback) {
  start();
  cfg.feedback = FeedbackFunction::input;
  ModbusBackend& b = up();
  hal::Feedback fb;
  ASSERT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.3, 0.0, 0.0})), Status::ok);
  EXPECT_TRUE(cycle_until(b, joints({0.3, 0.0, 0.0}), [&](Status r, Status) {
    return r == Status::ok && std::abs(b.device_state().position[0] - 0.3) < 2e-4;
  }));
}

TEST_F(BackendTcp, low_word_first_on_both_ends_streams_correctly) {
  sim::GimbalOptions o = tcp_gimbal();
  o.word_order = WordOrder::low_first;
  start(o);
  cfg.word_order = WordOrder::low_first;
  ModbusBackend& b = up();
  ASSERT_EQ(b.write(rotrax::test::monotonic_now(), joints({-0.75, 0.5, 0.0})), Status::ok);
  EXPECT_NEAR(gimbal->snapshot().target[0], -0.75, 0.5e-4);
  EXPECT_NEAR(gimbal->snapshot().target[1], 0.5, 0.5e-4);
}

TEST_F(BackendTcp, wrong_word_order_garbles_the_feedback) {
  start();
  ModbusBackend& b = up();
  const Setpoint sp = joints({0.5, 0.0, 0.0});
  ASSERT_TRUE(cycle_until(b, sp, [&](Status r, Status) {
    return r == Status::ok && std::abs(b.device_state().position[0] - 0.5) < 0.5e-4;  // settled to the count
  }));
  gimbal->inject(sim::GimbalFault::wrong_word_order);
  hal::Feedback fb;
  ASSERT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::ok);
  // 5000 counts = 0x0000'1388 read with the words swapped: 0x1388'0000 counts.
  EXPECT_NEAR(fb.position[0], static_cast<double>(0x13880000) * 1e-4, 1e-3);
}

TEST_F(BackendTcp, each_device_exception_is_reported_by_name) {
  start();
  ModbusBackend& b = up();
  const struct {
    unsigned code;
    const char* name;
  } cases[] = {{MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS, "illegal data address"},
               {MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE, "illegal data value"},
               {MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE, "server device failure"},
               {MODBUS_EXCEPTION_GATEWAY_PATH, "gateway path unavailable"},
               {MODBUS_EXCEPTION_GATEWAY_TARGET, "gateway target device failed to respond"}};
  for (const auto& c : cases) {
    gimbal->inject(sim::GimbalFault::exception, static_cast<std::uint16_t>(c.code));
    EXPECT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.0, 0.0, 0.0})), Status::device_fault);
    EXPECT_THAT(b.last_error(), HasSubstr(c.name));
    EXPECT_THAT(b.last_error(), HasSubstr("FC16"));
    hal::Feedback fb;
    EXPECT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::device_fault);
    EXPECT_EQ(fb.fault_code, kFaultExceptionBase + c.code);
  }
  gimbal->inject(sim::GimbalFault::none);
  hal::Feedback fb;
  EXPECT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::ok);
}

TEST_F(BackendTcp, no_reply_is_a_timeout_and_repeated_timeouts_a_lost_link) {
  start();
  cfg.response_timeout_s = 0.01;
  cfg.timeouts_before_disconnect = 3;
  ModbusBackend& b = up();
  gimbal->inject(sim::GimbalFault::no_reply);
  hal::Feedback fb;
  EXPECT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::timeout);
  EXPECT_THAT(b.last_error(), HasSubstr("timeout"));
  EXPECT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.0, 0.0, 0.0})), Status::timeout);
  EXPECT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::disconnected);
}

TEST_F(BackendTcp, a_slow_reply_times_out_and_the_link_recovers_after) {
  start();
  cfg.response_timeout_s = 0.01;
  ModbusBackend& b = up();
  gimbal->inject(sim::GimbalFault::slow_reply, 40);
  hal::Feedback fb;
  // The first read may hand over feedback that activation's last exchange already brought (an
  // FC23 reply: no request then); whether it did depends on how many cycles the enable took.
  // The first read that asks the gimbal must time out.
  Status first = b.read(rotrax::test::monotonic_now(), fb);
  if (first == Status::ok) first = b.read(rotrax::test::monotonic_now(), fb);
  EXPECT_EQ(first, Status::timeout);
  gimbal->inject(sim::GimbalFault::none);
  std::this_thread::sleep_for(std::chrono::milliseconds(60));  // let the late reply arrive, to be flushed
  EXPECT_TRUE(cycle_until(
      b, joints({0.0, 0.0, 0.0}), [](Status r, Status w) { return r == Status::ok && w == Status::ok; }, 500));
}

TEST_F(BackendTcp, a_dropped_connection_reconnects_with_backoff_and_then_only_holds) {
  start();
  ModbusBackend& b = up();
  ASSERT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.2, 0.0, 0.0})), Status::ok);
  gimbal->inject(sim::GimbalFault::disconnect);
  hal::Feedback fb;
  Status first = Status::ok;
  for (int i = 0; i < 3000 && first == Status::ok; ++i) {  // until the server has dropped us
    first = b.read(rotrax::test::monotonic_now(), fb);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(first, Status::disconnected);
  // Cycles go on: the backend reconnects on its own once the backoff has passed, commands a hold,
  // and keeps reporting the lost motion link (resume_after_reconnect is off by default).
  ASSERT_TRUE(cycle_until(b, joints({0.9, 0.0, 0.0}), [&](Status r, Status) { return r == Status::ok; }));
  EXPECT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.9, 0.0, 0.0})), Status::disconnected);
  EXPECT_THAT(b.last_error(), HasSubstr("resume_after_reconnect"));
  const sim::GimbalSnapshot s = gimbal->snapshot();
  EXPECT_EQ(s.connections, 2u);
  EXPECT_EQ(s.controlword, kControlHold);
  EXPECT_LT(std::abs(s.target[0] - 0.9), 1.0);  // sanity: the snapshot is of this gimbal
  EXPECT_NE(s.target[0], 0.9);                  // never streamed after the loss
  double reconnects = 0;
  for (const auto& [k, v] : b.counters()) {
    if (k == "reconnects") reconnects = v;
  }
  EXPECT_EQ(reconnects, 1.0);
}

TEST_F(BackendTcp, with_resume_on_an_outage_is_ridden_through_and_streaming_resumes) {
  start();
  cfg.resume_after_reconnect = true;
  ModbusBackend& b = up();
  gimbal->inject(sim::GimbalFault::disconnect);
  hal::Feedback fb;
  bool saw_no_data = false;
  ASSERT_TRUE(cycle_until(b, joints({0.4, 0.0, 0.0}), [&](Status r, Status w) {
    EXPECT_NE(r, Status::disconnected);
    EXPECT_EQ(w, Status::ok);
    saw_no_data = saw_no_data || r == Status::no_data;
    return saw_no_data && r == Status::ok && std::abs(b.device_state().position[0] - 0.4) < 2e-4;
  }));
  const sim::GimbalSnapshot s = gimbal->snapshot();
  EXPECT_EQ(s.connections, 2u);
  EXPECT_EQ(s.statusword & kStatusFollowing, kStatusFollowing);
  EXPECT_NEAR(s.target[0], 0.4, 0.5e-4);
}

TEST_F(BackendTcp, a_frozen_sequence_echo_is_a_stall) {
  start();
  cfg.stall_cycles = 5;
  ModbusBackend& b = up();
  gimbal->inject(sim::GimbalFault::frozen_echo);
  Status r = Status::ok;
  int cycles = 0;
  hal::Feedback fb;
  while (r == Status::ok && cycles < 50) {
    ASSERT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.0, 0.0, 0.0})), Status::ok);
    r = b.read(rotrax::test::monotonic_now(), fb);
    ++cycles;
  }
  EXPECT_EQ(r, Status::device_fault);
  EXPECT_EQ(fb.fault_code, kFaultStalledEcho);
  EXPECT_GE(cycles, 5);
  EXPECT_THAT(b.last_error(), HasSubstr("sequence"));
}

TEST_F(BackendTcp, feedback_frozen_while_off_target_is_reported) {
  start();
  cfg.frozen_time_s = 0.02;
  ModbusBackend& b = up();
  gimbal->inject(sim::GimbalFault::frozen_feedback);
  Status r = Status::ok;
  int cycles = 0;
  hal::Feedback fb;
  while (r == Status::ok && cycles < 2000) {  // the limit only bounds a broken run
    ASSERT_EQ(b.write(rotrax::test::monotonic_now(), joints({1.0, 0.0, 0.0})), Status::ok);
    r = b.read(rotrax::test::monotonic_now(), fb);
    ++cycles;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(r, Status::device_fault);
  EXPECT_EQ(fb.fault_code, kFaultFrozenFeedback);
  EXPECT_THAT(b.last_error(), HasSubstr("feedback"));
}

TEST_F(BackendTcp, a_loop_faster_than_the_device_updates_is_not_frozen) {
  start();
  ModbusBackend& b = up();  // default frozen_time_s; the gimbal's model steps every 1 ms
  hal::Feedback fb;
  for (int i = 0; i < 500; ++i) {  // back to back: many reads see the same positions
    ASSERT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.5, 0.0, 0.0})), Status::ok);
    ASSERT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::ok) << b.last_error();
  }
}

TEST_F(BackendTcp, a_held_still_gimbal_on_target_is_not_frozen) {
  start();
  cfg.frozen_time_s = 1e-9;  // any spell at all would count
  ModbusBackend& b = up();
  hal::Feedback fb;
  for (int i = 0; i < 20; ++i) {
    ASSERT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.0, 0.0, 0.0})), Status::ok);
    ASSERT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::ok);
  }
}

TEST_F(BackendTcp, the_gimbal_watchdog_trips_without_commands_and_is_named) {
  start();
  cfg.watchdog_ms = 20;
  ModbusBackend& b = up();
  hal::Feedback fb;
  Status r = Status::ok;
  for (int i = 0; i < 3000 && r == Status::ok; ++i) {  // reads only: no command feeds the watchdog
    r = b.read(rotrax::test::monotonic_now(), fb);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(r, Status::device_fault);
  EXPECT_EQ(fb.fault_code, kErrorWatchdog);
  EXPECT_THAT(b.last_error(), HasSubstr("watchdog"));
  EXPECT_NE(gimbal->snapshot().statusword & kStatusWatchdog, 0);
}

TEST_F(BackendTcp, targets_beyond_the_limits_are_clamped_and_flagged) {
  sim::GimbalOptions o = tcp_gimbal();
  o.limits = {{-1.0, 1.0}, {-0.5, 0.5}, {-1.0, 1.0}};
  start(o);
  ModbusBackend& b = up();
  ASSERT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.0, 0.7, -2.0})), Status::ok);
  hal::Feedback fb;
  ASSERT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::ok);
  const sim::GimbalSnapshot s = gimbal->snapshot();
  EXPECT_EQ(s.target[1], 0.5);
  EXPECT_EQ(s.target[2], -1.0);
  EXPECT_EQ(b.device_state().limit_flags, (1u << 3) | (1u << 4));  // axis 1 upper, axis 2 lower
  EXPECT_NE(b.device_state().statusword & kStatusLimit, 0);
}

TEST_F(BackendTcp, stop_holds_and_deactivate_disables) {
  start();
  ModbusBackend& b = up();
  ASSERT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.3, 0.0, 0.0})), Status::ok);
  b.stop();
  EXPECT_EQ(gimbal->snapshot().statusword & kStatusHolding, kStatusHolding);
  EXPECT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.6, 0.0, 0.0})),
            Status::ok);  // keeps the hold (and the watchdog) alive
  EXPECT_EQ(gimbal->snapshot().controlword, kControlHold);
  b.deactivate();
  EXPECT_EQ(gimbal->snapshot().statusword, 0);
  hal::Feedback fb;
  EXPECT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::not_active);
  b.deactivate();  // idempotent
}

TEST_F(BackendTcp, euler_streaming_sends_the_three_angles) {
  start();
  backend = std::make_unique<ModbusBackend>(cfg);
  hal::BackendSetup s = joints_setup(3);
  s.stream = hal::CommandKind::euler;
  backend->configure(s);
  backend->activate();
  Setpoint sp;
  sp.euler = Eigen::Vector3d(0.25, -0.125, 0.5);
  ASSERT_EQ(backend->write(rotrax::test::monotonic_now(), sp), Status::ok);
  const sim::GimbalSnapshot g = gimbal->snapshot();
  EXPECT_NEAR(g.target[0], 0.25, 0.5e-4);
  EXPECT_NEAR(g.target[1], -0.125, 0.5e-4);
  EXPECT_NEAR(g.target[2], 0.5, 0.5e-4);
}

TEST_F(BackendTcp, a_refused_connection_fails_activation_naming_the_address) {
  start();
  const std::uint16_t port = gimbal->port();
  gimbal.reset();  // nobody listens there now
  ModbusBackend b(cfg);
  b.configure(joints_setup());
  try {
    b.activate();
    FAIL();
  } catch (const hal::BackendError& e) {
    const std::string where = std::string("127.0.0.1:").append(std::to_string(port));
    EXPECT_THAT(e.what(), HasSubstr(where));
    EXPECT_THAT(e.what(), HasSubstr("refused"));
  }
}

TEST(BackendConfigure, bad_setups_are_refused_with_reasons) {
  ModbusConfig c;
  c.host = "gimbal.local";
  EXPECT_THROW(ModbusBackend(c).configure(joints_setup()), hal::BackendError);
  ModbusConfig two;
  two.axes.resize(2);
  try {
    ModbusBackend(two).configure(joints_setup(3));
    FAIL();
  } catch (const hal::BackendError& e) {
    EXPECT_THAT(e.what(), HasSubstr("2 axes configured"));
  }
  ModbusConfig gap;
  gap.map.axis_command = 7;
  try {
    ModbusBackend(gap).configure(joints_setup(3));
    FAIL();
  } catch (const hal::BackendError& e) {
    EXPECT_THAT(e.what(), HasSubstr("contiguous"));
  }
  ModbusConfig unit;
  unit.unit_id = 0;
  EXPECT_THROW(ModbusBackend(unit).configure(joints_setup(3)), hal::BackendError);
}

TEST(BackendConfigure, response_timeout_comes_from_the_cycle_budget) {
  ModbusBackend two(ModbusConfig{});
  two.configure(joints_setup(3, 0.01));
  EXPECT_DOUBLE_EQ(two.response_timeout_s(), 0.8 * 0.01 / 2);  // FC16 + FC03 per cycle
  ModbusConfig fc23;
  fc23.write_and_read = true;
  ModbusBackend one(fc23);
  one.configure(joints_setup(3, 0.01));
  EXPECT_DOUBLE_EQ(one.response_timeout_s(), 0.8 * 0.01);
}

}  // namespace
}  // namespace rotrax::modbus
