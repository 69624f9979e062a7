// c2::Builder (the planner's stretching rounds solve one spline again at new times, on memory
// that is never zero-filled) and the c2 Trajectory built from its segments: each solve gives
// build()'s spline at its times bit for bit, whatever was solved before on the same memory;
// local segments have the same bounds; the Trajectory from segments is the one Trajectory builds,
// and refuses segments that do not belong to its waypoints and times.
// Seeded: ROTRAX_TEST_SEED, ROTRAX_TEST_COUNT (cases per end rule; default 40, 8 under ASan).
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "../math/test_support.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/c2_bounds.hpp"
#include "rotrax/plan/c2_spline.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {
namespace {

// Unit (normalized, as Trajectory keeps them), sign-aligned waypoints with steps up to `step` [rad].
std::vector<Eigen::Quaterniond> walk(test::Random& rng, std::size_t n, double step) {
  std::vector<Eigen::Quaterniond> q{rng.rotation()};
  while (q.size() < n) {
    const Eigen::Vector3d axis(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    Eigen::Quaterniond next = (q.back() * from_rotvec(rng.uniform(0.0, step) * axis.normalized())).normalized();
    if (next.dot(q.back()) < 0.0) next.coeffs() = -next.coeffs();
    q.push_back(next);
  }
  return q;
}

std::vector<double> times(test::Random& rng, std::size_t n, double lo, double hi) {
  std::vector<double> t{0.0};
  while (t.size() < n) t.push_back(t.back() + rng.uniform(lo, hi));
  return t;
}

bool same_bits(const c2::Segment& a, const c2::Segment& b) {
  bool same = a.h == b.h && std::memcmp(a.base.coeffs().data(), b.base.coeffs().data(), 4 * sizeof(double)) == 0;
  for (std::size_t k = 0; k < 5; ++k) same = same && std::memcmp(a.c[k].data(), b.c[k].data(), 3 * sizeof(double)) == 0;
  return same;
}

TEST(C2Builder, every_solve_is_builds_spline_at_its_times_bit_for_bit) {
  test::Random rng;
  const std::size_t cases = test::Random::count(test::sanitized(40, 8));
  for (const c2::EndRule ends : {c2::EndRule::chord, c2::EndRule::natural, c2::EndRule::rest}) {
    for (std::size_t i = 0; i < cases; ++i) {
      const std::size_t n = 2 + i % 30;
      const auto q = walk(rng, n, i % 2 == 0 ? 0.3 : 2.0);
      c2::Builder b(q, ends);
      // Four solves on the same memory, at durations spread over two decades, in turn.
      for (int round = 0; round < 4; ++round) {
        const auto t = round % 2 == 0 ? times(rng, n, 0.05, 0.5) : times(rng, n, 0.5, 5.0);
        c2::BuildReport built, solved;
        const auto expected = c2::build(q, t, ends, &built);
        b.solve(t, c2::kRateTolerance, &solved);
        EXPECT_EQ(solved.iterations, built.iterations);
        const auto got = b.segments();
        ASSERT_EQ(got.size(), expected.size());
        for (std::size_t s = 0; s < got.size(); ++s) {
          ASSERT_TRUE(same_bits(got[s], expected[s]) && same_bits(b.segment(s), expected[s]))
              << "seed " << rng.seed() << " case " << i << " round " << round << " segment " << s;
          // In the segment's own axes: the same norms, so the same bounds to the rounding of the
          // rotation (relative to the coefficients' size: a bound may be far smaller).
          const c2::RateBounds w = c2::rate_bounds(expected[s]), l = c2::rate_bounds(b.local_segment(s));
          double size = 0.0;
          for (const auto& c : expected[s].c) size += 120.0 * c.norm();
          const double h = expected[s].h;
          EXPECT_NEAR(l.omega, w.omega, 1e-13 * size / h);
          EXPECT_NEAR(l.alpha, w.alpha, 1e-13 * size * (1.0 + size) / (h * h));
          EXPECT_NEAR(l.jerk, w.jerk, 1e-13 * size * (1.0 + size) * (1.0 + size) / (h * h * h));
        }
      }
    }
  }
}

TEST(C2Builder, a_trajectory_from_its_segments_is_the_one_trajectory_builds) {
  test::Random rng;
  const auto q = walk(rng, 12, 0.8);
  const auto t = times(rng, 12, 0.2, 2.0);
  c2::Builder b(q, c2::EndRule::rest);
  b.solve(t);
  const Trajectory built(Method::c2, q, t, Ends::rest);
  const Trajectory handed(q, t, Ends::rest, b.segments());
  EXPECT_EQ(handed.method(), Method::c2);
  EXPECT_EQ(handed.ends(), Ends::rest);
  ASSERT_EQ(handed.knot_times(), built.knot_times());
  for (double x = 0.0; x <= built.duration(); x += built.duration() / 997.0) {
    const State a = handed.at(x), e = built.at(x);
    EXPECT_EQ(a.q.coeffs(), e.q.coeffs()) << x;
    EXPECT_EQ(a.omega, e.omega) << x;
    EXPECT_EQ(a.alpha, e.alpha) << x;
    EXPECT_EQ(a.jerk, e.jerk) << x;
  }
  // Segments of other times or waypoints, or too few, are refused.
  auto later = t;
  for (double& x : later) x += 1.0;
  EXPECT_THROW(Trajectory(q, later, Ends::rest, b.segments()), std::invalid_argument);
  auto stretched = t;
  stretched.back() += 0.1;
  EXPECT_THROW(Trajectory(q, stretched, Ends::rest, b.segments()), std::invalid_argument);
  auto other = q;
  other[3] = other[3].slerp(0.5, other[4]);
  EXPECT_THROW(Trajectory(other, t, Ends::rest, b.segments()), std::invalid_argument);
  auto fewer = b.segments();
  fewer.pop_back();
  EXPECT_THROW(Trajectory(q, t, Ends::rest, fewer), std::invalid_argument);
}

}  // namespace
}  // namespace rotrax
