// The certified joint bounds (src/plan/joint_bounds.hpp, joint_certify.cpp) never fall below the
// joints' ratio max(|rate| / V, sqrt(|acceleration| / A)) found by dense sampling plus
// golden-section refinement of the evaluated trajectory, with the rates from the closed forms of
// chain_rates (joint_timing.cpp: JointMapping's Euler rates, a separate derivation), on random
// segments of every method (bezier, c2, constant-speed and point-to-point slerp, time-warped bezier
// grid intervals), random chains (Tait-Bryan and proper, 2 and 3 joints), limits at both ends of
// their ranges, and paths passing 0.5 degrees, 1.5e-3 rad and 1.05e-3 rad from the singularity and
// through it (refused, never a finite bound below the samples). Where converged, the bound is
// within 0.2 % of the sampled peak (so it is tight enough to time by). Also: the interval formulas
// at a point agree with chain_rates.
// Seeded: ROTRAX_TEST_SEED, ROTRAX_TEST_COUNT (default 120 segments; a tenth under ASan).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "../../src/plan/joint_timing.hpp"
#include "../math/test_support.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/plan.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {
namespace {

constexpr std::size_t kDefaultCount = test::sanitized(120, 12);
constexpr double kMargin = 1e-3;  // kGimbalLockMargin

const EulerConvention kChains[] = {EulerConvention::ZYX, EulerConvention::XYZ, EulerConvention::YZX,
                                   EulerConvention::ZXZ, EulerConvention::XYX, EulerConvention::YXZ};

// The joints' ratio at one state from chain_rates; negative when chain_rates refuses (damped).
double ratio_at(const JointRateLimits& j, const State& st, double* sine = nullptr) {
  ChainRates r;
  const bool ok = chain_rates(j.chain, st.q, st.omega, st.alpha, r);
  if (sine != nullptr) *sine = r.sine;
  if (!ok) return -1.0;
  double rho = 0.0;
  for (std::size_t i = 0; i < j.joints; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    if (j.velocity[i] > 0.0) rho = std::max(rho, std::abs(r.rate[k]) / j.velocity[i]);
    if (j.acceleration[i] > 0.0) rho = std::max(rho, std::sqrt(std::abs(r.accel[k]) / j.acceleration[i]));
  }
  return rho;
}

struct Sampled {
  double peak = 0.0, least_sine = 1.0;
  bool damped = false;
};

// Sup over t in [t0, t1] of f(t) (a state): 2001 samples, then golden-section search around the best.
template <class F>
Sampled sample(const JointRateLimits& j, double t0, double t1, F&& state_at) {
  Sampled s;
  const auto value = [&](double t) {
    double sine = 1.0;
    const double v = ratio_at(j, state_at(std::clamp(t, t0, t1)), &sine);
    s.least_sine = std::min(s.least_sine, sine);
    if (v < 0.0) s.damped = true;
    return v;
  };
  constexpr int kSamples = 2000;
  double best = -1.0, at = t0;
  for (int i = 0; i <= kSamples; ++i) {
    const double t = t0 + (t1 - t0) * i / kSamples, v = value(t);
    if (v > best) best = v, at = t;
  }
  constexpr double g = 0.6180339887498949;
  double a = at - (t1 - t0) / kSamples, b = at + (t1 - t0) / kSamples;
  for (int it = 0; it < 60; ++it) {
    const double c = b - g * (b - a), d = a + g * (b - a), fc = value(c), fd = value(d);
    if (fc > fd) {
      b = d;
    } else {
      a = c;
    }
    best = std::max({best, fc, fd});
  }
  s.peak = best;
  return s;
}

JointRateLimits random_limits(std::mt19937_64& rng, std::size_t k) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  JointRateLimits j;
  j.chain = kChains[k % std::size(kChains)];
  j.joints = j.chain.proper() || k % 2 == 0 ? 3 : 2;
  for (std::size_t i = 0; i < j.joints; ++i) {
    // Both ends of the ranges: max_acceleration in [1e-3, 1e5], velocities from 1e-3 to 1e3; or none.
    const int pick = static_cast<int>((k + i) % 5);
    j.velocity[i] = pick == 0 ? 1e-3 : pick == 1 ? 1e3 : pick == 2 ? 0.0 : 0.1 + 5.0 * u(rng);
    j.acceleration[i] = pick == 0 ? 1e5 : pick == 1 ? 1e-3 : pick == 3 ? 0.0 : 0.5 + 50.0 * u(rng);
    j.name[i] = std::string(1, static_cast<char>('a' + i));
  }
  if (j.velocity[0] == 0.0 && j.acceleration[0] == 0.0) j.velocity[0] = 1.0;
  if (k % 3 == 0) {
    // One limit on one joint (each joint's rate and acceleration bound alone, not hidden by the
    // fastest joint): cycles through the joints and both kinds.
    const std::size_t which = (k / 3) % j.joints;
    const bool rate = (k / 3 / j.joints) % 2 == 0;
    for (std::size_t i = 0; i < j.joints; ++i) j.velocity[i] = j.acceleration[i] = 0.0;
    (rate ? j.velocity : j.acceleration)[which] = rate ? 0.1 + 5.0 * u(rng) : 0.5 + 50.0 * u(rng);
  }
  return j;
}

