// update() and at() allocate nothing: this binary counts every global operator new
// (tests/support/counting_new.hpp) while the generator replans and samples a random stream.
#include <gtest/gtest.h>

#include "../support/counting_new.hpp"
#include "online_support.hpp"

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

}  // namespace
}  // namespace rotrax::test
