// Feasibility over random cases (issue 14): every update either is certified within the limits
// and that holds when the returned trajectory is sampled (|omega|, |alpha|, |jerk| to 1e-9
// relative), and it reaches the target (q to 1e-9 rad, omega matched) at duration(); or it names
// an explicit reason (recovering: then alpha and jerk hold; target_clamped; uncertified: the
// previous trajectory is kept). Starts at rest towards targets at rest are always ok. The share
// of uncertified cases is printed (see /work/notes/issue-14-online.md for the figures).
// Count: ROTRAX_ONLINE_COUNT (default 100000, the CI figure; 1000000 by hand), divided by
// ROTRAX_ONLINE_COUNT_DIVISOR (the ASan build sets 20, see CMakeLists.txt). Seed: ROTRAX_TEST_SEED.
#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "online_support.hpp"

namespace rotrax::test {
namespace {

TEST(OnlineGeneratorProperty, every_case_is_certified_within_the_limits_or_names_a_reason) {
  Random rng;
  std::size_t count = env_or("ROTRAX_ONLINE_COUNT", 100000) / std::max<std::uint64_t>(1, env_or("ROTRAX_ONLINE_COUNT_DIVISOR", ROTRAX_ONLINE_DIVISOR));
  const int samples = static_cast<int>(env_or("ROTRAX_ONLINE_SAMPLES", 400));
  std::map<online::Result, std::size_t> seen;
  std::size_t rest_cases = 0;
  double worst_omega = 0.0, worst_alpha = 0.0, worst_jerk = 0.0;
  for (std::size_t n = 0; n < count; ++n) {
    const Case c = random_case(rng);
    online::Generator g(c.limits);
    const online::Result r = g.update(c.start, c.target);
    ++seen[r];
    SCOPED_TRACE("case " + std::to_string(n) + " seed " + std::to_string(rng.seed()) + " result " + online::to_string(r));
    ASSERT_NE(r, online::Result::invalid_input);
    // From rest to a target at rest the motion is a line through the target in the chart, where
    // the bound is exact: it is always certified.
    const bool rest = c.start.omega.isZero(0.0) && c.start.alpha.isZero(0.0) && c.target.omega.isZero(0.0);
    if (rest) {
      ++rest_cases;
      ASSERT_EQ(r, online::Result::ok);
    }
    if (r == online::Result::uncertified) {  // the previous trajectory (none: rest) is kept
      ASSERT_EQ(g.duration(), 0.0);
      continue;
    }
    const double V = c.limits.max_velocity, A = c.limits.max_acceleration, J = c.limits.max_jerk;
    const Peaks p = sampled_peaks(g, samples);
    const double a_lim = std::max(A, c.start.alpha.norm());
    if (r == online::Result::ok || r == online::Result::target_clamped) {
      ASSERT_LE(p.omega, V * (1 + 1e-9));
      worst_omega = std::max(worst_omega, p.omega / V);
    }
    {
      ASSERT_LE(p.alpha, a_lim * (1 + 1e-9));
      ASSERT_LE(p.jerk, J * (1 + 1e-9));
      worst_alpha = std::max(worst_alpha, p.alpha / a_lim);
      worst_jerk = std::max(worst_jerk, p.jerk / J);
      // The generator's own bound is never below what the samples show.
      ASSERT_LE(p.alpha, g.certificate().alpha * (1 + 1e-9));
      ASSERT_LE(p.jerk, g.certificate().jerk * (1 + 1e-9));
    }
    // Reaching the target: the end of the planned motion itself (just before duration()).
    const double T = g.duration();
    const State end = g.at(T > 0.0 ? std::nextafter(T, 0.0) : 0.0);
    Eigen::Vector3d omega_T = c.target.omega;
    if (omega_T.norm() > V) omega_T *= V / omega_T.norm();
    ASSERT_LE(angular_distance(end.q, c.target.q), 1e-9);
    ASSERT_LE((end.omega - omega_T).norm(), 1e-9 * (1.0 + V));
    ASSERT_LE(end.alpha.norm(), 1e-9 * (1.0 + A));
  }
  std::printf("cases %zu:", count);
  for (const auto& [r, k] : seen) std::printf(" %s %zu", online::to_string(r), k);
  std::printf(" (from rest %zu, all ok)\nworst sampled peak / limit: omega %.12f alpha %.12f jerk %.12f\n", rest_cases,
              worst_omega, worst_alpha, worst_jerk);
  EXPECT_GT(rest_cases, 0U);
}

}  // namespace
}  // namespace rotrax::test