// Waypoints on the circle that c2 = R e_C draws when the orientation turns about a fixed axis n,
// passing `delta` [rad] from the singularity (c2 = e_A) at its middle waypoint; steps of `step` rad.
std::vector<Eigen::Quaterniond> near_singularity(const JointRateLimits& j, double delta, double step, double roll,
                                                 double beta, int count) {
  const Eigen::Vector3d ea = Eigen::Vector3d::Unit(static_cast<int>(j.chain.axes[0]));
  const Eigen::Vector3d ec = Eigen::Vector3d::Unit(static_cast<int>(j.chain.axes[2]));
  const Eigen::Vector3d side = ea.unitOrthogonal();
  const Eigen::Vector3d n = Eigen::AngleAxisd(beta, side) * ea;          // the turning axis
  const Eigen::Vector3d closest = Eigen::AngleAxisd(-delta, side) * ea;  // delta from e_A, toward n's meridian
  const Eigen::Quaterniond q_star = Eigen::Quaterniond::FromTwoVectors(ec, closest) * Eigen::AngleAxisd(roll, ec);
  std::vector<Eigen::Quaterniond> q;
  for (int i = 0; i < count; ++i) {
    q.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(step * (i - count / 2), n)) * q_star);
  }
  return q;
}

struct Tally {
  std::size_t checked = 0, refused = 0, unbounded = 0, converged = 0;
  double worst_excess = 0.0;  // bound / sampled - 1 where converged
};

void expect_sound(const joint_bounds::RatioResult& r, const Sampled& s, const char* what, std::size_t k, Tally& t,
                  std::uint64_t seed) {
  ++t.checked;
  if (r.singular) {
    ++t.refused;
    EXPECT_LT(r.sine, kMargin) << what << " " << k << " seed " << seed;
    return;
  }
  if (!std::isfinite(r.upper)) {
    ++t.unbounded;  // allowed only next to the singularity
    EXPECT_LT(s.least_sine, 3.0 * kMargin) << what << " " << k << " seed " << seed;
    return;
  }
  ASSERT_FALSE(s.damped) << what << " " << k << ": a finite bound where the samples are damped, seed " << seed;
  // The bound holds exactly; the samples are evaluated in floating point (1e-9 relative covers the
  // closed forms' rounding at a sine of 1e-3).
  EXPECT_GE(r.upper * (1.0 + 1e-9), s.peak) << what << " " << k << " seed " << seed;
  EXPECT_LE(r.lower, r.upper) << what << " " << k << " seed " << seed;
  if (r.upper <= r.lower * (1.0 + 1e-3) && s.peak > 0.0) {
    ++t.converged;
    t.worst_excess = std::max(t.worst_excess, r.upper / s.peak - 1.0);
  }
}

joint_bounds::RatioQuery converge() {
  joint_bounds::RatioQuery q;
  q.limit = std::numeric_limits<double>::infinity();
  q.rel_tol = 1e-3;
  q.singular_below = 0.9999998 * kMargin;
  q.max_boxes = 1u << 14;
  return q;
}

TEST(JointBounds, the_interval_formulas_agree_with_the_closed_forms_at_points) {
  test::Random rnd;
  std::mt19937_64 rng(rnd.seed() + 71);
  std::normal_distribution<double> g;
  for (std::size_t k = 0; k < 2000; ++k) {
    const EulerConvention c = kChains[k % std::size(kChains)];
    const Eigen::Quaterniond q = rnd.rotation();
    const Eigen::Vector3d w(g(rng), g(rng), g(rng)), a(g(rng), g(rng), g(rng));
    ChainRates ref;
    if (!chain_rates(c, q, w, a, ref) || ref.sine < 1e-2) continue;
    joint_bounds::ChainIn<Interval> in;
    const Eigen::Vector3d c2 = joint_bounds::last_axis(c, q);
    for (std::size_t i = 0; i < 3; ++i) {
      const auto e = static_cast<Eigen::Index>(i);
      in.c[i] = point(c2[e]);
      in.omega[i] = point(w[e]);
      in.alpha[i] = point(a[e]);
    }
    const auto out = joint_bounds::chain_rates_of(c, in);
    ASSERT_TRUE(out.ok);
    for (std::size_t i = 0; i < 3; ++i) {
      const auto e = static_cast<Eigen::Index>(i);
      const double tol = 1e-9 * (1.0 + std::abs(ref.rate[e])) / ref.sine;
      // Joint 2 up to its sign eps; the products with it keep eps (checked through the accelerations).
      EXPECT_NEAR(std::abs(mid(out.rate[i])), std::abs(ref.rate[e]), tol) << k << " " << i;
      EXPECT_NEAR(std::abs(mid(out.accel[i])), std::abs(ref.accel[e]), 1e-9 * (1.0 + std::abs(ref.accel[e])) / ref.sine)
          << k << " " << i;
    }
  }
}

