// Splicing a plan into a followed motion (issue 14, `plan,FILE`): the follower replaces whatever
// moves at plan time tau with the generator's approach to the plan's first state, then the plan as
// planned, then a way to rest at its end. Checked here on the follower itself, no loop:
//  - at the splice, the state replanned from and the new motion's start meet to the generator's
//    hand-off (|dq| <= 1e-12 rad, |d omega| <= 1e-9 rad/s, |d alpha| <= 1e-6 rad/s^2);
//  - the approach stays within the online limits (dense sampling) and meets the plan's first
//    q and omega; from then on the motion is the plan's, exactly;
//  - the run ends at rest on the plan's last waypoint; refused plans change nothing;
//  - the follower's rate bounds over any window of it are certified and hold at dense samples.
// Seeded random starts and plans (ROTRAX_TEST_SEED / ROTRAX_TEST_COUNT, tests/math/test_support.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "../math/test_support.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/plan.hpp"
#include "rotrax/stream/plan_store.hpp"
#include "rotrax/stream/target_follower.hpp"

namespace rotrax::stream {
namespace {

constexpr double kRate = 1000.0;

OnlineConfig online_limits() {
  OnlineConfig c;
  c.max_angular_velocity = 2.0;
  c.max_angular_acceleration = 8.0;
  c.max_angular_jerk = 80.0;
  c.allow_plan = true;
  return c;
}

// A c2 plan (ends rest) through a few random waypoints, derived times.
Eigen::Vector3d random_axis(test::Random& rng) { return rng.rotation().vec().normalized(); }

Sampler random_plan(test::Random& rng) {
  PlanRequest r;
  r.method = Method::c2;
  r.ends = Ends::rest;
  r.limits.max_angular_velocity = 1.5;
  r.limits.max_angular_acceleration = 4.0;
  r.limits.max_angular_jerk = 40.0;
  Eigen::Quaterniond q = rng.rotation();
  for (int k = 0; k < 4; ++k) {
    r.waypoints.push_back(Waypoint{std::nullopt, q, ""});
    q = q * from_rotvec(random_axis(rng) * rng.uniform(0.2, 1.0));
  }
  return Sampler(plan(r), SamplerOptions{kRate, EulerConvention{}, std::nullopt});
}

TargetLine orientation(const Eigen::Quaterniond& q) {
  TargetLine l;
  l.kind = LineKind::orientation;
  l.q = q;
  return l;
}

TargetLine plan_line(int slot) {
  TargetLine l;
  l.kind = LineKind::plan;
  l.plan_slot = static_cast<std::int16_t>(slot);
  return l;
}

TEST(Splice, a_plan_spliced_mid_move_is_continuous_within_the_limits_and_then_exactly_the_plan) {
  test::Random rng;
  const auto count = test::Random::count(40);
  const OnlineConfig cfg = online_limits();
  std::size_t refused = 0;
  for (std::size_t c = 0; c < count; ++c) {
    const Sampler next = random_plan(rng);
    PlanStore store([&next](const std::string&) { return next; });
    const int slot = store.load("next.yaml");
    ASSERT_EQ(slot, 0);
    TargetFollower f(cfg, SamplerOptions{kRate, EulerConvention{}, std::nullopt}, rng.rotation(), &store);
    // Moving toward a random target, then a plan arrives while it moves.
    Setpoint due = f.at(0.0, nullptr);
    ASSERT_TRUE(f.target(orientation(rng.rotation()), 0.0, due));
    const double tau = rng.uniform(0.05, 0.6);
    due = f.at(tau, nullptr);
    const Setpoint before = due;
    if (!f.target(plan_line(slot), tau, due)) {
      // No certified approach from this state (the generator's `uncertified`): refused, counted,
      // and the motion goes on exactly as before.
      EXPECT_EQ(f.counts().plans_refused, 1u);
      EXPECT_FALSE(f.plan_window().has_value());
      const Setpoint same = f.at(tau, nullptr);
      EXPECT_LE(angular_distance(before.q, same.q), 0.0);
      EXPECT_LE((before.omega - same.omega).norm(), 0.0);
      ++refused;
      continue;
    }
    const Setpoint after = f.at(tau, nullptr);
    EXPECT_LE(angular_distance(before.q, after.q), 1e-12) << "case " << c;
    EXPECT_LE((before.omega - after.omega).norm(), 1e-9) << "case " << c;
    EXPECT_LE((before.alpha - after.alpha).norm(), 1e-6) << "case " << c;

    const auto w = f.plan_window();
    ASSERT_TRUE(w.has_value());
    EXPECT_GE(w->start, tau);
    EXPECT_NEAR(w->end - w->start, next.trajectory().duration(), 1e-12);
    // The approach: within the online limits (sampled densely; the generator certifies it).
    for (double t = tau; t < w->start; t += 1e-4) {
      const Setpoint s = f.at(t, nullptr);
      EXPECT_LE(s.omega.norm(), cfg.max_angular_velocity * (1 + 1e-9)) << "case " << c << " t " << t;
      EXPECT_LE(s.alpha.norm(), cfg.max_angular_acceleration * (1 + 1e-9)) << "case " << c << " t " << t;
      EXPECT_LE(s.jerk.norm(), cfg.max_angular_jerk * (1 + 1e-9)) << "case " << c << " t " << t;
    }
    // It meets the plan's first state (q, omega) and the plan then runs exactly as planned.
    const State first = next.trajectory().at(0.0);
    const Setpoint just_before = f.at(w->start - 1e-9, nullptr);
    EXPECT_LE(angular_distance(just_before.q, first.q), 1e-8) << "case " << c;
    EXPECT_LE((just_before.omega - first.omega).norm(), 1e-7) << "case " << c;
    for (int k = 0; k <= 20; ++k) {
      const double x = next.trajectory().duration() * k / 20.0 * (1 - 1e-12);
      const Setpoint s = f.at(w->start + x, nullptr);
      const State p = next.trajectory().at(w->start + x - w->start);
      EXPECT_LE(angular_distance(s.q, p.q), 1e-12) << "case " << c << " x " << x;
      EXPECT_LE((s.omega - p.omega).norm(), 1e-9) << "case " << c << " x " << x;
    }
    // Its rate bounds are certified over any window (approach, plan, tail, and windows across
    // them: a speed change or stop here is planned on proofs, not samples) and hold densely.
    for (int k = 0; k < 6; ++k) {
      double t0 = rng.uniform(tau, w->end + 0.5), t1 = rng.uniform(tau, w->end + 0.5);
      if (k == 0) t0 = tau, t1 = w->end + 0.5;
      if (t1 < t0) std::swap(t0, t1);
      RateBounds b;
      ASSERT_TRUE(f.rate_bounds(t0, t1, b)) << "case " << c << " window " << t0 << " " << t1;
      for (int i = 0; i <= 400; ++i) {
        const Setpoint s = f.at(t0 + (t1 - t0) * i / 400.0, nullptr);
        ASSERT_LE(s.omega.norm(), b.omega * (1 + 1e-9) + 1e-12) << "case " << c << " window " << k;
        ASSERT_LE(s.alpha.norm(), b.alpha * (1 + 1e-9) + 1e-12) << "case " << c << " window " << k;
        ASSERT_LE(s.jerk.norm(), b.jerk * (1 + 1e-9) + 1e-12) << "case " << c << " window " << k;
      }
    }
    // The end: at rest on the plan's last waypoint, and the follower says it is finished.
    const double done = w->end + 1.0;
    ASSERT_TRUE(f.finished(done));
    EXPECT_FALSE(f.finished(w->start));
    const Setpoint end = f.at(done, nullptr);
    const State last = next.trajectory().at(next.trajectory().duration());
    EXPECT_LE(angular_distance(end.q, last.q), 1e-9) << "case " << c;
    EXPECT_LE(end.omega.norm(), 1e-9) << "case " << c;
    EXPECT_EQ(f.counts().plans, 1u);
  }
  std::printf("spliced %zu of %zu plans; %zu refused (no certified approach)\n", count - refused, count, refused);
  // Every state here is within the limits (a certified piece), and the generator certifies every
  // such start (tests/online): no splice may be refused.
  EXPECT_EQ(refused, 0u);
}

TEST(Splice, refused_plans_change_nothing_and_are_counted) {
  test::Random rng;
  const Sampler next = random_plan(rng);
  OnlineConfig cfg = online_limits();
  PlanStore store([&next](const std::string& path) {
    if (path == "missing.yaml") throw std::runtime_error("missing.yaml: cannot open");
    return next;
  });
  EXPECT_EQ(store.load("missing.yaml"), -1);
  EXPECT_EQ(store.counts().failed, 1u);
  EXPECT_NE(store.counts().first_error.find("missing.yaml: cannot open"), std::string::npos);
  for (std::size_t k = 0; k < PlanStore::kMaxPlans; ++k) EXPECT_EQ(store.load("p.yaml"), static_cast<int>(k));
  EXPECT_EQ(store.load("p.yaml"), -1);  // the bound: at most kMaxPlans a run
  EXPECT_EQ(store.counts().loaded, PlanStore::kMaxPlans);
  EXPECT_EQ(store.counts().failed, 2u);
  EXPECT_EQ(store.get(-1), nullptr);
  EXPECT_EQ(store.get(static_cast<int>(PlanStore::kMaxPlans)), nullptr);

  const Eigen::Quaterniond start = rng.rotation();
  for (const bool allow : {false, true}) {
    cfg.allow_plan = allow;
    TargetFollower f(cfg, SamplerOptions{kRate, EulerConvention{}, std::nullopt}, start, &store);
    const Setpoint due = f.at(0.0, nullptr);
    // A refused load reaches the loop with slot -1; without allow_plan every plan is refused.
    EXPECT_FALSE(f.target(plan_line(-1), 0.0, due));
    EXPECT_EQ(f.target(plan_line(0), 0.0, due), allow);
    EXPECT_EQ(f.counts().plans_refused, allow ? 1u : 2u);
    if (!allow) {
      const Setpoint s = f.at(1.0, nullptr);
      EXPECT_LE(angular_distance(s.q, start), 1e-12);  // still holding the start
    }
  }
}

}  // namespace
}  // namespace rotrax::stream
