// Certified bounds of a mount's joint rates and accelerations over a piece of path (issue 12
// item 4). Private to src/plan.
//
// The chain (joint_timing.hpp): rotating axes A, B, C, R = R_A(e1) R_B(e2) R_C(e3), Jacobian
// columns c0 = e_A, c1 = R_A(e1) e_B, c2 = R_A(e1) R_B(e2) e_C, omega = J de. Two facts make the
// bound depend on the orientation only through c2 = R(q) e_C (R_C(e3) fixes e_C), the chain's
// last axis in the world:
//   - c1 is orthogonal to c0 and c2 (e_B _|_ e_A; R_B(e2) e_C _|_ e_B), both Tait-Bryan and proper;
//   - so c1 = eps n / sigma with n = c0 x c2, sigma = |n| the singularity sine (Tait-Bryan
//     c0 . c2 = +-sin e2, so sigma = |cos e2|; proper c0 . c2 = cos e2, sigma = |sin e2|), and
//     eps = +-1 constant away from the singularity.
// In the frame (e_A, e_p, e_q), p = A + 1, q = A + 2 cyclic (e_A x e_p = e_q), write c2 = (z, x, y):
// n = (0, -y, x), sigma^2 = x^2 + y^2 (= 1 - z^2, but x^2 + y^2 is far tighter in intervals near
// the singularity, where x and y are small). Solving omega = de1 c0 + de2 c1 + de3 c2 with the
// dual basis (c0 . (c2 x n) = c2 . (n x c0) = n . n = sigma^2; c2 x n = e_A - z c2, n x c0 = (0, x, y)
// for unit c2) and c1's orthogonality:
//   de3 = (x w_p + y w_q) / sigma^2,   de1 = w_A - z de3,   de2 = eps (x w_q - y w_p) / sigma.
// Differentiating the columns (c1 turns with de1 c0, c2 with de1 c0 + de2 c1):
//   alpha = J dde + de1 de2 (c0 x c1) + de3 (de1 c0 + de2 c1) x c2 =: J dde + m, and with
//   g = (x w_q - y w_p) / sigma^2 (= eps de2 / sigma; eps^2 = 1 removes eps from m):
//   c0 x n = (0, -x, -y), n x c2 = (-sigma^2, z x, z y), so b = alpha - m is
//   b = alpha + de1 g (0, x, y) - de3 de1 (0, -y, x) - de3 g (-sigma^2, z x, z y), and dde = J^-1 b:
//   dde3 = (x a_p + y a_q) / sigma^2 + g (de1 - z de3),
//   dde2 = eps ((x a_q - y a_p) / sigma - de1 de3 sigma),
//   dde1 = a_A + de3 (eps de2) sigma - z dde3.
// (The existing closed forms of joint_timing.cpp, chain_rates, are the same map; the test checks
// these against them.) Each formula equals the true value at every true point (the identities
// use |c2| = 1, which holds there), so evaluating it in interval arithmetic (peaks.hpp's outward
// rounding) on boxes containing the true c2, omega, alpha encloses the true rates: the
// fundamental theorem of interval arithmetic (Moore, Kearfott, Cloud 2009, Thm 5.1). Joint 2 is
// enclosed up to the sign eps, constant on any piece that stays off the singularity, so its
// magnitude and its products with de2 (the time warp's a_g x + v_g k) are exact enclosures.
// The enclosure's excess over the true range is O(box width) (linear convergence), with a
// constant ~ 1 / sigma relative near the singularity: certify_ratio below bisects until it decides.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <queue>

#include <Eigen/Geometry>

#include "rotrax/math/euler.hpp"
#include "rotrax/plan/peaks.hpp"

