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
//   fall: c the most negative value with |jerk| <= kappa J at kInner points along the piece
//     (fit_room: between a piece's ends the path's jerk may jump at a knot), until s' meets its
//     boundary (alpha_floor, at the piece's start and end): the most negative s' with
//     |alpha| <= kappa A and with the jerk's part across omega_p, |jerk_p s^3 + 3 alpha_p s s'|
//     across omega_p, within kAcross x kappa J (no c can change that part: on a curved path it
//     caps the braking, and a boundary on alpha alone led the fall where no c is left), and with
//     room for a rising c (kRiseRoom);
//   hold: s' follows that boundary, c within the jerk's room (about kHoldSteps pieces);
//   rise: kUp pieces of equal steps of s' back to rest, each at the jerk's room where it runs
//     (rise(): planned back from rest, with the path's values at the plan time each piece runs
//     at), the last one c = s'^2 / (2 s), which brings s and s' to 0 together; it starts where
//     the s the rise needs reaches the s left (false position on the piece's time, kFind steps;
//     not where the room at the state leaves c no positive value), and each of its pieces is
//     planned again from the state it starts at.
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
// proof with the full limits. Where none passes, the nearest is slowed down in time (stretch():
// the same s along the same plan time at lambda x the rate, kStretchRounds proofs; a kappa below
// the path's own use of a limit leaves no plan, a slower stretch always tends to the path's own
// motion).
// The path is taken over a window of plan time sized by the stop's own need (kWindow x the 1-D
// minimal stop), once wider (kWiden x) where a plan ran past it and none passed.
// Bounded work, no allocation: per window (at most two) the path's pieces once
// (jerk_stop_proof.hpp: at most kMaxSegments segments, kMaxBoxes enclosures in all and kMaxPieces
// evaluations, about 35 KB on the stack); then candidates, each at most kMax - kUp pieces before
// the rise (each: a few rooms, fit_room and one rise), one search of kFind rises, kUp rise pieces,
// and one proof; counted (kWork): no candidate starts once a stop's work reaches kWork rooms and
// proof pairs, so a stop's plan takes at most kWork plus one candidate plus its two paths;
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
constexpr int kRiseRounds = 3;      // rounds of each rise piece's room
constexpr int kFind = 12;           // steps to find where the rise starts
constexpr int kStretchRounds = 6;   // proofs of the nearest plan slowed down in time (jerk_stop_in)
constexpr int kInner = 4;           // points along a piece where c is kept within the jerk's room
constexpr double kWindow = 3.0;     // the plan-time window: x the minimal stop's s0 t_min (jerk_stop)
constexpr double kWiden = 3.0;      // and once that much wider
constexpr double kAcross = 0.8;     // share of the jerk limit the part across omega_p may take (alpha_floor)
constexpr double kRiseRoom = 0.1;   // the c a rise keeps room for, x j_lim / |omega_p| (alpha_floor)
// The work of a stop's plan, counted in rooms (one jerk_room or alpha_floor: a few vector
// operations and a square root) and proof pairs (Excess::pairs, about as many): no candidate starts
// once kWork are spent. So a stop takes at most kWork plus one candidate plus its windows' paths
// (jerk_stop_proof.hpp's bounds; two windows at most).
constexpr std::size_t kRiseWork = kUp * (2 * kRiseRounds + 2) + 1;  // rooms of one rise() (with its lookups)
constexpr std::size_t kFitWork = 2 * kInner;                        // rooms of one fit_room()
constexpr std::size_t kFloorWork = 2;                               // rooms of one alpha_floor() (five ranges)
constexpr std::size_t kWork = 6000;
constexpr std::size_t kKappaTenths = 7;  // of the work left, tenths the kappa search may take (jerk_stop_in)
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
  const double e = std::clamp(tau, p.lo, p.hi) - p.m;  // past the pieces: the last one's end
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

