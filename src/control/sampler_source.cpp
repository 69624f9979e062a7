// SamplerSource's certified per-segment bounds and their range maxima
// (rotrax/control/sampler_source.hpp).
#include "rotrax/control/sampler_source.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "rotrax/plan/peaks.hpp"
#include "rotrax/plan/time_warp.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {

namespace {

RateBounds max_of(const RateBounds& a, const RateBounds& b) noexcept {
  return {std::max(a.omega, b.omega), std::max(a.alpha, b.alpha), std::max(a.jerk, b.jerk)};
}

// Bounds per segment, the way the time warp bounds its grid (src/plan/time_warp.cpp). On each
// eighth of a segment (a part) one interval enclosure (peaks.hpp, enclose_segment: the curve's
// formulas in outward-rounded interval arithmetic) bounds the geometry's |omega_g|, |alpha_g| and
// their u-derivatives; between K + 1 grid points a Lipschitz bound
//   |g| <= (|g_j| + |g_j+1|) / 2 + (span / 2) sup |dg/dt|   on each grid interval
// combines exact point values with that enclosure (point values are floating-point evaluations,
// covered by a relative 1e-12 of the enclosed magnitude, and the whole by another 1e-12).
// Unwarped (plan time = nominal time, K = 32): g = omega_g, alpha_g directly; where a part's
// Lipschitz bound is more than 10 % above its grid values (a loose derivative enclosure), the
// part's certified sup (branch and bound to 5 %) caps it.
// Time-warped (time_warp.hpp; K its grid): on grid interval i the rate r = dtau/dt is linear in t
// and k = d2tau/dt2 constant, omega = omega_g r, alpha = alpha_g r^2 + omega_g k, so (h the
// nominal duration, W, A, Lw, La the part's enclosures of |omega_g|, |alpha_g|, |d omega_g/du|,
// |d alpha_g/du|, r the larger end rate)
//   |d omega/dt| <= A r^2 + W |k|,   |d alpha/dt| <= (La / h) r^3 + 3 A r |k|,
// and the point values are the warped omega, alpha at the interval's ends (the warp may cancel
// the geometry's tangential acceleration, so they are taken as vectors, not bounded by parts).
// false when a part has no enclosure (the caller then certifies by branch and bound).
constexpr std::size_t kGroups = 8;
constexpr std::size_t kGrid = 32;
constexpr std::size_t kMaxPart = 64;  // grid intervals per part this code handles
constexpr double kPoint = 1e-12;

struct PartBounds {
  double w = 0.0, a = 0.0, lw = 0.0, la = 0.0;
};

bool part_bounds(const Trajectory& tr, std::size_t n, double u0, double u1, PartBounds& p) {
  using interval_detail::norm_upper;
  const SegmentEnclosure e = enclose_segment(tr, n, u0, u1);
  if (!e.ok) return false;
  p = {norm_upper(e.omega), norm_upper(e.alpha), norm_upper(e.domega), norm_upper(e.dalpha)};
  return std::isfinite(p.w + p.a + p.lw + p.la);
}

// The certified sup of |omega_g| (or |alpha_g|) on [u0, u1] of segment n, to 5 % (branch and
// bound, peaks.hpp).
double part_peak(const Trajectory& tr, std::size_t n, double u0, double u1, bool omega) {
  PeakQuery q;
  q.rel_tol = 0.05;
  q.max_boxes = 512;
  const double len = u1 - u0;
  return certify_peak(
             [&](double a, double c) {
               const SegmentEnclosure e = enclose_segment(tr, n, u0 + a * len, c >= 1.0 ? u1 : u0 + c * len);
               NormEnclosure r;
               r.ok = e.ok;
               r.v = omega ? e.omega : e.alpha;
               r.dv = omega ? e.domega : e.dalpha;
               for (auto& c3 : r.dv.c) c3 = len * c3;  // d/da = len d/du
               return r;
             },
             q)
      .upper;
}

bool unwarped_bounds(const Trajectory& tr, std::size_t n, RateBounds& b) {
  const double d = 1.0 / static_cast<double>(kGrid);
  constexpr std::size_t per = kGrid / kGroups;
  for (std::size_t g = 0; g < kGroups; ++g) {
    const double u0 = static_cast<double>(g * per) * d,
                 u1 = g + 1 == kGroups ? 1.0 : static_cast<double>((g + 1) * per) * d;
    PartBounds p;
    if (!part_bounds(tr, n, u0, u1, p)) return false;
    double wv[per + 1], av[per + 1], w_top = 0.0, a_top = 0.0;
    for (std::size_t j = 0; j <= per; ++j) {
      const State st = tr.geometry_state(n, j == per ? u1 : u0 + static_cast<double>(j) * d);
      wv[j] = st.omega.norm();
      av[j] = st.alpha.norm();
      w_top = std::max(w_top, wv[j]);
      a_top = std::max(a_top, av[j]);
    }
    double w_lip = 0.0, a_lip = 0.0;
    for (std::size_t j = 0; j < per; ++j) {
      w_lip = std::max(w_lip, 0.5 * (wv[j] + wv[j + 1]) + 0.5 * d * p.lw + kPoint * p.w);
      a_lip = std::max(a_lip, 0.5 * (av[j] + av[j + 1]) + 0.5 * d * p.la + kPoint * p.a);
    }
    double w = std::min(p.w, w_lip), a = std::min(p.a, a_lip);
    if (w > 1.1 * w_top + 1e-12) w = std::min(w, part_peak(tr, n, u0, u1, true));
    if (a > 1.1 * a_top + 1e-12) a = std::min(a, part_peak(tr, n, u0, u1, false));
    b.omega = std::max(b.omega, w);
    b.alpha = std::max(b.alpha, a);
  }
  b.omega *= 1.0 + 1e-12;
  b.alpha *= 1.0 + 1e-12;
  return true;
}

bool warped_bounds(const Trajectory& tr, std::size_t n, RateBounds& b) {
  const TimeMap& m = tr.time_map();
  const std::size_t k = m.per_segment;
  const std::size_t groups = k % kGroups == 0 ? kGroups : 1;
  if (k / groups > kMaxPart) return false;
  const double d = 1.0 / static_cast<double>(k), h = tr.nominal_duration(n);
  State prev = tr.geometry_state(n, 0.0);
  for (std::size_t g = 0; g < groups; ++g) {
    const std::size_t j0 = g * (k / groups), j1 = (g + 1) * (k / groups);
    PartBounds p;
    if (!part_bounds(tr, n, static_cast<double>(j0) * d, g + 1 == groups ? 1.0 : static_cast<double>(j1) * d, p)) {
      return false;
    }
    for (std::size_t j = j0; j < j1; ++j) {
      const State next = tr.geometry_state(n, j + 1 == k ? 1.0 : static_cast<double>(j + 1) * d);
      const std::size_t i = n * k + j;
      const double span = m.t[i + 1] - m.t[i];
      const double r0 = m.rate[i], r1 = m.rate[i + 1], r = std::max(r0, r1);
      const double kk = span > 0.0 ? (r1 - r0) / span : 0.0, ak = std::abs(kk);
      const double w0 = (prev.omega * r0).norm(), w1 = (next.omega * r1).norm();
      const double a0 = (prev.alpha * (r0 * r0) + prev.omega * kk).norm();
      const double a1 = (next.alpha * (r1 * r1) + next.omega * kk).norm();
      const double dw = p.a * r * r + p.w * ak, da = p.la / h * r * r * r + 3.0 * p.a * r * ak;
      const double margin_w = kPoint * p.w * r, margin_a = kPoint * (p.a * r * r + p.w * ak);
      b.omega = std::max(b.omega, std::min(p.w * r, 0.5 * (w0 + w1) + 0.5 * span * dw + margin_w));
      b.alpha = std::max(b.alpha, std::min(p.a * r * r + p.w * ak, 0.5 * (a0 + a1) + 0.5 * span * da + margin_a));
      prev = next;
    }
  }
  b.omega *= 1.0 + 1e-12;
  b.alpha *= 1.0 + 1e-12;
  return true;
}

bool segment_bounds(const Trajectory& tr, std::size_t n, RateBounds& b) {
  return tr.warped() ? warped_bounds(tr, n, b) : unwarped_bounds(tr, n, b);
}

}  // namespace

