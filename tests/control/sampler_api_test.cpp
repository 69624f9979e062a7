// The planning API is safe to hold: a sampler owns its trajectory (built from a temporary plan it
// keeps the plan alive), a cursor cannot be built from a temporary sampler, the cursor threads
// `previous` exactly as a caller would by hand, and the named conventions are the parsed ones.
#include <memory>
#include <numbers>
#include <type_traits>

#include <gtest/gtest.h>

#include "rotrax/planning.hpp"

namespace rotrax {
namespace {

// Compile-time checks: these would dangle, so they must not compile.
static_assert(!std::is_constructible_v<SampleCursor, Sampler&&>, "a cursor must not hold a temporary sampler");
static_assert(std::is_constructible_v<SampleCursor, const Sampler&>);
// A sampler from a temporary trajectory takes it over (no reference to the temporary).
static_assert(std::is_constructible_v<Sampler, Trajectory&&, SamplerOptions>);

PlanRequest sweep() {
  PlanRequest r;
  r.waypoints = {{0.0, from_euler({0.0, 0.0, 0.0}, EulerConvention::ZYX), ""},
                 {1.0, from_euler({3.0, 0.3, 0.0}, EulerConvention::ZYX), ""},
                 {2.0, from_euler({-3.0, -0.2, 0.1}, EulerConvention::ZYX), ""}};
  return r;
}

TEST(SamplerApi, a_sampler_built_from_a_temporary_plan_keeps_it_alive) {
  const Sampler s(plan(sweep()), {.rate_hz = 100.0});
  const Trajectory reference = plan(sweep());
  ASSERT_EQ(s.tick_count(), 201U);
  EXPECT_DOUBLE_EQ(s.trajectory().duration(), reference.duration());
  for (std::size_t k = 0; k < s.tick_count(); k += 17) {
    EXPECT_TRUE(s.tick(k, nullptr).q.isApprox(reference.at(s.tick_time(k)).q, 1e-15)) << k;
  }
  const Sampler copy = s;  // shares the trajectory
  EXPECT_EQ(&copy.trajectory(), &s.trajectory());
  EXPECT_THROW(Sampler(std::shared_ptr<const Trajectory>{}, SamplerOptions{}), std::invalid_argument);
}

TEST(SamplerApi, the_cursor_threads_previous_like_a_caller_by_hand) {
  const Sampler s(plan(sweep()), {.rate_hz = 250.0});
  SampleCursor cursor(s);
  EXPECT_EQ(cursor.previous(), nullptr);
  Setpoint by_hand;
  std::size_t n = 0;
  while (!cursor.done()) {
    const std::size_t k = cursor.index();
    const Setpoint expected = s.tick(k, k == 0 ? nullptr : &by_hand);
    const Setpoint got = cursor.next();
    // Unwrapped across the +-pi yaw crossing exactly as with the hand-threaded previous.
    EXPECT_EQ(got.euler, expected.euler) << k;
    EXPECT_EQ(got.q.coeffs(), expected.q.coeffs()) << k;
    by_hand = expected;
    ++n;
  }
  EXPECT_EQ(n, s.tick_count());
  EXPECT_GT(by_hand.euler[0], std::numbers::pi);  // the yaw went on past pi (unwrapped) instead of jumping to -3
  cursor.reset();
  EXPECT_EQ(cursor.index(), 0U);
  EXPECT_EQ(cursor.previous(), nullptr);
}

TEST(SamplerApi, named_conventions_are_the_parsed_ones) {
  EXPECT_EQ(EulerConvention::ZYX, *EulerConvention::parse("ZYX"));
  EXPECT_EQ(EulerConvention::xyz, *EulerConvention::parse("xyz"));
  EXPECT_EQ(EulerConvention::ZXZ, *EulerConvention::parse("intrinsic ZXZ"));
  EXPECT_EQ(EulerConvention::zyz, *EulerConvention::parse("static zyz"));
  EXPECT_EQ(EulerConvention::ZYX, EulerConvention{});  // the default
  EXPECT_TRUE(EulerConvention::XYX.proper());
  EXPECT_TRUE(EulerConvention::yzx.tait_bryan());
}

}  // namespace
}  // namespace rotrax
