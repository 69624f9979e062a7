// Certified peaks of a derivative norm over a segment: the maximum of |v(u)| for u in [0, 1], with a
// lower bound that is attained and an upper bound that cannot be beaten, refined until they agree
// to a relative tolerance (1e-9 by default). No sample count decides anything.
//
// Method (branch and bound on a second-order bound, the "centered form" of interval analysis,
// Moore, Kearfott, Cloud, "Introduction to Interval Analysis", SIAM 2009, ch. 6 and 8): the caller
// supplies, for any box U = [u0, u1], interval enclosures of v(U) and of its derivative dv/du over U
// (for example by evaluating the curve's formulas in interval arithmetic). For m the midpoint and
// r = (u1 - u0) / 2, Taylor with integral remainder gives for every u in U
//   v(u) = v(m) + v'(m) (u - m) + int_m^u (v'(s) - v'(m)) ds, so
//   |v(u)| <= max(|v(m) - v'(m) r|, |v(m) + v'(m) r|) + r sup_U |v'(U) - v'(m)|
// (|v(m) + v'(m) s| is convex in s, so its maximum over |s| <= r is at an end). The sup of the
// enclosure's box minus v'(m) is O(r), so the bound's excess over the true maximum is O(r^2): the
// number of boxes kept near a maximum stays bounded while they halve (quadratic convergence).
// The lower bound is |v| at box midpoints and at u = 0 and u = 1 (interval-evaluated too, so it is a
// value the curve attains up to the rounding recorded in the enclosure).
//
// Invariant (the contract of certify_peak): upper >= max_{u in [0,1]} |v(u)| always (also when the
// box budget runs out; then the result is marked not converged and upper is just looser), and
// lower <= |v(u_lower)| <= upper. Converged means upper - lower <= rel_tol * lower + abs_tol.
// Early exit (decide mode): with `limit` set the search stops as soon as upper <= limit (certified
// within) or lower > limit (certified beyond), which is what a planner deciding a scale needs.
//
// Interval arithmetic here rounds outward by widening every result by one unit of relative
// rounding (2.3e-16 |x|, one ulp covers a correctly rounded IEEE operation) plus the smallest
// normal number; libm's sin, cos, asin (glibc: < 1 ulp) are widened by 3 ulp.
//
// Generic over the method: any curve that can enclose its derivative vectors on a box can be
// certified (bezier, slerp and c2 below; c2's jerk the same way).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <queue>
#include <vector>

