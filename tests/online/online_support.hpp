// Helpers for the online generator tests: random limits, states and targets, and an independent
// check of a planned trajectory (dense samples of the returned State plus a local refinement
// around the largest samples; nothing from the generator's own certificate is used).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>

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

// The time-optimal 1-D jerk-limited velocity change (v0, a0) -> (v1, 0) under |a| <= A, |j| <= J
// (|a0| <= A): time and distance. Written here independently of src/online/profile.cpp: braking a0
// to 0 at once ends at v0 + a0 |a0| / (2 J); the change goes that way or the other (sign s), a
// ramps to a peak a_p (capped at A, with a hold) and back to 0.
struct Change1d {
  double time = 0.0, distance = 0.0;
};
inline Change1d velocity_change_1d(double v0, double a0, double v1, double A, double J) {
  const double s = v1 >= v0 + a0 * std::abs(a0) / (2.0 * J) ? 1.0 : -1.0;
  const double b0 = s * a0, dv = s * (v1 - v0);
  double ap = std::sqrt(std::max(0.0, J * dv + 0.5 * b0 * b0)), hold = 0.0;
  if (ap > A) {
    ap = A;
    hold = std::max(0.0, (dv - (A * A - b0 * b0) / (2.0 * J) - A * A / (2.0 * J)) / A);
  }
  // Three phases of jerk +-J (to ap), 0 (hold), -J (to 0), in the mirrored frame; the distance by
  // the constant-jerk kinematics, phase by phase.
  double v = s * v0, a = b0, x = 0.0;
  const std::array<std::pair<double, double>, 3> ph{
      {{std::abs(ap - b0) / J, ap >= b0 ? J : -J}, {hold, 0.0}, {ap / J, -J}}};
  Change1d c;
  for (const auto& [t, j] : ph) {
    x += t * (v + t * (0.5 * a + t * j / 6.0));
    v += t * (a + 0.5 * t * j);
    a += t * j;
    c.time += t;
  }
  c.distance = s * x;
  return c;
}

// The fastest 1-D jerk-limited motion from (0, v0, a0) to (d, vT, 0) (|v| <= V, |a| <= A,
// |j| <= J) of the standard 7-phase family: velocity change to a cruise velocity vc, cruise at vc,
// velocity change to vT. vc is scanned on 401 points of [-V, V]: where the two changes alone
// cover d (no cruise) the root is bisected to 1e-13 of V; the best cruising point is refined by a
// golden-section search between its neighbours. The generator plans each axis in this family too
// (profile.hpp). Its time is the 1-D optimum when the optimum has this form (it does from rest,
// the double S); profiles that reverse the acceleration twice without a = 0 in between (Ruckig's
// UDUD) are not in it, so in rare cases this is above the true 1-D optimum.
inline double fastest_1d(double d, double v0, double a0, double vT, double V, double A, double J) {
  // Time with the cruise at vc that covers the rest of d (INFINITY if the cruise would go backwards).
  const auto total = [&](double vc, double* gap) {
    const Change1d c1 = velocity_change_1d(v0, a0, vc, A, J), c2 = velocity_change_1d(vc, 0.0, vT, A, J);
    *gap = d - c1.distance - c2.distance;
    const double cruise = *gap == 0.0 ? 0.0 : (vc != 0.0 && *gap / vc >= 0.0 ? *gap / vc : INFINITY);
    return c1.time + c2.time + cruise;
  };
  constexpr int kN = 400;
  double best = INFINITY, prev_gap = 0.0;
  int best_i = -1;
  const auto vc_at = [&](int i) { return -V + 2.0 * V * i / kN; };
  for (int i = 0; i <= kN; ++i) {
    double gap = 0.0;
    const double t = total(vc_at(i), &gap);
    if (t < best) {
      best = t;
      best_i = i;
    }
    if (i > 0 && (gap > 0.0) != (prev_gap > 0.0)) {
      double lo = vc_at(i - 1), hi = vc_at(i), glo = prev_gap, g = 0.0;
      for (int it = 0; it < 200 && hi - lo > 1e-13 * V; ++it) {
        const double m = 0.5 * (lo + hi);
        (void)total(m, &g);
        if ((g > 0.0) == (glo > 0.0)) {
          lo = m;
          glo = g;
        } else {
          hi = m;
        }
      }
      const Change1d c1 = velocity_change_1d(v0, a0, 0.5 * (lo + hi), A, J);
      const Change1d c2 = velocity_change_1d(0.5 * (lo + hi), 0.0, vT, A, J);
      best = std::min(best, c1.time + c2.time);  // the root: the two changes cover d
    }
    prev_gap = gap;
  }
  if (best_i >= 0) {
    double lo = vc_at(std::max(0, best_i - 1)), hi = vc_at(std::min(kN, best_i + 1)), g = 0.0;
    constexpr double r = 0.6180339887498949;
    for (int it = 0; it < 60; ++it) {
      const double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
      const double f1 = total(x1, &g), f2 = total(x2, &g);
      best = std::min({best, f1, f2});
      (f1 < f2 ? hi : lo) = f1 < f2 ? x2 : x1;
    }
  }
  return best;
}

