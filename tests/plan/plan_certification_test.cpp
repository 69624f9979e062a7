// Property test of issue 12: after planning, every limit holds at every instant to
// limit * (1 + 1e-9), on seeded random plans (2-50 waypoints, given and derived times, every
// method and end rule, random limits, a jerk limit in half of the c2 plans), each checked by an
// independent dense sampling of |omega|, |alpha| and |jerk| plus a local refinement (golden section)
// around every sampled local maximum.
// Seed: ROTRAX_TEST_SEED. Count: ROTRAX_PLAN_CERT_COUNT (all shards together), default the issue's
// 100 000 (about 2.1 ms of CPU a plan at load 7, planning ~75 % of it: ~210 s of CPU, ~105 s on 2
// cores). The plans are split over kShards gtest cases (plan c in shard c mod kShards; ctest runs
// them in parallel), each drawing every plan so that plan c is the same for any shard count. In a
// sanitizer build (run-tests.sh's second pass) the default is 500: the same code paths.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "../math/test_support.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {
namespace {

constexpr double kTol = 1.0 + 1e-9;
constexpr std::uint64_t kDefaultCount = test::sanitized(100000, 500);
constexpr std::size_t kShards = 8;

// The maximum of f on [t0, t1] by 24 samples, then golden section on the bracket of every sampled
// local maximum (and the ends).
template <class F>
double dense_max(F&& f, double t0, double t1) {
  constexpr int kN = 24;
  double v[kN + 1];
  for (int k = 0; k <= kN; ++k) v[k] = f(t0 + (t1 - t0) * k / kN);
  double best = std::max(v[0], v[kN]);
  for (int k = 0; k <= kN; ++k) {
    const bool peak = (k == 0 || v[k] >= v[k - 1]) && (k == kN || v[k] >= v[k + 1]);
    if (!peak) continue;
    best = std::max(best, v[k]);
    double a = t0 + (t1 - t0) * std::max(0, k - 1) / kN, b = t0 + (t1 - t0) * std::min(kN, k + 1) / kN;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = f(x1), f2 = f(x2);
    for (int it = 0; it < 40; ++it) {
      if (f1 < f2) {
        a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = f(x2);
      } else {
        b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = f(x1);
      }
    }
    best = std::max({best, f1, f2});
  }
  return best;
}

// One random plan of the property (all of its draws, whether or not it is planned, so that plan c
// is the same for every shard and count).
struct RandomPlan {
  PlanRequest r;
  bool timed = false;
  double step = 0.0;
};
RandomPlan random_plan(test::Random& rnd) {
  RandomPlan p;
  PlanRequest& r = p.r;
  // 2..50 waypoints, log-uniform (short plans are as likely as long ones per octave).
  const auto n = static_cast<std::size_t>(std::floor(std::exp(rnd.uniform(std::log(2.0), std::log(51.0)))));
  p.step = rnd.uniform(0.01, 2.0);  // [rad]
  p.timed = rnd.uniform(0, 1) < 0.5;
  Eigen::Quaterniond q = rnd.rotation();
  double t = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    Waypoint w;
    if (i > 0) {
      const Eigen::Vector3d axis =
          Eigen::Vector3d(rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(-1, 1)).normalized();
      q = q * from_rotvec(axis * rnd.uniform(0.05, 1.0) * p.step);
      t += rnd.uniform(0.05, 2.0);
    }
    w.q = q;
    if (p.timed) w.t = t;
    r.waypoints.push_back(w);
  }
  const double pick = rnd.uniform(0, 1);
  r.method = pick < 1.0 / 3 ? Method::slerp : pick < 2.0 / 3 ? Method::bezier : Method::c2;
  r.ends = rnd.uniform(0, 1) < 0.5 ? Ends::rest : Ends::lecture;
  const double kind = rnd.uniform(0, 1);  // both limits, velocity only, acceleration only
  r.limits.max_angular_velocity = kind < 0.8 ? rnd.uniform(0.2, 5.0) : 0.0;
  r.limits.max_angular_acceleration = kind < 0.6 || kind >= 0.8 ? rnd.uniform(0.5, 20.0) : 0.0;
  r.limits.enforce = rnd.uniform(0, 1) < 0.7 ? Limits::Enforce::stretch : Limits::Enforce::error;
  // c2: a jerk limit in half of the plans (alone when nothing else is limited).
  if (r.method == Method::c2 && rnd.uniform(0, 1) < 0.5) r.limits.max_angular_jerk = rnd.uniform(2.0, 200.0);
  return p;
}

