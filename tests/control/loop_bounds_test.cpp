// The loop's bounds (issue 15, classes 1, 2 and 4): a controlled stop never commands an axis past
// its limits, at any stop deceleration, and no setpoint beyond them is ever written; a cycle count that a double cannot give as an integer is
// refused before anything starts (GCC's UBSan does not check float-to-integer overflow, so the
// conversions are tested here).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "backend/sim_backend.hpp"
#include "rotrax/control/loop.hpp"
#include "test_sources.hpp"

namespace rotrax {
namespace {

using test::joint_setup;
using test::RampSource;
using test::WatchBackend;

struct StopRun {
  RunReport report;
  double max_command = -1e300, min_command = 1e300;  // over every setpoint written
};

// One axis ramping at `velocity` from 0; a stop request at write 500; the stop runs with `decel`.
StopRun stop_near_limit(double velocity, double decel, double lo, double hi) {
  const RampSource source(1, 2.0, 0.0, velocity);
  sim::SimBackend sim;
  WatchBackend watch(sim);
  ManualClock clock;
  std::atomic<int> requests{0};
  StopRun out;
  watch.on_write = [&](std::size_t n, const Setpoint& sp) {
    if (n == 500) requests = 1;
    out.max_command = std::max(out.max_command, sp.joint_pos[0]);
    out.min_command = std::min(out.min_command, sp.joint_pos[0]);
  };
  LoopSetup setup = joint_setup(1);
  setup.stop_requests = &requests;
  setup.controller.stop_policy = StopPolicy::decelerate;
  setup.controller.stop_deceleration = decel;
  setup.stop_min[0] = lo;
  setup.stop_max[0] = hi;
  ControlLoop loop(source, watch, clock, setup);
  out.report = loop.run();
  EXPECT_FALSE(sim.enabled());
  return out;
}

TEST(LoopBounds, a_slow_stop_toward_a_limit_brakes_harder_and_rests_on_the_limit) {
  // 1 rad/s at 0.1 rad/s^2 would ramp 5 rad on from 0.501: the limit is 0.6.
  for (const double decel : {0.1, 1.0, 5.0}) {
    const StopRun r = stop_near_limit(1.0, decel, -1.0, 0.6);
    EXPECT_EQ(r.report.action, StopAction::decelerated) << decel;
    EXPECT_LE(r.max_command, 0.6) << decel;
    EXPECT_LE(r.report.final_command[0], 0.6) << decel;
    EXPECT_GT(r.report.final_command[0], 0.59) << decel;  // it used the room it had
    EXPECT_EQ(r.report.stop_limited_axis, 0) << decel;
    EXPECT_NE(r.report.message.find("braked harder"), std::string::npos) << r.report.message;
  }
}

TEST(LoopBounds, the_same_holds_moving_toward_the_lower_limit) {
  const StopRun r = stop_near_limit(-1.0, 0.1, -0.55, 1.0);
  EXPECT_GE(r.min_command, -0.55);
  EXPECT_LT(r.report.final_command[0], -0.54);
  EXPECT_EQ(r.report.stop_limited_axis, 0);
}

TEST(LoopBounds, a_stop_with_room_to_spare_ramps_at_the_configured_deceleration) {
  // v^2 / (2 a) = 0.05 rad from 0.501: well inside the 0.6 limit, nothing is limited.
  const StopRun r = stop_near_limit(1.0, 10.0, -1.0, 0.6);
  EXPECT_NEAR(r.report.final_command[0], 0.551, 1e-3);
  EXPECT_EQ(r.report.stop_limited_axis, -1);
}

TEST(LoopBounds, a_stop_already_on_the_limit_holds_there) {
  const StopRun r = stop_near_limit(1.0, 0.1, -1.0, 0.501);
  EXPECT_LE(r.max_command, 0.501 + 1e-12);
  EXPECT_NEAR(r.report.final_command[0], 0.501, 1e-9);
}

// A path that leads out of an axis's limits (as a followed target's path can): the setpoint
// beyond the limit is never written, the run stops on the limit (axis_limit) with a stop per axis
// that stays within it, also when the loop would otherwise stop along the path.
TEST(LoopBounds, a_setpoint_beyond_an_axis_limit_is_never_written_and_the_loop_stops) {
  for (const bool along_path : {false, true}) {
    // From 5e-10 rad at 1 rad/s: tick 300 lies 5e-10 beyond the limit 0.3 (rounding: clamped onto
    // it), tick 301 a milliradian beyond (refused).
    const RampSource source(1, 2.0, 5e-10, 1.0);
    sim::SimBackend sim;
    WatchBackend watch(sim);
    ManualClock clock;
    double max_command = -1e300;
    watch.on_write = [&](std::size_t, const Setpoint& sp) { max_command = std::max(max_command, sp.joint_pos[0]); };
    LoopSetup setup = joint_setup(1);
    setup.controller.stop_policy = StopPolicy::decelerate;
    setup.controller.stop_deceleration = 2.0;
    setup.stop_along_path = along_path;
    setup.path_limits = PathLimits{0.0, 2.0, 0.0};
    setup.stop_min[0] = -1.0;
    setup.stop_max[0] = 0.3;
    ControlLoop loop(source, watch, clock, setup);
    const RunReport r = loop.run();
    EXPECT_EQ(r.reason, StopReason::axis_limit) << r.message;
    EXPECT_EQ(r.outcome, Outcome::aborted);
    EXPECT_EQ(r.axis, 0);
    EXPECT_NEAR(r.value, 0.301, 1e-9);
    EXPECT_EQ(r.limit, 0.3);
    EXPECT_LE(max_command, 0.3) << "along_path " << along_path;
    EXPECT_EQ(r.final_command[0], 0.3);
    EXPECT_EQ(r.action, StopAction::decelerated);
    EXPECT_NE(r.message.find("beyond its limit"), std::string::npos) << r.message;
    EXPECT_FALSE(sim.enabled());
  }
}

TEST(LoopBounds, a_non_finite_setpoint_is_never_written) {
  class NanSource final : public SetpointSource {
   public:
    [[nodiscard]] double duration() const noexcept override { return 1.0; }
    [[nodiscard]] Setpoint at(double t, const Setpoint*) const noexcept override {
      Setpoint sp;
      sp.t = t;
      sp.joint_count = 1;
      sp.joint_pos[0] = t < 0.1 ? 0.0 : std::numeric_limits<double>::quiet_NaN();
      return sp;
    }
  };
  const NanSource source;
  sim::SimBackend sim;
  WatchBackend watch(sim);
  ManualClock clock;
  bool wrote_nan = false;
  watch.on_write = [&](std::size_t, const Setpoint& sp) { wrote_nan = wrote_nan || std::isnan(sp.joint_pos[0]); };
  LoopSetup setup = joint_setup(1);
  setup.stop_min[0] = -1.0;
  setup.stop_max[0] = 1.0;
  ControlLoop loop(source, watch, clock, setup);
  const RunReport r = loop.run();
  EXPECT_EQ(r.reason, StopReason::axis_limit);
  EXPECT_FALSE(wrote_nan);
}

LoopSetup one_axis() { return joint_setup(1); }

TEST(LoopBounds, a_cycle_count_beyond_an_integer_is_refused_not_cast) {
  const RampSource source(1, 5.0, 0.0, 0.1);
  sim::SimBackend sim;
  ManualClock clock;
  // 5 s x 1 kHz / 1e-17 = 5e20 cycles: more than a uint64, and than any deadline in ns.
  for (const double speed : {1e-17, 1e-300, 1e-9}) {
    LoopSetup s = one_axis();
    s.speed = speed;
    EXPECT_THROW(ControlLoop(source, sim, clock, s), std::invalid_argument) << speed;
  }
  LoopSetup goal = one_axis();
  goal.controller.goal_time = 1e300;
  EXPECT_THROW(ControlLoop(source, sim, clock, goal), std::invalid_argument);
  LoopSetup hold = one_axis();
  hold.controller.stop_hold_time = 1e300;
  EXPECT_THROW(ControlLoop(source, sim, clock, hold), std::invalid_argument);
  LoopSetup limits = one_axis();
  limits.stop_min[0] = 1.0;
  limits.stop_max[0] = -1.0;
  EXPECT_THROW(ControlLoop(source, sim, clock, limits), std::invalid_argument);
  // The documented slowest speed is accepted.
  LoopSetup slow = one_axis();
  slow.speed = 1e-3;
  EXPECT_NO_THROW(ControlLoop(source, sim, clock, slow));
}

}  // namespace
}  // namespace rotrax
