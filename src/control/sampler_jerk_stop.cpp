// control_detail::jerk_stop (rotrax/control/jerk_stop_path.hpp) and SamplerSource::jerk_stop
// (rotrax/control/sampler_source.hpp): a stop with a jerk limit along a path given in pieces (a c2
// plan: build_path; a followed target stream: src/stream/follower_jerk_stop.cpp), its s''
// planned from the path's own motion and certified with the directions of the path's omega,
// alpha and jerk (the proof: jerk_stop_proof.cpp).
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
// On a path whose jerk jumps (Path::jump > 0, a followed target's correction: +J, -J, +J along
// omega_p), the rooms at a piece's two ends say nothing of a phase between them, so a piece of
// the fall or the hold that would cross a jump ends 3 pads of plan time before it, and a piece of
// 6 pads crosses it with a c within the rooms on both sides (the proof takes the path on both
// sides within a pad of it); where the room's lower end is > 0 (the path's own jerk points
// against braking) the fall brakes less, s' staying <= 0; where braking has little room the fall's
// pieces are kBlocked x shorter (the room grows with |s'|: the 3 alpha_p s s' term); and where
// the stop cannot start braking at all it first coasts at s0 to the next jump (c = 0, s' = 0:
// the path's own motion, proved by its own bounds, jerk_stop_proof.cpp, Excess::coast, to
// kCoastTol). At most kMaxJumps jumps, each 2 pieces, while 9 pieces are left for the rest.
// kappa is searched (kRounds candidates: scaled down by the excess of the last proof until one
// passes, up where a kappa leaves no plan, then bisection) for the fastest stop that passes the
// proof with the full limits.
// The path is taken over a window of plan time sized by the stop's own need (kWindow x the 1-D
// minimal stop), once wider (kWiden x) where a plan ran past it and none passed.
// Bounded work, no allocation: per window (at most two) the path's pieces once
// (jerk_stop_proof.hpp: at most kMaxSegments segments, kMaxBoxes enclosures in all and kMaxPieces
// evaluations, about 35 KB on the stack); then at most kRounds candidates, each at most kMax - kUp pieces before the rise (each: a few rooms and one rise of
// kUp x (2 kRiseRounds + 1) x 2 rooms), one search of kFind rises, kUp rise pieces, and one proof;
// per window the jumps once (kMaxPieces differences) and per piece at most one Newton search of 8
// steps to a jump.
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

constexpr int kRounds = 12;         // candidates per stop
constexpr int kDownSteps = 8;       // pieces of the ramp down (about)
constexpr int kHoldSteps = 12;      // pieces of the hold (about)
constexpr int kUp = 4;              // pieces of the rise
constexpr double kBlocked = 4.0;    // the fall's pieces are this much shorter where braking has little room,
constexpr int kBlockedPieces = 14;  // among the stop's first pieces
constexpr int kRiseRounds = 6;      // rounds of each rise piece's room
constexpr int kFind = 18;           // steps to find where the rise starts
constexpr double kWindow = 3.0;     // the plan-time window: x the minimal stop's s0 t_min (jerk_stop)
constexpr double kWiden = 3.0;      // and once that much wider
// A coast at the stop's start is the path's own motion (s = s0 <= 1): taken within the path's own
// certified bounds to the tolerance they are certified to (the online generator's: 1e-10), as
// the loop's own coast to a source's next piece (ControlLoop::stop_on_path).
constexpr double kCoastTol = 1e-9;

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

// Where the path's jerk jumps (on a path with Path::jump > 0: a piece boundary whose two pieces'
// jerks differ by more than jump x the jerk limit; a followed target's bang-bang correction, 2 J
// at a switch): a piece of the fall or the hold that would cross one ends there instead, and the
// next is planned with the values after it (the rooms at a piece's two ends say nothing of a
// phase between them).
constexpr int kMaxJumps = 16;
struct Jumps {
  std::array<std::size_t, kMaxJumps> piece{};  // the first piece after each jump
  int n = 0;
};
Jumps jumps_of(const Path& path, double j_max) noexcept {
  Jumps out;
  if (!(path.jump > 0.0)) return out;
  for (std::size_t k = 1; k < path.count && out.n < kMaxJumps; ++k) {
    if ((path.piece[k].j - path.piece[k - 1].j).norm() > path.jump * j_max)
      out.piece[static_cast<std::size_t>(out.n++)] = k;
  }
  return out;
}

// The time h' <= h at which the piece (c from m) reaches plan time edge (m.tau < edge <= its end):
// Newton from below on tau(h), increasing and concave while s > 0 and s' <= 0, so every step
// stays below the root.
double time_to(const Motion& m, double c, double h, double edge) noexcept {
  double x = std::clamp((edge - m.tau) / m.s, 0.0, h);
  for (int it = 0; it < 8; ++it) {
    const Motion e = advance(m, c, x);
    if (!(e.s > 0.0)) break;
    x = std::clamp(x + (edge - e.tau) / e.s, 0.0, h);
  }
  return x;
}

