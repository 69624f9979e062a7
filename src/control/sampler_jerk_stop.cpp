// SamplerSource::jerk_stop (rotrax/control/sampler_source.hpp): a stop with a jerk limit along a c2
// path, its s'' planned from the path's own motion and certified with the directions of the
// path's omega, alpha and jerk.
//
// A stop at rate s (plan time tau advances at s, s' = ds/dt, s'' = c) commands (time_scale.hpp)
//   alpha = alpha_p s^2 + omega_p s',   jerk = jerk_p s^3 + 3 alpha_p s s' + omega_p c.
// The norm bounds (phased_jerk_stop) take |jerk_p| s^3 + 3 |alpha_p| s |s'| + |omega_p| |c| <= J,
// but a path's own jerk and alpha at speed lie mostly along omega (a plan speeding up or slowing
// down), and braking (c < 0, s' < 0) cancels what points forward: the along-track part behaves as
// a 1-D speed v = |omega_p| s, whose stop takes minimal_stop_time.
//
// The plan (generate): pieces of constant c, in three phases as the 1-D time-optimal stop has,
// each piece chosen from the exact constraints at its ends with the path's values there, within
// kappa x the limits:
//   down: c the most negative value with |jerk| <= kappa J (at the piece's start and end), until
//     s' meets the most negative s' with |alpha| <= kappa A;
//   hold: s' follows that boundary (c within the jerk's room);
//   up: one last piece c = s'^2 / (2 s), which brings s and s' to 0 together, started as soon as
//     that c reaches the largest c the jerk's room allows there.
// kappa is searched (kRounds candidates: scaled by the excess of the last check, then bisection)
// for the fastest stop that passes the check.
//
// The check (certify) is the proof: on every piece of plan time [lo, hi] (within one segment, at
// most kPart long, midpoint m, e = tau - m), Taylor with the segment's certified bounds gives
//   omega_p = w + a e + R_w,  |R_w| <= Jseg e^2 / 2     (d2 omega_p / dtau2 = jerk_p)
//   alpha_p = a + j e + R_a,  |R_a| <= Snap e^2 / 2     (d2 alpha_p / dtau2 = d jerk_p / dtau)
//   jerk_p  = j + R_j,        |R_j| <= Snap |e|
// (w, a, j the path's omega, alpha, jerk at m; Jseg the segment's certified |jerk| bound, Snap a
// bound of |d jerk_p / dtau| over the segment's share from one interval enclosure,
// c2_jerk_enclosure.hpp). Every piece of the profile is cut into kSub intervals of loop time
// [ta, tb] (delta = tb - ta) on which s, s' and tau are polynomials in t (tau' = s, s'' = c); with
// the path's Taylor parts,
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
// s' <= 0 throughout: s falls, |omega| = |omega_p| s stays within the path's own) and the stop to
// end before the plan's end. Point values are floating-point evaluations: each is covered by a
// relative 1e-12 of its segment's bounds (over the plan times' magnitude too), each norm by a
// relative 1e-12, each plan time by a pad of 1e-9 (1 + tau0) s.
// Bounded work, no allocation: at most kMaxSegments segments (one enclosure each) and kMaxPieces
// pieces of plan time (one evaluation each), kRounds candidates of at most ProfilePieces::kMax
// pieces, each checked on kSub intervals per piece against the pieces of plan time it meets
// (ordered: at most kSub x kMax + kMaxPieces pairs per candidate, each a few vector operations).
#include <algorithm>
#include <array>
#include <cmath>

#include "rotrax/control/sampler_source.hpp"
#include "rotrax/control/time_scale.hpp"
#include "rotrax/plan/c2_jerk_enclosure.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {

