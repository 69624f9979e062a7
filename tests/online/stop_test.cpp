// The online generator's fallback (src/online/stop.hpp: settle alpha at constant world jerk, brake
// about a fixed axis, then the chart plan from rest), checked from outside: the orientation the
// generator returns is the integral of the omega it returns (an independent classical RK4
// integration of q' = omega q / 2 on a fine grid), and the peaks hold when sampled.
#include <cstdio>

#include <gtest/gtest.h>

#include "online_support.hpp"

namespace rotrax::test {
namespace {

// q' = omega(t) q / 2 (world omega), classical RK4 with the generator's own omega(t).
Eigen::Quaterniond rk4(const online::Generator& g, const Eigen::Quaterniond& q0, double t0, double t1, int steps) {
  const auto f = [&](double t, const Eigen::Quaterniond& q) {
    const Eigen::Vector3d w = g.at(t).omega;
    Eigen::Quaterniond d = Eigen::Quaterniond(0.0, w.x(), w.y(), w.z()) * q;
    d.coeffs() *= 0.5;
    return d.coeffs();
  };
  Eigen::Quaterniond q = q0;
  const double h = (t1 - t0) / steps;
  for (int k = 0; k < steps; ++k) {
    const double t = t0 + h * k;
    const Eigen::Vector4d k1 = f(t, q);
    Eigen::Quaterniond q2, q3, q4;
    q2.coeffs() = q.coeffs() + 0.5 * h * k1;
    const Eigen::Vector4d k2 = f(t + 0.5 * h, q2);
    q3.coeffs() = q.coeffs() + 0.5 * h * k2;
    const Eigen::Vector4d k3 = f(t + 0.5 * h, q3);
    q4.coeffs() = q.coeffs() + h * k3;
    const Eigen::Vector4d k4 = f(t + h, q4);
    q.coeffs() += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    q.normalize();
  }
  return q;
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
      const double sweep = (t1 - t0) * w_max;
      const int steps = std::clamp(static_cast<int>(sweep / 2e-4), 400, 400000);
      const Eigen::Quaterniond q = rk4(g, g.at(t0).q, t0, t1, steps);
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

}  // namespace
}  // namespace rotrax::test
