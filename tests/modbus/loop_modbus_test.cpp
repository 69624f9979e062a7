// The control loop driving the Modbus backend against the simulated gimbal, in real time over
// TCP loopback and RTU on a pseudo-terminal: a clean run completes; faults end the run with the
// reason and the gimbal is left disabled. The gimbal moves on the real clock, so the loop does
// too; the runs that must complete get timeouts and tolerances no stall of a shared machine
// reaches (these tests check correctness, not timing).
#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gimbal_fixture.hpp"
#include "rotrax/control/clock.hpp"
#include "rotrax/control/loop.hpp"

namespace rotrax::modbus {
namespace {

using namespace rotrax::modbus::test;
using ::testing::HasSubstr;

// Three joints: q_i(t) = a_i (1 - cos(pi t / T)) / 2, from rest to rest [rad].
class Swing final : public SetpointSource {
 public:
  explicit Swing(double duration) : duration_(duration) {}
  [[nodiscard]] double duration() const noexcept override { return duration_; }
  [[nodiscard]] Setpoint at(double t, const Setpoint*) const noexcept override {
    Setpoint sp;
    sp.t = t;
    sp.joint_count = 3;
    const double w = std::numbers::pi / duration_;
    for (std::size_t i = 0; i < 3; ++i) {
      sp.joint_pos[i] = kAmp[i] * 0.5 * (1.0 - std::cos(w * t));
      sp.joint_vel[i] = kAmp[i] * 0.5 * w * std::sin(w * t);
    }
    return sp;
  }
  static constexpr std::array<double, 3> kAmp{0.4, -0.2, 0.1};

 private:
  double duration_;
};

LoopSetup setup_at(double rate_hz) {
  LoopSetup s;
  s.stream = hal::CommandKind::joints;
  s.axis_names = {"pan", "tilt", "roll"};
  s.rate_hz = rate_hz;
  s.controller.path_tolerance = per_axis(0.2);
  s.controller.goal_tolerance = per_axis(2e-3);
  s.controller.goal_time = 2.0;
  return s;
}

// For the runs that must complete: no tracking limit while moving (a stall of the test process
// lets the gimbal run ahead of or behind the plan) and seconds to settle.
LoopSetup stall_proof(LoopSetup s) {
  s.controller.path_tolerance = per_axis(0.0);
  s.controller.goal_time = 30.0;
  return s;
}
// config_for() with a response timeout no stall reaches: a run here ends on the fault under test.
ModbusConfig loop_config(const sim::ModbusGimbal& g, bool rtu) {
  ModbusConfig c = config_for(g, rtu);
  c.response_timeout_s = 5.0;  // [s]
  return c;
}

double counter(const RunReport& r, const std::string& name) {
  for (const auto& [k, v] : r.counters) {
    if (k == name) return v;
  }
  return -1;
}

TEST(LoopOverModbus, a_tcp_run_completes_and_the_gimbal_ends_disabled_at_the_goal) {
  sim::ModbusGimbal g(tcp_gimbal());
  g.start();
  ModbusBackend backend(loop_config(g, false));
  const Swing plan(1.0);
  MonotonicClock clock;
  ControlLoop loop(plan, backend, clock, stall_proof(setup_at(100.0)));
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::completed) << r.message;
  const sim::GimbalSnapshot s = g.snapshot();
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(s.target[i], Swing::kAmp[i], 0.5e-4);
    EXPECT_NEAR(s.position[i], Swing::kAmp[i], 2e-3);
  }
  EXPECT_EQ(s.statusword, 0);  // deactivated
  EXPECT_GT(counter(r, "cycles_written"), 0.0);
  EXPECT_EQ(counter(r, "timeouts"), 0.0);
}

