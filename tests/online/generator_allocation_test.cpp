// update() and at() allocate nothing: this binary counts every global operator new
// (tests/support/alloc_counter.hpp) while the generator replans and samples a random stream;
// nor do a followed stream's targets and the planning of its stops along the path
// (stream::TargetFollower::target and jerk_stop, which the loop calls).
#include <gtest/gtest.h>

#include "../support/alloc_counter.hpp"
#include "online_support.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/stream/target_follower.hpp"

namespace rotrax::test {
namespace {

TEST(OnlineGeneratorAllocation, update_and_at_allocate_nothing) {
  Random rng;
  std::vector<Case> cases;
  for (int i = 0; i < 2000; ++i) cases.push_back(random_case(rng));
  online::Generator g({2.0, 4.0, 40.0});
  double sum = 0.0;
  std::size_t updates = 0;
  const std::size_t before = allocations();
  for (const Case& c : cases) {
    const online::Result r = g.update(c.start, c.target);
    updates += r == online::Result::ok ? 1U : 0U;
    for (int k = 0; k <= 10; ++k) sum += g.at(g.duration() * k / 8.0).jerk.norm();
  }
  const std::size_t after = allocations();
  EXPECT_EQ(after, before);
  EXPECT_GT(updates, 0U);
  EXPECT_TRUE(std::isfinite(sum));
  // The counter counts: a vector's growth is seen.
  const std::size_t b2 = allocations();
  cases.reserve(cases.capacity() + 1);
  EXPECT_GT(allocations(), b2);
}

TEST(OnlineGeneratorAllocation, a_followed_streams_targets_and_stops_allocate_nothing) {
  stream::OnlineConfig config;
  config.max_angular_velocity = 3.0;
  config.max_angular_acceleration = 20.0;
  config.max_angular_jerk = 400.0;
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 0.1, 1.0).normalized();
  stream::TargetFollower f(config, SamplerOptions{1000.0, EulerConvention{}, std::nullopt}, from_rotvec(axis * 0.0));
  int stops = 0;
  double sum = 0.0;
  const std::size_t before = allocations();
  for (int k = 0; k < 200; ++k) {  // 50 Hz targets on a 1 rad/s sweep, a stop planned every 7 ms
    const double t = 0.02 * k;
    stream::TargetLine line;
    line.kind = stream::LineKind::orientation;
    line.q = from_rotvec(axis * t);
    line.omega = axis;
    (void)f.target(line, t, f.at(t, nullptr));
    for (double s = t; s < t + 0.02; s += 0.007) {
      ProfilePieces pc;
      if (f.jerk_stop(s, 1.0, 20.0 * (1 - 1e-12), 400.0 * (1 - 1e-12), 1.0, pc)) ++stops;
      sum += pc.count;
    }
  }
  const std::size_t after = allocations();
  EXPECT_EQ(after, before);
  EXPECT_GT(stops, 100);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace rotrax::test
