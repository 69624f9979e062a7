// Sampling allocates nothing: this binary replaces the global operator new and counts calls
// while every tick of a Bezier and a slerp trajectory is sampled with Euler angles and joints.

#include <gtest/gtest.h>

#include "../plan/reference_data.hpp"
#include "../support/alloc_counter.hpp"
#include "rotrax/control/sampler.hpp"

namespace rotrax {
namespace {

TEST(SamplerAllocation, sampling_every_tick_allocates_nothing) {
  const auto q = test::reference_waypoints(2);
  std::vector<double> t(q.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = 0.5 * static_cast<double>(i);
  Mount m;
  m.joints.push_back({"pan", Axis::Z, -1e3, 1e3, 0.0, 1.0, 0.0});
  m.joints.push_back({"tilt", Axis::Y, -1e3, 1e3, 0.0, -1.0, 0.1});
  for (Method method : {Method::bezier, Method::slerp, Method::c2}) {
    const Trajectory tr(method, q, t, method == Method::c2 ? Ends::rest : Ends::lecture);
    const Sampler s(tr, SamplerOptions{1000.0, EulerConvention{}, m});
    Setpoint prev = s.tick(0, nullptr);
    double sum = 0.0;
    const std::size_t before = test::allocations();
    for (std::size_t k = 1; k < s.tick_count(); ++k) {
      const Setpoint sp = s.tick(k, &prev);
      sum += sp.joint_pos[0] + sp.euler[0] + sp.alpha[0] + sp.jerk[0];
      prev = sp;
    }
    for (double x = -0.1; x < tr.duration() + 0.1; x += 0.0137) sum += s.at(x, nullptr).q.w() + tr.orientation(x).w();
    const std::size_t after = test::allocations();
    EXPECT_EQ(after - before, 0u);
    EXPECT_TRUE(std::isfinite(sum));
  }
  // The counter works: a vector allocates.
  const std::size_t before = test::allocations();
  std::vector<int> v(10);
  EXPECT_GT(test::allocations(), before);
  EXPECT_EQ(v.size(), 10u);
}

}  // namespace
}  // namespace rotrax