TEST(LoopOverModbus, an_rtu_run_with_fc23_completes) {
  sim::ModbusGimbal g(rtu_gimbal());
  g.start();
  ModbusConfig c = loop_config(g, true);
  c.write_and_read = true;
  ModbusBackend backend(c);
  const Swing plan(1.0);
  MonotonicClock clock;
  ControlLoop loop(plan, backend, clock, stall_proof(setup_at(50.0)));
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::completed) << r.message;
  EXPECT_NEAR(g.snapshot().target[0], Swing::kAmp[0], 0.5e-4);
  EXPECT_EQ(counter(r, "crc_errors"), 0.0);
}

TEST(LoopOverModbus, a_stalled_echo_aborts_the_run_and_the_gimbal_is_disabled) {
  sim::GimbalOptions o = tcp_gimbal();
  o.fault = sim::GimbalFault::frozen_echo;
  o.fault_after = 40;  // requests: activation plus some cycles
  sim::ModbusGimbal g(o);
  g.start();
  ModbusConfig c = loop_config(g, false);
  c.stall_cycles = 5;
  ModbusBackend backend(c);
  const Swing plan(1.0);
  MonotonicClock clock;
  ControlLoop loop(plan, backend, clock, setup_at(100.0));
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::aborted);
  EXPECT_EQ(r.reason, StopReason::read_error);
  EXPECT_EQ(r.backend_status, hal::Status::device_fault);
  EXPECT_THAT(backend.last_error(), HasSubstr("sequence"));
  EXPECT_EQ(g.snapshot().statusword, 0);
  EXPECT_EQ(counter(r, "stalls"), 1.0);
}

TEST(LoopOverModbus, a_dropped_link_stops_at_once_and_the_gimbal_is_held_then_disabled) {
  sim::GimbalOptions o = tcp_gimbal();
  o.fault = sim::GimbalFault::disconnect;
  o.fault_after = 40;
  sim::ModbusGimbal g(o);
  g.start();
  ModbusBackend backend(loop_config(g, false));
  const Swing plan(1.0);
  MonotonicClock clock;
  ControlLoop loop(plan, backend, clock, setup_at(100.0));
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::aborted);
  EXPECT_EQ(r.backend_status, hal::Status::disconnected);
  EXPECT_EQ(r.action, StopAction::immediate);
  const sim::GimbalSnapshot s = g.snapshot();
  EXPECT_EQ(s.connections, 2u);  // stop() reached the gimbal again to command the hold
  EXPECT_EQ(s.statusword, 0);    // and deactivate() disabled it
  EXPECT_EQ(counter(r, "reconnects"), 1.0);
}

TEST(LoopOverModbus, with_resume_on_a_dropped_link_is_ridden_through_to_completion) {
  sim::GimbalOptions o = tcp_gimbal();
  o.fault = sim::GimbalFault::disconnect;
  o.fault_after = 40;
  sim::ModbusGimbal g(o);
  g.start();
  ModbusConfig c = loop_config(g, false);
  c.resume_after_reconnect = true;
  ModbusBackend backend(c);
  const Swing plan(1.0);
  MonotonicClock clock;
  ControlLoop loop(plan, backend, clock, stall_proof(setup_at(100.0)));
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::completed) << r.message;
  EXPECT_EQ(g.snapshot().connections, 2u);
  EXPECT_EQ(counter(r, "reconnects"), 1.0);
}

TEST(LoopOverModbus, a_device_exception_aborts_with_the_write_error) {
  sim::GimbalOptions o = tcp_gimbal();
  o.fault = sim::GimbalFault::exception;
  o.fault_param = 0x0B;  // gateway target device failed to respond
  o.fault_after = 40;
  sim::ModbusGimbal g(o);
  g.start();
  ModbusBackend backend(loop_config(g, false));
  const Swing plan(1.0);
  MonotonicClock clock;
  ControlLoop loop(plan, backend, clock, setup_at(100.0));
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::aborted);
  EXPECT_EQ(r.backend_status, hal::Status::device_fault);
  EXPECT_THAT(backend.last_error(), HasSubstr("gateway target device failed to respond"));
}

}  // namespace
}  // namespace rotrax::modbus
