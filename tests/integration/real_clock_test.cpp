// The loop on the real monotonic clock at 1 kHz for 2 s: statistics are produced. No timing is
// asserted (shared, noisy machines); only that every cycle was measured.
#include <gtest/gtest.h>

#include "../control/test_sources.hpp"
#include "backend/sim_backend.hpp"
#include "rotrax/control/loop.hpp"

namespace rotrax {
namespace {

TEST(RealClock, one_kilohertz_for_two_seconds_produces_statistics) {
  const test::RampSource source(2, 2.0, 0.0, 0.25);
  sim::SimBackend sim;
  MonotonicClock clock;
  LoopSetup setup = test::joint_setup(2);
  setup.controller.realtime.enabled = true;  // may be refused here: a notice, the run goes on
  ControlLoop loop(source, sim, clock, setup);
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::completed) << r.message;
  EXPECT_GE(r.stats.cycles, 2000U - r.stats.skipped_ticks);
  EXPECT_EQ(r.stats.wake_latency.count(), r.stats.cycles);
  EXPECT_GT(r.stats.compute.count(), 0U);
  EXPECT_LE(r.stats.wake_latency.percentile_ns(0.5), r.stats.wake_latency.percentile_ns(0.99));
  EXPECT_LE(r.stats.wake_latency.percentile_ns(0.99), r.stats.wake_latency.max_ns());
  EXPECT_EQ(r.realtime.fifo + r.realtime.notices.size() > 0, true);
  EXPECT_FALSE(sim.enabled());
}

}  // namespace
}  // namespace rotrax
