// The certificate's bound at one chart state (src/online/bound.hpp; white box: the profiles of
// the three axes are built by hand and certify_window is asked for the instant window at 0):
// it is never below the exact |omega|, |alpha|, |jerk| of that state (c2::rotvec_motion, the
// chart's own derivatives), and at the chart origin its jerk is exact, |z + (v x w) / 2| when z
// is along v x w (the world-frame bound of bound.hpp; the body-frame one, before session 7, gave
// |z| + 5 |v x w| / 2 there). Count: ROTRAX_TEST_COUNT (default 100000), seed: ROTRAX_TEST_SEED.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "bound.hpp"
#include "online_support.hpp"
#include "rotrax/plan/c2_spline.hpp"

namespace rotrax::test {
namespace {

using online::detail::Peaks;
using online::detail::Profile;

// Three one-phase profiles whose state at t = 0 is (x, v, w) with jerk z; the bound at t = 0.
Peaks bound_at(const Eigen::Vector3d& x, const Eigen::Vector3d& v, const Eigen::Vector3d& w, const Eigen::Vector3d& z) {
  std::array<Profile, 3> axes{};
  for (int i = 0; i < 3; ++i) {
    Profile& p = axes[i];
    p.n = 1;
    p.t[0] = 0.0;
    p.t[1] = 1.0;
    p.p[0] = x(i);
    p.v[0] = v(i);
    p.a[0] = w(i);
    p.j[0] = z(i);
  }
  return online::detail::certify_window(axes, 0.0, 0.0, {INFINITY, INFINITY, INFINITY}, false);
}

Eigen::Vector3d random_vector(Random& rng) { return in_ball(rng, 1.0).normalized() * log_uniform(rng, 1e-3, 1e3); }

TEST(OnlineBound, the_bound_at_a_state_is_never_below_its_exact_peaks_and_is_exact_at_the_chart_origin) {
  Random rng;
  const std::size_t count = Random::count(100000);
  double worst_jerk = 0.0, worst_alpha = 0.0, worst_omega = 0.0, tightest = 0.0;
  for (std::size_t n = 0; n < count; ++n) {
    // theta: near 0, in (0, pi], and past pi (the closed-form coefficients of bound.hpp).
    const double pick = rng.uniform(0.0, 1.0);
    const double theta =
        pick < 0.2 ? log_uniform(rng, 1e-9, 1e-2) : (pick < 0.8 ? rng.uniform(0.0, 3.14159) : rng.uniform(3.2, 9.0));
    const Eigen::Vector3d x = in_ball(rng, 1.0).normalized() * theta;
    const Eigen::Vector3d v = random_vector(rng), w = random_vector(rng);
    Eigen::Vector3d z = random_vector(rng);
    if (n % 4 == 0 && v.cross(w).norm() > 0.0) z = v.cross(w).normalized() * z.norm();
    const c2::Motion m = c2::rotvec_motion(x, v, w, z);
    const Peaks b = bound_at(x, v, w, z);
    SCOPED_TRACE("case " + std::to_string(n) + " seed " + std::to_string(rng.seed()) + " theta " +
                 std::to_string(theta));
    ASSERT_LE(m.omega.norm(), b.omega * (1 + 1e-12));
    ASSERT_LE(m.alpha.norm(), b.alpha * (1 + 1e-12));
    ASSERT_LE(m.jerk.norm(), b.jerk * (1 + 1e-12));
    worst_omega = std::max(worst_omega, m.omega.norm() / b.omega);
    worst_alpha = std::max(worst_alpha, m.alpha.norm() / b.alpha);
    worst_jerk = std::max(worst_jerk, m.jerk.norm() / b.jerk);
    // At the chart origin: the bound is |z| + |v x w| / 2, and exact when z is along v x w.
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    const Peaks b0 = bound_at(zero, v, w, z);
    const double expected = z.norm() + 0.5 * v.cross(w).norm();
    ASSERT_NEAR(b0.jerk, expected, 1e-12 * expected);
    const Eigen::Vector3d jerk0 = c2::rotvec_motion(zero, v, w, z).jerk;
    ASSERT_LE(jerk0.norm(), b0.jerk * (1 + 1e-12));
    if (n % 4 == 0) {
      ASSERT_NEAR(jerk0.norm(), b0.jerk, 1e-12 * b0.jerk);
      tightest = std::max(tightest, jerk0.norm() / b0.jerk);
    }
  }
  std::printf(
      "%zu states: largest exact / bound: omega %.12f alpha %.12f jerk %.12f; at the origin, z along v x w: %.15f\n",
      count, worst_omega, worst_alpha, worst_jerk, tightest);
}

}  // namespace
}  // namespace rotrax::test