namespace {

constexpr std::size_t kMaxPieces = 256;
constexpr std::size_t kMaxSegments = 4;
constexpr double kPart = 5e-4;  // [s] of plan time per piece, at most (unless the stretch needs more)
constexpr int kSub = 12;        // intervals of loop time per piece of the profile
constexpr int kRounds = 12;     // candidates per stop
constexpr int kDownSteps = 8;   // pieces of the ramp down (about)
constexpr int kHoldSteps = 12;  // pieces of the hold (about)
constexpr int kUp = 4;          // pieces of the rise
constexpr int kRiseRounds = 6;  // rounds of each rise piece's room
constexpr int kFind = 18;       // steps to find where the rise starts

struct Piece {
  Eigen::Vector3d w, a, j;  // omega_p, alpha_p, jerk_p at m
  double lo = 0.0, hi = 0.0, m = 0.0;
  double jseg = 0.0, snap = 0.0;        // |d alpha_p/dtau|, |d jerk_p/dtau| on the piece's segment
  double ew = 0.0, ea = 0.0, ej = 0.0;  // rounding of the point values
};

struct Path {
  std::array<Piece, kMaxPieces> piece;
  std::size_t count = 0;
  double end = 0.0;  // the plan time the pieces cover up to
  double pad = 0.0;  // [s] of plan time
};

// The pieces of plan time [tau0, t_end] (module comment); false: more than kMaxSegments segments,
// no enclosure, or a bound that is not finite.
bool build_path(const Trajectory& tr, const RateBounds* segments, double tau0, double t_end, Path& path) noexcept {
  path.count = 0;
  path.end = t_end;
  path.pad = 1e-9 * (1.0 + tau0);
  const std::vector<double>& knots = tr.knot_times();
  const std::size_t first_seg = tr.segment_at(tau0), last_seg = tr.segment_at(t_end);
  if (last_seg - first_seg >= kMaxSegments) return false;
  const double width = std::max(kPart, (t_end - tau0) / static_cast<double>(kMaxPieces - 2 * kMaxSegments));
  for (std::size_t n = first_seg; n <= last_seg; ++n) {
    const double k0 = knots[n], k1 = knots[n + 1], h = k1 - k0;
    const double a = std::clamp(tau0, k0, k1), b = std::clamp(t_end, k0, k1);
    if (!(h > 0.0) || (b <= a && n != first_seg)) continue;
    const RateBounds& seg = segments[n];
    const NormEnclosure e =
        enclose_c2_jerk(tr, n, std::clamp((a - k0) / h, 0.0, 1.0), std::clamp((b - k0) / h, 0.0, 1.0));
    if (!e.ok) return false;
    const double snap = interval_detail::norm_upper(e.dv) / h;
    if (!std::isfinite(snap) || !std::isfinite(seg.jerk) || !std::isfinite(seg.alpha) || !std::isfinite(seg.omega)) {
      return false;
    }
    const auto parts = static_cast<std::size_t>(std::max(1.0, std::ceil((b - a) / width)));
    const double span = std::abs(k1) + h;  // the magnitude of the plan times
    for (std::size_t q = 0; q < parts; ++q) {
      if (path.count == kMaxPieces) return false;
      const double qa = a + (b - a) * static_cast<double>(q) / static_cast<double>(parts);
      const double qb = q + 1 == parts ? b : a + (b - a) * static_cast<double>(q + 1) / static_cast<double>(parts);
      Piece& p = path.piece[path.count++];
      p.lo = qa;
      p.hi = qb;
      p.m = 0.5 * (qa + qb);
      const State st = tr.segment_state(n, (p.m - k0) / h);
      p.w = st.omega;
      p.a = st.alpha;
      p.j = st.jerk;
      p.jseg = seg.jerk;
      p.snap = snap;
      p.ew = 1e-12 * (seg.omega + seg.alpha * span);
      p.ea = 1e-12 * (seg.alpha + seg.jerk * span);
      p.ej = 1e-12 * (seg.jerk + snap * span);
    }
  }
  return path.count > 0;
}

struct Excess {
  double alpha = 0.0, jerk = 0.0;  // the largest bound / limit
  bool ok = false;                 // on the path, s' <= 0, within the pieces
};

// The proof of the module comment for the stop `prof` (pieces `pc` from (s0, 0)) from plan time tau0.
Excess certify(const Path& path, const ScaleProfile& prof, const ProfilePieces& pc, double tau0, double a_max,
               double j_max) noexcept {
  Excess out;
  const double pad = path.pad;
  std::size_t first = 0;
  double t = 0.0;
  for (int i = 0; i < pc.count; ++i) {
    const double c = pc.dds[i], h = pc.duration[i], ac = std::abs(c);
    ScaleProfile::Point pa = prof.at(t);
    for (int q = 1; q <= kSub; ++q) {
      const double tb = q == kSub ? t + h : t + h * q / kSub;
      const ScaleProfile::Point pb = prof.at(tb);
      if (!(pa.ds <= 0.0 && pb.ds <= 0.0 && pb.s >= -1e-12)) return out;
      const double ta_s = pa.s, tb_s = std::max(pb.s, 0.0);
      const double big_s = std::max(ta_s, tb_s), big_d = std::max(std::abs(pa.ds), std::abs(pb.ds));
      const double tau_a = tau0 + pa.integral, tau_b = tau0 + pb.integral;
      if (tau_b + pad > path.end) return out;
      const double delta = h / kSub, d8 = delta * delta / 8.0;
      while (first < path.count && path.piece[first].hi < tau_a - pad) ++first;
      for (std::size_t k = first; k < path.count && path.piece[k].lo <= tau_b + pad; ++k) {
        const Piece& p = path.piece[k];
        // The plan times of the interval's ends are rounded: every distance to m is taken a pad
        // further out.
        const double ea = tau_a - p.m, eb = tau_b - p.m, big_e = std::max(std::abs(ea), std::abs(eb)) + pad;
        const double er =
            std::max(std::abs(std::max(tau_a, p.lo) - pad - p.m), std::abs(std::min(tau_b, p.hi) + pad - p.m));
        const double na = p.a.norm(), nj = p.j.norm();
        const Eigen::Vector3d fa = (p.a + p.j * ea) * (ta_s * ta_s) + (p.w + p.a * ea) * pa.ds;
        const Eigen::Vector3d fb = (p.a + p.j * eb) * (tb_s * tb_s) + (p.w + p.a * eb) * pb.ds;
        const Eigen::Vector3d ga =
            p.j * (ta_s * ta_s * ta_s) + (p.a + p.j * ea) * (3.0 * ta_s * pa.ds) + (p.w + p.a * ea) * c;
        const Eigen::Vector3d gb =
            p.j * (tb_s * tb_s * tb_s) + (p.a + p.j * eb) * (3.0 * tb_s * pb.ds) + (p.w + p.a * eb) * c;
        const double s2 = big_s * big_s, dd = big_d * big_d, pe = na + nj * big_e;
        const double f2 = 5.0 * nj * s2 * big_d + pe * (2.0 * dd + 2.0 * big_s * ac) + na * (dd + 2.0 * big_s * ac);
        const double g2 = nj * (6.0 * big_s * dd + 3.0 * s2 * ac) + 3.0 * nj * (3.0 * big_s * dd + 2.0 * s2 * ac) +
                          9.0 * pe * big_d * ac + na * big_d * ac;
        const double r_w = p.jseg * er * er / 2.0 + p.ew, r_a = p.snap * er * er / 2.0 + p.ea;
        const double r_j = p.snap * er + p.ej;
        const double b_alpha = std::max(fa.norm(), fb.norm()) * (1.0 + 1e-12) + d8 * f2 + r_a * s2 + r_w * big_d;
        const double b_jerk = std::max(ga.norm(), gb.norm()) * (1.0 + 1e-12) + d8 * g2 + r_j * s2 * big_s +
                              3.0 * r_a * big_s * big_d + r_w * ac;
        out.alpha = std::max(out.alpha, b_alpha / a_max);
        out.jerk = std::max(out.jerk, b_jerk / j_max);
      }
      pa = pb;
    }
    t += h;
  }
  out.ok = std::isfinite(out.alpha) && std::isfinite(out.jerk);
  return out;
}

// The path's Taylor parts at plan time tau (the piece holding it; pieces are searched forward
// from `hint`): omega_p, alpha_p, jerk_p, for the plan (not the proof).
struct Local {
  Eigen::Vector3d w, a, j;
};
Local local_at(const Path& path, double tau, std::size_t& hint) noexcept {
  while (hint + 1 < path.count && path.piece[hint].hi < tau) ++hint;
  const Piece& p = path.piece[hint];
  const double e = tau - p.m;
  return {p.w + p.a * e, p.a + p.j * e, p.j};
}

// The interval of x with |p + q x| <= lim: [lo, hi] (empty: lo = hi = the x nearest to it).
struct Range {
  double lo, hi;
};
Range within(const Eigen::Vector3d& p, const Eigen::Vector3d& q, double lim) noexcept {
  const double qq = q.squaredNorm();
  if (!(qq > 0.0)) return {-1e300, 1e300};
  const double pq = p.dot(q), mid = -pq / qq;
  const double disc = pq * pq - qq * (p.squaredNorm() - lim * lim);
  if (!(disc > 0.0)) return {mid, mid};
  const double r = std::sqrt(disc) / qq;
  return {mid - r, mid + r};
}

struct Motion {
  double tau, s, d;
};
Motion advance(const Motion& m, double c, double h) noexcept {
  return {m.tau + m.s * h + 0.5 * m.d * h * h + c * h * h * h / 6.0, m.s + m.d * h + 0.5 * c * h * h, m.d + c * h};
}

// The jerk's room for c at a state, and the alpha's boundary for s' (module comment).
Range jerk_room(const Local& l, const Motion& m, double lim) noexcept {
  return within(l.j * (m.s * m.s * m.s) + l.a * (3.0 * m.s * m.d), l.w, lim);
}
double alpha_floor(const Local& l, const Motion& m, double lim) noexcept {
  return within(l.a * (m.s * m.s), l.w, lim).lo;
}

// The rise of s' from the state x (d = x.d < 0) to rest in n pieces of equal steps of s', each at
// the jerk's room for c (the smaller of the rooms at its two ends, each with the path's values at
// x and where the rise ends, l and l_end: the smaller of the two, |omega_p| may grow or shrink on
// the way): the s it takes (the least that rise can land from), and the pieces' c in order
// (rooms[0] first). Planned back from rest, where the room is that of s = s' = 0; a piece's start
// (s, s') follows from its c, so its room is found in kRiseRounds damped rounds, except the first
// piece's, which starts at x itself (where the rise is due, the s it takes is x.s).
double rise(const Local& l, const Local& l_end, const Motion& x, int n, double j_lim, double* rooms) noexcept {
  const double step = -x.d / n;
  const auto room = [&](double s, double d) {
    const Motion at{x.tau, s, d};
    return std::min(jerk_room(l, at, j_lim).hi, jerk_room(l_end, at, j_lim).hi);
  };
  double s = 0.0;
  for (int k = n - 1; k >= 0; --k) {
    const double d_end = -(n - 1 - k) * step, d_start = d_end - step;
    const double r_end = room(s, d_end);
    double r = r_end;
    if (k == 0) {
      r = std::min(r_end, jerk_room(l, x, j_lim).hi);
    } else {
      for (int it = 0; it < kRiseRounds && r > 0.0; ++it) {
        const double s_start = s + (d_start * d_start - d_end * d_end) / (2.0 * r);
        r = 0.5 * (r + std::min(r_end, room(s_start, d_start)));
      }
    }
    if (!(r > 0.0)) return 1e300;
    s += (d_start * d_start - d_end * d_end) / (2.0 * r);
    rooms[k] = r;
  }
  return s;
}

// The path's values where a rise from x ends, about: a rise of one constant c from x covers
// x.s^2 / |x.d| x 2/3 of plan time (s falls from x.s to 0 in 2 x.s / |x.d|, a third of it on average).
Local rise_end(const Path& path, const Motion& x, std::size_t hint) noexcept {
  return local_at(path, x.tau + 2.0 / 3.0 * x.s * x.s / std::max(-x.d, 1e-300), hint);
}

// The plan of the module comment within the limits a_lim, j_lim (kappa x the limits); false: no
// landing within the pieces.
bool generate(const Path& path, double tau0, double s0, double a_lim, double j_lim, double t_guess,
              ProfilePieces& out) noexcept {
  out.count = 0;
  std::size_t hint = 0;
  Motion m{tau0, s0, 0.0};
  bool hold = false;
  const double h_down = t_guess / kDownSteps, h_hold = t_guess / kHoldSteps;
  double rooms[kUp];
  // How late the rise from the state x would start: the s it needs less the s left (>= 0: it
  // must start), with the path's values at x.
  const auto late = [&](const Motion& x) {
    std::size_t hint_x = hint;
    if (!(x.d < 0.0)) return -x.s;
    const Local l = local_at(path, x.tau, hint_x);
    return std::min(rise(l, rise_end(path, x, hint_x), x, kUp, j_lim, rooms), 1e300) - x.s;
  };
  double late_next = late(m);  // late() at the next piece's start
  while (out.count < ProfilePieces::kMax - kUp) {
    const Local l = local_at(path, m.tau, hint);
    const double late_m = late_next;
    if (m.d < 0.0 && late_m >= 0.0) break;
    const Range room = jerk_room(l, m, j_lim);
    const double floor = alpha_floor(l, m, a_lim);
    double c = 0.0, h = 0.0;
    bool to_hold = false;
    if (!hold) {
      c = std::min(room.lo, 0.0);
      h = h_down;
      // The room at the piece's end with that c (the cross term grows with |s'|).
      const Motion e = advance(m, c, h);
      std::size_t hint_e = hint;
      const Range room_e = jerk_room(local_at(path, e.tau, hint_e), e, j_lim);
      c = std::min(std::max(c, room_e.lo), 0.0);
      if (!(c < 0.0)) c = -1e-9;
      if (m.d + c * h <= floor) {
        h = std::max((floor - m.d) / c, 0.0);
        to_hold = true;
      }
    } else {
      const double left = ProfilePieces::kMax - kUp - out.count;
      h = std::max(h_hold, m.s / std::max(std::abs(m.d), 1e-300) / left);
      double target = floor;
      for (int it = 0; it < 2; ++it) {
        c = std::clamp((target - m.d) / h, room.lo, room.hi);
        const Motion e = advance(m, c, h);
        std::size_t hint_e = hint;
        target = alpha_floor(local_at(path, e.tau, hint_e), e, a_lim);
      }
      c = std::clamp((target - m.d) / h, room.lo, room.hi);
      if (m.d + c * h > 0.0) c = -m.d / h;  // s' stays <= 0
    }
    // The rise starts within this piece: where it must (false position, Illinois: kFind steps on
    // the piece's time, the end kept where the rise is already due).
    bool rising = false;
    if (h > 0.0) {
      double late_hi = late(advance(m, c, h));
      late_next = late_hi;
      if (late_hi >= 0.0) {
        double lo = 0.0, hi = h, late_lo = late_m;
        for (int it = 0; it < kFind && hi - lo > 1e-9 * h; ++it) {
          // Every third step, and where the rise has no room at all (late_hi near 1e300), bisection.
          const bool halve = it % 3 == 2 || !(late_hi < 1e200);
          const double x = halve ? 0.5 * (lo + hi)
                                 : std::clamp(lo - late_lo * (hi - lo) / (late_hi - late_lo), lo + 1e-3 * (hi - lo),
                                              hi - 1e-3 * (hi - lo));
          const double late_x = late(advance(m, c, x));
          if (late_x >= 0.0) {
            hi = x, late_hi = late_x, late_lo *= 0.5;
          } else {
            lo = x, late_lo = late_x, late_hi *= 0.5;
          }
        }
        h = hi;
        rising = true;
      }
    }
    if (h > 0.0) {
      out.dds[out.count] = c;
      out.duration[out.count] = h;
      ++out.count;
      m = advance(m, c, h);
    }
    hold = hold || to_hold;
    if (rising || !(m.s > 0.0)) break;
  }
  // The rise: kUp pieces of equal steps of s', each planned again from the state it starts at
  // (its c scaled so that the rise lands at rest from the s left); the last lands exactly.
  for (int k = 0; k < kUp; ++k) {
    if (!(m.s > 0.0) || !(m.d < 0.0) || !std::isfinite(m.s) || !std::isfinite(m.d)) return false;
    const int n = kUp - k;
    double c = m.d * m.d / (2.0 * m.s), h = -2.0 * m.s / m.d;
    if (n > 1) {
      const Local l = local_at(path, m.tau, hint);
      const double need = rise(l, rise_end(path, m, hint), m, n, j_lim, rooms);
      if (!(need < 1e300)) return false;
      c = rooms[0] * need / m.s;
      h = -m.d / n / c;
    }
    out.dds[out.count] = c;
    out.duration[out.count] = h;
    ++out.count;
    m = advance(m, c, h);
  }
  return true;
}

}  // namespace

