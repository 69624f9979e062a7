// Helpers for the online generator tests: random limits, states and targets, and an independent
// check of a planned trajectory (dense samples of the returned State plus a local refinement
// around the largest samples; nothing from the generator's own certificate is used).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include <Eigen/Geometry>

#include "../math/test_support.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/online/generator.hpp"

namespace rotrax::test {

inline double log_uniform(Random& rng, double lo, double hi) {
  return std::exp(rng.uniform(std::log(lo), std::log(hi)));
}

inline Eigen::Vector3d in_ball(Random& rng, double radius) {
  // A random direction (from a random rotation's vector part) and a radius of uniform volume.
  Eigen::Vector3d d = rng.rotation().vec();
  while (d.norm() < 1e-3) d = rng.rotation().vec();
  return d.normalized() * radius * std::cbrt(rng.uniform(0.0, 1.0));
}

// V in [0.05, 20] rad/s; the times V/A and A/J (to reach the limits) in [0.01, 10] s.
inline online::Limits random_limits(Random& rng) {
  const double V = log_uniform(rng, 0.05, 20.0);
  const double A = V / log_uniform(rng, 0.01, 10.0);
  return {V, A, A / log_uniform(rng, 0.01, 10.0)};
}

// A state within the limits (|omega| <= V, |alpha| <= A; possibly one from which braking alpha
// overshoots V: the generator then says recovering) and a target: random, or near, or far.
struct Case {
  online::Limits limits;
  State start;
  online::Target target;
};
inline Case random_case(Random& rng) {
  Case c{random_limits(rng), {}, {}};
  c.start.q = rng.rotation();
  const double pick = rng.uniform(0.0, 1.0);
  c.start.omega = pick < 0.1 ? Eigen::Vector3d::Zero() : in_ball(rng, c.limits.max_velocity);
  c.start.alpha = pick < 0.2 ? Eigen::Vector3d::Zero() : in_ball(rng, c.limits.max_acceleration);
  const double where = rng.uniform(0.0, 1.0);
  if (where < 0.6) {
    c.target.q = rng.rotation();
  } else {
    c.target.q = c.start.q * from_rotvec(in_ball(rng, where < 0.8 ? 0.3 : 1e-3));
  }
  if (rng.uniform(0.0, 1.0) < 0.4) c.target.omega = in_ball(rng, c.limits.max_velocity);
  return c;
}

struct Peaks {
  double omega = 0.0, alpha = 0.0, jerk = 0.0;
};

inline Peaks norms(const State& s) { return {s.omega.norm(), s.alpha.norm(), s.jerk.norm()}; }

// Sampled maxima over [0, T] of |omega|, |alpha|, |jerk| (each refined by golden-section search on
// the bracket around its largest sample; the state's own jerk is what is checked, and a
// finite-difference check of that state is in generator_test.cpp).
inline Peaks sampled_peaks(const online::Generator& g, int samples) {
  const double T = g.duration();
  Peaks best;
  std::array<double, 3> t_best{0.0, 0.0, 0.0};
  for (int k = 0; k <= samples; ++k) {
    const double t = T * k / samples;
    const Peaks p = norms(g.at(std::min(t, std::nextafter(T, 0.0))));
    const std::array<double, 3> v{p.omega, p.alpha, p.jerk};
    std::array<double*, 3> b{&best.omega, &best.alpha, &best.jerk};
    for (int i = 0; i < 3; ++i) {
      if (v[i] > *b[i]) {
        *b[i] = v[i];
        t_best[i] = t;
      }
    }
  }
  if (T <= 0.0) return best;
  const double h = T / samples;
  for (int i = 0; i < 3; ++i) {
    const auto f = [&](double t) {
      const Peaks p = norms(g.at(std::clamp(t, 0.0, std::nextafter(T, 0.0))));
      return i == 0 ? p.omega : (i == 1 ? p.alpha : p.jerk);
    };
    double lo = std::max(0.0, t_best[i] - h), hi = std::min(T, t_best[i] + h);
    constexpr double r = 0.6180339887498949;
    double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo), f1 = f(x1), f2 = f(x2);
    for (int it = 0; it < 40; ++it) {
      if (f1 < f2) {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + r * (hi - lo);
        f2 = f(x2);
      } else {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - r * (hi - lo);
        f1 = f(x1);
      }
    }
    double* b = i == 0 ? &best.omega : (i == 1 ? &best.alpha : &best.jerk);
    *b = std::max({*b, f1, f2});
  }
  return best;
}

// The 1-D time-optimal jerk-limited rest-to-rest time over `angle` (the closed-form double S,
// Biagiotti and Melchiorri 2008, sec. 3.4; written here independently of the generator).
inline double double_s_time(double angle, double V, double A, double J) {
  if (angle <= 0.0) return 0.0;
  // Acceleration phase to the peak velocity vp: T_a = vp/A + A/J if vp >= A^2/J else 2 sqrt(vp/J);
  // distance without cruise: vp * T_a. Find the largest vp <= V whose distance <= angle.
  const auto accel_time = [&](double vp) { return vp >= A * A / J ? vp / A + A / J : 2.0 * std::sqrt(vp / J); };
  if (V * accel_time(V) <= angle) return angle / V + accel_time(V);  // cruise at V for (angle - V Ta)/V
  double lo = 0.0, hi = V;
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (lo + hi);
    (m * accel_time(m) <= angle ? lo : hi) = m;
  }
  return 2.0 * accel_time(lo);
}

}  // namespace rotrax::test
