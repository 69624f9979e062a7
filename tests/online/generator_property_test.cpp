// Feasibility over random cases (issue 14): every update either is certified within the limits
// and that holds when the returned trajectory is sampled (|omega|, |alpha|, |jerk| to 1e-9
// relative), and it reaches the target (q to 1e-9 rad, omega matched) at duration(); or it names
// an explicit reason (recovering: then alpha and jerk hold; target_clamped; uncertified: the
// previous trajectory is kept). Starts at rest towards targets at rest are always ok, and a start
// within the limits (|omega| <= V, |alpha| <= A, and braking alpha at J does not take |omega|
// over V; tested here, not asked of the generator) is never uncertified. Printed: the counts, the
// share of plans that used the fallback (stop, then go), and the duration over issue 14's
// reference, the 1-D optimum along the geodesic from the start's components of omega and alpha
// along it (online_support.hpp: geodesic_reference, with the lower-bound argument), in classes.
// The medians and shares within 1.5 x are asserted as regression bounds (end of the test).
// Count: ROTRAX_ONLINE_COUNT (default 100000, the CI figure; 1000000 by hand), divided by
// ROTRAX_ONLINE_COUNT_DIVISOR (the ASan build sets 20, see CMakeLists.txt). Seed: ROTRAX_TEST_SEED.
#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "online_support.hpp"

