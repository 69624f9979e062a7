// SamplerSource::brake_rate (rotrax/control/sampler_source.hpp): how hard a stop without a jerk
// limit may brake along a planned path, certified with the direction of the path's own alpha.
//
// A stop at rate s (plan time tau advances at s) braking at s' = -b commands
//   alpha(t) = alpha_p(tau) s^2 - omega_p(tau) b,   s in [0, s0], b in [0, D]
// (time_scale.hpp). The norm bounds of scale_bounds take |alpha_p| s^2 + |omega_p| b <= A, but a
// path's own alpha at speed is mostly along omega (a time-optimal plan speeding up or slowing
// down), and braking cancels that part: the time-optimal stop along the demo's path is within 1 %
// of the 1-D minimal, the norm bounds' 1.6 x (tests/control/speed_bounds_test.cpp).
// Here the stretch of plan time the stop covers is cut into pieces on which alpha_p is continuous
// (a segment; for a time-warped bezier, a grid interval of its time map, where the map's d2tau/dt2
// steps). On a piece with midpoint m and half-width w, with a = alpha_p(m), v = omega_p(m)
// (evaluated), |d omega_p/dtau| <= A_seg (the segment's certified |alpha| bound) and
// |d alpha_p/dtau| <= J_piece (below):
//   |alpha(t)| <= |a s^2 - v b| + s0^2 J_piece w + D A_seg w,
// and a s^2 - v b is linear in (s^2, b) on the box [0, s0^2] x [0, D], so its norm (convex) is
// largest at a corner: max(|a s0^2 - v D|, |a| s0^2, |v| D). The right side grows with D, so the
// D that keeps every piece within a_max is found by bisection. J_piece: c2, the segment's
// certified jerk bound; bezier, from one interval enclosure of the geometry on the piece's
// segment share (peaks.hpp: |alpha_g| <= Ag, |d alpha_g/du| <= La per nominal parameter u,
// nominal duration h): unwarped La / h; warped, with the map's rate r (linear in plan time on a
// grid interval, r <= r_max) and its constant d2tau/dt2 k, alpha_p = alpha_g r^2 + omega_g k, so
// d alpha_p/dtau = (d alpha_g/du / h) r^3 + 3 alpha_g r k and J_piece = (La / h) r_max^3 + 3 Ag r_max |k|.
// The stretch is taken for the smallest D searched (the longest stop): a larger D covers less of
// it, so the bound holds for every D above; two rounds (the second on the first's shorter stretch).
// Evaluations are floating point: each piece's terms carry a relative 1e-12 of their bounds.
// At most kMaxSegments segments (one enclosure each) and kMaxPieces pieces per round, else false
// (the caller keeps the norm bounds), 60 bisection steps; no allocation. Measured by hand (a
// scratch timer around scale_bounds over the demo path's stops, not in the tree): at most
// 0.19 ms per stop, wall time at load 4.5, in the cycle the stop starts.
#include <algorithm>
#include <array>
#include <cmath>

#include "rotrax/control/sampler_source.hpp"
#include "rotrax/plan/peaks.hpp"
#include "rotrax/plan/time_warp.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {

namespace {

constexpr std::size_t kMaxPieces = 96;
constexpr std::size_t kMaxSegments = 4;
constexpr double kPart = 1e-3;  // [s] of plan time
constexpr double kSplit = 8.0;

struct Piece {
  Eigen::Vector3d a, v;  // alpha_p, omega_p at the midpoint
  double rem_a = 0.0;    // s0^2 coefficient: J_piece w (+ rounding)
  double rem_w = 0.0;    // D coefficient: A_seg w (+ rounding)
};

// The bound on |alpha| over one piece for braking D (module comment).
double piece_bound(const Piece& p, double s2, double d) noexcept {
  const double corner = std::max({(p.a * s2 - p.v * d).norm(), p.a.norm() * s2, p.v.norm() * d});
  return corner * (1.0 + 1e-12) + s2 * p.rem_a + d * p.rem_w;
}

}  // namespace

