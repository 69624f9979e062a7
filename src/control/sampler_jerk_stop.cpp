// SamplerSource::jerk_stop (rotrax/control/sampler_source.hpp): a stop with a jerk limit along a c2
// path, its s'' planned from the path's own motion and certified with the directions of the
// path's omega, alpha and jerk (the proof: jerk_stop_proof.cpp).
//
// A stop at rate s (plan time tau advances at s, s' = ds/dt, s'' = c) commands (time_scale.hpp)
//   alpha = alpha_p s^2 + omega_p s',   jerk = jerk_p s^3 + 3 alpha_p s s' + omega_p c.
// The norm bounds (phased_jerk_stop) take |jerk_p| s^3 + 3 |alpha_p| s |s'| + |omega_p| |c| <= J,
// but a path's own jerk and alpha at speed lie mostly along omega (a plan speeding up or slowing
// down), and braking (c < 0, s' < 0) cancels what points forward: the along-track part behaves as
// a 1-D speed v = |omega_p| s, whose stop takes minimal_stop_time.
//
// The plan (generate): pieces of constant c, in three phases as the 1-D time-optimal stop has,
// each chosen from the exact constraints with the path's values (its Taylor parts, local_at)
// within kappa x the limits:
//   fall: c the most negative value with |jerk| <= kappa J at the piece's start and end, until s'
//     meets the most negative s' with |alpha| <= kappa A (about kDownSteps pieces);
//   hold: s' follows that boundary, c within the jerk's room (about kHoldSteps pieces);
//   rise: kUp pieces of equal steps of s' back to rest, each at the jerk's room where it runs
//     (rise(): planned back from rest), the last one c = s'^2 / (2 s), which brings s and s' to 0
//     together; it starts where the s the rise needs reaches the s left (false position on the
//     piece's time, kFind steps), and each of its pieces is planned again from the state it
//     starts at.
// kappa is searched (kRounds candidates: scaled down by the excess of the last proof until one
// passes, up where a kappa leaves no plan, then bisection) for the fastest stop that passes the
// proof with the full limits.
// The path is taken over a window of plan time sized by the stop's own need (kWindow x the 1-D
// minimal stop), once wider (kWiden x) where a plan ran past it and none passed.
// Bounded work, no allocation: per window (at most two) the path's pieces once
// (jerk_stop_proof.hpp: at most kMaxSegments segments, kMaxBoxes enclosures in all and kMaxPieces
// evaluations, about 35 KB on the stack); then at most kRounds candidates, each at most kMax - kUp pieces before the rise (each: a few rooms and one rise of
// kUp x (2 kRiseRounds + 1) x 2 rooms), one search of kFind rises, kUp rise pieces, and one proof.
#include <algorithm>
#include <array>
#include <cmath>

#include "jerk_stop_proof.hpp"
#include "rotrax/control/sampler_source.hpp"
#include "rotrax/control/time_scale.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {

namespace {

using control_detail::build_path;
using control_detail::certify;
using control_detail::Excess;
using control_detail::Path;
using control_detail::Piece;

constexpr int kRounds = 12;      // candidates per stop
constexpr int kDownSteps = 8;    // pieces of the ramp down (about)
constexpr int kHoldSteps = 12;   // pieces of the hold (about)
constexpr int kUp = 4;           // pieces of the rise
constexpr int kRiseRounds = 6;   // rounds of each rise piece's room
constexpr int kFind = 18;        // steps to find where the rise starts
constexpr double kWindow = 3.0;  // the plan-time window: x the minimal stop's s0 t_min (jerk_stop)
constexpr double kWiden = 3.0;   // and once that much wider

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

// The stop of SamplerSource::jerk_stop taking less than t_max, on the path over
// [tau0, tau0 + s0 t_win] (t_win <= t_max); past: a plan ran past that window.
bool jerk_stop_in(const Trajectory& tr, const RateBounds* segments, double tau0, double s0, double a_max, double j_max,
                  double t_max, double t_win, ProfilePieces& out, bool& past) noexcept {
  const double t_end = std::min(tr.duration(), tau0 + s0 * t_win + 1e-9 * (1.0 + tau0));
  Path path;
  if (!build_path(tr, segments, tau0, t_end, path)) return false;
  std::size_t hint = 0;
  const Local l0 = local_at(path, tau0, hint);
  const double v0 = l0.w.norm() * s0;
  const double a0 = v0 > 0.0 ? l0.w.dot(l0.a) / l0.w.norm() * s0 * s0 : 0.0;
  // kappa's search: pass, the largest kappa whose stop passed the proof; fail, the smallest above
  // it whose stop did not; low, the largest below fail with no plan (a kappa below the path's own
  // use of a limit leaves the plan no room to start braking).
  double best = t_max, pass = 0.0, fail = 2.0, low = 0.0, kappa = 1.0;
  bool found = false;
  for (int r = 0; r < kRounds; ++r) {
    const double t_guess = std::max(minimal_stop_time(v0, a0, kappa * a_max, kappa * j_max), 1e-6);
    ProfilePieces pc;
    double excess = 2.0;
    const bool planned = generate(path, tau0, s0, kappa * a_max, kappa * j_max, t_guess, pc);
    if (planned) {
      const ScaleProfile prof(s0, 0.0, pc, 0.0);
      past = past || !(tau0 + prof.covered() + path.pad <= path.end);
      const Excess x = certify(path, prof, pc, tau0, a_max, j_max);
      excess = x.ok ? std::max(x.alpha, x.jerk) : 2.0;
      if (excess <= 1.0) {
        if (prof.duration() < best) best = prof.duration(), out = pc, found = true;
        pass = kappa;
      } else {
        fail = std::min(fail, kappa);
      }
    } else if (kappa < 1.0 && pass == 0.0) {
      low = std::max(low, kappa);
    } else {
      fail = std::min(fail, kappa);
    }
    if (fail - std::max(pass, low) < 3e-3) break;
    if (pass > 0.0) {
      if (fail > 1.0) break;  // the full limits passed
      kappa = 0.5 * (pass + fail);
    } else if (!planned) {
      kappa = 0.5 * (low + std::min(fail, 1.0));
    } else {
      kappa = std::max(kappa * std::clamp(1.0 / excess, 0.7, 0.999), 0.5 * (low + fail));
    }
  }
  return found;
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
  // The window of plan time the path is taken over: s falls from s0 (s' <= 0, certified), so a
  // stop of at most t_win covers at most s0 t_win of it. t_win is sized by the stop's own need,
  // kWindow x the 1-D minimal stop from the path's |omega| and along-track alpha at tau0 (no stop is
  // faster), not by t_max alone (a slower stop's time, or 1 s: over a path of short segments that
  // window spans more segments than the pieces can hold); once wider (kWiden x) where no stop
  // passed and a plan ran past the window.
  const State st0 = tr.at(tau0);
  const double w0 = st0.omega.norm(), v0 = w0 * s0;
  const double a0 = w0 > 0.0 ? st0.omega.dot(st0.alpha) / w0 * s0 * s0 : 0.0;
  const double t_min = minimal_stop_time(v0, a0, a_max, j_max);
  double t_win = std::min(t_max, kWindow * std::max(t_min, 1e-6));
  for (int attempt = 0; attempt < 2; ++attempt) {
    bool past = false;
    if (jerk_stop_in(tr, &tree_[leaves_], tau0, s0, a_max, j_max, t_max, t_win, out, past)) return true;
    if (!past || !(t_win < t_max)) break;
    t_win = std::min(t_max, kWiden * t_win);
  }
  return false;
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