namespace rotrax::test {
namespace {

TEST(OnlineGeneratorProperty, every_case_is_certified_within_the_limits_or_names_a_reason) {
  Random rng;
  std::size_t count = env_or("ROTRAX_ONLINE_COUNT", 100000) /
                      std::max<std::uint64_t>(1, env_or("ROTRAX_ONLINE_COUNT_DIVISOR", ROTRAX_ONLINE_DIVISOR));
  const int samples = static_cast<int>(env_or("ROTRAX_ONLINE_SAMPLES", 400));
  std::map<online::Result, std::size_t> seen;
  std::size_t rest_cases = 0, inside_cases = 0, stopped = 0;
  std::vector<double> ratios, ratios_from_rest, ratios_both;
  std::size_t change_larger = 0, return_larger = 0;
  std::array<std::vector<double>, 4> by_class, by_class_proven;
  struct Worst {
    double ratio;
    std::size_t n;
    int cls;
    double side, angle, reference, change, back, duration;
  };
  std::vector<Worst> worst;
  double worst_omega = 0.0, worst_alpha = 0.0, worst_jerk = 0.0;
  for (std::size_t n = 0; n < count; ++n) {
    const Case c = random_case(rng);
    online::Generator g(c.limits);
    const online::Result r = g.update(c.start, c.target);
    ++seen[r];
    SCOPED_TRACE("case " + std::to_string(n) + " seed " + std::to_string(rng.seed()) + " result " +
                 online::to_string(r));
    ASSERT_NE(r, online::Result::invalid_input);
    // From rest to a target at rest the motion is a line through the target in the chart, where
    // the bound is exact: it is always certified.
    const bool rest = c.start.omega.isZero(0.0) && c.start.alpha.isZero(0.0) && c.target.omega.isZero(0.0);
    if (rest) {
      ++rest_cases;
      ASSERT_EQ(r, online::Result::ok);
    }
    const double V = c.limits.max_velocity, A = c.limits.max_acceleration, J = c.limits.max_jerk;
    const Eigen::Vector3d& w0 = c.start.omega;
    const Eigen::Vector3d& a0 = c.start.alpha;
    const bool inside = w0.norm() <= V * (1 - 1e-9) && a0.norm() <= A * (1 - 1e-9) &&
                        (w0 + a0 * (a0.norm() / (2.0 * J))).norm() <= V * (1 - 1e-9);
    if (inside) {
      ++inside_cases;
      ASSERT_NE(r, online::Result::uncertified);
    }
    if (r == online::Result::uncertified) {  // the previous trajectory (none: rest) is kept
      ASSERT_EQ(g.duration(), 0.0);
      continue;
    }
    if (g.certificate().stopped) ++stopped;
    if (r == online::Result::ok) {
      const double from_rest = double_s_time(angular_distance(c.start.q, c.target.q), V, A, J);
      if (from_rest > 0.0) ratios_from_rest.push_back(g.duration() / from_rest);
      const double reference = geodesic_reference(c.start, c.target.q, c.target.omega, c.limits);
      if (reference > 0.0) {
        const double ratio = g.duration() / reference;
        ratios.push_back(ratio);
        // Classes: the chart plan alone, or the fallback; and how much of omega_0 is sideways.
        const double side = sideways_share(c.start, c.target.q);
        (g.certificate().stopped ? by_class[side < 0.1 ? 1 : (side < 0.5 ? 2 : 3)] : by_class[0]).push_back(ratio);
        // Against the larger of the reference and the velocity-change bound (both lower bounds).
        Eigen::Vector3d omega_T = c.target.omega;
        if (omega_T.norm() > V) omega_T *= V / omega_T.norm();
        const double change = velocity_change_bound(c.start, omega_T, c.limits);
        ratios_both.push_back(g.duration() / std::max(reference, change));
        if (change > reference) ++change_larger;
        // The two proven bounds hold for this plan too (both are proofs; 1e-6 for the limits'
        // certified slack of 1e-10 and the rounding of the bounds).
        const double back = return_bound(c.start, c.target.q, c.target.omega, c.limits);
        ASSERT_GE(g.duration(), change * (1 - 1e-6));
        ASSERT_GE(g.duration(), back * (1 - 1e-6));
        if (back > std::max(reference, change)) ++return_larger;
        const int cls = g.certificate().stopped ? (side < 0.1 ? 1 : (side < 0.5 ? 2 : 3)) : 0;
        const double proven = g.duration() / std::max({reference, change, back});
        by_class_proven[cls].push_back(proven);
        worst.push_back(
            {proven, n, cls, side, angular_distance(c.start.q, c.target.q), reference, change, back, g.duration()});
      }
    }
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
  std::printf(" (from rest %zu, all ok; within the limits %zu, none uncertified; fallback used %zu)\n", rest_cases,
              inside_cases, stopped);
  std::printf("worst sampled peak / limit: omega %.12f alpha %.12f jerk %.12f\n", worst_omega, worst_alpha, worst_jerk);
  const auto print = [](const char* what, std::vector<double>& v) {
    if (v.empty()) return;
    std::sort(v.begin(), v.end());
    std::printf("%s (%zu): median %.3f p90 %.3f p99 %.3f worst %.3f, <= 1.5: %.1f %%\n", what, v.size(),
                v[v.size() / 2], v[v.size() * 9 / 10], v[v.size() * 99 / 100], v.back(),
                100.0 * static_cast<double>(std::upper_bound(v.begin(), v.end(), 1.5) - v.begin()) /
                    static_cast<double>(v.size()));
  };
  print("ok plans, duration / 1-D optimum along the geodesic (issue 14's reference)", ratios);
  print("  chart plan alone", by_class[0]);
  print("  fallback, sideways share of omega_0 < 0.1", by_class[1]);
  print("  fallback, sideways share 0.1 .. 0.5", by_class[2]);
  print("  fallback, sideways share >= 0.5", by_class[3]);
  print("ok plans, duration / max(reference, velocity-change bound)", ratios_both);
  std::printf("  (the velocity-change bound is the larger in %zu)\n", change_larger);
  std::vector<double> proven_all;
  for (const auto& v : by_class_proven) proven_all.insert(proven_all.end(), v.begin(), v.end());
  print("ok plans, duration / max(reference, velocity-change bound, return bound)", proven_all);
  std::printf("  (the return bound is the largest in %zu)\n", return_larger);
  print("  chart plan alone", by_class_proven[0]);
  print("  fallback, sideways share of omega_0 < 0.1", by_class_proven[1]);
  print("  fallback, sideways share 0.1 .. 0.5", by_class_proven[2]);
  print("  fallback, sideways share >= 0.5", by_class_proven[3]);
  std::sort(worst.begin(), worst.end(), [](const Worst& a, const Worst& b) { return a.ratio > b.ratio; });
  for (std::size_t i = 0; i < std::min<std::size_t>(5, worst.size()); ++i) {
    const Worst& w = worst[i];
    std::printf(
        "  worst %zu: case %zu, %.3f x, class %d, sideways %.2f, angle %.3g rad, duration %.4g s, reference %.4g, "
        "velocity change %.4g, return %.4g\n",
        i + 1, w.n, w.ratio, w.cls, w.side, w.angle, w.duration, w.reference, w.change, w.back);
  }
  print("ok plans, duration / 1-D optimum over the angle from rest (the session-4 figure)", ratios_from_rest);
  EXPECT_GT(rest_cases, 0U);
  // Regression bounds on the durations (not the 1.5 x, which is not met). Measured at the
  // defaults (100 000 cases, seed 20261212; session 9): against the largest of the reference and the
  // two proven bounds median 1.292, 63.7 % within 1.5 x; against the reference 1.319, 60.1 %.
  // Tight from 50 000 cases on (five seeds gave 1.289-1.292, 63.5-64.0 % and 1.317-1.322,
  // 59.9-60.5 %), loose below (5 000 under the sanitizers: eight seeds gave
  // 1.286-1.313, 61.7-64.1 % and 1.319-1.345, 58.5-60.8 %).
  const auto median = [](const std::vector<double>& v) { return v.empty() ? 0.0 : v[v.size() / 2]; };
  const auto within = [](const std::vector<double>& v) {
    return v.empty() ? 1.0
                     : static_cast<double>(std::upper_bound(v.begin(), v.end(), 1.5) - v.begin()) /
                           static_cast<double>(v.size());
  };
  std::sort(proven_all.begin(), proven_all.end());  // (print has sorted both; cheap)
  ASSERT_FALSE(ratios.empty());
  ASSERT_FALSE(proven_all.empty());
  const bool large = count >= 50000;
  EXPECT_LE(median(proven_all), large ? 1.30 : 1.35);
  EXPECT_GE(within(proven_all), large ? 0.630 : 0.59);
  EXPECT_LE(median(ratios), large ? 1.33 : 1.38);
  EXPECT_GE(within(ratios), large ? 0.594 : 0.555);
}

}  // namespace
}  // namespace rotrax::test