TEST(JointBounds, hold_on_random_segments_of_every_method_near_and_at_the_singularity) {
  test::Random rnd;
  std::mt19937_64 rng(rnd.seed() + 73);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t count = test::Random::count(kDefaultCount);
  Tally t;
  for (std::size_t k = 0; k < count; ++k) {
    const JointRateLimits j = random_limits(rng, k);
    // The path: random steps, or a pass 0.5 degrees, 1.5e-3 rad, 1.05e-3 rad from the singularity or through it.
    const int kind = static_cast<int>(k % 6);
    std::vector<Eigen::Quaterniond> q;
    if (kind < 2) {
      q.push_back(rnd.rotation());
      for (int i = 0; i < 3; ++i) {
        q.push_back(q.back() * from_rotvec((kind == 0 ? 0.2 : 1.5) * u(rng) * rnd.rotation().vec().normalized()));
      }
    } else {
      const double delta = kind == 2 ? 0.5 * std::numbers::pi / 180.0 : kind == 3 ? 1.5e-3 : kind == 4 ? 1.05e-3 : 0.0;
      q = near_singularity(j, delta, 0.05 + 0.3 * u(rng), 2.0 * std::numbers::pi * u(rng), 0.3 + 1.0 * u(rng), 4);
    }
    std::vector<double> times{0.0};
    for (std::size_t i = 1; i < q.size(); ++i) times.push_back(times.back() + std::pow(10.0, -2.0 + 3.0 * u(rng)));
    const int method = static_cast<int>((k / 6) % 4);  // bezier, c2, slerp, point-to-point slerp
    Trajectory tr = method == 0   ? Trajectory(Method::bezier, q, times, k % 2 ? Ends::rest : Ends::lecture)
                    : method == 1 ? Trajectory(Method::c2, q, times, k % 2 ? Ends::rest : Ends::natural)
                                  : Trajectory(Method::slerp, q, times);
    if (method == 3) {
      std::vector<double> acc;
      for (std::size_t n = 0; n + 1 < q.size(); ++n) {
        const double h = times[n + 1] - times[n], theta = angular_distance(q[n], q[n + 1]);
        acc.push_back(std::max(1e-9, 4.0 * theta / (h * h) * (1.0 + 2.0 * u(rng))));
      }
      tr = Trajectory(Method::slerp, q, times, acc);
    }
    const char* what = method == 0 ? "bezier" : method == 1 ? "c2" : method == 2 ? "slerp" : "p2p slerp";
    for (std::size_t n = 0; n < tr.segment_count(); ++n) {
      const double t0 = tr.knot_times()[n], t1 = tr.knot_times()[n + 1];
      const Sampled s = sample(j, t0, t1, [&](double tt) { return tr.segment_state(n, (tt - t0) / (t1 - t0)); });
      expect_sound(segment_joint_ratio(tr, n, j, converge()), s, what, k, t, rnd.seed());
    }
  }
  std::printf(
      "joint bounds: %zu segments, %zu refused (singular), %zu unbounded, %zu converged: worst %.3g %% over the "
      "samples\n",
      t.checked, t.refused, t.unbounded, t.converged, 100.0 * t.worst_excess);
  EXPECT_GT(t.refused, 0U);  // the passes through the singularity
  EXPECT_GT(t.converged, t.checked / 2);
  EXPECT_LE(t.worst_excess, 2e-3);
}

TEST(JointBounds, hold_on_the_grid_intervals_of_warped_plans) {
  test::Random rnd;
  std::mt19937_64 rng(rnd.seed() + 79);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t plans = test::Random::count(kDefaultCount) / 20 + 1;
  Tally t;
  for (std::size_t k = 0; k < plans; ++k) {
    JointRateLimits j = random_limits(rng, k);
    const double delta = k % 2 == 0 ? 0.5 * std::numbers::pi / 180.0 : 0.02;
    PlanRequest r;
    r.method = Method::bezier;
    r.ends = Ends::rest;
    r.limits.max_angular_velocity = 2.0;
    r.limits.max_angular_acceleration = 8.0;
    for (const auto& w : near_singularity(j, delta, 0.2, 2.0 * std::numbers::pi * u(rng), 0.5 + u(rng), 5)) {
      r.waypoints.push_back(Waypoint{std::nullopt, w, ""});
    }
    const Trajectory tr = plan(r);  // warped, without joint limits: the bound must hold on any map
    ASSERT_TRUE(tr.warped());
    const TimeMap& m = tr.time_map();
    for (std::size_t i = 0; i + 1 < m.t.size(); i += 7) {
      const Sampled s =
          sample(j, m.t[i], m.t[i + 1], [&](double tt) { return tr.at(std::min(tt, m.t[i + 1] * (1.0 - 1e-15))); });
      expect_sound(warped_joint_ratio(tr, m, i, j, converge()), s, "warped", i, t, rnd.seed());
    }
  }
  std::printf("warped joint bounds: %zu grid intervals, %zu unbounded, %zu converged: worst %.3g %% over the samples\n",
              t.checked, t.unbounded, t.converged, 100.0 * t.worst_excess);
  EXPECT_GT(t.converged, t.checked / 2);
  EXPECT_LE(t.worst_excess, 2e-3);
}

}  // namespace
}  // namespace rotrax