bool SamplerSource::brake_rate(double tau0, double s0, double a_max, double d_lo, double d_cap, double ramp,
                               double& d_out) const noexcept {
  const Trajectory& tr = sampler_.trajectory();
  if (tr.method() == Method::slerp || tr.segment_count() == 0 || !(s0 > 0.0) || !(d_lo > 0.0) || !(d_cap >= d_lo) ||
      !(a_max > 0.0) || !(ramp >= 0.0) || !(tau0 >= 0.0)) {
    return false;
  }
  const std::vector<double>& knots = tr.knot_times();
  const double s2 = s0 * s0;
  std::array<Piece, kMaxPieces> pieces;
  double d_valid = d_lo;
  bool found = false;
  for (int round = 0; round < 2; ++round) {
    // The stretch a stop braking at d_valid covers: s0^2 / (2 D) plus at most s0 ramp while s' ramps.
    const double t_end = std::min(tr.duration(), tau0 + s2 / (2.0 * d_valid) + s0 * ramp);
    std::size_t count = 0;
    bool ok = true;
    const std::size_t first = tr.segment_at(tau0), last = tr.segment_at(t_end);
    if (last - first >= kMaxSegments) return false;
    for (std::size_t n = first; n <= last && ok; ++n) {
      const double k0 = knots[n], k1 = knots[n + 1], h = k1 - k0;
      const double a = std::clamp(tau0, k0, k1), b = std::clamp(t_end, k0, k1);
      if (!(h > 0.0)) continue;
      const RateBounds& seg = tree_[leaves_ + n];
      if (!std::isfinite(seg.alpha)) return false;
      // A piece [pa, pb] on which alpha_p is continuous with |d alpha_p/dtau| <= j_piece, cut into
      // parts of at most kPart of plan time (the remainders shrink with the width; at most kSplit).
      const auto add = [&](double pa, double pb, double j_piece) {
        if (!std::isfinite(j_piece)) return false;
        const auto parts = static_cast<std::size_t>(std::clamp(std::ceil((pb - pa) / kPart), 1.0, kSplit));
        for (std::size_t q = 0; q < parts; ++q) {
          if (count == kMaxPieces) return false;
          const double qa = pa + (pb - pa) * static_cast<double>(q) / static_cast<double>(parts);
          const double qb =
              q + 1 == parts ? pb : pa + (pb - pa) * static_cast<double>(q + 1) / static_cast<double>(parts);
          const double w = 0.5 * (qb - qa), m = 0.5 * (qa + qb);
          const State st = tr.segment_state(n, (m - k0) / h);  // plan time m of segment n
          Piece& p = pieces[count++];
          p.a = st.alpha;
          p.v = st.omega;
          const double span = std::abs(k1) + h;  // the magnitude of the plan times
          p.rem_a = j_piece * w + 1e-12 * (seg.alpha + j_piece * span);
          p.rem_w = seg.alpha * w + 1e-12 * (seg.omega + seg.alpha * span);
        }
        return true;
      };
      if (!tr.warped()) {
        double j_piece = seg.jerk;  // c2: certified
        if (tr.method() == Method::bezier) {
          const SegmentEnclosure e = enclose_segment(tr, n, (a - k0) / h, (b - k0) / h);
          if (!e.ok) return false;
          j_piece = interval_detail::norm_upper(e.dalpha) / tr.nominal_duration(n);
        }
        ok = add(a, b, j_piece);
        continue;
      }
      const TimeMap& map = tr.time_map();
      const std::size_t kk = map.per_segment, i0 = n * kk;
      // Grid intervals of segment n meeting [a, b], and one geometry enclosure over their share.
      std::size_t lo = i0, hi = i0 + kk - 1;
      while (lo < hi && map.t[lo + 1] <= a) ++lo;
      while (hi > lo && map.t[hi] >= b) --hi;
      const double u0 = static_cast<double>(lo - i0) / static_cast<double>(kk);
      const double u1 = hi + 1 == i0 + kk ? 1.0 : static_cast<double>(hi + 1 - i0) / static_cast<double>(kk);
      const SegmentEnclosure e = enclose_segment(tr, n, u0, u1);
      if (!e.ok) return false;
      const double la = interval_detail::norm_upper(e.dalpha) / tr.nominal_duration(n);
      const double ag = interval_detail::norm_upper(e.alpha);
      for (std::size_t i = lo; i <= hi && ok; ++i) {
        const double pa = std::max(a, map.t[i]), pb = std::min(b, map.t[i + 1]);
        if (pb < pa) continue;
        const double span = map.t[i + 1] - map.t[i];
        const double r = std::max(map.rate[i], map.rate[i + 1]);
        const double k = span > 0.0 ? std::abs(map.rate[i + 1] - map.rate[i]) / span : 0.0;
        ok = add(pa, pb, la * r * r * r + 3.0 * ag * r * k);
      }
    }
    if (!ok || count == 0) break;
    const auto within = [&](double d) {
      for (std::size_t i = 0; i < count; ++i) {
        if (!(piece_bound(pieces[i], s2, d) <= a_max)) return false;
      }
      return true;
    };
    if (!within(d_valid)) break;
    double good = d_valid, bad = d_cap;
    if (within(d_cap)) {
      good = d_cap;
    } else {
      for (int it = 0; it < 60 && bad - good > 1e-12 * bad; ++it) {
        const double mid = 0.5 * (good + bad);
        (within(mid) ? good : bad) = mid;
      }
    }
    found = true;
    if (good <= d_valid * (1.0 + 1e-9)) break;  // no shorter stretch to gain from
    d_valid = good;
  }
  if (found) d_out = d_valid;
  return found;
}

}  // namespace rotrax