namespace rotrax::joint_bounds {

// Interval helpers (peaks.hpp's outward rounding).
[[nodiscard]] Interval sqr(Interval a) noexcept;
[[nodiscard]] Interval sqrt_of(Interval a) noexcept;  // a.lo >= 0
[[nodiscard]] Interval recip(Interval a) noexcept;    // a.lo > 0
[[nodiscard]] inline double lower_mag(Interval a) noexcept {
  return contains_zero(a) ? 0.0 : std::min(std::abs(a.lo), std::abs(a.hi));
}

// An enclosure of a function and of its derivative (first-order forward mode on intervals: each
// operation's derivative by the product, quotient and chain rules, so `d` encloses the true
// derivative wherever `v` encloses the true value and the inputs' d theirs).
struct Dual {
  Interval v, d;
};
inline Dual operator+(Dual a, Dual b) noexcept { return {a.v + b.v, a.d + b.d}; }
inline Dual operator-(Dual a, Dual b) noexcept { return {a.v - b.v, a.d - b.d}; }
inline Dual operator*(Dual a, Dual b) noexcept { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
[[nodiscard]] inline Dual sqr(Dual a) noexcept { return {sqr(a.v), 2.0 * (a.v * a.d)}; }
[[nodiscard]] inline Dual recip(Dual a) noexcept {  // a.v.lo > 0
  const Interval r = recip(a.v);
  return {r, -(a.d * sqr(r))};
}
[[nodiscard]] inline Dual sqrt_of(Dual a) noexcept {  // a.v.lo > 0
  const Interval r = sqrt_of(a.v);
  return {r, a.d * recip(2.0 * r)};
}
[[nodiscard]] inline Interval value(Interval a) noexcept { return a; }
[[nodiscard]] inline Interval value(Dual a) noexcept { return a.v; }
[[nodiscard]] inline bool finite(Interval a) noexcept { return std::isfinite(a.lo) && std::isfinite(a.hi); }
[[nodiscard]] inline bool finite(Dual a) noexcept { return finite(a.v) && finite(a.d); }

// What a piece of path supplies: component-wise enclosures, world frame, of c2 = R(q) e_C, of
// omega and of alpha over the piece (in one time unit: plan seconds or the geometry's nominal
// ones); T = Interval, or Dual with their time derivatives (d c2/dt = omega x c2, d omega/dt =
// alpha in the world frame, d alpha/dt the jerk).
template <class T>
struct ChainIn {
  std::array<T, 3> c, omega, alpha;
};

// Enclosures of de and dde (joint index 1 up to the sign eps, see the top). ok = false where
// sigma^2's enclosure reaches 0 (the box may hold the singularity) or a value is not finite.
template <class T>
struct ChainOut {
  std::array<T, 3> rate{}, accel{};
  bool ok = true;
};

// The formulas at the top, for either number type.
template <class T>
ChainOut<T> chain_rates_of(EulerConvention chain, const ChainIn<T>& in) noexcept {
  ChainOut<T> out;
  const int a = static_cast<int>(chain.axes[0]), p = (a + 1) % 3, q = (a + 2) % 3;
  const auto ia = static_cast<std::size_t>(a), ip = static_cast<std::size_t>(p), iq = static_cast<std::size_t>(q);
  const T z = in.c[ia], x = in.c[ip], y = in.c[iq];
  const T s2 = sqr(x) + sqr(y);
  if (!(value(s2).lo > 0.0) || !std::isfinite(value(s2).hi)) {
    out.ok = false;
    return out;
  }
  const T inv2 = recip(s2), sig = sqrt_of(s2), isig = recip(sig);
  const auto& w = in.omega;
  const auto& al = in.alpha;
  const T d3 = (x * w[ip] + y * w[iq]) * inv2;
  const T d1 = w[ia] - z * d3;
  const T cross = x * w[iq] - y * w[ip];  // n . omega
  const T g = cross * inv2;               // eps de2 / sigma
  const T d2 = cross * isig;              // eps de2
  const T dd3 = (x * al[ip] + y * al[iq]) * inv2 + g * (d1 - z * d3);
  const T dd2 = (x * al[iq] - y * al[ip]) * isig - d1 * d3 * sig;
  const T dd1 = al[ia] + d3 * d2 * sig - z * dd3;
  out.rate = {d1, d2, d3};
  out.accel = {dd1, dd2, dd3};
  for (std::size_t i = 0; i < 3; ++i) out.ok = out.ok && finite(out.rate[i]) && finite(out.accel[i]);
  return out;
}

// A point value as a box: each component widened by `radius` (the caller's rounding allowance),
// and a point of the unit sphere clipped to [-1, 1].
[[nodiscard]] std::array<Interval, 3> ball(const Eigen::Vector3d& v, double radius) noexcept;
[[nodiscard]] std::array<Interval, 3> clip_unit(std::array<Interval, 3> c) noexcept;
// a x b on enclosures.
[[nodiscard]] std::array<Interval, 3> cross(const std::array<Interval, 3>& a,
                                            const std::array<Interval, 3>& b) noexcept;
// The chain's last column c2 = R(q) e_C for orientation q.
[[nodiscard]] Eigen::Vector3d last_axis(EulerConvention chain, const Eigen::Quaterniond& q) noexcept;

// The centered form (Moore, Kearfott, Cloud 2009, ch. 6; peaks.hpp): for f on a box of half-width r
// around m, with f(m), f'(m) enclosed by `at` and f' over the box by `box.d`,
//   |f(m + s)| <= max(|f(m) - f'(m) r|, |f(m) + f'(m) r|) + r sup |f'(box) - f'(m)|   (|s| <= r),
// an excess O(r^2) (f'(box) - f'(m) is O(r)); never above the box's own |f| enclosure.
[[nodiscard]] double centered_mag(const Dual& box, const Dual& at, double r) noexcept;

// Branch and bound of a scalar ratio over u in [0, 1] (the joints' max over joints of |rate| / V
// and sqrt(|accel| / A): what a uniform time scaling would have to divide the speed by).
//   upper(u0, u1): a certified upper bound over [u0, u1] (infinity where there is none);
//   point(u): the ratio at u (a floating-point value the path attains, for the lower bound) and
//             the singularity sine there (refused below `singular_below`).
// Invariant: result.upper >= the ratio's sup over [0, 1] whenever it is finite (the boxes kept
// cover [0, 1] and each carries a certified bound); lower <= sup up to the point's rounding.
// Stops when upper <= limit (certified within; an infinite limit never stops it), when
// upper <= lower (1 + rel_tol) (converged:
// then upper is a tight bound to scale by), at the box budget, or on a singular point.
struct RatioQuery {
  double limit = 1.0;
  double rel_tol = 1e-3;
  double singular_below = 0.0;
  std::size_t max_boxes = 1u << 16;
};
struct RatioResult {
  double upper = 0.0, lower = 0.0, u = 0.0;  // u: where lower is attained
  bool singular = false;                     // a point within the margin of the singularity, at u
  double sine = 1.0;                         // the least singularity sine seen at points
  std::size_t boxes = 0;                     // boxes bounded (the search's cost)
};

template <class Upper, class Point>
RatioResult certify_ratio(Upper&& upper, Point&& point, const RatioQuery& q) {
  struct Box {
    double u0, u1, upper;
    bool operator<(const Box& o) const noexcept { return upper < o.upper; }
  };
  RatioResult res;
  const auto probe = [&](double u) {
    const auto [value, sine] = point(u);
    res.sine = std::min(res.sine, sine);
    if (sine < q.singular_below) {
      res.singular = true;
      res.u = u;
      return false;
    }
    if (value > res.lower) {
      res.lower = value;
      res.u = u;
    }
    return true;
  };
  if (!probe(0.0) || !probe(1.0)) return res;
  std::priority_queue<Box> open;
  open.push({0.0, 1.0, upper(0.0, 1.0)});
  std::size_t boxes = 1;
  for (;;) {
    const Box b = open.top();
    res.upper = std::max(b.upper, res.lower);
    res.boxes = boxes;
    if ((std::isfinite(q.limit) && res.upper <= q.limit) || res.upper <= res.lower * (1.0 + q.rel_tol) ||
        boxes >= q.max_boxes) {
      return res;
    }
    const double m = 0.5 * (b.u0 + b.u1);
    if (!(m > b.u0 && m < b.u1)) return res;  // one ulp wide: upper stays valid (possibly infinite)
    if (!probe(m)) return res;
    open.pop();
    open.push({b.u0, m, upper(b.u0, m)});
    open.push({m, b.u1, upper(m, b.u1)});
    boxes += 2;
  }
}

}  // namespace rotrax::joint_bounds