// Shard s of kShards plans and checks plans c = s, s + kShards, ... of the count (ctest runs the
// shards in parallel); together they are the count's plans 0 .. count - 1 of the seed.
class PlanCertification : public ::testing::TestWithParam<std::size_t> {};

TEST_P(PlanCertification, every_limit_holds_at_every_instant_on_random_plans) {
  const std::size_t shard = GetParam();
  test::Random rnd;
  const std::size_t count = static_cast<std::size_t>(test::env_or("ROTRAX_PLAN_CERT_COUNT", kDefaultCount));
  std::size_t mine = 0, refused = 0, checked = 0, uncertified = 0;
  for (std::size_t c = 0; c < count; ++c) {
    const RandomPlan p = random_plan(rnd);
    if (c % kShards != shard) continue;
    ++mine;
    const PlanRequest& r = p.r;
    const bool timed = p.timed;
    const bool a_limited = r.limits.max_angular_acceleration > 0.0;  // slerp too: point-to-point
    const bool j_limited = r.limits.max_angular_jerk > 0.0;
    if (r.limits.max_angular_velocity == 0.0 && !a_limited && !j_limited) continue;  // nothing to certify
    Trajectory tr = [&] {
      try {
        return plan(r);
      } catch (const PlanError& e) {
        if (std::string(e.what()).find("could not certify") != std::string::npos) {
          // Refused rather than emitted uncertified (a De Casteljau step near 180 degrees); counted.
          ++uncertified;
          std::printf("uncertified: plan %zu method %d ends %d timed %d step %.3g\n", c, static_cast<int>(r.method),
                      static_cast<int>(r.ends), timed ? 1 : 0, p.step);
          return Trajectory(Method::slerp, {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()},
                            {0.0, 1.0});
        }
        ++refused;
        EXPECT_TRUE(timed && r.limits.enforce == Limits::Enforce::error) << e.what();
        EXPECT_NE(std::string(e.what()).find("certified peak"), std::string::npos) << e.what();
        return Trajectory(Method::slerp, {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()}, {0.0, 1.0});
      }
    }();
    if (tr.waypoints().size() != r.waypoints.size()) continue;
    ++checked;
    const auto& k = tr.knot_times();
    for (std::size_t s = 0; s < tr.segment_count(); ++s) {
      // Inside the segment (slightly inset: the outgoing segment is used at a knot).
      const double t0 = k[s], t1 = std::nextafter(k[s + 1], k[s]);
      if (r.limits.max_angular_velocity > 0.0) {
        const double w = dense_max([&](double x) { return tr.at(x).omega.norm(); }, t0, t1);
        ASSERT_LE(w, r.limits.max_angular_velocity * kTol)
            << "seed " << rnd.seed() << " plan " << c << " segment " << s << " |omega| method "
            << static_cast<int>(r.method) << " timed " << timed << " ends " << static_cast<int>(r.ends) << " enforce "
            << static_cast<int>(r.limits.enforce);
      }
      if (a_limited) {
        const double a = dense_max([&](double x) { return tr.at(x).alpha.norm(); }, t0, t1);
        ASSERT_LE(a, r.limits.max_angular_acceleration * kTol)
            << "seed " << rnd.seed() << " plan " << c << " segment " << s << " |alpha|";
      }
      if (j_limited) {
        const double j = dense_max([&](double x) { return tr.at(x).jerk.norm(); }, t0, t1);
        ASSERT_LE(j, r.limits.max_angular_jerk * kTol)
            << "seed " << rnd.seed() << " plan " << c << " segment " << s << " |jerk|";
      }
    }
  }
  std::printf("seed %llu shard %zu of %zu: %zu plans certified and checked, %zu refused (given times beyond a limit)\n",
              static_cast<unsigned long long>(rnd.seed()), shard, kShards, checked, refused);
  std::printf("%zu refused as not certifiable\n", uncertified);
  EXPECT_LE(uncertified, mine / 100);  // rare: large turns only
  EXPECT_GT(checked, mine / 2);
}

INSTANTIATE_TEST_SUITE_P(Shards, PlanCertification, ::testing::Range<std::size_t>(0, kShards));

}  // namespace
}  // namespace rotrax
