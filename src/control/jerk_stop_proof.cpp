// The proof of a stop with a jerk limit along a c2 path (jerk_stop_proof.hpp; the plan it checks
// in sampler_jerk_stop.cpp). A stop at rate s (plan time tau advances at s, s' = ds/dt, s'' = c)
// commands (time_scale.hpp)
//   alpha = alpha_p s^2 + omega_p s',   jerk = jerk_p s^3 + 3 alpha_p s s' + omega_p c.
//
// certify: on every piece of plan time [lo, hi] (within one segment, at most kPart long or
// 1/(kMaxPieces - kMaxBoxes) of the window where that is longer, midpoint m, e = tau - m), Taylor with the segment's certified bounds gives
//   omega_p = w + a e + R_w,  |R_w| <= Jseg e^2 / 2     (d2 omega_p / dtau2 = jerk_p)
//   alpha_p = a + j e + R_a,  |R_a| <= Snap e^2 / 2     (d2 alpha_p / dtau2 = d jerk_p / dtau)
//   jerk_p  = j + R_j,        |R_j| <= Snap |e|
// (w, a, j the path's omega, alpha, jerk at m; Jseg the segment's certified |jerk| bound, Snap a
// bound of |d jerk_p / dtau| from one interval enclosure, c2_jerk_enclosure.hpp, over the piece's
// box: the segment's share cut into boxes of at most 1/16 of the segment, up to kBoxes). Every
// piece of the profile is cut into kSub intervals of loop time on which s, s' and tau are
// polynomials in t (tau' = s, s'' = c); for each piece of plan time an interval meets, the bound
// is taken over [ta, tb] (delta = tb - ta), the part of the interval outside which tau lies
// outside the piece (restrict(): tau rises and is concave in t; without it an interval spanning
// many pieces of plan time took each piece's Taylor parts far past its ends); with the path's
// Taylor parts,
//   f(t) = (a + j e) s^2 + (w + a e) s',   g(t) = j s^3 + 3 (a + j e) s s' + (w + a e) c
// are smooth in t, so (the linear interpolant's norm is at most its larger end, a norm being
// convex, and the interpolation error is at most delta^2 / 8 sup |f''|, Peano's kernel, valid for
// vectors)
//   |f(t)| <= max(|f(ta)|, |f(tb)|) + delta^2 / 8 F2,   |g(t)| <= max(|g(ta)|, |g(tb)|) + delta^2 / 8 G2
// with (e' = s, e'' = s', chain rule; S, D the interval's largest s and |s'|, E its largest |e|)
//   F2 = 5 |j| S^2 D + (|a| + |j| E) (2 D^2 + 2 S |c|) + |a| (D^2 + 2 S |c|),
//   G2 = |j| (6 S D^2 + 3 S^2 |c|) + 3 |j| (3 S D^2 + 2 S^2 |c|) + 9 (|a| + |j| E) D |c| + |a| D |c|.
// For t whose plan time lies in the piece (|e| <= e_r), the remainders add
//   |alpha - f| <= R_a S^2 + R_w D,   |jerk - g| <= R_j S^3 + 3 R_a S D + R_w |c|.
// The check also requires s' <= 0 at both ends of every interval (s' is linear in each piece, so
// s' <= 0 throughout: s falls, |omega| = |omega_p| s stays within the path's own), the stop to
// end before the plan's end, and the stop to end at rest: the last piece's own end state (its
// start state, c and duration; not the profile's value at its end, which is the target) within
// rounding of s = s' = 0 (kRestS, kRestD), with the step it leaves in the commanded alpha,
// |alpha_p| s^2 + |omega_p| |s'|, at most kRestAlpha x the limit (in omega: |omega_p| |s|).
// Point values are floating-point evaluations: each is covered by a relative 1e-12 of its
// segment's bounds (over the plan times' magnitude too), each norm by a relative 1e-12, each plan
// time by a pad of 1e-9 (1 + tau0) s (in the remainders' distances, and at the intervals' ends as
// pad x |df/de| = pad (|j| S^2 + |a| D), pad x |dg/de| = pad (3 |j| S D + |a| |c|)); each
// enclosure's box in u is widened outward past its rounding.
// A coast (a piece with c = 0 and s' = 0 exactly at its ends, s <= 1: the planner's wait at the
// stop's start where braking has no room, and the piece across the jump after it) commands the path's own motion scaled by s, alpha =
// alpha_p s^2 and jerk = jerk_p s^3: its bound is the least of the above and the piece's own
// certified bounds (Piece::own_alpha, jseg) times s^2, s^3, reported apart (Excess::coast; the
// path's own bounds hold to the tolerance they were certified to, the online generator's 1e-10).
// Bounded work, no allocation: at most kMaxSegments segments (kBoxes enclosures each) and kMaxPieces
// pieces of plan time (one evaluation each); a profile of at most ProfilePieces::kMax pieces is
// checked on kSub intervals per piece against the pieces of plan time each meets (an ordered walk:
// at most kSub x kMax + kMaxPieces pairs and their overlaps, each a few vector operations and at
// most 6 steps of restrict(); counted in Excess::pairs).
#include "jerk_stop_proof.hpp"

