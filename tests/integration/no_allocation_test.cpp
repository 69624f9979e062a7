// Nothing allocates in the control loop: global operator new is replaced by a counting one, and
// the count is sampled at every write() from the first to the last cycle (motion, goal and stop
// phases, with the per-cycle log enabled).
#include <gtest/gtest.h>

#include <atomic>

#include "../control/test_sources.hpp"
#include "../support/alloc_counter.hpp"
#include "backend/sim_backend.hpp"
#include "rotrax/control/loop.hpp"
#include "rotrax/control/sampler.hpp"
#include "rotrax/control/sampler_source.hpp"
#include "rotrax/math/euler.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {
namespace {

struct Counted {
  std::size_t first = 0;
  std::size_t last = 0;
  std::size_t writes = 0;
};

Counted run_counting(LoopSetup setup, const std::vector<sim::Fault>& faults, int stop_at_write) {
  const test::RampSource source(2, 1.0, 0.0, 1.0);
  sim::SimConfig config;
  config.faults = faults;
  config.servo.noise_stddev = 1e-5;
  sim::SimBackend sim(config);
  test::WatchBackend watch(sim);
  ManualClock clock;
  LogRing ring(8192);
  std::atomic<int> requests{0};
  setup.log = &ring;
  setup.stop_requests = &requests;
  Counted c;
  watch.on_write = [&](std::size_t n, const Setpoint&) {
    const std::size_t now = test::allocations();
    if (n == 0) c.first = now;
    c.last = now;
    c.writes = n + 1;
    if (static_cast<int>(n) == stop_at_write) requests = 1;
  };
  ControlLoop loop(source, watch, clock, std::move(setup));
  const RunReport r = loop.run();
  EXPECT_NE(r.outcome, Outcome::refused) << r.message;
  return c;
}

TEST(NoAllocation, loop_cycles_do_not_allocate_through_motion_and_goal) {
  const Counted c = run_counting(test::joint_setup(2), {}, -1);
  EXPECT_GE(c.writes, 1000U);
  EXPECT_EQ(c.last - c.first, 0U);
}

TEST(NoAllocation, controlled_stop_does_not_allocate) {
  LoopSetup setup = test::joint_setup(2);
  setup.controller.stop_policy = StopPolicy::decelerate;
  const Counted c = run_counting(setup, {}, 400);
  EXPECT_GT(c.writes, 440U);
  EXPECT_EQ(c.last - c.first, 0U);
}

TEST(NoAllocation, faults_and_watchdog_do_not_allocate) {
  const Counted c = run_counting(
      test::joint_setup(2),
      {sim::Fault{.kind = sim::FaultKind::feedback_delayed, .at_cycle = 100, .cycles = 100, .delay_cycles = 5},
       sim::Fault{.kind = sim::FaultKind::feedback_frozen, .at_cycle = 300}},
      -1);
  EXPECT_GT(c.writes, 320U);
  EXPECT_EQ(c.last - c.first, 0U);
}

TEST(NoAllocation, planned_bezier_through_the_sampler_and_a_pan_tilt_mount_does_not_allocate) {
  // A planned pan-tilt sweep: the real Sampler (Bezier evaluation, Euler unwrap, joint mapping)
  // runs inside the cycle.
  PlanRequest request;
  const EulerConvention zyx{};
  for (const auto& [t, yaw, pitch] : {std::array<double, 3>{0.0, 0.0, 0.0}, {0.5, 0.6, -0.2}, {1.0, -0.4, 0.3}}) {
    request.waypoints.push_back(Waypoint{t, from_euler(Eigen::Vector3d(yaw, pitch, 0.0), zyx), ""});
  }
  const Trajectory trajectory = plan(request);
  Mount mount;
  mount.joints = {JointSpec{.name = "pan", .axis = Axis::Z}, JointSpec{.name = "tilt", .axis = Axis::Y}};
  const Sampler sampler(trajectory, SamplerOptions{1000.0, zyx, mount});
  const SamplerSource source(sampler);

  sim::SimBackend sim;
  test::WatchBackend watch(sim);
  ManualClock clock;
  LogRing ring(4096);
  LoopSetup setup = test::joint_setup(2);
  setup.axis_names = {"pan", "tilt"};
  setup.log = &ring;
  Counted c;
  watch.on_write = [&](std::size_t n, const Setpoint&) {
    const std::size_t now = test::allocations();
    if (n == 0) c.first = now;
    c.last = now;
    c.writes = n + 1;
  };
  ControlLoop loop(source, watch, clock, setup);
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::completed) << r.message;
  EXPECT_GE(c.writes, 1000U);
  EXPECT_EQ(c.last - c.first, 0U);
}

TEST(NoAllocation, the_counter_sees_allocations) {
  const std::size_t before = test::allocations();
  std::vector<int>* volatile p = new std::vector<int>(10);  // volatile: the allocations are not elided
  delete p;
  EXPECT_GE(test::allocations() - before, 2U);
}

}  // namespace
}  // namespace rotrax
