// c2::rate_bounds (rotrax/plan/c2_bounds.hpp) never falls below the segment's |omega|, |alpha|,
// |jerk| found by dense sampling plus golden-section refinement: on random polynomial segments
// (cubics, quartics, quintics; rotations up to and beyond pi; tiny and huge coefficients; holds,
// rest ends; durations 1e-3 .. 10 s) and on the segments of built c2 splines (steps up to 3 rad,
// every end rule). And it is tight where it should be: |omega|'s bound within 5 % of the sampled
// peak on built splines with small steps. Seeded: ROTRAX_TEST_SEED, ROTRAX_TEST_COUNT (default 600 segments).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "../math/test_support.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/c2_bounds.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {
namespace {

struct Peaks {
  double omega = 0.0, alpha = 0.0, jerk = 0.0;
};

// The largest |omega|, |alpha|, |jerk| over u in [0, 1]: 2001 samples, then golden-section search
// around the best sample of each (a test's estimate from below, never part of the planner).
Peaks sampled(const c2::Segment& s) {
  constexpr int kSamples = 2000;
  const auto rate = [&](int which, double u) {
    const c2::Motion m = c2::evaluate(s, std::clamp(u, 0.0, 1.0));
    return which == 0 ? m.omega.norm() : which == 1 ? m.alpha.norm() : m.jerk.norm();
  };
  double out[3];
  for (int which = 0; which < 3; ++which) {
    double best = -1.0, at = 0.0;
    for (int i = 0; i <= kSamples; ++i) {
      const double u = static_cast<double>(i) / kSamples, v = rate(which, u);
      if (v > best) best = v, at = u;
    }
    constexpr double g = 0.6180339887498949;
    double a = at - 1.0 / kSamples, b = at + 1.0 / kSamples;
    for (int it = 0; it < 60; ++it) {
      const double c = b - g * (b - a), d = a + g * (b - a), fc = rate(which, c), fd = rate(which, d);
      if (fc > fd) {
        b = d;
      } else {
        a = c;
      }
      best = std::max({best, fc, fd});
    }
    out[which] = best;
  }
  return {out[0], out[1], out[2]};
}

void expect_bounds(const c2::Segment& s, const char* what, std::size_t k, std::uint64_t seed) {
  const c2::RateBounds b = c2::rate_bounds(s);
  const Peaks p = sampled(s);
  ASSERT_TRUE(std::isfinite(b.omega) && std::isfinite(b.alpha) && std::isfinite(b.jerk)) << what << " " << k;
  // The bound holds exactly; the samples are evaluated in floating point (1e-12 relative covers it).
  constexpr double kEval = 1.0 + 1e-12;
  EXPECT_GE(b.omega * kEval, p.omega) << what << " " << k << " seed " << seed;
  EXPECT_GE(b.alpha * kEval, p.alpha) << what << " " << k << " seed " << seed;
  EXPECT_GE(b.jerk * kEval, p.jerk) << what << " " << k << " seed " << seed;
}

TEST(C2Bounds, hold_random_polynomial_segments_including_rotations_near_and_beyond_pi) {
  test::Random rnd;
  std::mt19937_64 rng(rnd.seed() + 31);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t n = test::Random::count(600);
  for (std::size_t k = 0; k < n; ++k) {
    c2::Segment s;
    for (auto& c : s.c) c.setZero();  // Eigen's vectors are not zeroed by value-initialization
    s.base = rnd.rotation();
    s.h = std::pow(10.0, -3.0 + 4.0 * u(rng));
    const int degree = 1 + static_cast<int>(k % 5);  // r of degree 1 .. 5
    // Scales: tiny, small, about 1 rad, near pi (the chord scaled to |r(1)| close to pi), huge.
    const double scale = k % 7 == 0 ? 1e-9 : k % 7 == 1 ? 0.05 : k % 7 == 2 ? 0.5 : k % 7 == 6 ? 6.0 : 2.0;
    for (int j = 0; j < degree; ++j) s.c[static_cast<std::size_t>(j)] = scale * Eigen::Vector3d(g(rng), g(rng), g(rng));
    if (k % 11 == 3) s.c[0] = s.c[1] = Eigen::Vector3d::Zero();  // a rest end: r'(0) = r''(0) = 0
    if (k % 13 == 5) {
      for (auto& c : s.c) c.setZero();  // a hold
    }
    if (k % 7 == 5) {
      // |r(1)| = pi - 1e-6 or pi + 1e-3: rescale the whole polynomial.
      Eigen::Vector3d r1 = Eigen::Vector3d::Zero();
      for (const auto& c : s.c) r1 += c;
      if (r1.norm() > 1e-6) {
        const double target = k % 2 == 0 ? std::numbers::pi - 1e-6 : std::numbers::pi + 1e-3;
        for (auto& c : s.c) c *= target / r1.norm();
      }
    }
    expect_bounds(s, "random segment", k, rnd.seed());
  }
}

TEST(C2Bounds, hold_on_built_splines_with_large_steps_and_every_end_rule) {
  test::Random rnd;
  std::mt19937_64 rng(rnd.seed() + 37);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t n = test::Random::count(600) / 20 + 1;
  std::size_t checked = 0;
  double worst_omega_ratio = 1.0;  // bound / sampled peak on the small steps
  for (std::size_t k = 0; k < n; ++k) {
    const double step = k % 3 == 0 ? 3.0 : k % 3 == 1 ? 1.0 : 0.2;
    std::vector<Eigen::Quaterniond> q{rnd.rotation()};
    std::vector<double> t{0.0};
    for (int i = 0; i < 6; ++i) {
      Eigen::Vector3d axis = rnd.rotation().vec().normalized();
      q.push_back(q.back() * from_rotvec(step * u(rng) * axis));
      t.push_back(t.back() + 0.05 + 2.0 * u(rng));
    }
    if (k % 4 == 1) q[3] = q[2];  // a hold
    for (Ends e : {Ends::rest, Ends::natural, Ends::scipy}) {
      const Trajectory tr(Method::c2, q, t, e);
      for (std::size_t s = 0; s < tr.segment_count(); ++s, ++checked) {
        expect_bounds(tr.c2_segment(s), "built segment", s, rnd.seed());
        const double peak = sampled(tr.c2_segment(s)).omega;
        if (step < 0.5 && peak > 1e-3) {
          worst_omega_ratio = std::max(worst_omega_ratio, c2::rate_bounds(tr.c2_segment(s)).omega / peak);
        }
      }
    }
  }
  EXPECT_GT(checked, 0U);
  std::printf("c2 omega bound / sampled peak, steps up to 0.2 rad: worst %.4f\n", worst_omega_ratio);
  EXPECT_LE(worst_omega_ratio, 1.05);
}

// An exact case: a single rotation at constant rate (r = v u, J r' = v since r is parallel to r'):
// |omega| = |v| / h exactly, alpha = 0, jerk = 0; the bounds are |v| / h (to rounding) and their
// alpha term c1 |v|^2 / h^2 with c1 = min(1/2, |v| / 6).
TEST(C2Bounds, constant_rate_rotation_is_bounded_exactly_in_omega) {
  c2::Segment s;
  for (auto& c : s.c) c.setZero();  // Eigen's vectors are not zeroed by value-initialization
  s.h = 0.5;
  s.c[0] = Eigen::Vector3d(0.3, -0.4, 1.2);  // |v| = 1.3
  const c2::RateBounds b = c2::rate_bounds(s);
  EXPECT_NEAR(b.omega, 1.3 / 0.5, 1e-12);
  EXPECT_NEAR(b.alpha, (1.3 / 6.0) * 1.3 * 1.3 / 0.25, 1e-12);
  EXPECT_GE(b.jerk, 0.0);
}

}  // namespace
}  // namespace rotrax