SamplerSource::SamplerSource(Sampler sampler) : sampler_(std::move(sampler)) {
  const Trajectory& tr = sampler_.trajectory();
  const std::size_t n = tr.segment_count();
  leaves_ = 1;
  while (leaves_ < n) leaves_ *= 2;
  tree_.assign(2 * leaves_, RateBounds{});
  PeakQuery q;
  q.rel_tol = 0.05;  // the upper bound is valid at any tolerance; a speed change needs no more
  q.max_boxes = 512;
  for (std::size_t i = 0; i < n; ++i) {
    RateBounds& b = tree_[leaves_ + i];
    b.jerk = std::numeric_limits<double>::infinity();  // bezier and slerp: unbounded at the waypoints
    if (tr.method() == Method::c2) b.jerk = certified_peak(tr, i, Rate::jerk, q).upper;
    if (tr.method() == Method::slerp || !segment_bounds(tr, i, b)) {
      b.omega = certified_peak(tr, i, Rate::omega, q).upper;  // slerp: closed form
      b.alpha = certified_peak(tr, i, Rate::alpha, q).upper;
    }
  }
  for (std::size_t i = leaves_ - 1; i >= 1; --i) tree_[i] = max_of(tree_[2 * i], tree_[2 * i + 1]);
}

bool SamplerSource::rate_bounds(double t0, double t1, RateBounds& out) const noexcept {
  const Trajectory& tr = sampler_.trajectory();
  if (tr.segment_count() == 0 || !(t0 <= t1)) return false;
  // Segments whose time span meets [t0, t1] (a knot belongs to both of its segments).
  std::size_t lo = tr.segment_at(t0), hi = tr.segment_at(t1);
  const std::vector<double>& knots = tr.knot_times();
  if (lo > 0 && t0 <= knots[lo]) --lo;
  if (hi + 1 < tr.segment_count() && t1 >= knots[hi + 1]) ++hi;
  RateBounds r;
  for (std::size_t a = lo + leaves_, b = hi + leaves_ + 1; a < b; a /= 2, b /= 2) {
    if (a & 1U) r = max_of(r, tree_[a++]);
    if (b & 1U) r = max_of(r, tree_[--b]);
  }
  // |omega| (and |alpha| where the segment's jerk is bounded: c2) on the window's share of its
  // first and last segment, from the values at that share's ends: within a segment omega is
  // continuous and |d omega / dt| = |alpha| <= A (the segment's bound; world frame, where alpha is
  // the derivative of omega), so on [a, b]
  //   |omega(t)| <= min(|omega(a)| + A (t - a), |omega(b)| + A (b - t)) <= (|omega(a)| + |omega(b)| + A (b - a)) / 2,
  // and the same for alpha with the jerk bound (bezier's and slerp's alpha may jump inside a
  // segment: their jerk bound is infinite, and their |alpha| keeps the segment's bound). A short
  // window (a stop covers milliseconds of plan time) is then bounded by its own motion, not by the
  // segment's peaks. The point values are floating-point evaluations: covered by a relative 1e-12
  // of the segment's bounds (over the times' magnitude too). Interior segments keep the tree's.
  const auto local = [&](std::size_t n) {
    const RateBounds& seg = tree_[leaves_ + n];
    const double k0 = knots[n], k1 = knots[n + 1], h = k1 - k0;
    const double a = std::clamp(t0, k0, k1), b = std::clamp(t1, k0, k1);
    RateBounds l = seg;
    if (!(h > 0.0) || !std::isfinite(seg.alpha)) return l;
    const State sa = tr.segment_state(n, (a - k0) / h), sb = tr.segment_state(n, (b - k0) / h);
    const double span = std::abs(k1) + h;
    l.omega = std::min(seg.omega, 0.5 * (sa.omega.norm() + sb.omega.norm() + seg.alpha * (b - a)) +
                                      1e-12 * (seg.omega + seg.alpha * span));
    if (std::isfinite(seg.jerk)) {
      l.alpha = std::min(seg.alpha, 0.5 * (sa.alpha.norm() + sb.alpha.norm() + seg.jerk * (b - a)) +
                                        1e-12 * (seg.alpha + seg.jerk * span));
    }
    return l;
  };
  RateBounds w = lo == hi ? local(lo) : max_of(local(lo), local(hi));
  if (hi > lo + 1) {
    for (std::size_t a = lo + 1 + leaves_, b = hi + leaves_; a < b; a /= 2, b /= 2) {
      if (a & 1U) w = max_of(w, tree_[a++]);
      if (b & 1U) w = max_of(w, tree_[--b]);
    }
  }
  if (!std::isnan(w.omega)) r.omega = std::min(r.omega, w.omega);
  if (!std::isnan(w.alpha)) r.alpha = std::min(r.alpha, w.alpha);
  out = r;
  return true;
}

}  // namespace rotrax
