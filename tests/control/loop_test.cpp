// The fixed-rate loop on a manual clock against the simulated backend: timeline, look-ahead,
// overrun policy, stop requests, statistics. No real time passes.
#include "rotrax/control/loop.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "backend/sim_backend.hpp"
#include "test_sources.hpp"

namespace rotrax {
namespace {

using test::joint_setup;
using test::RampSource;
using test::WatchBackend;

constexpr std::int64_t kPeriodNs = 1'000'000;  // 1 kHz

TEST(ControlLoop, clean_run_completes_settles_and_leaves_nothing_enabled) {
  const RampSource source(2, 1.0, 0.0, 0.5);
  sim::SimBackend sim;
  ManualClock clock;
  ControlLoop loop(source, sim, clock, joint_setup(2));
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::completed) << r.message;
  EXPECT_EQ(r.reason, StopReason::none);
  EXPECT_FALSE(sim.enabled());
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(sim.axis(i).position(), source.end_position(), 0.01);
    EXPECT_DOUBLE_EQ(r.final_command[i], source.end_position());
  }
  // 1000 motion cycles, then the goal phase until settled.
  EXPECT_GE(r.stats.cycles, 1000U);
  EXPECT_LT(r.stats.cycles, 1000U + 1000U);
  EXPECT_EQ(r.stats.overruns, 0U);
  EXPECT_EQ(r.stats.wake_latency.count(), r.stats.cycles);
  // Cycle 0 sees the same measurement as the activation read (no write yet): not fresh.
  EXPECT_EQ(r.stats.stale_feedback, 1U);
  EXPECT_EQ(r.stats.tracking.samples + r.stats.stale_feedback, r.stats.cycles);
  EXPECT_GT(r.stats.tracking.max_abs[0], 0.0);
  EXPECT_LE(r.stats.tracking.rms(0), r.stats.tracking.max_abs[0]);
}

TEST(ControlLoop, writes_the_next_ticks_setpoint_each_cycle) {
  const RampSource source(1, 0.1, 0.0, 1.0);
  sim::SimBackend sim;
  WatchBackend watch(sim);
  ManualClock clock;
  ControlLoop loop(source, watch, clock, joint_setup(1));
  ASSERT_EQ(loop.run().outcome, Outcome::completed);
  ASSERT_GE(watch.times.size(), 100U);
  // Cycle c writes tick c + 1: 1 ms, 2 ms, ... 100 ms, then the end is held.
  for (std::size_t c = 0; c < 100; ++c) EXPECT_DOUBLE_EQ(watch.times[c], static_cast<double>(c + 1) / 1000.0);
  for (std::size_t c = 100; c < watch.times.size(); ++c) EXPECT_DOUBLE_EQ(watch.times[c], 0.1);
}

TEST(ControlLoop, overrun_skips_to_the_current_tick_without_streaming_stale_setpoints) {
  const RampSource source(1, 0.5, 0.0, 0.2);
  sim::SimBackend sim;
  WatchBackend watch(sim);
  ManualClock clock;
  // Write 100 (cycle 100) takes 3.5 periods: the deadlines of cycles 101, 102 and 103 pass
  // meanwhile and are skipped; the loop sleeps until cycle 104's deadline, which writes tick 105.
  watch.on_write = [&](std::size_t n, const Setpoint&) {
    if (n == 100) clock.advance(3 * kPeriodNs + kPeriodNs / 2);
  };
  ControlLoop loop(source, watch, clock, joint_setup(1));
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::completed) << r.message;
  EXPECT_EQ(r.stats.overruns, 1U);
  EXPECT_EQ(r.stats.skipped_ticks, 3U);
  ASSERT_GT(watch.times.size(), 102U);
  EXPECT_DOUBLE_EQ(watch.times[100], 0.101);
  EXPECT_DOUBLE_EQ(watch.times[101], 0.105);
  for (std::size_t i = 1; i < watch.times.size(); ++i) EXPECT_GE(watch.times[i], watch.times[i - 1]);
}

