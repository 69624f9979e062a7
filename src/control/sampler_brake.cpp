// SamplerSource::brake_schedule (rotrax/control/sampler_source.hpp): how hard a stop without a
// jerk limit may brake along a planned path, phase by phase, certified with the direction of the
// path's own alpha.
//
// A stop at rate s (plan time tau advances at s) braking at s' = -b commands
//   alpha(t) = alpha_p(tau) s^2 - omega_p(tau) b
// (time_scale.hpp). The norm bounds of scale_bounds take |alpha_p| s^2 + |omega_p| b <= A, but a
// path's own alpha at speed is mostly along omega (a time-optimal plan speeding up or slowing
// down): braking cancels that part where the path speeds up, and where it slows down its share
// alpha_p s^2 shrinks as s falls, so the brake may grow. The time-optimal stop along the demo's
// path is within 1 % of the 1-D minimal (tests/control/stop_time_test.cpp).
// The stop is cut into K = BrakeSchedule::kMaxPhases phases of equal steps of s^2 (s^2 from
// s0^2 (1 - k/K) to s0^2 (1 - (k+1)/K)), each at its own constant b_k (s' steps between them).
// While phase k brakes at b from plan time tau_k, s^2 = s_k^2 - 2 b (tau - tau_k) exactly, so on
// a stretch of plan time the phase's s^2 lies in a known range.
// The plan time the stop can cover is cut into pieces on which alpha_p is continuous (a segment;
// for a time-warped bezier, a grid interval of its time map, where the map's d2tau/dt2 steps), at
// most kPart of plan time each. On a piece with midpoint m and half-width w, with a = alpha_p(m),
// v = omega_p(m) (evaluated), |d omega_p/dtau| <= A_seg (the segment's certified |alpha| bound)
// and |d alpha_p/dtau| <= J_piece (below), while s^2 lies in [l, u]:
//   |alpha(t)| <= max(|a u - v b|, |a l - v b|) + u J_piece w + b A_seg w,
// since a s^2 - v b is linear in s^2 and its norm convex (largest at an end of the range).
// J_piece: c2, the segment's certified jerk bound; bezier, from one interval enclosure of the
// geometry on the piece's segment share (peaks.hpp: |alpha_g| <= Ag, |d alpha_g/du| <= La per
// nominal parameter u, nominal duration h): unwarped La / h; warped, with the map's rate r (linear
// in plan time on a grid interval, r <= r_max) and its constant d2tau/dt2 k,
// alpha_p = alpha_g r^2 + omega_g k, so d alpha_p/dtau = (d alpha_g/du / h) r^3 + 3 alpha_g r k and
// J_piece = (La / h) r_max^3 + 3 Ag r_max |k|.
// Each phase in turn takes the largest b in [d_lo, d_cap] found by bisection for which every piece
// its stretch [tau_k, tau_k + (s_k^2 - s_(k+1)^2) / (2 b)] meets is within a_max (each tried b is
// checked in full, so the result holds whether or not the bound is monotone in b); a phase not
// within a_max even at d_lo gives false (the caller keeps the norm bounds). Since every b_k >= d_lo,
// the stop covers at most s0^2 / (2 d_lo) of plan time: the pieces are built once on that stretch.
// Evaluations are floating point: each piece's terms carry a relative 1e-12 of their bounds, each
// stretch is widened by 1e-9 (1 + tau0) s and each s^2 range by 1e-9 s0^2.
// Bounded work, no allocation: at most kMaxSegments segments (one enclosure each) and kMaxPieces
// pieces (else false), K = 16 phases of at most kSteps + 2 checks, each over the pieces its
// stretch meets. Measured by hand (a scratch timer around scale_bounds over the demo path's stops,
// not in the tree): see the issue note; it runs in the cycle the stop starts.
#include <algorithm>
#include <array>
#include <cmath>

#include "rotrax/control/sampler_source.hpp"
#include "rotrax/plan/peaks.hpp"
#include "rotrax/plan/time_warp.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {

namespace {

constexpr std::size_t kMaxPieces = 192;
constexpr std::size_t kMaxSegments = 4;
constexpr double kPart = 1e-3;  // [s] of plan time
constexpr double kSplit = 8.0;
constexpr int kSteps = 48;  // bisection steps per phase, at most

struct Piece {
  Eigen::Vector3d a, v;       // alpha_p, omega_p at the midpoint
  double lo = 0.0, hi = 0.0;  // [s] the piece's plan time
  double rem_a = 0.0;         // s^2 coefficient: J_piece w (+ rounding)
  double rem_w = 0.0;         // b coefficient: A_seg w (+ rounding)
};

// The bound on |alpha| over one piece while s^2 lies in [s2_lo, s2_hi] and s' = -b (module comment):
// a s^2 - v b is linear in s^2, so its norm is largest at an end of that range.
double piece_bound(const Piece& p, double s2_lo, double s2_hi, double b) noexcept {
  const double corner = std::max((p.a * s2_hi - p.v * b).norm(), (p.a * s2_lo - p.v * b).norm());
  return corner * (1.0 + 1e-12) + s2_hi * p.rem_a + b * p.rem_w;
}

// The largest rate in [lo, hi] that `within` accepts, given within(lo): hi itself, else by at most
// kSteps bisection steps to 1e-9 relative (every rate tried is checked in full by `within`).
template <class Within>
double largest_within(double lo, double hi, Within&& within) noexcept {
  if (within(hi)) return hi;
  double good = lo, bad = hi;
  for (int it = 0; it < kSteps && bad - good > 1e-9 * bad; ++it) {
    const double mid = 0.5 * (good + bad);
    (within(mid) ? good : bad) = mid;
  }
  return good;
}

// The pieces of plan time [tau0, t_end] (module comment), in order; false: more than kMaxSegments
// segments or kMaxPieces pieces, or a bound that is not finite. segments: each segment's bounds.
bool build_pieces(const Trajectory& tr, const RateBounds* segments, double tau0, double t_end,
                  std::array<Piece, kMaxPieces>& pieces, std::size_t& count) noexcept {
  count = 0;
  const std::vector<double>& knots = tr.knot_times();
  const std::size_t first_seg = tr.segment_at(tau0), last_seg = tr.segment_at(t_end);
  if (last_seg - first_seg >= kMaxSegments) return false;
  for (std::size_t n = first_seg; n <= last_seg; ++n) {
    const double k0 = knots[n], k1 = knots[n + 1], h = k1 - k0;
    const double a = std::clamp(tau0, k0, k1), b = std::clamp(t_end, k0, k1);
    if (!(h > 0.0)) continue;
    const RateBounds& seg = segments[n];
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
        p.lo = qa;
        p.hi = qb;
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
      if (!add(a, b, j_piece)) return false;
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
    for (std::size_t i = lo; i <= hi; ++i) {
      const double pa = std::max(a, map.t[i]), pb = std::min(b, map.t[i + 1]);
      if (pb < pa) continue;
      const double span = map.t[i + 1] - map.t[i];
      const double r = std::max(map.rate[i], map.rate[i + 1]);
      const double k = span > 0.0 ? std::abs(map.rate[i + 1] - map.rate[i]) / span : 0.0;
      if (!add(pa, pb, la * r * r * r + 3.0 * ag * r * k)) return false;
    }
  }
  return count > 0;
}

}  // namespace