// The plan of the module comment within the limits a_lim, j_lim (kappa x the limits); false: no
// landing within the pieces.
bool generate(const Path& path, const Jumps& jumps, double tau0, double s0, double a_lim, double j_lim, double t_guess,
              ProfilePieces& out) noexcept {
  out.count = 0;
  std::size_t hint = 0;
  int jump = 0;  // the next jump ahead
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
  std::size_t across = 0;      // > 0: the piece after a jump (the last piece ended 3 pads before it)
  while (out.count < ProfilePieces::kMax - kUp) {
    if (across > 0 && m.s > 0.0) {
      // Across the jump: 6 pads of plan time with a c within the rooms on both sides of it (the
      // proof takes the path on either side within a pad of it), then the values after it.
      const Range left = jerk_room(local_at(path, m.tau, hint), m, j_lim);
      std::size_t after = across;
      const Range right = jerk_room(local_at(path, path.piece[across].lo, after), m, j_lim);
      double c = std::max({left.lo, right.lo, m.d < 0.0 ? -1e300 : 0.0});
      if (!(c <= std::min(left.hi, right.hi))) c = std::min(left.hi, right.hi);
      const double h = 6.0 * path.pad / m.s;
      if (m.d + c * h > 0.0) c = -m.d / h;  // s' stays <= 0
      out.dds[out.count] = c;
      out.duration[out.count] = h;
      ++out.count;
      m = advance(m, c, h);
      hint = std::max(hint, across);
      across = 0;
      late_next = late(m);
      continue;
    }
    const Local l = local_at(path, m.tau, hint);
    const double late_m = late_next;
    if (m.d < 0.0 && late_m >= 0.0) break;
    const Range room = jerk_room(l, m, j_lim);
    const double floor = alpha_floor(l, m, a_lim);
    // The next jump, while the pieces leave room for the rest of the stop. A piece ends 3 pads of
    // plan time before it: the proof takes every plan time within a pad of an interval's as its own
    // (rounding), so a piece that ended at the jump itself would be checked against the path after
    // it too, with its own c.
    while (jump < jumps.n && path.piece[jumps.piece[static_cast<std::size_t>(jump)]].lo <= m.tau + 4.0 * path.pad) {
      ++jump;
    }
    const bool capped = jump < jumps.n && out.count + 9 < ProfilePieces::kMax - kUp;
    const double edge = capped ? path.piece[jumps.piece[static_cast<std::size_t>(jump)]].lo - 3.0 * path.pad : 1e300;
    const auto cap = [&](double c_, double& h_) {
      if (advance(m, c_, h_).tau > edge) {
        h_ = time_to(m, c_, h_, edge);
        return true;
      }
      return false;
    };
    double c = 0.0, h = 0.0;
    bool to_hold = false, at_jump = false;
    if (!hold && out.count == 0 && room.lo >= 0.0 && jump < jumps.n) {
      // No room to start braking (the path's own jerk uses the limit against it): coast at s0 to
      // the next jump (certify: Excess::coast), and brake from there.
      c = 0.0;
      h = 1e300;
      at_jump = cap(c, h);
      if (!at_jump) return false;
    } else if (!hold && !(path.jump > 0.0)) {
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
    } else if (!hold) {
      // A path whose jerk jumps (Path::jump): the room's lower end may be > 0 (less braking),
      // and the pieces cross no jump.
      c = room.lo;
      // Where the path's own jerk leaves little room (c above half the jerk's full braking), the
      // room grows as s' does: shorter pieces follow it.
      const bool blocked = c > -0.5 * j_lim / std::max(l.w.norm(), 1e-300) && out.count < kBlockedPieces;
      h = blocked ? h_down / kBlocked : h_down;
      (void)cap(std::min(c, 0.0), h);
      // The room at the piece's end with that c (the cross term grows with |s'|).
      const Motion e = advance(m, std::min(c, 0.0), h);
      std::size_t hint_e = hint;
      const Range room_e = jerk_room(local_at(path, e.tau, hint_e), e, j_lim);
      c = std::max(c, room_e.lo);
      // Where the room says less braking (c > 0), s' rises toward 0 but stays <= 0.
      c = c > 0.0 ? std::min(c, -m.d / h) : c;
      if (!(c < 0.0) && !(m.d < 0.0)) c = -1e-9;
      if (c < 0.0 && m.d + c * h <= floor) {
        h = std::max((floor - m.d) / c, 0.0);
        to_hold = true;
      }
      at_jump = cap(c, h);
    } else {
      const double left = ProfilePieces::kMax - kUp - out.count;
      h = std::max(h_hold, m.s / std::max(std::abs(m.d), 1e-300) / left);
      (void)cap(0.0, h);
      double target = floor;
      for (int it = 0; it < 2; ++it) {
        c = std::clamp((target - m.d) / h, room.lo, room.hi);
        const Motion e = advance(m, c, h);
        std::size_t hint_e = hint;
        target = alpha_floor(local_at(path, e.tau, hint_e), e, a_lim);
      }
      c = std::clamp((target - m.d) / h, room.lo, room.hi);
      if (m.d + c * h > 0.0) c = -m.d / h;  // s' stays <= 0
      at_jump = cap(c, h);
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
    // At a jump: the next piece crosses it (above).
    if (at_jump && !rising) across = jumps.piece[static_cast<std::size_t>(jump)];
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

// The stop of jerk_stop taking less than t_max, on the path over [tau0, tau0 + s0 t_win]
// (t_win <= t_max); past: a plan ran past that window.
bool jerk_stop_in(const control_detail::PathSource& src, double tau0, double s0, double a_max, double j_max,
                  double t_max, double t_win, ProfilePieces& out, bool& past) noexcept {
  const double t_end = std::min(src.end, tau0 + s0 * t_win + 1e-9 * (1.0 + tau0));
  Path path;
  if (!src.build(src.self, tau0, t_end, path)) return false;
  std::size_t hint = 0;
  const Local l0 = local_at(path, tau0, hint);
  const Jumps jumps = jumps_of(path, j_max);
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
    const bool planned = generate(path, jumps, tau0, s0, kappa * a_max, kappa * j_max, t_guess, pc);
    if (planned) {
      const ScaleProfile prof(s0, 0.0, pc, 0.0);
      past = past || !(tau0 + prof.covered() + path.pad <= path.end);
      const Excess x = certify(path, prof, pc, tau0, a_max, j_max);
      excess = x.ok && x.coast <= 1.0 + kCoastTol ? std::max(x.alpha, x.jerk) : 2.0;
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

namespace control_detail {

bool jerk_stop(const PathSource& src, double tau0, double s0, double w0, double a0, double a_max, double j_max,
               double t_max, ProfilePieces& out) noexcept {
  if (src.build == nullptr || !(s0 > 0.0) || !std::isfinite(s0) || !(a_max > 0.0) || !(j_max > 0.0) || !(t_max > 0.0) ||
      !std::isfinite(t_max) || !(tau0 >= 0.0) || !(tau0 < src.end) || !std::isfinite(w0) || !std::isfinite(a0)) {
    return false;
  }
  // The window of plan time the path is taken over: s falls from s0 (s' <= 0, certified), so a
  // stop of at most t_win covers at most s0 t_win of it. t_win is sized by the stop's own need,
  // kWindow x the 1-D minimal stop from the path's |omega| and along-track alpha at tau0 (no stop is
  // faster), not by t_max alone (a slower stop's time, or 1 s: over a path of short segments that
  // window spans more segments than the pieces can hold); once wider (kWiden x) where no stop
  // passed and a plan ran past the window.
  const double t_min = minimal_stop_time(w0 * s0, a0 * s0 * s0, a_max, j_max);
  double t_win = std::min(t_max, kWindow * std::max(t_min, 1e-6));
  for (int attempt = 0; attempt < 2; ++attempt) {
    bool past = false;
    if (jerk_stop_in(src, tau0, s0, a_max, j_max, t_max, t_win, out, past)) return true;
    if (!past || !(t_win < t_max)) break;
    t_win = std::min(t_max, kWiden * t_win);
  }
  return false;
}

}  // namespace control_detail

namespace {

// A c2 plan's pieces (jerk_stop_proof.hpp, build_path) for control_detail::jerk_stop.
struct C2Path {
  const Trajectory* tr;
  const RateBounds* segments;
};
bool build_c2(const void* self, double tau0, double t_end, Path& path) noexcept {
  const auto& p = *static_cast<const C2Path*>(self);
  return build_path(*p.tr, p.segments, tau0, t_end, path);
}

}  // namespace

bool SamplerSource::jerk_stop(double tau0, double s0, double a_max, double j_max, double t_max,
                              ProfilePieces& out) const noexcept {
  const Trajectory& tr = sampler_.trajectory();
  if (tr.method() != Method::c2 || tr.warped() || tr.segment_count() == 0 || !(tau0 >= 0.0) ||
      !(tau0 < tr.duration())) {
    return false;
  }
  const State st0 = tr.at(tau0);
  const double w0 = st0.omega.norm();
  const double a0 = w0 > 0.0 ? st0.omega.dot(st0.alpha) / w0 : 0.0;
  const C2Path self{&tr, &tree_[leaves_]};
  return control_detail::jerk_stop({&self, &build_c2, tr.duration()}, tau0, s0, w0, a0, a_max, j_max, t_max, out);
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