// Issue 14's reference for the general time: the fastest 1-D motion along the geodesic from the
// start to the target, from the start's components of omega and alpha along it to the target's
// component of omega along it (the sideways parts ignored). Why it bounds every motion from below
// (the argument, and where it stops being a proof): let d(t) be the angle from q(t) to the target
// and n(t) the world axis of the geodesic from q(t) to it (q_T = Exp(d n) q). Then d' = -n.omega
// (|d'| <= |omega|), and d'' = -n.alpha + c with c >= 0: the sideways part of omega only adds the
// centripetal term c (the spheres of constant angle about the target are convex for d < pi), so
// it never brings the target closer. In R^3 the same holds with a fixed n (the projection of any
// motion on the line through the target is a 1-D motion within the limits), and there the
// reference is a proof; on SO(3) the argument covers omega and alpha, not the jerk (the third
// derivative of d carries a curvature term of either sign). Reported, never asserted against 1.5.
inline double geodesic_reference(const State& start, const Eigen::Quaterniond& qT, const Eigen::Vector3d& omega_T,
                                 const online::Limits& l) {
  Eigen::Quaterniond qt = qT;
  if (qt.dot(start.q) < 0.0) qt.coeffs() = -qt.coeffs();
  const Eigen::Vector3d r = to_rotvec(qt * start.q.conjugate());  // world rotation vector to the target
  const double d = r.norm();
  // With no direction (at the target already) the start's own omega direction is the line.
  const Eigen::Vector3d n =
      d > 0.0 ? Eigen::Vector3d(r / d)
              : (start.omega.norm() > 0.0 ? Eigen::Vector3d(start.omega.normalized()) : Eigen::Vector3d::UnitX());
  const double V = l.max_velocity, A = l.max_acceleration, J = l.max_jerk;
  const double v0 = std::clamp(n.dot(start.omega), -V, V), a0 = std::clamp(n.dot(start.alpha), -A, A);
  return fastest_1d(d, v0, a0, std::clamp(n.dot(omega_T), -V, V), V, A, J);
}

// |omega_0 across the geodesic to the target| / |omega_0| (0 at rest or with no direction).
inline double sideways_share(const State& start, const Eigen::Quaterniond& qT) {
  Eigen::Quaterniond qt = qT;
  if (qt.dot(start.q) < 0.0) qt.coeffs() = -qt.coeffs();
  const Eigen::Vector3d r = to_rotvec(qt * start.q.conjugate());
  const double w = start.omega.norm();
  if (w == 0.0 || r.norm() == 0.0) return 0.0;
  const Eigen::Vector3d n = r.normalized();
  return (start.omega - n.dot(start.omega) * n).norm() / w;
}

// A second lower bound, a proof: the world omega must change from omega_0 to omega_T, and with d
// the unit direction of omega_T - omega_0, s(t) = d.omega(t) has s' = d.alpha (|s'| <= A) and
// s'' = d.jerk (|s''| <= J) exactly (world frame: alpha = omega', jerk = alpha'). So no motion is
// faster than the 1-D time-optimal velocity change from (d.omega_0, d.alpha_0) to (d.omega_T, 0).
// It holds the sideways velocity that geodesic_reference ignores (0 when omega_0 = omega_T).
inline double velocity_change_bound(const State& start, const Eigen::Vector3d& omega_T, const online::Limits& l) {
  const Eigen::Vector3d dw = omega_T - start.omega;
  if (dw.norm() == 0.0) return 0.0;
  const Eigen::Vector3d d = dw.normalized();
  const double A = l.max_acceleration;
  return velocity_change_1d(d.dot(start.omega), std::clamp(d.dot(start.alpha), -A, A), d.dot(omega_T), A, l.max_jerk)
      .time;
}

// The time-optimal 1-D motion from (x0, v0) to (0, v1) with |x''| <= A and |x'| <= V (|v0|,
// |v1| <= V), no jerk limit (so a lower bound of every jerk-limited one): bang-bang, a at +A then
// -A (s = +1) or the mirror (s = -1). With D = -s x0, w0 = s v0, w1 = s v1 the peak is
// vp = sqrt(A D + (w0^2 + w1^2) / 2), feasible when vp >= max(w0, w1); then T = (2 vp - w0 - w1) / A,
// or with vp capped at V a cruise over the rest of D. The optimum is the faster feasible one (one
// of the two always is).
inline double double_integrator_time(double x0, double v0, double v1, double A, double V) {
  double best = INFINITY;
  for (const double s : {1.0, -1.0}) {
    const double D = -s * x0, w0 = s * v0, w1 = s * v1;
    const double vp2 = A * D + 0.5 * (w0 * w0 + w1 * w1);
    if (vp2 < 0.0) continue;
    const double vp = std::sqrt(vp2);
    if (vp < std::max(w0, w1) * (1.0 - 1e-12) - 1e-300) continue;
    const double T = vp <= V ? (2.0 * vp - w0 - w1) / A
                             : (2.0 * V - w0 - w1) / A + (D - (2.0 * V * V - w0 * w0 - w1 * w1) / (2.0 * A)) / V;
    best = std::min(best, T);
  }
  return best;
}