TEST(ControlLoop, an_overrun_across_the_plan_end_completes_only_after_the_end_was_commanded) {
  // 0 -> 1 rad in 0.5 s (end tick 500). Write 400 (tick 401, 0.802 rad) takes 150 periods: the
  // loop resumes at cycle 551, past the end, with 0.802 rad still the command in force, and the
  // axis settled near it. A loose goal tolerance would accept that; the end must be written first.
  const RampSource source(1, 0.5, 0.0, 2.0);
  sim::SimBackend sim;
  WatchBackend watch(sim);
  ManualClock clock;
  watch.on_write = [&](std::size_t n, const Setpoint&) {
    if (n == 400) clock.advance(150 * kPeriodNs);
  };
  LoopSetup setup = joint_setup(1);
  setup.controller.path_tolerance = per_axis(0.0);
  setup.controller.goal_tolerance = per_axis(0.05);
  ControlLoop loop(source, watch, clock, setup);
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::completed) << r.message;
  EXPECT_EQ(r.stats.overruns, 1U);
  ASSERT_FALSE(watch.times.empty());
  EXPECT_DOUBLE_EQ(watch.times.back(), 0.5);  // the last command written is the plan's end
  EXPECT_DOUBLE_EQ(r.final_command[0], source.end_position());
  EXPECT_NEAR(r.final_position[0], source.end_position(), 0.05);
}

