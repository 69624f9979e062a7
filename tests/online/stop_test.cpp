// The online generator's fallback (src/online/stop.hpp: settle alpha at constant world jerk, brake
// about a fixed axis, then the chart plan from rest), checked from outside: the orientation the
// generator returns is the integral of the omega it returns (an independent classical RK4
// integration of q' = omega q / 2 with error control), and the peaks hold when sampled.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "online_support.hpp"

namespace rotrax::test {
namespace {

// q' = omega(t) q / 2 (world omega) with the generator's own omega(t): classical RK4 with step
// doubling (Richardson: two half steps against one full step, local error ~ |half - full| / 15,
// then the extrapolated half + (half - full) / 15 kept). A step is accepted when its error estimate
// is within tol times its share of [t0, t1] (at least 1e-15, the rounding of one step), so the
// accepted estimates sum to at most tol plus rounding; the step grows or shrinks by the usual
// (allowed / error)^(1/5) rule. At least `min_steps` steps, so omega is sampled at least that
// densely (a feature shorter than that could otherwise go unseen by both estimates). Ends after
// 10^7 tries whatever happens (then q is where it got to, and the check fails).
// It replaces a fixed-step RK4 of 2e-4 rad per step (up to 400 000 steps a piece, 185 s under
// ASan): that one's own error reached 0.73 of the allowance on plans with short jerk phases
// (steps set by the angle, not by the time scale of omega); this one's stays below 1e-3 of it.
Eigen::Quaterniond rk4_adaptive(const online::Generator& g, const Eigen::Quaterniond& q0, double t0, double t1,
                                double tol, int min_steps) {
  const auto f = [&](double t, const Eigen::Vector4d& q) {
    const Eigen::Vector3d w = g.at(t).omega;
    const Eigen::Quaterniond d = Eigen::Quaterniond(0.0, w.x(), w.y(), w.z()) * Eigen::Quaterniond(q);
    return Eigen::Vector4d(0.5 * d.coeffs());
  };
  const auto step = [&](double t, const Eigen::Vector4d& q, const Eigen::Vector4d& k1, double h) {
    const Eigen::Vector4d k2 = f(t + 0.5 * h, q + 0.5 * h * k1);
    const Eigen::Vector4d k3 = f(t + 0.5 * h, q + 0.5 * h * k2);
    const Eigen::Vector4d k4 = f(t + h, q + h * k3);
    return Eigen::Vector4d(q + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
  };
  const double L = t1 - t0, h_max = L / min_steps;
  Eigen::Vector4d q = q0.coeffs();
  double t = t0, h = h_max;
  for (long it = 0; t < t1 && it < 10'000'000; ++it) {  // bounded: a non-finite omega ends it
    h = std::min(h, t1 - t);
    const Eigen::Vector4d k1 = f(t, q);
    const Eigen::Vector4d full = step(t, q, k1, h);
    const Eigen::Vector4d mid = step(t, q, k1, 0.5 * h);
    const Eigen::Vector4d half = step(t + 0.5 * h, mid, f(t + 0.5 * h, mid), 0.5 * h);
    const double error = (half - full).norm() / 15.0, allowed = std::max(tol * h / L, 1e-15);
    if (error <= allowed) {
      t = h >= t1 - t ? t1 : t + h;
      q = half + (half - full) / 15.0;
      q.normalize();
    }
    h = std::min(h_max, h * std::clamp(0.9 * std::pow(allowed / std::max(error, 1e-300), 0.2), 0.2, 2.0));
  }
  return Eigen::Quaterniond(q(3), q(0), q(1), q(2));
}

TEST(OnlineStop, the_returned_orientation_is_the_integral_of_the_returned_omega) {
  Random rng;
  std::size_t checked = 0;
  double worst = 0.0;
  for (std::size_t n = 0; n < 20000 && checked < 100; ++n) {
    const Case c = random_case(rng);
    online::Generator g(c.limits);
    const online::Result r = g.update(c.start, c.target);
    if (r == online::Result::uncertified || !g.certificate().stopped) continue;
    ++checked;
    // Along the whole motion in 8 pieces, each integrated from the returned q at its start. The
    // generator integrates to 1e-9 of the angle swept (at least 1 rad): allowed here, 1e-8 of T
    // times the largest sampled |omega| (at least 1e-8 rad).
    const double T = g.duration();
    double w_max = 0.0;
    for (int k = 0; k <= 400; ++k) w_max = std::max(w_max, g.at(T * k / 400.0).omega.norm());
    const double allowed = 1e-8 * std::max(1.0, T * w_max);
    for (int k = 0; k < 8; ++k) {
      const double t0 = T * k / 8.0, t1 = T * (k + 1) / 8.0;
      // The reference's own error: at most 1e-3 of the allowance (plus rounding).
      const Eigen::Quaterniond q = rk4_adaptive(g, g.at(t0).q, t0, t1, 1e-3 * allowed, 100);
      const double d = angular_distance(q, g.at(t1).q);
      worst = std::max(worst, d / allowed * 1e-8);
      ASSERT_LE(d, allowed) << n << " piece " << k;
    }
  }
  std::printf(
      "fallback plans %zu: worst |q - integral of omega| over a piece %.3g rad per 1e-8 of the angle swept (or rad)\n",
      checked, worst);
  EXPECT_GE(checked, 50U);
}

// omega_0 along alpha_0 (no part across u): the settle turns about the fixed axis u, so its
// orientation has a closed form, q(t) = Exp(theta(t) u) q_0 with theta = w t + a t^2 / 2 - J t^3 / 6.
// The integrator must meet it to 1e-9 of the angle swept (at least 1 rad), on sweeps up to the
// largest it accepts (400 rad) and on tiny and huge limits (random_limits spans V 0.05 to 20 rad/s,
// times 0.01 to 10 s; a tenth of the cases are scaled by 1e-3 or 1e3).
TEST(OnlineStop, a_settle_about_a_fixed_axis_is_the_closed_form_rotation) {
  Random rng;
  const std::size_t count = Random::count(400);
  std::size_t checked = 0;
  double worst = 0.0, largest = 0.0;
  for (std::size_t n = 0; n < count; ++n) {
    online::Limits l = random_limits(rng);
    const double scale = n % 10 == 0 ? 1e-3 : (n % 10 == 1 ? 1e3 : 1.0);
    l = {l.max_velocity * scale, l.max_acceleration * scale, l.max_jerk * scale};
    const Eigen::Vector3d u = in_ball(rng, 1.0).normalized();
    const double a = l.max_acceleration * rng.uniform(0.05, 1.0), w = l.max_velocity * rng.uniform(-1.0, 1.0);
    State start;
    start.q = rng.rotation();
    start.omega = w * u;
    start.alpha = a * u;
    // A target a quarter turn across u: the chart plan is far off the line, the fallback is used.
    const online::Target target{start.q * from_rotvec(1.5 * u.unitOrthogonal()), Eigen::Vector3d::Zero()};
    online::Generator g(l);
    if (g.update(start, target) == online::Result::uncertified || !g.certificate().stopped) continue;
    ++checked;
    const double J = l.max_jerk, tau = a / J;
    const auto theta = [&](double t) { return w * t + a * t * t / 2.0 - J * t * t * t / 6.0; };
    // The angle swept: |theta'| = |w + a t - J t^2 / 2| changes sign at most once on [0, tau].
    const double disc = a * a + 2.0 * J * w, root = disc >= 0.0 ? (a - std::sqrt(disc)) / J : -1.0;
    const double sweep =
        root > 0.0 && root < tau ? std::abs(theta(root)) + std::abs(theta(tau) - theta(root)) : std::abs(theta(tau));
    largest = std::max(largest, sweep);
    const double allowed = 1e-9 * std::max(1.0, sweep);
    for (int k = 0; k <= 200; ++k) {
      const double t = tau * k / 200.0 * (1.0 - 1e-12);
      const double d = angular_distance(g.at(t).q, from_rotvec(theta(t) * u) * start.q);
      worst = std::max(worst, d / allowed);
      ASSERT_LE(d, allowed) << n << " t " << t << " of " << tau;
    }
  }
  std::printf("fixed-axis settles %zu (largest sweep %.0f rad): worst |q - closed form| %.3g of the allowance\n",
              checked, largest, worst);
  EXPECT_GE(checked, count / 4);
  EXPECT_GT(largest, 100.0);
}

}  // namespace
}  // namespace rotrax::test