// The path's Taylor parts at any plan time tau (binary search over the pieces; for the rise,
// which is planned backwards in plan time).
Local local_near(const Path& path, double tau) noexcept {
  std::size_t lo = 0, hi = path.count - 1;
  while (lo < hi) {  // at most log2(kMaxPieces) steps: the first piece with hi >= tau
    const std::size_t mid = (lo + hi) / 2;
    if (path.piece[mid].hi < tau) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  const Piece& p = path.piece[lo];
  const double e = std::clamp(tau, p.lo, p.hi) - p.m;  // past the pieces: the last one's end
  return {p.w + p.a * e, p.a + p.j * e, p.j};
}

// The jerk's room for c at a state, and the boundary for s' (module comment): the most negative s'
// with |alpha| <= lim, and with the jerk's part across omega_p, |jerk_p s^3 + 3 alpha_p s s'| across
// omega_p (which no c can change), within kAcross x j_lim (or, where that leaves no braking, within
// kAcross of the way to the jerk's own boundary), so that c keeps room along omega_p.
Range jerk_room(const Local& l, const Motion& m, double lim) noexcept {
  return within(l.j * (m.s * m.s * m.s) + l.a * (3.0 * m.s * m.d), l.w, lim);
}
double alpha_floor(const Local& l, const Motion& m, double a_lim, double j_lim, bool rise_room) noexcept {
  const double floor_a = within(l.a * (m.s * m.s), l.w, a_lim).lo;
  const double ww = l.w.squaredNorm();
  if (!(ww > 0.0)) return floor_a;
  const Eigen::Vector3d across_j = l.j - l.w * (l.w.dot(l.j) / ww), across_a = l.a - l.w * (l.w.dot(l.a) / ww);
  const Eigen::Vector3d p = across_j * (m.s * m.s * m.s), q = across_a * (3.0 * m.s);
  const double floor_j = std::min(within(p, q, kAcross * j_lim).lo, kAcross * within(p, q, j_lim).lo);
  // And a rise stays possible: c0 = kRiseRoom x j_lim / |omega_p| > 0 within the room (along omega_p
  // the cross term 3 alpha_p s s' of a path slowing down leaves c no positive value where s' falls
  // too far), in the same shares. Not on a path whose jerk jumps (Path::jump: a followed
  // correction's own jerk is +-J along omega_p, so this boundary would stop the fall there; its
  // plan waits and crosses the jumps instead).
  if (!rise_room) return std::max(floor_a, floor_j);
  const double c0 = kRiseRoom * j_lim / std::sqrt(ww);
  const Eigen::Vector3d p_rise = l.j * (m.s * m.s * m.s) + l.w * c0, q_rise = l.a * (3.0 * m.s);
  const double floor_r =
      std::min(within(p_rise, q_rise, kAcross * j_lim).lo, kAcross * within(p_rise, q_rise, j_lim).lo);
  return std::max({floor_a, floor_j, floor_r});
}

// The plan time a piece of constant c from (s, d) over h covers.
double covered(double s, double d, double c, double h) noexcept {
  return s * h + 0.5 * d * h * h + c * h * h * h / 6.0;
}

// The rise of s' from the state x (d = x.d < 0) to rest in n pieces of equal steps of s', each at
// the jerk's room for c (the smaller of the rooms at its two ends, with the path's values where
// each end runs: the rise planned back from rest, whose plan time tau_end is estimated, rise_end;
// each piece's ends lie the plan time of the pieces after it before that): the s it takes (the
// least that rise can land from), and the pieces' c in order (rooms[0] first). Planned back from
// rest, where the room is that of s = s' = 0; a piece's start (s, s') follows from its c, so its
// room is found in kRiseRounds damped rounds, except the first piece's, which starts at x itself
// (where the rise is due, the s it takes is x.s); -1 where the room at x itself leaves c no
// positive value (no rise can start there).
double rise(const Path& path, const Local& l, double tau_end, const Motion& x, int n, double j_lim,
            double* rooms) noexcept {
  const double step = -x.d / n;
  const auto room = [&](const Local& at_l, double s, double d) {
    return jerk_room(at_l, Motion{x.tau, s, d}, j_lim).hi;
  };
  double s = 0.0, cov = 0.0;  // the s and the plan time from the piece's end to rest
  for (int k = n - 1; k >= 0; --k) {
    const double d_end = -(n - 1 - k) * step, d_start = d_end - step;
    const Local l_b = local_near(path, std::max(x.tau, tau_end - cov));
    const double r_end = room(l_b, s, d_end);
    double r = r_end;
    if (k == 0) {
      const double r_x = jerk_room(l, x, j_lim).hi;
      if (!(r_x > 0.0)) return -1.0;  // no rise can start at x (s' must still fall there)
      r = std::min(r_end, r_x);
    } else {
      for (int it = 0; it < kRiseRounds && r > 0.0; ++it) {
        const double s_start = s + (d_start * d_start - d_end * d_end) / (2.0 * r);
        const double h = step / r;
        const Local l_a = local_near(path, std::max(x.tau, tau_end - cov - covered(s_start, d_start, r, h)));
        r = 0.5 * (r + std::min(r_end, room(l_a, s_start, d_start)));
      }
    }
    if (!(r > 0.0)) return 1e300;
    const double s_start = s + (d_start * d_start - d_end * d_end) / (2.0 * r);
    cov += covered(s_start, d_start, r, step / r);
    s = s_start;
    rooms[k] = r;
  }
  return s;
}

// Where a rise from x ends in plan time, about: a rise of one constant c from x covers
// x.s^2 / |x.d| x 2/3 of plan time (s falls from x.s to 0 in 2 x.s / |x.d|, a third of it on average).
double rise_end(const Motion& x) noexcept { return x.tau + 2.0 / 3.0 * x.s * x.s / std::max(-x.d, 1e-300); }

// The c of a piece of length h from m, moved into the jerk's room at kInner points along it (its
// end included; between a piece's ends the path's jerk may jump at a knot, and the room moves with
// the state, which moves with c: two rounds). Where the rooms do not meet: their middle.
double fit_room(const Path& path, std::size_t hint, const Motion& m, double c, double h, double j_lim) noexcept {
  for (int it = 0; it < 2; ++it) {
    double lo = -1e300, hi = 1e300;
    std::size_t hint_q = hint;
    for (int q = 1; q <= kInner; ++q) {
      const Motion e = advance(m, c, h * q / kInner);
      const Range r = jerk_room(local_at(path, e.tau, hint_q), e, j_lim);
      lo = std::max(lo, r.lo);
      hi = std::min(hi, r.hi);
    }
    c = lo <= hi ? std::clamp(c, lo, hi) : 0.5 * (lo + hi);
  }
  return c;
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
              ProfilePieces& out, std::size_t& work) noexcept {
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
    work += kRiseWork;
    if (!(x.d < 0.0)) return -x.s;
    const Local l = local_at(path, x.tau, hint_x);
    const double need = rise(path, l, rise_end(x), x, kUp, j_lim, rooms);
    return need < 0.0 ? -x.s : std::min(need, 1e300) - x.s;  // no rise from x: not yet due
  };
  double late_next = late(m);  // late() at the next piece's start
  std::size_t across = 0;      // > 0: the piece after a jump (the last piece ended 3 pads before it)
  // At most 2 kMax iterations (review10: one whose piece has no length adds none).
  for (int step = 0; step < 2 * ProfilePieces::kMax && out.count < ProfilePieces::kMax - kUp; ++step) {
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
    const double floor = alpha_floor(l, m, a_lim, j_lim, !(path.jump > 0.0));
    work += 1 + 2 * kFloorWork + kFitWork;  // the room, the boundary at both ends (the hold: two), fit_room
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
      h = h_down;
      // Within the room along the piece (the cross term grows with |s'|).
      c = std::min(fit_room(path, hint, m, std::min(room.lo, 0.0), h, j_lim), 0.0);
      if (!(c < 0.0)) c = -1e-9;
      // The boundary at the piece's end too (it moves with the path's values: at a knot it jumps).
      const Motion e = advance(m, c, h);
      std::size_t hint_e = hint;
      const double floor_e = alpha_floor(local_at(path, e.tau, hint_e), e, a_lim, j_lim, !(path.jump > 0.0));
      if (e.d <= floor_e && floor_e > floor) {
        // s' meets the end's boundary first: where, about (both lines in the piece's time).
        const double x = std::clamp((floor - m.d) / (c - (floor_e - floor) / h), 0.0, h);
        h = x;
        to_hold = true;
      } else if (m.d + c * h <= floor) {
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
      h = std::max(h_hold, std::min(m.s / std::max(std::abs(m.d), 1e-300) / left, t_guess));
      (void)cap(0.0, h);
      double target = floor;
      for (int it = 0; it < 2; ++it) {
        c = std::clamp((target - m.d) / h, room.lo, room.hi);
        const Motion e = advance(m, c, h);
        std::size_t hint_e = hint;
        target = alpha_floor(local_at(path, e.tau, hint_e), e, a_lim, j_lim, !(path.jump > 0.0));
      }
      c = fit_room(path, hint, m, std::clamp((target - m.d) / h, room.lo, room.hi), h, j_lim);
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
      work += kRiseWork;
      const double need = rise(path, l, rise_end(m), m, n, j_lim, rooms);
      if (!(need >= 0.0 && need < 1e300)) return false;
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

// The stop `in` slowed down in time by lambda (0 < lambda <= 1): s_l(t) = s(lambda t), so s'' x
// lambda^2 and each piece's duration / lambda; the same s along the same plan time, with
// |alpha_p s^2 + omega_p lambda s'| and |jerk_p s^3 + 3 alpha_p s lambda s' + omega_p lambda^2 s''|
// falling to the path's own (x s^2, s^3 <= 1) as lambda falls. The last piece lands again from
// the state the others reach (c = s'^2 / (2 s), as in generate); false where it cannot.
bool stretch(const ProfilePieces& in, double s0, double lambda, ProfilePieces& out) noexcept {
  if (!(in.count >= 2 && in.count <= ProfilePieces::kMax && lambda > 0.0 && lambda <= 1.0)) return false;
  Motion m{0.0, s0, 0.0};
  out.count = in.count;
  for (int k = 0; k + 1 < in.count; ++k) {
    out.dds[k] = in.dds[k] * lambda * lambda;
    out.duration[k] = in.duration[k] / lambda;
    m = advance(m, out.dds[k], out.duration[k]);
  }
  if (!(m.s > 0.0 && m.d < 0.0 && std::isfinite(m.s) && std::isfinite(m.d))) return false;
  out.dds[in.count - 1] = m.d * m.d / (2.0 * m.s);
  out.duration[in.count - 1] = -2.0 * m.s / m.d;
  return true;
}

// The stop of jerk_stop taking less than t_max, on the path over [tau0, tau0 + s0 t_win]
// (t_win <= t_max); past: a plan ran past that window.
bool jerk_stop_in(const control_detail::PathSource& src, double tau0, double s0, double a_max, double j_max,
                  double t_max, double t_win, ProfilePieces& out, bool& past, std::size_t& work) noexcept {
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
  ProfilePieces near;  // the plan that failed the proof by the least, and by how much
  double near_excess = 1e300;
  // The kappa search leaves part of the work left (3 tenths) to the stretch below.
  const std::size_t kappa_work = work + (kWork - std::min(work, kWork)) / 10 * kKappaTenths;
  for (int r = 0; r < kRounds && work < kappa_work; ++r) {
    const double t_guess = std::max(minimal_stop_time(v0, a0, kappa * a_max, kappa * j_max), 1e-6);
    ProfilePieces pc;
    double excess = 2.0;
    const bool planned = generate(path, jumps, tau0, s0, kappa * a_max, kappa * j_max, t_guess, pc, work);
    if (planned) {
      const ScaleProfile prof(s0, 0.0, pc, 0.0);
      past = past || !(tau0 + prof.covered() + path.pad <= path.end);
      const Excess x = certify(path, prof, pc, tau0, a_max, j_max);
      work += x.pairs;
      excess = x.ok && x.coast <= 1.0 + kCoastTol ? std::max(x.alpha, x.jerk) : 2.0;
      if (excess <= 1.0) {
        if (prof.duration() < best) best = prof.duration(), out = pc, found = true;
        pass = kappa;
      } else {
        fail = std::min(fail, kappa);
        if (x.ok && excess < near_excess) near_excess = excess, near = pc;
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
  // Where no candidate passed: the nearest one slowed down in time (stretch()), lambda searched by
  // bisection below 1 (kStretchRounds proofs); each slower one covers the same plan time.
  if (!found && near_excess < 1e300) {
    double lo = 0.0, hi = 1.0, lambda = std::clamp(1.0 / (near_excess * near_excess), 0.25, 0.98);
    for (int r = 0; r < kStretchRounds && work < kWork; ++r) {
      ProfilePieces pc;
      if (stretch(near, s0, lambda, pc)) {
        const ScaleProfile prof(s0, 0.0, pc, 0.0);
        const Excess x = certify(path, prof, pc, tau0, a_max, j_max);
        work += x.pairs;
        if (x.ok && x.coast <= 1.0 + kCoastTol && std::max(x.alpha, x.jerk) <= 1.0 && prof.duration() < best) {
          best = prof.duration(), out = pc, found = true;
          lo = lambda;
        } else {
          hi = lambda;
        }
      } else {
        hi = lambda;
      }
      lambda = lo > 0.0 ? 0.5 * (lo + hi) : 0.5 * lambda;
    }
  }
  return found;
}

}  // namespace

namespace control_detail {

bool jerk_stop(const PathSource& src, double tau0, double s0, double w0, double a0, double a_max, double j_max,
               double t_max, ProfilePieces& out) noexcept {
  if (src.build == nullptr || !(s0 > 0.0) || !std::isfinite(s0) || !(a_max > 0.0) || !(j_max > 0.0) ||
      !std::isfinite(a_max) || !std::isfinite(j_max) || !(t_max > 0.0) || !std::isfinite(t_max) || !(tau0 >= 0.0) ||
      !(tau0 < src.end) || !std::isfinite(w0) || !std::isfinite(a0)) {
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
  std::size_t work = 0;  // the plan's work so far (kWork)
  for (int attempt = 0; attempt < 2 && work < kWork; ++attempt) {
    bool past = false;
    if (jerk_stop_in(src, tau0, s0, a_max, j_max, t_max, t_win, out, past, work)) return true;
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