bool SamplerSource::jerk_stop(double tau0, double s0, double a_max, double j_max, double t_max,
                              ProfilePieces& out) const noexcept {
  const Trajectory& tr = sampler_.trajectory();
  if (tr.method() != Method::c2 || tr.warped() || tr.segment_count() == 0 || !(s0 > 0.0) || !std::isfinite(s0) ||
      !(a_max > 0.0) || !(j_max > 0.0) || !(t_max > 0.0) || !std::isfinite(t_max) || !(tau0 >= 0.0) ||
      !(tau0 < tr.duration())) {
    return false;
  }
  // s falls from s0 (s' <= 0, certified): the stop covers at most s0 t_max of plan time.
  const double t_end = std::min(tr.duration(), tau0 + s0 * t_max + 1e-9 * (1.0 + tau0));
  Path path;
  if (!build_path(tr, &tree_[leaves_], tau0, t_end, path)) return false;
  std::size_t hint = 0;
  const Local l0 = local_at(path, tau0, hint);
  const double v0 = l0.w.norm() * s0;
  const double a0 = v0 > 0.0 ? l0.w.dot(l0.a) / l0.w.norm() * s0 * s0 : 0.0;
  double best = t_max, pass = 0.0, fail = 2.0, kappa = 1.0;
  bool found = false;
  for (int r = 0; r < kRounds; ++r) {
    const double t_guess = std::max(minimal_stop_time(v0, a0, kappa * a_max, kappa * j_max), 1e-6);
    ProfilePieces pc;
    double excess = 2.0;
    if (generate(path, tau0, s0, kappa * a_max, kappa * j_max, t_guess, pc)) {
      const ScaleProfile prof(s0, 0.0, pc, 0.0);
      const Excess x = certify(path, prof, pc, tau0, a_max, j_max);
      excess = x.ok ? std::max(x.alpha, x.jerk) : 2.0;
      if (excess <= 1.0) {
        if (prof.duration() < best) best = prof.duration(), out = pc, found = true;
        pass = kappa;
      }
    }
    if (excess > 1.0) fail = std::min(fail, kappa);
    if (fail - pass < 3e-3) break;
    if (pass == 0.0) {
      kappa = std::min(0.999 * kappa, kappa / std::pow(std::min(excess, 2.0), 1.5));
    } else {
      kappa = 0.5 * (pass + std::min(fail, 1.0));
      if (fail > 1.0) break;  // the full limits passed
    }
  }
  return found;
}

bool SamplerSource::jerk_stop_bounds(double tau0, double s0, const ProfilePieces& pieces, double& alpha,
                                     double& jerk) const noexcept {
  const Trajectory& tr = sampler_.trajectory();
  if (tr.method() != Method::c2 || tr.warped() || tr.segment_count() == 0 || !(s0 > 0.0) || !std::isfinite(s0) ||
      !(tau0 >= 0.0) || !(tau0 < tr.duration())) {
    return false;
  }
  const ScaleProfile prof(s0, 0.0, pieces, 0.0);
  const double t_end = std::min(tr.duration(), tau0 + prof.covered() + 2e-9 * (1.0 + tau0));
  Path path;
  if (!build_path(tr, &tree_[leaves_], tau0, t_end, path)) return false;
  const Excess x = certify(path, prof, pieces, tau0, 1.0, 1.0);
  alpha = x.alpha;
  jerk = x.jerk;
  return x.ok;
}

}  // namespace rotrax