// A third lower bound, a proof on SO(3): the return from a sideways start. Let
// g(t) = q(t) q_T^-1 (unit quaternion, sign with g_w(0) >= 0). With world omega and alpha,
// g' = (0, omega) g / 2 and, since (0, omega)(0, omega) = (-|omega|^2, 0),
// g'' = (0, alpha) g / 2 - |omega|^2 g / 4. For a fixed unit p let y = 2 p.vec(g) (2 sin(d/2) for
// p along the axis to the target, d the angle). Then y' = p.vec((0, omega) g), so |y'| <= |omega| <= V,
// and y'' = p.vec((0, alpha) g) - (|omega|^2 / 4) y, so |y''| <= A + V^2 |y| / 4 (|vec(x g)| <= |x|).
// At the end g = +-1 and omega = omega_T: y = 0, y' = +-p.omega_T (the sign unknown: the faster of
// the two is taken). While |y| <= Y, |y''| <= A + V^2 Y / 4, so the motion takes at least
// double_integrator_time(y0, y0', y'(T), A + V^2 Y / 4, V); if |y| passes Y it takes at least
// (2 Y - |y0|) / V (out to Y and back at |y'| <= V). So T >= the smaller of the two, for every
// Y >= |y0|; |y| <= 2 always, so at Y = 2 only the first counts. The larger of those over Y
// (bisection for the crossing: the first decreases in Y, the second increases) and over the
// directions p (to the target, omega_0, omega_0 across it, and 7 fixed ones) is the bound. It
// holds the cost of a sideways start that the reference ignores: at the target moving sideways
// at w towards a target at rest, the reference is 0 and the velocity-change bound about w / A;
// this one is about (1 + sqrt 2) w / A (brake, then come back over the drift w^2 / (2 A)).
inline double return_bound(const State& start, const Eigen::Quaterniond& qT, const Eigen::Vector3d& omega_T,
                           const online::Limits& l) {
  Eigen::Quaterniond g = start.q.normalized() * qT.normalized().conjugate();
  if (g.w() < 0.0) g.coeffs() = -g.coeffs();
  const double V = l.max_velocity, A = std::max(l.max_acceleration, start.alpha.norm());
  const Eigen::Vector3d& w = start.omega;
  const Eigen::Quaterniond wg = Eigen::Quaterniond(0.0, w.x(), w.y(), w.z()) * g;  // (0, omega) g
  const Eigen::Vector3d across = g.vec().norm() > 0.0
                                     ? Eigen::Vector3d(w - w.dot(g.vec().normalized()) * g.vec().normalized())
                                     : Eigen::Vector3d::Zero();
  const std::array<Eigen::Vector3d, 10> dirs{g.vec(),
                                             w,
                                             across,
                                             Eigen::Vector3d::UnitX(),
                                             Eigen::Vector3d::UnitY(),
                                             Eigen::Vector3d::UnitZ(),
                                             Eigen::Vector3d(1, 1, 1),
                                             Eigen::Vector3d(1, -1, 1),
                                             Eigen::Vector3d(1, 1, -1),
                                             Eigen::Vector3d(-1, 1, 1)};
  double best = 0.0;
  for (Eigen::Vector3d p : dirs) {
    if (!(p.norm() > 0.0)) continue;
    p.normalize();
    const double y0 = 2.0 * p.dot(g.vec()), v0 = std::clamp(p.dot(wg.vec()), -V, V);
    const double v1 = std::min(std::abs(p.dot(omega_T)), V);
    const auto inside = [&](double Y) {
      const double a = A + V * V * Y / 4.0;
      return std::min(double_integrator_time(y0, v0, v1, a, V), double_integrator_time(y0, v0, -v1, a, V));
    };
    const auto escape = [&](double Y) { return (2.0 * Y - std::abs(y0)) / V; };
    double b = inside(2.0);
    double lo = std::abs(y0), hi = 2.0;
    if (lo < hi && inside(lo) >= escape(lo)) {
      for (int it = 0; it < 60; ++it) {
        const double m = 0.5 * (lo + hi);
        (inside(m) >= escape(m) ? lo : hi) = m;
      }
      b = std::max(b, std::min(inside(lo), escape(lo)));
    }
    best = std::max(best, b);
  }
  return best;
}

}  // namespace rotrax::test
