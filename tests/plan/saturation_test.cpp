// Saturation of derived timings (issue 12 item 2): with derived times and ends: rest, at least 90 %
// of the 1 kHz ticks have max(|omega|/w, |alpha|/a) >= 0.9, on the 1000-waypoint random walk
// (steps about 0.26 rad, w = 2, a = 8), on the demo's waypoints and on random plans (the worst
// fraction is printed). Every tick is also checked against the limits. Seeded (ROTRAX_TEST_SEED);
// the number of random plans from ROTRAX_TEST_COUNT (default 1000, the count; 100 in a
// sanitizer build, the same code paths: about 5 s of CPU in Release, ten times that under ASan).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "../math/test_support.hpp"
#include "rotrax/config/job.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {
namespace {

constexpr std::size_t kPlans = test::sanitized(1000, 100);

PlanRequest request(const std::vector<Eigen::Quaterniond>& q, Method m, double w, double a) {
  PlanRequest r;
  for (const auto& x : q) {
    Waypoint wp;
    wp.q = x;
    r.waypoints.push_back(wp);
  }
  r.method = m;
  r.ends = Ends::rest;
  r.limits.max_angular_velocity = w;
  r.limits.max_angular_acceleration = a;
  return r;
}

std::vector<Eigen::Quaterniond> walk(test::Random& rnd, std::size_t n, double lo, double hi) {
  std::vector<Eigen::Quaterniond> q{rnd.rotation()};
  while (q.size() < n) {
    const Eigen::Vector3d axis =
        Eigen::Vector3d(rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(-1, 1)).normalized();
    q.push_back(q.back() * from_rotvec(axis * rnd.uniform(lo, hi)));
  }
  return q;
}

struct Saturation {
  double fraction = 0.0;  // of the ticks with max(|omega|/w, |alpha|/a) >= 0.9
  double duration = 0.0, bound = 0.0;
  double peak_w = 0.0, peak_a = 0.0;
};

Saturation survey(const Trajectory& tr, const std::vector<Eigen::Quaterniond>& q, double w, double a) {
  Saturation s;
  std::size_t ticks = 0, near = 0;
  for (double t = 0.0; t < tr.duration(); t += 1e-3, ++ticks) {
    const State st = tr.at(t);
    s.peak_w = std::max(s.peak_w, st.omega.norm());
    s.peak_a = std::max(s.peak_a, st.alpha.norm());
    near += std::max(st.omega.norm() / w, st.alpha.norm() / a) >= 0.9 ? 1 : 0;
  }
  s.fraction = static_cast<double>(near) / static_cast<double>(std::max<std::size_t>(ticks, 1));
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < q.size(); ++i) length += angular_distance(q[i], q[i + 1]);
  s.bound = length >= w * w / a ? length / w + w / a : 2.0 * std::sqrt(length / a);
  s.duration = tr.duration();
  return s;
}

TEST(Saturation, the_1000_waypoint_random_walk_keeps_a_limit_within_10_percent_for_90_percent_of_the_ticks) {
  test::Random rnd;
  const auto q = walk(rnd, 1000, 0.2, 0.32);
  const Trajectory tr = plan(request(q, Method::bezier, 2.0, 8.0));
  const Saturation s = survey(tr, q, 2.0, 8.0);
  std::printf("random walk: %.2f s = %.3f x the lower bound %.2f s, saturated %.1f %% of the ticks\n", s.duration,
              s.duration / s.bound, s.bound, 100.0 * s.fraction);
  EXPECT_LE(s.peak_w, 2.0 * (1 + 1e-9));
  EXPECT_LE(s.peak_a, 8.0 * (1 + 1e-9));
  EXPECT_GE(s.fraction, 0.9) << "seed " << rnd.seed();
}

// The demo (config/gimbal_pan_tilt.yaml) without its times: its limits (w = 2, a = 12) and mount.
TEST(Saturation, the_demo_waypoints_with_derived_times_keep_a_limit_within_10_percent_for_90_percent_of_the_ticks) {
  JobConfig job = load_job(std::string(ROTRAX_SOURCE_DIR) + "/config/gimbal_pan_tilt.yaml");
  std::vector<Eigen::Quaterniond> q;
  for (auto& w : job.plan.waypoints) {
    w.t.reset();
    q.push_back(w.q);
  }
  job.plan.ends = Ends::rest;
  const Limits l = job.plan.limits;
  const Trajectory tr = plan(job.plan);
  const Saturation s = survey(tr, q, l.max_angular_velocity, l.max_angular_acceleration);
  std::printf("demo: %.3f s = %.3f x the lower bound %.3f s, saturated %.1f %% of the ticks\n", s.duration,
              s.duration / s.bound, s.bound, 100.0 * s.fraction);
  EXPECT_LE(s.peak_w, l.max_angular_velocity * (1 + 1e-9));
  EXPECT_LE(s.peak_a, l.max_angular_acceleration * (1 + 1e-9));
  EXPECT_GE(s.fraction, 0.9);
}

// Random plans: 2-50 waypoints (log-uniform), steps up to 1.5 rad on random axes, random limits,
// derived times, ends: rest, bezier (warped) and slerp (point-to-point).
TEST(Saturation, random_plans_keep_a_limit_within_10_percent_for_90_percent_of_the_ticks) {
  test::Random rnd;
  const std::size_t count = rnd.count(kPlans);
  double worst = 1.0;
  std::size_t worst_plan = 0;
  for (std::size_t c = 0; c < count; ++c) {
    const auto n = static_cast<std::size_t>(std::floor(std::exp(rnd.uniform(std::log(2.0), std::log(51.0)))));
    const double step = rnd.uniform(0.02, 1.5);
    const auto q = walk(rnd, n, 0.05 * step, step);
    const double w = rnd.uniform(0.2, 5.0), a = rnd.uniform(0.5, 20.0);
    const Method m = rnd.uniform(0, 1) < 0.5 ? Method::bezier : Method::slerp;
    const Trajectory tr = plan(request(q, m, w, a));
    const Saturation s = survey(tr, q, w, a);
    ASSERT_LE(s.peak_w, w * (1 + 1e-9)) << "seed " << rnd.seed() << " plan " << c;
    ASSERT_LE(s.peak_a, a * (1 + 1e-9)) << "seed " << rnd.seed() << " plan " << c;
    if (s.fraction < worst) {
      worst = s.fraction;
      worst_plan = c;
    }
    EXPECT_GE(s.fraction, 0.9) << "seed " << rnd.seed() << " plan " << c << ": " << n << " waypoints, method "
                               << static_cast<int>(m) << ", w " << w << ", a " << a << ", " << s.duration / s.bound
                               << " x the lower bound, warped " << tr.warped();
  }
  std::printf("%zu random plans: the worst saturated %.1f %% of the ticks (plan %zu, seed %llu)\n", count,
              100.0 * worst, worst_plan, static_cast<unsigned long long>(rnd.seed()));
}

}  // namespace
}  // namespace rotrax