#include <algorithm>
#include <cmath>

#include "rotrax/plan/c2_jerk_enclosure.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax::control_detail {

namespace {
constexpr int kSub = 6;  // intervals of loop time per piece of the profile
// At rest at the end (certify): the last piece's own end state within rounding of s = s' = 0.
constexpr double kRestS = 1e-12;      // x the stop's largest s
constexpr double kRestD = 1e-12;      // x the stop's largest |s'|
constexpr double kRestAlpha = 1e-10;  // x a_max: the step in the commanded alpha at the end
}  // namespace

bool build_path(const Trajectory& tr, const RateBounds* segments, double tau0, double t_end, Path& path) noexcept {
  path.count = 0;
  path.end = t_end;
  path.pad = 1e-9 * (1.0 + tau0);
  const std::vector<double>& knots = tr.knot_times();
  const std::size_t first_seg = tr.segment_at(tau0), last_seg = tr.segment_at(t_end);
  if (last_seg < first_seg || last_seg - first_seg >= kMaxSegments) return false;
  // Each box adds at most one piece to its share of the width's count (ceil).
  const double width = std::max(kPart, (t_end - tau0) / static_cast<double>(kMaxPieces - kMaxBoxes));
  std::size_t boxes_left = kMaxBoxes;
  for (std::size_t n = first_seg; n <= last_seg; ++n) {
    const double k0 = knots[n], k1 = knots[n + 1], h = k1 - k0;
    const double a = std::clamp(tau0, k0, k1), b = std::clamp(t_end, k0, k1);
    if (!(h > 0.0) || (b <= a && n != first_seg)) continue;
    const RateBounds& seg = segments[n];
    if (!std::isfinite(seg.jerk) || !std::isfinite(seg.alpha) || !std::isfinite(seg.omega)) return false;
    const double span = std::abs(k1) + h;  // the magnitude of the plan times
    // Boxes of at most 1/16 of the segment (up to kBoxes): an enclosure's excess grows with its
    // box's width.
    // At most kMaxBoxes in all: each later segment keeps one (kMaxBoxes >= kMaxSegments).
    const std::size_t keep = last_seg - n;
    const auto want =
        static_cast<std::size_t>(std::clamp(std::ceil((b - a) / h * 16.0), 1.0, static_cast<double>(kBoxes)));
    const std::size_t boxes = std::max<std::size_t>(1, std::min(want, boxes_left - keep));
    boxes_left -= boxes;
    for (std::size_t x = 0; x < boxes; ++x) {
      const double ba = a + (b - a) * static_cast<double>(x) / static_cast<double>(boxes);
      const double bb = x + 1 == boxes ? b : a + (b - a) * static_cast<double>(x + 1) / static_cast<double>(boxes);
      // The box in u, widened outward past its rounding.
      const NormEnclosure e = enclose_c2_jerk(tr, n, std::clamp(interval_detail::down((ba - k0) / h), 0.0, 1.0),
                                              std::clamp(interval_detail::up((bb - k0) / h), 0.0, 1.0));
      if (!e.ok) return false;
      const double snap = interval_detail::norm_upper(e.dv) / h;
      if (!std::isfinite(snap)) return false;
      const auto parts = static_cast<std::size_t>(std::max(1.0, std::ceil((bb - ba) / width)));
      for (std::size_t q = 0; q < parts; ++q) {
        if (path.count == kMaxPieces) return false;
        const double qa = ba + (bb - ba) * static_cast<double>(q) / static_cast<double>(parts);
        const double qb =
            q + 1 == parts ? bb : ba + (bb - ba) * static_cast<double>(q + 1) / static_cast<double>(parts);
        Piece& p = path.piece[path.count++];
        p.lo = qa;
        p.hi = qb;
        p.m = 0.5 * (qa + qb);
        const State st = tr.segment_state(n, (p.m - k0) / h);
        p.w = st.omega;
        p.a = st.alpha;
        p.j = st.jerk;
        p.jseg = seg.jerk;
        p.own_alpha = seg.alpha;
        p.snap = snap;
        p.ew = 1e-12 * (seg.omega + seg.alpha * span);
        p.ea = 1e-12 * (seg.alpha + seg.jerk * span);
        p.ej = 1e-12 * (seg.jerk + snap * span);
      }
    }
  }
  return path.count > 0;
}