bool SamplerSource::brake_schedule(double tau0, double s0, double a_max, double d_lo, double d_cap,
                                   BrakeSchedule& out) const noexcept {
  const Trajectory& tr = sampler_.trajectory();
  if (tr.method() == Method::slerp || tr.segment_count() == 0 || !(s0 > 0.0) || !(d_lo > 0.0) || !(d_cap >= d_lo) ||
      !(a_max > 0.0) || !(tau0 >= 0.0) || !(tau0 < tr.duration()) || !std::isfinite(s0) || !std::isfinite(d_cap)) {
    return false;
  }
  const double s2 = s0 * s0;
  // The stretch every schedule with rates >= d_lo stays within: s0^2 / (2 d_lo) of plan time.
  const double pad_t = 1e-9 * (1.0 + tau0);  // plan time [s] each stretch is widened by
  const double t_end = std::min(tr.duration(), tau0 + s2 / (2.0 * d_lo) + pad_t);
  std::array<Piece, kMaxPieces> pieces;
  std::size_t count = 0;
  if (!build_pieces(tr, &tree_[leaves_], tau0, t_end, pieces, count)) return false;
  // Phase k: s^2 from s0^2 (1 - k / K) down to s0^2 (1 - (k + 1) / K) at rate b from plan time
  // tau_k, so s^2 = s[k]^2 - 2 b (tau - tau_k): on a piece the phase meets, s^2 lies between its
  // values at the piece's ends (clamped to the phase's range, widened by pad_s2 for rounding).
  constexpr int kPhases = BrakeSchedule::kMaxPhases;
  const double pad_s2 = 1e-9 * s2;
  BrakeSchedule sched;
  sched.phases = kPhases;
  for (int k = 0; k <= kPhases; ++k) {
    sched.s[k] = k == 0 ? s0 : (k == kPhases ? 0.0 : s0 * std::sqrt(1.0 - static_cast<double>(k) / kPhases));
  }
  double tau_k = tau0;
  std::size_t first = 0;
  for (int k = 0; k < kPhases; ++k) {
    const double hi2 = sched.s[k] * sched.s[k], lo2 = sched.s[k + 1] * sched.s[k + 1], delta = hi2 - lo2;
    while (first < count && pieces[first].hi < tau_k - pad_t) ++first;
    const auto within = [&](double rate) {
      const double t_hi = tau_k + delta / (2.0 * rate);
      if (t_hi + pad_t > t_end && t_end < tr.duration()) return false;  // beyond the pieces
      for (std::size_t i = first; i < count && pieces[i].lo <= t_hi + pad_t; ++i) {
        const Piece& p = pieces[i];
        const double top = std::min(hi2, hi2 - 2.0 * rate * (std::max(p.lo, tau_k) - tau_k)) + pad_s2;
        const double bottom = std::max(lo2, hi2 - 2.0 * rate * (std::min(p.hi, t_hi) - tau_k)) - pad_s2;
        if (!(piece_bound(p, std::max(bottom, 0.0), top, rate) <= a_max)) return false;
      }
      return true;
    };
    if (tau_k >= tr.duration()) {
      // The stop has reached the plan's end, where the loop holds it (TimeScale): nothing of the
      // path is left to command, the phase keeps the last rate.
      sched.rate[k] = sched.rate[k - 1];
      continue;
    }
    if (!within(d_lo)) return false;
    const double good = largest_within(d_lo, d_cap, within);
    sched.rate[k] = good;
    tau_k += delta / (2.0 * good);
  }
  out = sched;
  return true;
}

// The largest D in [d_lo, d_cap] with |alpha_p s^2 + omega_p s'| <= a_max for every s in [0, s0]
// and s' in [-D, 0] at every plan time of [tau0, t1]: on each piece the corners of the box
// [0, s0^2] x [-D, 0] of (s^2, s') (the bound is convex in them), with the same remainders.
bool SamplerSource::brake_box(double tau0, double t1, double s0, double a_max, double d_lo, double d_cap,
                              double& d) const noexcept {
  const Trajectory& tr = sampler_.trajectory();
  if (tr.method() == Method::slerp || tr.segment_count() == 0 || !(s0 > 0.0) || !std::isfinite(s0) || !(d_lo > 0.0) ||
      !(d_cap >= d_lo) || !std::isfinite(d_cap) || !(a_max > 0.0) || !(tau0 >= 0.0) || !(t1 >= tau0)) {
    return false;
  }
  std::array<Piece, kMaxPieces> pieces;
  std::size_t count = 0;
  const double pad_t = 1e-9 * (1.0 + tau0);
  if (!build_pieces(tr, &tree_[leaves_], tau0, std::min(tr.duration(), t1 + pad_t), pieces, count)) return false;
  const double s2 = s0 * s0 * (1.0 + 1e-9);
  const auto within = [&](double rate) {
    for (std::size_t i = 0; i < count; ++i) {
      const Piece& p = pieces[i];
      const double at_rest_in_s = p.a.norm() * s2 * (1.0 + 1e-12) + s2 * p.rem_a;  // the corner s' = 0
      if (!(std::max(piece_bound(p, 0.0, s2, rate), at_rest_in_s) <= a_max)) return false;
    }
    return true;
  };
  if (!within(d_lo)) return false;
  const double good = largest_within(d_lo, d_cap, within);
  d = good;
  return true;
}

}  // namespace rotrax
