// Closed loop on the simulated backend, one test per injected fault: each asserts the outcome,
// the reason, the stop action, where the axes ended and that nothing is left enabled.
#include <gtest/gtest.h>

#include "../control/test_sources.hpp"
#include "backend/sim_backend.hpp"
#include "rotrax/control/loop.hpp"

namespace rotrax {
namespace {

using sim::Fault;
using sim::FaultKind;

// Two joints ramping 0 -> 1 rad at 1 rad/s on a 1 kHz manual clock.
struct SimRun {
  explicit SimRun(std::vector<Fault> faults, std::vector<double> initial = {}) {
    sim::SimConfig config;
    config.faults = std::move(faults);
    config.initial_position = std::move(initial);
    backend = std::make_unique<sim::SimBackend>(config);
  }
  RunReport go() {
    ControlLoop loop(source, *backend, clock, setup);
    return loop.run();
  }
  test::RampSource source{2, 1.0, 0.0, 1.0};
  std::unique_ptr<sim::SimBackend> backend;
  ManualClock clock;
  LoopSetup setup = test::joint_setup(2);
};

void expect_at_rest_where_commanded(const SimRun& run, const RunReport& r, double tol = 0.01) {
  EXPECT_FALSE(run.backend->enabled());
  EXPECT_TRUE(run.backend->stopped());
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(run.backend->axis(i).position(), r.final_command[i], tol) << "axis " << i;
    EXPECT_NEAR(run.backend->axis(i).velocity(), 0.0, 1e-6) << "axis " << i;
  }
}

TEST(SimFaults, no_fault_completes_at_the_plan_end) {
  SimRun run({});
  const RunReport r = run.go();
  EXPECT_EQ(r.outcome, Outcome::completed) << r.message;
  EXPECT_FALSE(run.backend->enabled());
  for (std::size_t i = 0; i < 2; ++i) EXPECT_NEAR(run.backend->axis(i).position(), 1.0, 0.01);
}

TEST(SimFaults, dropped_feedback_trips_the_watchdog_and_decelerates) {
  SimRun run({Fault{.kind = FaultKind::feedback_dropped, .at_cycle = 300}});
  const RunReport r = run.go();
  EXPECT_EQ(r.outcome, Outcome::aborted);
  EXPECT_EQ(r.reason, StopReason::watchdog);
  EXPECT_EQ(r.backend_status, hal::Status::no_data);
  EXPECT_EQ(r.action, StopAction::decelerated);
  // Detected watchdog_cycles (20) after the drop; the sim counts from the write index.
  EXPECT_NEAR(static_cast<double>(r.stop_cycle), 320.0, 1.0);
  // Stopped from ~0.32 rad at 1 rad/s with 20 rad/s^2: 0.025 rad further.
  EXPECT_NEAR(r.final_command[0], r.plan_time + 0.025, 2e-3);
  expect_at_rest_where_commanded(run, r);
}

TEST(SimFaults, frozen_feedback_trips_the_watchdog) {
  SimRun run({Fault{.kind = FaultKind::feedback_frozen, .at_cycle = 300}});
  const RunReport r = run.go();
  EXPECT_EQ(r.outcome, Outcome::aborted);
  EXPECT_EQ(r.reason, StopReason::watchdog);
  EXPECT_EQ(r.backend_status, hal::Status::ok);  // reads succeed, the data just never changes
  EXPECT_NEAR(static_cast<double>(r.stop_cycle), 320.0, 1.0);
  expect_at_rest_where_commanded(run, r);
}

TEST(SimFaults, short_feedback_delay_is_tolerated) {
  SimRun run({Fault{.kind = FaultKind::feedback_delayed, .at_cycle = 0, .delay_cycles = 3}});
  const RunReport r = run.go();
  EXPECT_EQ(r.outcome, Outcome::completed) << r.message;
  // Three cycles at 1 rad/s: the measured error while moving is about 3 mrad larger.
  EXPECT_GT(r.stats.tracking.max_abs[0], 0.003);
  EXPECT_LT(r.stats.tracking.max_abs[0], 0.1);
}

TEST(SimFaults, long_feedback_delay_exceeds_the_path_tolerance) {
  SimRun run({Fault{.kind = FaultKind::feedback_delayed, .at_cycle = 200, .delay_cycles = 150}});
  const RunReport r = run.go();
  EXPECT_EQ(r.outcome, Outcome::aborted);
  EXPECT_EQ(r.reason, StopReason::path_tolerance);
  EXPECT_GT(std::abs(r.value), 0.1);
  EXPECT_EQ(r.limit, 0.1);
  // From cycle 200 the feedback is 150 cycles old: 0.15 rad behind at 1 rad/s, at once.
  EXPECT_NEAR(static_cast<double>(r.stop_cycle), 201.0, 1.0);
  expect_at_rest_where_commanded(run, r);
}

TEST(SimFaults, stuck_joint_trips_the_path_tolerance_and_stays_where_it_stuck) {
  SimRun run({Fault{.kind = FaultKind::joint_stuck, .at_cycle = 300, .axis = 1}});
  const RunReport r = run.go();
  EXPECT_EQ(r.outcome, Outcome::aborted);
  EXPECT_EQ(r.reason, StopReason::path_tolerance);
  EXPECT_EQ(r.axis, 1);
  EXPECT_NEAR(static_cast<double>(r.stop_cycle), 400.0, 3.0);  // 0.1 rad at 1 rad/s after 0.3 s
  EXPECT_FALSE(run.backend->enabled());
  EXPECT_NEAR(run.backend->axis(1).position(), 0.3, 0.005);
  EXPECT_NEAR(run.backend->axis(0).position(), r.final_command[0], 0.01);
  EXPECT_NE(r.message.find("j1"), std::string::npos) << r.message;
}

TEST(SimFaults, slowed_joint_trips_the_path_tolerance) {
  SimRun run({Fault{.kind = FaultKind::joint_slowed, .at_cycle = 0, .axis = 0, .factor = 0.5}});
  const RunReport r = run.go();
  EXPECT_EQ(r.outcome, Outcome::aborted);
  EXPECT_EQ(r.reason, StopReason::path_tolerance);
  EXPECT_EQ(r.axis, 0);
  EXPECT_NEAR(static_cast<double>(r.stop_cycle), 200.0, 3.0);  // lag grows at 0.5 rad/s
  EXPECT_FALSE(run.backend->enabled());
}

TEST(SimFaults, slowed_joint_without_path_tolerance_misses_the_goal_time) {
  SimRun run({Fault{.kind = FaultKind::joint_slowed, .at_cycle = 0, .axis = 0, .factor = 0.5}});
  run.setup.controller.path_tolerance = per_axis(0.0);
  run.setup.controller.goal_time = 0.3;
  const RunReport r = run.go();
  EXPECT_EQ(r.outcome, Outcome::aborted);
  EXPECT_EQ(r.reason, StopReason::goal_tolerance);
  EXPECT_EQ(r.axis, 0);
  EXPECT_EQ(r.stop_cycle, 1300U);
  EXPECT_FALSE(run.backend->enabled());
  EXPECT_NEAR(run.backend->axis(0).position(), 0.5, 0.01);  // half the speed, then held at rest
}

TEST(SimFaults, write_failure_stops_at_once) {
  SimRun run({Fault{.kind = FaultKind::write_failure, .at_cycle = 400, .cycles = 1}});
  const RunReport r = run.go();
  EXPECT_EQ(r.outcome, Outcome::aborted);
  EXPECT_EQ(r.reason, StopReason::write_error);
  EXPECT_EQ(r.backend_status, hal::Status::comm_error);
  EXPECT_EQ(r.action, StopAction::immediate);
  EXPECT_EQ(r.stop_cycle, 400U);
  EXPECT_TRUE(run.backend->stopped());
  EXPECT_FALSE(run.backend->enabled());
  EXPECT_NEAR(run.backend->axis(0).position(), 0.4, 0.01);
}

TEST(SimFaults, disconnect_stops_at_once) {
  SimRun run({Fault{.kind = FaultKind::disconnect, .at_cycle = 400}});
  const RunReport r = run.go();
  EXPECT_EQ(r.outcome, Outcome::aborted);
  EXPECT_EQ(r.reason, StopReason::read_error);
  EXPECT_EQ(r.backend_status, hal::Status::disconnected);
  EXPECT_EQ(r.action, StopAction::immediate);
  EXPECT_FALSE(run.backend->enabled());
}

TEST(SimFaults, start_far_from_the_plan_is_refused_before_any_write) {
  SimRun run({}, {0.0, 0.2});
  const RunReport r = run.go();
  EXPECT_EQ(r.outcome, Outcome::refused);
  EXPECT_EQ(r.reason, StopReason::start_mismatch);
  EXPECT_EQ(r.axis, 1);
  EXPECT_DOUBLE_EQ(r.value, -0.2);
  EXPECT_EQ(run.backend->cycle(), 0U);  // nothing was written
  EXPECT_FALSE(run.backend->enabled());
  EXPECT_DOUBLE_EQ(run.backend->axis(1).position(), 0.2);
}

TEST(SimFaults, no_feedback_after_activation_is_refused) {
  SimRun run({Fault{.kind = FaultKind::feedback_dropped, .at_cycle = 0}});
  const RunReport r = run.go();
  EXPECT_EQ(r.outcome, Outcome::refused);
  EXPECT_EQ(r.reason, StopReason::no_initial_feedback);
  EXPECT_EQ(run.backend->cycle(), 0U);
  EXPECT_FALSE(run.backend->enabled());
}

}  // namespace
}  // namespace rotrax