namespace {

// The state u after the piece's start p0 (constant c), by the piece's own polynomial.
ScaleProfile::Point state_at(const ScaleProfile::Point& p0, double c, double u) noexcept {
  return {p0.s + p0.ds * u + 0.5 * c * u * u, p0.ds + c * u, c,
          p0.integral + p0.s * u + 0.5 * p0.ds * u * u + c * u * u * u / 6.0};
}

}  // namespace

// The part of the interval [ua, ub] (ends' states pa, pb) outside of which the plan time
// tau0 + integral lies below lo or above hi. Plan time rises with u and is concave in it (its
// rate s >= 0 falls: s' <= 0, checked at the interval's ends and linear in it), so
//   from below lo: Newton's steps from ua stay below lo (the tangent lies above a concave
//     function), kept only where the computed plan time is at most lo;
//   from above hi: a chord between a point below hi and one above crosses hi at or after the
//     function does (the chord lies below it), kept only where the computed plan time is at
//     least hi.
// Every u of the interval whose plan time lies in [lo, hi] then lies in the part (the plan time
// rises). Three steps each; where a step is not kept, the interval's own end stays.
Span restrict(const ScaleProfile::Point& p0, double c, double tau0, double ua, double ub, const ScaleProfile::Point& pa,
              const ScaleProfile::Point& pb, double lo, double hi) noexcept {
  Span sp{ua, ub, pa, pb};
  if (tau0 + pa.integral < lo) {
    double u = ua;
    ScaleProfile::Point at = pa;
    for (int it = 0; it < 3 && at.s > 0.0; ++it) {
      const double next = u + (lo - (tau0 + at.integral)) / at.s;
      if (!(next > u && next < ub)) break;
      const ScaleProfile::Point pn = state_at(p0, c, next);
      if (!(tau0 + pn.integral <= lo)) break;
      u = next;
      at = pn;
    }
    sp.ua = u;
    sp.a = at;
  }
  if (tau0 + pb.integral > hi) {
    double xl = sp.ua, xr = ub;
    double tl = tau0 + sp.a.integral, tr = tau0 + pb.integral;
    ScaleProfile::Point at = pb;
    for (int it = 0; it < 3 && tl < hi && tr > hi; ++it) {
      const double x = xl + (hi - tl) * (xr - xl) / (tr - tl);
      if (!(x > xl && x < xr)) break;
      const ScaleProfile::Point px = state_at(p0, c, x);
      const double tx = tau0 + px.integral;
      if (tx >= hi) {
        xr = x, tr = tx, at = px;
      } else {
        xl = x, tl = tx;
      }
    }
    sp.ub = xr;
    sp.b = at;
  }
  return sp;
}