namespace rotrax {

class Trajectory;

struct Interval {
  double lo = 0.0, hi = 0.0;
};

namespace interval_detail {
constexpr double kRel = 2.3e-16;
constexpr double kAbs = std::numeric_limits<double>::min();
inline double down(double x) noexcept { return x - (std::abs(x) * kRel + kAbs); }
inline double up(double x) noexcept { return x + (std::abs(x) * kRel + kAbs); }
}  // namespace interval_detail

inline Interval point(double x) noexcept { return {x, x}; }
inline Interval hull(double a, double b) noexcept { return {std::min(a, b), std::max(a, b)}; }
inline Interval operator+(Interval a, Interval b) noexcept {
  return {interval_detail::down(a.lo + b.lo), interval_detail::up(a.hi + b.hi)};
}
inline Interval operator-(Interval a, Interval b) noexcept {
  return {interval_detail::down(a.lo - b.hi), interval_detail::up(a.hi - b.lo)};
}
inline Interval operator-(Interval a) noexcept { return {-a.hi, -a.lo}; }
inline Interval operator*(Interval a, Interval b) noexcept {
  const double p0 = a.lo * b.lo, p1 = a.lo * b.hi, p2 = a.hi * b.lo, p3 = a.hi * b.hi;
  return {interval_detail::down(std::min(std::min(p0, p1), std::min(p2, p3))),
          interval_detail::up(std::max(std::max(p0, p1), std::max(p2, p3)))};
}
inline Interval operator*(double k, Interval a) noexcept {
  return k >= 0.0 ? Interval{interval_detail::down(k * a.lo), interval_detail::up(k * a.hi)}
                  : Interval{interval_detail::down(k * a.hi), interval_detail::up(k * a.lo)};
}
inline double mag(Interval a) noexcept { return std::max(std::abs(a.lo), std::abs(a.hi)); }
inline double mid(Interval a) noexcept { return 0.5 * (a.lo + a.hi); }
inline bool contains_zero(Interval a) noexcept { return a.lo <= 0.0 && a.hi >= 0.0; }

// A vector in R^3 enclosed component-wise.
struct IVec3 {
  Interval c[3];
};

// What a curve supplies per box [u0, u1] for one norm: enclosures of v and dv/du there.
// ok = false: no enclosure on this box (for example a formula's branch is ambiguous); the box is split.
struct NormEnclosure {
  IVec3 v, dv;
  bool ok = true;
};

struct PeakQuery {
  double rel_tol = 1e-9;
  double abs_tol = 1e-300;  // in the norm's unit: below this a peak counts as zero (holds)
  double limit = std::numeric_limits<double>::infinity();  // decide mode: stop once on one side
  std::size_t max_boxes = 200000;
};

struct PeakResult {
  double lower = 0.0;  // |v(u)| at u (rounding-safe lower bound of the attained value)
  double upper = 0.0;  // >= max |v| on [0, 1]
  double u = 0.0;      // where lower is attained
  bool converged = false;
};

namespace interval_detail {

inline double norm_upper(const IVec3& a) noexcept {
  double s = 0.0;
  for (const auto& c : a.c) s += mag(c) * mag(c);
  return up(up(std::sqrt(s)));
}

// |c + d s| with c, d mid-points, maximized over s = +-r, plus the enclosure radii (rounding).
inline double box_upper(const NormEnclosure& at_mid, const NormEnclosure& box, double r) noexcept {
  double cm[3], dm[3], e_plus = 0.0, e_minus = 0.0, rad = 0.0, dev = 0.0;
  for (int i = 0; i < 3; ++i) {
    cm[i] = mid(at_mid.v.c[i]);
    dm[i] = mid(at_mid.dv.c[i]);
    const double rv = 0.5 * (at_mid.v.c[i].hi - at_mid.v.c[i].lo);
    const double rd = 0.5 * (at_mid.dv.c[i].hi - at_mid.dv.c[i].lo);
    rad += (rv + rd * r) * (rv + rd * r);
    const double p = cm[i] + dm[i] * r, q = cm[i] - dm[i] * r;
    e_plus += p * p;
    e_minus += q * q;
    const double dv = std::max(std::abs(box.dv.c[i].hi - dm[i]), std::abs(box.dv.c[i].lo - dm[i]));
    dev += dv * dv;
  }
  const double lin = std::sqrt(std::max(e_plus, e_minus));
  const double bound = up(up(lin) + up(std::sqrt(rad)) + up(r * up(std::sqrt(dev))));
  return up(up(bound) * (1.0 + 1e-15));  // the few roundings of this sum
}

inline double norm_lower(const IVec3& a) noexcept {
  double s = 0.0;
  for (const auto& c : a.c) {
    const double m = contains_zero(c) ? 0.0 : std::min(std::abs(c.lo), std::abs(c.hi));
    s += m * m;
  }
  return std::max(0.0, down(down(std::sqrt(s))));
}

}  // namespace interval_detail

// The certified maximum of |v(u)| over u in [0, 1]; enclose(u0, u1) -> NormEnclosure.
template <class Enclose>
PeakResult certify_peak(Enclose&& enclose, const PeakQuery& query = {}) {
  using namespace interval_detail;
  struct Box {
    double u0, u1, upper;
    bool operator<(const Box& o) const noexcept { return upper < o.upper; }
  };
  PeakResult res;
  auto probe = [&](double u) {
    const NormEnclosure e = enclose(u, u);
    if (!e.ok) return;
    const double l = norm_lower(e.v);
    if (l > res.lower) {
      res.lower = l;
      res.u = u;
    }
  };
  auto bound = [&](double u0, double u1) {
    const double m = 0.5 * (u0 + u1);
    const NormEnclosure box = enclose(u0, u1);
    if (!box.ok) return std::numeric_limits<double>::infinity();
    const NormEnclosure at_m = enclose(m, m);
    const double direct = norm_upper(box.v);
    if (!at_m.ok) return direct;
    const double l = norm_lower(at_m.v);
    if (l > res.lower) {
      res.lower = l;
      res.u = m;
    }
    return std::min(direct, box_upper(at_m, box, 0.5 * (u1 - u0)));
  };
  probe(0.0);
  probe(1.0);
  std::priority_queue<Box> open;
  constexpr int kStart = 4;
  for (int k = 0; k < kStart; ++k) {
    const double u0 = static_cast<double>(k) / kStart, u1 = static_cast<double>(k + 1) / kStart;
    open.push({u0, u1, bound(u0, u1)});
  }
  std::size_t boxes = kStart;
  for (;;) {
    const Box b = open.top();
    res.upper = std::max(b.upper, res.lower);
    if (res.upper <= res.lower * (1.0 + query.rel_tol) + query.abs_tol) {
      res.converged = true;
      return res;
    }
    if (std::isfinite(query.limit) && (res.upper <= query.limit || res.lower > query.limit)) return res;
    if (boxes >= query.max_boxes) return res;
    const double m = 0.5 * (b.u0 + b.u1);
    if (!(m > b.u0 && m < b.u1)) return res;  // one ulp wide: the rounding floor, upper stays valid
    open.pop();
    open.push({b.u0, m, bound(b.u0, m)});
    open.push({m, b.u1, bound(m, b.u1)});
    boxes += 2;
  }
}

// Which derivative of a trajectory segment (world frame; the norm is frame independent).
// jerk: method c2 only (bezier and slerp: unbounded at waypoints, upper = infinity).
enum class Rate { omega, alpha, jerk };

// Enclosures of omega [rad/s], alpha [rad/s^2] and their u-derivatives on [u0, u1] of segment n
// (bezier and slerp; the same formulas as Trajectory's evaluation, in interval arithmetic to third
// order). Declared here, defined in src/plan/peaks.cpp. For a time-warped trajectory this encloses
// its geometry (u the nominal parameter, rates per nominal second; time_warp.hpp).
struct SegmentEnclosure {
  IVec3 omega, domega, alpha, dalpha;
  bool ok = true;
};
[[nodiscard]] SegmentEnclosure enclose_segment(const Trajectory& tr, std::size_t n, double u0, double u1) noexcept;

// The certified peak of |omega|, |alpha| or (c2 only) |jerk| over segment n; PeakResult::u is the
// segment parameter. Method c2: |omega| and |alpha| are certified like the others (enclose_segment's
// c2 branch), |jerk| by the same branch and bound on enclosures of the jerk and d jerk/du
// (q = base exp(r(u)) on fourth-order interval jets). bezier, slerp: |jerk| has upper = infinity.
// Time-warped segments: the same branch and bound per grid interval of the time map, on the
// geometry's enclosure chained through the map (src/plan/time_warp.cpp).
[[nodiscard]] PeakResult certified_peak(const Trajectory& tr, std::size_t n, Rate rate, const PeakQuery& query = {});

}  // namespace rotrax