TEST(ControlLoop, wake_latency_and_compute_time_are_recorded_per_cycle) {
  const RampSource source(1, 0.2, 0.0, 0.1);
  sim::SimBackend sim;
  ManualClock clock;
  clock.set_wake_latency(12'300);
  ControlLoop loop(source, sim, clock, joint_setup(1));
  const RunReport r = loop.run();
  ASSERT_EQ(r.outcome, Outcome::completed);
  EXPECT_EQ(r.stats.wake_latency.max_ns(), 12'300);
  EXPECT_EQ(r.stats.wake_latency.percentile_ns(0.5), 12'300);
  EXPECT_EQ(r.stats.compute.max_ns(), 0);  // the manual clock does not move inside a cycle
}

TEST(ControlLoop, first_stop_request_decelerates_within_the_limit_then_stops) {
  const RampSource source(1, 2.0, 0.0, 1.0);
  sim::SimBackend sim;
  WatchBackend watch(sim);
  ManualClock clock;
  std::atomic<int> requests{0};
  watch.on_write = [&](std::size_t n, const Setpoint&) {
    if (n == 500) requests = 1;
  };
  LoopSetup setup = joint_setup(1);
  setup.stop_requests = &requests;
  setup.controller.stop_policy = StopPolicy::decelerate;
  setup.controller.stop_deceleration = 10.0;
  ControlLoop loop(source, watch, clock, setup);
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::interrupted);
  EXPECT_EQ(r.reason, StopReason::signal);
  EXPECT_EQ(r.action, StopAction::decelerated);
  EXPECT_FALSE(sim.enabled());
  // Commanded at 1 rad/s from the last written position: v^2 / (2 a) = 0.05 rad further.
  const double stop_from = 0.501;  // the command written at cycle 500 (tick 501)
  EXPECT_NEAR(r.final_command[0], stop_from + 0.05, 1e-3);
  EXPECT_NEAR(sim.axis(0).position(), r.final_command[0], 0.01);
}

// The overrun policy holds in a controlled stop too: write 510 (the stop's tenth) takes 3.5
// periods, so the deadlines of three stop cycles pass; the stop counts one overrun and three
// skipped ticks, resumes on the grid, and still writes each of its commands (the ramp continues
// from the last one written: the same end point).
TEST(ControlLoop, an_overrun_during_a_stop_is_counted_and_skips_to_the_next_deadline) {
  const RampSource source(1, 2.0, 0.0, 1.0);
  sim::SimBackend sim;
  WatchBackend watch(sim);
  ManualClock clock;
  std::atomic<int> requests{0};
  watch.on_write = [&](std::size_t n, const Setpoint&) {
    if (n == 500) requests = 1;
    if (n == 510) clock.advance(3 * kPeriodNs + kPeriodNs / 2);
  };
  LoopSetup setup = joint_setup(1);
  setup.stop_requests = &requests;
  setup.controller.stop_policy = StopPolicy::decelerate;
  setup.controller.stop_deceleration = 10.0;
  ControlLoop loop(source, watch, clock, setup);
  const RunReport r = loop.run();
  EXPECT_EQ(r.action, StopAction::decelerated);
  EXPECT_EQ(r.stats.overruns, 1U);
  EXPECT_EQ(r.stats.skipped_ticks, 3U);
  EXPECT_NEAR(r.final_command[0], 0.501 + 0.05, 1e-3);
  // Every period of the run is a cycle or a skipped tick.
  EXPECT_DOUBLE_EQ(r.run_time, static_cast<double>(r.stats.cycles + r.stats.skipped_ticks) / 1000.0);
}

TEST(ControlLoop, second_stop_request_during_the_stop_ends_it_at_once) {
  const RampSource source(1, 2.0, 0.0, 1.0);
  sim::SimBackend sim;
  WatchBackend watch(sim);
  ManualClock clock;
  std::atomic<int> requests{0};
  watch.on_write = [&](std::size_t n, const Setpoint&) {
    if (n == 500) requests = 1;
    if (n == 505) requests = 2;
  };
  LoopSetup setup = joint_setup(1);
  setup.stop_requests = &requests;
  setup.controller.stop_deceleration = 1.0;  // a long ramp: 1 s
  ControlLoop loop(source, watch, clock, setup);
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::interrupted);
  EXPECT_EQ(r.reason, StopReason::signal);
  EXPECT_EQ(r.action, StopAction::immediate);
  EXPECT_LE(watch.writes(), 507U);
  EXPECT_TRUE(sim.stopped());
  EXPECT_FALSE(sim.enabled());
}

TEST(ControlLoop, hold_policy_streams_the_last_command_with_zero_velocity) {
  const RampSource source(1, 2.0, 0.0, 1.0);
  sim::SimBackend sim;
  WatchBackend watch(sim);
  ManualClock clock;
  std::atomic<int> requests{0};
  double last_velocity = -1.0;
  double last_position = -1.0;
  watch.on_write = [&](std::size_t n, const Setpoint& sp) {
    if (n == 300) requests = 1;
    last_velocity = sp.joint_vel[0];
    last_position = sp.joint_pos[0];
  };
  LoopSetup setup = joint_setup(1);
  setup.stop_requests = &requests;
  setup.controller.stop_policy = StopPolicy::hold;
  ControlLoop loop(source, watch, clock, setup);
  const RunReport r = loop.run();
  EXPECT_EQ(r.action, StopAction::held);
  EXPECT_EQ(last_velocity, 0.0);
  EXPECT_DOUBLE_EQ(last_position, 0.301);
  EXPECT_DOUBLE_EQ(r.final_command[0], 0.301);
}

TEST(ControlLoop, log_ring_receives_one_record_per_cycle) {
  const RampSource source(2, 0.3, 0.0, 0.3);
  sim::SimBackend sim;
  ManualClock clock;
  LogRing ring(4096);
  LoopSetup setup = joint_setup(2);
  setup.log = &ring;
  ControlLoop loop(source, sim, clock, setup);
  const RunReport r = loop.run();
  ASSERT_EQ(r.outcome, Outcome::completed);
  LogRecord rec;
  std::uint64_t n = 0;
  while (ring.pop(rec)) {
    EXPECT_EQ(rec.axes, 2);
    EXPECT_DOUBLE_EQ(rec.error[1], rec.command[1] - rec.position[1]);
    ++n;
  }
  EXPECT_EQ(n, r.stats.cycles);
  EXPECT_EQ(r.stats.log_dropped, 0U);
}

TEST(ControlLoop, speed_factor_scales_plan_time) {
  const RampSource source(1, 0.2, 0.0, 1.0);
  sim::SimBackend sim;
  WatchBackend watch(sim);
  ManualClock clock;
  LoopSetup setup = joint_setup(1);
  setup.speed = 0.5;
  ControlLoop loop(source, watch, clock, setup);
  ASSERT_EQ(loop.run().outcome, Outcome::completed);
  EXPECT_DOUBLE_EQ(watch.times[0], 0.0005);
  EXPECT_DOUBLE_EQ(watch.times[399], 0.2);
  EXPECT_LT(watch.times[398], 0.2);
}

TEST(ControlLoop, refuses_a_backend_that_cannot_stream_the_kind) {
  // A backend that streams joints only, asked for an Euler stream.
  class JointsOnly final : public WatchBackend {
   public:
    using WatchBackend::WatchBackend;
    [[nodiscard]] bool accepts(hal::CommandKind k) const noexcept override { return k == hal::CommandKind::joints; }
  };
  const RampSource source(3, 0.2, 0.0, 1.0);
  sim::SimBackend sim;
  JointsOnly joints_only(sim);
  ManualClock clock;
  LoopSetup setup = joint_setup(3);
  setup.stream = hal::CommandKind::euler;
  EXPECT_THROW(ControlLoop(source, joints_only, clock, setup), hal::BackendError);
}

TEST(ControlLoop, euler_stream_tracks_the_three_angles) {
  const RampSource source(3, 0.5, 0.0, 0.4);
  sim::SimBackend sim;
  ManualClock clock;
  LoopSetup setup = joint_setup(3);
  setup.stream = hal::CommandKind::euler;
  setup.axis_names = {"e1", "e2", "e3"};
  ControlLoop loop(source, sim, clock, setup);
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::completed) << r.message;
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(sim.axis(i).position(), 0.2, 0.01);
}