Excess certify(const Path& path, const ScaleProfile& prof, const ProfilePieces& pc, double tau0, double a_max,
               double j_max) noexcept {
  Excess out;
  const double pad = path.pad;
  std::size_t first = 0;
  double t = 0.0;
  if (!(pc.count >= 1 && pc.count <= ProfilePieces::kMax && a_max > 0.0 && j_max > 0.0)) return out;
  double s_top = 0.0, d_top = 0.0;  // the largest s and |s'| at the intervals' ends
  double w_end = 0.0, a_end = 0.0;  // bounds of |omega_p|, |alpha_p| where the stop ends
  ScaleProfile::Point last{};
  for (int i = 0; i < pc.count; ++i) {
    const double c = pc.dds[i], h = pc.duration[i], ac = std::abs(c);
    if (!(std::isfinite(c) && std::isfinite(h) && h >= 0.0)) return out;
    const ScaleProfile::Point p0 = prof.at(t);  // the piece's start (prof.at is right-continuous)
    ScaleProfile::Point pa = p0;
    for (int q = 1; q <= kSub; ++q) {
      const double tb = q == kSub ? t + h : t + h * q / kSub;
      // The piece's own end state (its one-sided limit; prof.at(t + h) is the next piece's start,
      // or past the last piece the target), as ScaleProfile computes each piece's end.
      const ScaleProfile::Point pb =
          q == kSub ? ScaleProfile::Point{p0.s + p0.ds * h + 0.5 * c * h * h, p0.ds + c * h, c,
                                          p0.integral + p0.s * h + 0.5 * p0.ds * h * h + c * h * h * h / 6.0}
                    : prof.at(tb);
      const bool at_end = q == kSub && i + 1 == pc.count;
      // (The stop's own end is checked below, to rounding on either side of rest.)
      if (!(pa.ds <= 0.0 && ((pb.ds <= 0.0 && pb.s >= -1e-12) || at_end))) return out;
      const double ta_s = pa.s, tb_s = std::max(pb.s, 0.0);
      const double big_s = std::max(ta_s, tb_s), big_d = std::max(std::abs(pa.ds), std::abs(pb.ds));
      const double tau_a = tau0 + pa.integral, tau_b = tau0 + pb.integral;
      if (tau_b + pad > path.end) return out;
      // A coast: s'' = 0 and s' = 0 exactly at both ends, so s' = 0 throughout, s <= 1 constant and
      // the commanded motion is the path's own scaled by s (alpha = alpha_p s^2, jerk = jerk_p s^3).
      const bool coast = c == 0.0 && pa.ds == 0.0 && pb.ds == 0.0 && pa.s <= 1.0;
      while (first < path.count && path.piece[first].hi < tau_a - pad) ++first;
      for (std::size_t k = first; k < path.count && path.piece[k].lo <= tau_b + pad; ++k) {
        const Piece& p = path.piece[k];
        // The part of the interval whose plan time can lie in this piece (restrict()): its ends'
        // states from the profile piece's own polynomial.
        const Span sp = restrict(p0, c, tau0, (q - 1) * h / kSub, q == kSub ? h : h * q / kSub, pa, pb,
                                 p.lo - 2.0 * pad, p.hi + 2.0 * pad);
        const double sa = sp.a.s, sb = std::max(sp.b.s, 0.0);
        const double span_s = std::max(sa, sb), span_d = std::max(std::abs(sp.a.ds), std::abs(sp.b.ds));
        const double ta_tau = tau0 + sp.a.integral, tb_tau = tau0 + sp.b.integral;
        const double delta = sp.ub - sp.ua, d8 = delta * delta / 8.0;
        // The plan times of the interval's ends are rounded: every distance to m is taken a pad
        // further out.
        const double ea = ta_tau - p.m, eb = tb_tau - p.m, big_e = std::max(std::abs(ea), std::abs(eb)) + pad;
        const double er =
            std::max(std::abs(std::max(ta_tau, p.lo) - pad - p.m), std::abs(std::min(tb_tau, p.hi) + pad - p.m));
        const double na = p.a.norm(), nj = p.j.norm();
        const Eigen::Vector3d fa = (p.a + p.j * ea) * (sa * sa) + (p.w + p.a * ea) * sp.a.ds;
        const Eigen::Vector3d fb = (p.a + p.j * eb) * (sb * sb) + (p.w + p.a * eb) * sp.b.ds;
        const Eigen::Vector3d ga =
            p.j * (sa * sa * sa) + (p.a + p.j * ea) * (3.0 * sa * sp.a.ds) + (p.w + p.a * ea) * c;
        const Eigen::Vector3d gb =
            p.j * (sb * sb * sb) + (p.a + p.j * eb) * (3.0 * sb * sp.b.ds) + (p.w + p.a * eb) * c;
        const double s2 = span_s * span_s, dd = span_d * span_d, pe = na + nj * big_e;
        const double f2 = 5.0 * nj * s2 * span_d + pe * (2.0 * dd + 2.0 * span_s * ac) + na * (dd + 2.0 * span_s * ac);
        const double g2 = nj * (6.0 * span_s * dd + 3.0 * s2 * ac) + 3.0 * nj * (3.0 * span_s * dd + 2.0 * s2 * ac) +
                          9.0 * pe * span_d * ac + na * span_d * ac;
        const double r_w = p.jseg * er * er / 2.0 + p.ew, r_a = p.snap * er * er / 2.0 + p.ea;
        const double r_j = p.snap * er + p.ej;
        // The ends' plan times are off by at most the pad: f moves by at most pad x |df/de| =
        // pad (|j| S^2 + |a| D), g by pad (3 |j| S D + |a| |c|).
        const double b_alpha = std::max(fa.norm(), fb.norm()) * (1.0 + 1e-12) + d8 * f2 + r_a * s2 + r_w * span_d +
                               pad * (nj * s2 + na * span_d);
        const double b_jerk = std::max(ga.norm(), gb.norm()) * (1.0 + 1e-12) + d8 * g2 + r_j * s2 * span_s +
                              3.0 * r_a * span_s * span_d + r_w * ac + pad * (3.0 * nj * span_s * span_d + na * ac);
        ++out.pairs;
        if (!(b_alpha >= 0.0 && b_jerk >= 0.0)) return out;  // not a number: no bound
        if (coast) {
          // The path's own motion at s <= 1: within its own certified bounds (kept apart: Excess::coast).
          out.coast = std::max(
              {out.coast, std::min(b_alpha, p.own_alpha * s2) / a_max, std::min(b_jerk, p.jseg * s2 * span_s) / j_max});
          continue;
        }
        out.alpha = std::max(out.alpha, b_alpha / a_max);
        out.jerk = std::max(out.jerk, b_jerk / j_max);
        if (at_end) {
          w_end = std::max(w_end, p.w.norm() * (1.0 + 1e-12) + na * big_e + r_w);
          a_end = std::max(a_end, na * (1.0 + 1e-12) + nj * big_e + r_a);
        }
      }
      s_top = std::max(s_top, big_s);
      d_top = std::max(d_top, big_d);
      pa = pb;
      if (at_end) last = pb;
    }
    t += h;
  }
  // At rest where the last piece ends: past its end the loop commands s = s' = s'' = 0 (the
  // target), so the stop's own end state steps to it. The step must be rounding only:
  // |s| <= kRestS x the stop's largest s, |s'| <= kRestD x its largest |s'|, and the step it makes in
  // the commanded alpha (|alpha_p| s^2 + |omega_p| |s'|, with the path's bounds there) at most
  // kRestAlpha x a_max; the step in omega is |omega_p| |s| <= kRestS x s_top x |omega_p|.
  const double step_alpha = a_end * last.s * last.s + w_end * std::abs(last.ds);
  if (!(std::abs(last.s) <= kRestS * s_top && std::abs(last.ds) <= kRestD * d_top &&
        step_alpha <= kRestAlpha * a_max)) {
    return out;
  }
  out.ok = std::isfinite(out.alpha) && std::isfinite(out.jerk);
  return out;
}

}  // namespace rotrax::control_detail
