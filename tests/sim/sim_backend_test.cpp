// The simulated backend on its own: lifecycle, fault windows by cycle, and catching up on the
// loop's clock after an overrun.
#include "backend/sim_backend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rotrax/control/clock.hpp"

namespace rotrax::sim {
namespace {

// A caller whose time does not move: every write() is exactly one period.
constexpr hal::CycleTime kStill{0, 1'000'000};
hal::CycleTime at_clock(ManualClock& clock) { return {clock.now_ns(), 1'000'000}; }

hal::BackendSetup joints(std::size_t n) {
  hal::BackendSetup s;
  s.stream = hal::CommandKind::joints;
  for (std::size_t i = 0; i < n; ++i) s.axis_names.push_back(i == 0 ? "a" : "b");
  s.period_s = 1e-3;
  return s;
}

Setpoint at(double position, double velocity) {
  Setpoint sp;
  sp.joint_count = 1;
  sp.joint_pos[0] = position;
  sp.joint_vel[0] = velocity;
  return sp;
}

TEST(SimBackend, cyclic_calls_outside_activation_are_not_active) {
  SimBackend sim;
  sim.configure(joints(1));
  hal::Feedback fb;
  EXPECT_EQ(sim.read(kStill, fb), hal::Status::not_active);
  EXPECT_EQ(sim.write(kStill, at(0, 0)), hal::Status::not_active);
  sim.activate();
  EXPECT_EQ(sim.read(kStill, fb), hal::Status::ok);
  EXPECT_TRUE(fb.fresh);
  EXPECT_EQ(sim.read(kStill, fb), hal::Status::ok);
  EXPECT_FALSE(fb.fresh);  // no step since the last read
  sim.stop();
  sim.stop();  // idempotent
  EXPECT_EQ(sim.write(kStill, at(0, 0)), hal::Status::not_active);
  sim.deactivate();
  EXPECT_FALSE(sim.enabled());
  EXPECT_EQ(sim.read(kStill, fb), hal::Status::not_active);
}

TEST(SimBackend, refuses_bad_initial_positions_and_faults) {
  SimBackend sim(SimConfig{.initial_position = {0.0, 0.0}});
  hal::BackendSetup s = joints(1);
  EXPECT_THROW(sim.configure(s), hal::BackendError);  // 2 initial positions for 1 axis
  EXPECT_THROW(SimBackend(SimConfig{.faults = {Fault{.kind = FaultKind::joint_slowed, .factor = 0.0}}}),
               std::invalid_argument);
}

TEST(SimBackend, fault_windows_open_and_close_by_cycle) {
  SimBackend sim(SimConfig{
      .faults = {Fault{.kind = FaultKind::feedback_dropped, .at_cycle = 3, .cycles = 2},
                 Fault{.kind = FaultKind::write_failure, .at_cycle = 6, .cycles = 1, .status = hal::Status::timeout}}});
  sim.configure(joints(1));
  sim.activate();
  hal::Feedback fb;
  std::vector<hal::Status> reads, writes;
  for (int c = 0; c < 8; ++c) {
    reads.push_back(sim.read(kStill, fb));
    writes.push_back(sim.write(kStill, at(0.001 * c, 1.0)));
  }
  using S = hal::Status;
  EXPECT_EQ(reads, (std::vector<S>{S::ok, S::ok, S::ok, S::no_data, S::no_data, S::ok, S::ok, S::ok}));
  EXPECT_EQ(writes, (std::vector<S>{S::ok, S::ok, S::ok, S::ok, S::ok, S::ok, S::timeout, S::ok}));
}

TEST(SimBackend, delayed_feedback_is_the_measurement_of_n_cycles_ago) {
  SimBackend sim(SimConfig{.servo = {.lag_s = 0.0},
                           .faults = {Fault{.kind = FaultKind::feedback_delayed, .at_cycle = 10, .delay_cycles = 4}}});
  sim.configure(joints(1));
  sim.activate();
  hal::Feedback fb;
  std::vector<double> measured;
  for (int c = 0; c < 20; ++c) {
    (void)sim.read(kStill, fb);
    measured.push_back(fb.position[0]);
    (void)sim.write(kStill, at(0.001 * (c + 1), 1.0));  // an exact ramp: position (c + 1) ms after write c
  }
  EXPECT_NEAR(measured[9], 0.009, 1e-12);
  EXPECT_NEAR(measured[15], 0.011, 1e-12);  // cycle 15 shows cycle 11's measurement
}

TEST(SimBackend, with_the_loop_clock_axes_catch_up_on_missed_periods) {
  ManualClock clock;
  SimBackend sim(SimConfig{.servo = {.bandwidth_hz = 25.0, .lag_s = 0.0}});
  sim.configure(joints(1));
  sim.activate();
  // Without lag or limits a step to 0.1 rad closes by x = exp(-2 pi 25 Hz * 1 ms) per period.
  const double x = std::exp(-2.0 * std::numbers::pi * 25.0 * 1e-3);
  (void)sim.write(at_clock(clock), at(0.1, 0.0));  // simulated up to 1 ms
  EXPECT_NEAR(sim.axis(0).position(), 0.1 * (1.0 - x), 1e-12);
  clock.advance(6'000'000);  // the next write comes at 6 ms: 1 -> 6 ms caught up, then to 7 ms
  (void)sim.write(at_clock(clock), at(0.1, 0.0));
  EXPECT_NEAR(sim.axis(0).position(), 0.1 * (1.0 - std::pow(x, 7)), 1e-12);
  clock.advance(1'000'000);  // on time at 7 ms: one step, to 8 ms
  (void)sim.write(at_clock(clock), at(0.1, 0.0));
  EXPECT_NEAR(sim.axis(0).position(), 0.1 * (1.0 - std::pow(x, 8)), 1e-12);
}

}  // namespace
}  // namespace rotrax::sim