// A plan that ends moving (as `ends: lecture` does): its last setpoint carries velocity 1 rad/s.
class EndsMovingSource final : public SetpointSource {
 public:
  [[nodiscard]] double duration() const noexcept override { return 0.2; }
  [[nodiscard]] Setpoint at(double t, const Setpoint* /*previous*/) const noexcept override {
    Setpoint sp;
    sp.t = std::min(t, 0.2);
    sp.joint_count = 1;
    sp.joint_pos[0] = sp.t;  // 1 rad/s up to the end point 0.2 rad, velocity still 1 rad/s there
    sp.joint_vel[0] = 1.0;
    return sp;
  }
};

// Timeline at 1 kHz: cycle n writes tick n+1; tick 200 is the end point (0.2 rad, still 1 rad/s).
// The stop request raised at write 199 (the one carrying tick 200) is seen at cycle 200, the
// first of the goal phase, before any settle check: the stop must hold 0.2 rad, where ramping
// the end velocity down at 10 rad/s^2 would command 0.2 + v^2/(2a) = 0.25 rad.
TEST(ControlLoop, a_stop_after_the_plans_end_holds_the_end_point_instead_of_driving_past_it) {
  const EndsMovingSource source;
  sim::SimBackend sim;
  WatchBackend watch(sim);
  ManualClock clock;
  std::atomic<int> requests{0};
  double max_command = 0.0;
  watch.on_write = [&](std::size_t n, const Setpoint& sp) {
    if (n == 199) requests = 1;
    max_command = std::max(max_command, sp.joint_pos[0]);
  };
  LoopSetup setup = joint_setup(1);
  setup.stop_requests = &requests;
  setup.controller.stop_policy = StopPolicy::decelerate;
  setup.controller.stop_deceleration = 10.0;
  ControlLoop loop(source, watch, clock, setup);
  const RunReport r = loop.run();
  EXPECT_EQ(r.reason, StopReason::signal);
  EXPECT_EQ(r.action, StopAction::held);
  EXPECT_DOUBLE_EQ(r.final_command[0], 0.2);
  EXPECT_DOUBLE_EQ(max_command, 0.2);
}

}  // namespace
}  // namespace rotrax
