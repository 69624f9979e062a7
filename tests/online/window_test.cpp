// Generator::bounds, the certified peaks over a window of the planned motion (issue 14: speed
// changes and stops along a followed path are planned on them): on random cases and random
// windows every dense sample of the returned State lies within the window's bounds, the bounds
// never exceed the whole plan's certificate, and they are exact where the motion is a rotation
// about a fixed axis (a cruise has no alpha and no jerk, whatever the plan does before and after).
// Count: ROTRAX_TEST_COUNT (default 3000 cases, 6 windows each), divided by
// ROTRAX_ONLINE_COUNT_DIVISOR (the ASan build sets 20). Seed: ROTRAX_TEST_SEED.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "online_support.hpp"
#include "rotrax/plan/c2_jerk_enclosure.hpp"
#include "rotrax/plan/c2_spline.hpp"

namespace rotrax::test {
namespace {

using online::Generator;
using online::Result;

// The largest |omega|, |alpha|, |jerk| of `samples` + 1 evenly spaced states over [t0, t1].
Peaks window_samples(const Generator& g, double t0, double t1, int samples) {
  Peaks best;
  for (int k = 0; k <= samples; ++k) {
    const Peaks p = norms(g.at(samples > 0 ? t0 + (t1 - t0) * k / samples : t0));
    best.omega = std::max(best.omega, p.omega);
    best.alpha = std::max(best.alpha, p.alpha);
    best.jerk = std::max(best.jerk, p.jerk);
  }
  return best;
}

TEST(OnlineWindow, every_sample_of_a_window_is_within_its_bounds_and_they_are_within_the_certificate) {
  Random rng;
  const std::size_t count =
      Random::count(3000) / std::max<std::uint64_t>(1, env_or("ROTRAX_ONLINE_COUNT_DIVISOR", ROTRAX_ONLINE_DIVISOR));
  std::size_t windows = 0;
  std::vector<double> tightness;  // largest sample / bound of alpha, where the bound is not 0
  for (std::size_t n = 0; n < count; ++n) {
    const Case c = random_case(rng);
    Generator g(c.limits);
    const Result r = g.update(c.start, c.target);
    if (r == Result::uncertified || r == Result::invalid_input) continue;
    const double T = g.duration();
    const Generator::Certificate& cert = g.certificate();
    for (int w = 0; w < 6; ++w) {
      // Windows anywhere in [0, 1.2 T], from an instant to the whole plan; the instants 0 and T
      // (piece boundaries: with alpha_0 = 0 the fallback's brake starts at 0).
      double t0 = rng.uniform(0.0, 1.2 * T), t1 = rng.uniform(0.0, 1.2 * T);
      if (w == 0) t0 = 0.0, t1 = T;
      if (w == 1) t1 = t0;
      if (w == 2) t0 = t1 = 0.0;
      if (w == 3) t0 = t1 = T;
      if (t1 < t0) std::swap(t0, t1);
      const Generator::Certificate b = g.bounds(t0, t1);
      const Peaks s = window_samples(g, t0, t1, t1 > t0 ? 200 : 0);
      SCOPED_TRACE("case " + std::to_string(n) + " seed " + std::to_string(rng.seed()) + " window [" +
                   std::to_string(t0) + ", " + std::to_string(t1) + "] of " + std::to_string(T) + " s");
      ++windows;
      const double tol = 1 + 1e-9;
      // Rounding of the sampled state: 1e-12 of the limit (a cruise's jerk samples ~1e-15, bound 0).
      ASSERT_LE(s.omega, b.omega * tol + 1e-12 * c.limits.max_velocity);
      ASSERT_LE(s.alpha, b.alpha * tol + 1e-12 * c.limits.max_acceleration);
      ASSERT_LE(s.jerk, b.jerk * tol + 1e-12 * c.limits.max_jerk);
      if (t1 <= T) {
        // (At t1 = T the target's own rate joins: equal to the plan's end rate to rounding.)
        ASSERT_LE(b.omega, cert.omega * (1 + 1e-12));
        ASSERT_LE(b.alpha, cert.alpha);
        ASSERT_LE(b.jerk, cert.jerk);
      }
      if (b.alpha > 0.0 && t1 > t0) tightness.push_back(s.alpha / b.alpha);
    }
  }
  ASSERT_GT(windows, count);  // most cases are planned
  std::sort(tightness.begin(), tightness.end());
  if (!tightness.empty()) {
    std::printf("%zu windows; largest sampled |alpha| / its bound: median %.3f, p10 %.3f\n", windows,
                tightness[tightness.size() / 2], tightness[tightness.size() / 10]);
  }
}

// Generator::switches and jerk_box, what a stop with a jerk limit along a followed path is proved
// on (stream::TargetFollower::jerk_stop): on random cases, between consecutive switches over
// [0, 1.2 T] the sampled |jerk| stays within the box's jerk bound and the central differences of
// the jerk within its |d jerk/dt| bound (h = 1e-6 s, kept inside the box, with the difference's
// rounding and its third-order error as slack), each sample a pad of 1e-9 s off the box's ends
// (a switch's own instant belongs to the stretch after it), and the switches are increasing. Count: a tenth of the test above's cases.
TEST(OnlineWindow, between_switches_the_jerk_and_its_rate_stay_within_jerk_box) {
  Random rng;
  const std::size_t count = std::max<std::size_t>(
      20,
      Random::count(300) / std::max<std::uint64_t>(1, env_or("ROTRAX_ONLINE_COUNT_DIVISOR", ROTRAX_ONLINE_DIVISOR)));
  std::size_t boxes = 0, chart_boxes = 0;
  std::vector<double> tightness;  // largest sampled rate / bound on boxes with a bound > 0
  for (std::size_t n = 0; n < count; ++n) {
    Case c = random_case(rng);
    if (n % 2 == 1) {
      // A followed target's correction: moving near the target, which moves on, slightly across
      // (a chart plan off the line through the target: its jerk has a rate).
      const double w = rng.uniform(0.2, 0.9) * c.limits.max_velocity;
      const Eigen::Vector3d axis = in_ball(rng, 1.0).normalized();
      c.start.omega = axis * w;
      c.start.alpha.setZero();
      c.target.omega = (axis + in_ball(rng, 0.2)).normalized() * w;
      c.target.q = c.start.q * from_rotvec(axis * rng.uniform(0.0, 0.05) + in_ball(rng, 0.02));
    }
    Generator g(c.limits);
    const Result r = g.update(c.start, c.target);
    if (r == Result::uncertified || r == Result::invalid_input) continue;
    const double T = g.duration(), end = 1.2 * T + 1e-3;
    double edge[Generator::kMaxSwitches + 2];
    edge[0] = 0.0;
    const int k = g.switches(0.0, end, edge + 1, Generator::kMaxSwitches);
    ASSERT_GE(k, 0);
    edge[k + 1] = end;
    SCOPED_TRACE("case " + std::to_string(n) + " seed " + std::to_string(rng.seed()));
    for (int s = 0; s <= k; ++s) ASSERT_LT(edge[s], edge[s + 1]);
    for (int s = 0; s <= k; ++s) {
      // One box per stretch (at most 24 per case), of at most 4 ms as the follower takes them.
      if (k > 24 && rng.uniform(0.0, 1.0) > 24.0 / k) continue;
      const int parts = std::max(1, static_cast<int>(std::ceil((edge[s + 1] - edge[s]) / 4e-3)));
      {
        const int b = std::min(parts - 1, static_cast<int>(rng.uniform(0.0, parts)));
        const double a = edge[s] + (edge[s + 1] - edge[s]) * b / parts;
        const double z = edge[s] + (edge[s + 1] - edge[s]) * (b + 1) / parts;
        double jerk = 0.0, snap = 0.0;
        ASSERT_TRUE(g.jerk_box(a, z, jerk, snap)) << "[" << a << ", " << z << "]";
        ++boxes;
        if (snap > 0.0) ++chart_boxes;
        const double h = 1e-6;
        double top = 0.0;
        for (int q = 0; q <= 40; ++q) {
          // (The switches' own instants belong to the stretch after them, to rounding: a pad off.)
          const double pad = 1e-9 * (1.0 + z);
          const double t = std::clamp(a + (z - a) * q / 40.0, a + pad, z - pad);
          const Eigen::Vector3d j = g.at(t).jerk;
          ASSERT_LE(j.norm(), jerk * (1 + 1e-9) + 1e-12 * c.limits.max_jerk)
              << "t " << t << " T " << T << " box [" << a << ", " << z << "] stopped " << g.certificate().stopped;
          if (t - h <= a || t + h >= z) continue;
          const Eigen::Vector3d rate = (g.at(t + h).jerk - g.at(t - h).jerk) / (2 * h);
          // Rounding of the difference ~1e-15 |jerk| / h, and h^2 / 6 of the third derivative.
          const double slack = 1e-8 * (c.limits.max_jerk + jerk) / h * 1e-6 + 1e-3 * snap;
          ASSERT_LE(rate.norm(), snap + slack) << "t " << t << " box [" << a << ", " << z << "]";
          top = std::max(top, rate.norm());
        }
        if (snap > 0.0 && top > 0.0) tightness.push_back(top / snap);
      }
    }
  }
  ASSERT_GT(chart_boxes, count / 2);  // the chart plans' boxes are there
  std::sort(tightness.begin(), tightness.end());
  std::printf("%zu boxes (%zu with a rate bound > 0): largest sampled |d jerk/dt| / its bound: median %.3f, p90 %.3f\n",
              boxes, chart_boxes, tightness.empty() ? 0.0 : tightness[tightness.size() / 2],
              tightness.empty() ? 0.0 : tightness[tightness.size() * 9 / 10]);
}

// enclose_chart_jerk alone (what jerk_box uses on the chart plan), on random curved chart motions
// q0 Exp(M x(t)) with cubic axes far off any line (where the jerk has a rate): over random boxes
// of 0.5 to 4 ms, the exact jerk (c2::rotvec_motion, as Generator::at) and the central
// differences of it lie within the enclosure's intervals, component by component.
TEST(OnlineWindow, the_chart_motions_jerk_and_its_rate_lie_within_their_enclosure) {
  Random rng;
  const std::size_t count = std::max<std::size_t>(50, Random::count(400) / 4);
  std::vector<double> tightness;  // largest sampled |d jerk/dt| / the enclosure's bound
  for (std::size_t n = 0; n < count; ++n) {
    const Eigen::Quaterniond q0 = rng.rotation();
    const Eigen::Matrix3d M = rng.rotation().toRotationMatrix();
    std::array<CubicAxis, 3> x{};
    for (CubicAxis& c : x) {
      c = CubicAxis{rng.uniform(-0.01, 0.01), rng.uniform(-1.0, 1.0),     rng.uniform(-3.0, 3.0),
                    rng.uniform(-20.0, 20.0), rng.uniform(-400.0, 400.0), rng.uniform(-1.0, 1.0)};
    }
    const double t0 = rng.uniform(0.0, 0.01), t1 = t0 + rng.uniform(5e-4, 4e-3);
    const NormEnclosure e = enclose_chart_jerk(q0, M, x, t0, t1);
    ASSERT_TRUE(e.ok) << n;
    const auto jerk_at = [&](double t) {
      Eigen::Vector3d p, v, a, z;
      for (int i = 0; i < 3; ++i) {
        const CubicAxis& c = x[static_cast<std::size_t>(i)];
        const double d = t - c.t0;
        p(i) = c.p + d * (c.v + d * (0.5 * c.a + d * c.j / 6.0)) + c.drift * t;
        v(i) = c.v + d * (c.a + 0.5 * d * c.j) + c.drift;
        a(i) = c.a + c.j * d;
        z(i) = c.j;
      }
      const c2::Motion m = c2::rotvec_motion(M * p, M * v, M * a, M * z);
      return Eigen::Vector3d(to_matrix(q0 * from_rotvec(M * p)) * m.jerk);
    };
    const double h = 1e-6;
    double top = 0.0;
    for (int q = 0; q <= 20; ++q) {
      const double t = t0 + (t1 - t0) * q / 20.0;
      const Eigen::Vector3d j = jerk_at(t);
      const Eigen::Vector3d rate =
          (jerk_at(std::min(t + h, t1)) - jerk_at(std::max(t - h, t0))) / (std::min(t + h, t1) - std::max(t - h, t0));
      for (int i = 0; i < 3; ++i) {
        const Interval& vi = e.v.c[static_cast<std::size_t>(i)];
        const Interval& di = e.dv.c[static_cast<std::size_t>(i)];
        ASSERT_GE(j(i), vi.lo - 1e-9 * (1 + std::abs(vi.lo))) << n << " t " << t;
        ASSERT_LE(j(i), vi.hi + 1e-9 * (1 + std::abs(vi.hi))) << n << " t " << t;
        // The difference's rounding (~1e-13 |jerk| / h) and its error within the box's range.
        ASSERT_GE(rate(i), di.lo - 1e-3 * (1 + std::abs(di.lo))) << n << " t " << t;
        ASSERT_LE(rate(i), di.hi + 1e-3 * (1 + std::abs(di.hi))) << n << " t " << t;
      }
      top = std::max(top, rate.norm());
    }
    tightness.push_back(top / interval_detail::norm_upper(e.dv));
  }
  std::sort(tightness.begin(), tightness.end());
  std::printf("%zu chart boxes: largest sampled |d jerk/dt| / its enclosure's bound: median %.3f, p10 %.3f\n",
              tightness.size(), tightness[tightness.size() / 2], tightness[tightness.size() / 10]);
  EXPECT_GT(tightness[tightness.size() / 2], 0.3);  // the enclosure is not loose
}

// A long rest-to-rest move about one axis: accelerate, cruise at V, brake. Over a window inside
// the cruise the bounds are exactly (V, 0, 0), though the whole plan's certificate is (V, A, J).
TEST(OnlineWindow, a_cruise_window_of_a_rotation_about_a_fixed_axis_has_no_alpha_and_no_jerk) {
  const online::Limits l{1.0, 4.0, 40.0};
  Generator g(l);
  State start;
  start.q = Eigen::Quaterniond::Identity();
  ASSERT_EQ(g.update(start, {from_rotvec(Eigen::Vector3d(0.0, 0.0, 3.0)), Eigen::Vector3d::Zero()}), Result::ok);
  const double T = g.duration();  // 3 rad at 1 rad/s, about 0.35 s of ramps
  ASSERT_GT(T, 3.0);
  const Generator::Certificate whole = g.bounds(0.0, T);
  EXPECT_NEAR(whole.alpha, 4.0, 1e-9);
  EXPECT_NEAR(whole.jerk, 40.0, 1e-9);
  const Generator::Certificate cruise = g.bounds(1.0, 2.0);
  EXPECT_NEAR(cruise.omega, 1.0, 1e-12);
  EXPECT_EQ(cruise.alpha, 0.0);
  EXPECT_EQ(cruise.jerk, 0.0);
  // The brake at the end: alpha up to A again; after the end, rest.
  EXPECT_NEAR(g.bounds(T - 0.2, T).alpha, 4.0, 1e-9);
  const Generator::Certificate after = g.bounds(T + 1.0, T + 2.0);
  EXPECT_EQ(after.omega, 0.0);
  EXPECT_EQ(after.alpha, 0.0);
}

// The fallback from a start moving across the line to the target with alpha_0 = 0: no settle, the
// brake starts at 0. The instant window [0, 0] is the brake's start (it once matched no piece: 0).
TEST(OnlineWindow, the_instant_where_the_fallback_brake_starts_is_bounded) {
  const online::Limits l{1.0, 2.0, 10.0};
  int fallbacks = 0;
  for (int k = 0; k < 20; ++k) {
    Generator g(l);
    State start;
    start.q = Eigen::Quaterniond::Identity();
    start.omega = Eigen::Vector3d(0.0, 0.3 + 0.03 * k, 0.0);
    ASSERT_NE(g.update(start, {from_rotvec(Eigen::Vector3d(3.0, 0.0, 0.0)), Eigen::Vector3d::Zero()}),
              Result::uncertified);
    if (!g.certificate().stopped) continue;
    ++fallbacks;
    EXPECT_GE(g.bounds(0.0, 0.0).omega, g.at(0.0).omega.norm() * (1 - 1e-12)) << k;
    EXPECT_GE(g.bounds(0.0, 0.0).jerk, g.at(0.0).jerk.norm() * (1 - 1e-12)) << k;
  }
  EXPECT_GT(fallbacks, 0);  // the case this test is about was planned
}

// A moving target: past duration() the bounds are the target's own rate.
TEST(OnlineWindow, past_the_end_the_bounds_are_the_target_rate) {
  const online::Limits l{2.0, 4.0, 40.0};
  Generator g(l);
  State start;
  start.q = Eigen::Quaterniond::Identity();
  const Eigen::Vector3d wT(0.3, -0.4, 0.0);
  ASSERT_EQ(g.update(start, {from_rotvec(Eigen::Vector3d(0.5, 0.2, 0.1)), wT}), Result::ok);
  const double T = g.duration();
  const Generator::Certificate after = g.bounds(T + 0.5, T + 3.0);
  EXPECT_NEAR(after.omega, wT.norm(), 1e-12);
  EXPECT_EQ(after.alpha, 0.0);
  EXPECT_EQ(after.jerk, 0.0);
}

}  // namespace
}  // namespace rotrax::test
