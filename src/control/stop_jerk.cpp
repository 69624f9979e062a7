// phased_jerk_stop (rotrax/control/time_scale.hpp): a stop with a jerk limit whose s'' follows the
// room the norm bounds leave it, phase by phase.
//
// With s' = ds/dt and s'' along a stop (time_scale.hpp),
//   alpha = alpha_p s^2 + omega_p s',   jerk = jerk_p s^3 + 3 alpha_p s s' + omega_p s''.
// One (D, J) for the whole stop (budget() in time_scale.cpp) keeps Jp s0^3 + 3 Ap s0 D + W J <= Jmax
// at once, though the cross term 3 alpha_p s s' is largest only where |s'| is (the cruise, where
// s'' = 0) and s'' is largest where s' starts or ends its change: at the start |s'| is small,
// at the end s is. Here each phase keeps the bound on its own ranges of s, |s'| and |s''|:
//   ramp down, step k of kDown: s <= s0, |s'| <= D (k + 1) / kDown, |s''| = J_k with
//     W J_k = Jmax - Jp s0^3 - 3 Ap s0 D (k + 1) / kDown;
//   cruise: s <= s0, |s'| = D, s'' = 0: Jp s0^3 + 3 Ap s0 D <= Jmax (D's cap);
//   ramp up: s <= s_up = D^2 / (2 J_up) (the distance a rise from -D to 0 at J_up covers, ending
//     at rest), |s'| <= D, s'' = J_up with W J_up <= Jmax - Jp s_up^3 - 3 Ap s_up D;
//   every phase: s in [0, s0], s' in [-D, 0], so |alpha| <= Amax for D <= d_alpha, the caller's
//     cap (the norm bound (Amax - Ap s0^2) / W, or the source's brake_box with the direction of
//     alpha_p over that box).
// J_up: from J_0 = the last down step's J (certified with s <= s0), J_(n+1) = room(s_up(J_n)) / W.
// room falls with s_up and s_up falls with J, so the iterates do not decrease, and since
// s_up(J_(n+1)) <= s_up(J_n), room(s_up(J_(n+1))) >= W J_(n+1): each iterate keeps its bound.
// Every J is also at most D x rate_hz (a jerk-limited s' takes at least a tick to reach D, as in
// budget()). The cruise lasts (s0 - the down steps' distance - s_up) / D; a D with no room for it
// is not taken. Bounded work: kDown + 2 pieces, kUpRounds iterations, 16 + 2 x 24 candidate D.
#include <algorithm>
#include <cmath>
#include <limits>

#include "rotrax/control/time_scale.hpp"

#include "golden_section.hpp"

namespace rotrax {

namespace {

constexpr int kDown = 6;
constexpr int kUpRounds = 8;
static_assert(kDown + 2 <= ProfilePieces::kMax);

struct Peaks {
  double w, ap, jp, j_lim, s0, rate;
};

// The stop with cruise rate d (pieces written to out when not null); +infinity when d leaves no
// room for the cruise or no jerk.
double stop_with(const Peaks& k, double d, ProfilePieces* out) noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double room0 = k.j_lim - k.jp * k.s0 * k.s0 * k.s0;
  const double j_cap = d * k.rate;
  double t = 0.0, covered = 0.0, j_last = 0.0;
  ProfilePieces p;
  for (int i = 0; i < kDown; ++i) {
    const double room = room0 - 3.0 * k.ap * k.s0 * d * (i + 1) / kDown;
    if (!(room > 0.0)) return kInf;
    const double j = std::min(room / k.w, j_cap);
    const double h = d / kDown / j;
    p.dds[i] = -j;
    p.duration[i] = h;
    t += h;
    covered += d * (2.0 * i + 1.0) / (2.0 * kDown) * h;  // s falls by the mean |s'| times h
    j_last = j;
  }
  double j_up = j_last;
  for (int r = 0; r < kUpRounds; ++r) {
    const double s_up = d * d / (2.0 * j_up);
    const double room = k.j_lim - k.jp * s_up * s_up * s_up - 3.0 * k.ap * s_up * d;
    const double next = std::min(room / k.w, j_cap);
    if (!(next > j_up)) break;
    j_up = next;
  }
  const double s_up = d * d / (2.0 * j_up);
  const double cruise = (k.s0 - covered - s_up) / d;
  if (!(cruise >= 0.0)) return kInf;
  p.dds[kDown] = 0.0;
  p.duration[kDown] = cruise;
  p.dds[kDown + 1] = j_up;
  p.duration[kDown + 1] = d / j_up;
  p.count = kDown + 2;
  if (out) *out = p;
  return t + cruise + d / j_up;
}

}  // namespace

bool phased_jerk_stop(const RateBounds& p, double s0, double d_alpha, double j_lim, double rate_hz,
                      ProfilePieces& out) noexcept {
  if (!(s0 > 0.0) || !std::isfinite(s0) || !(d_alpha > 0.0) || !(j_lim > 0.0) || !(rate_hz > 0.0)) return false;
  const Peaks k{std::max(p.omega, 1e-12), p.alpha, std::isfinite(p.jerk) ? p.jerk : 0.0, j_lim, s0, rate_hz};
  if (!(std::isfinite(k.w) && std::isfinite(k.ap) && k.ap >= 0.0 && k.jp >= 0.0)) return false;
  const double room_j = j_lim - k.jp * s0 * s0 * s0;
  if (!(room_j > 0.05 * j_lim)) return false;
  double d_top = std::min(d_alpha, s0 * rate_hz);
  if (k.ap > 0.0) d_top = std::min(d_top, (room_j - 0.05 * j_lim) / (3.0 * k.ap * s0));
  if (!(d_top > 0.0)) return false;
  const auto duration = [&](double d) { return stop_with(k, d, nullptr); };
  constexpr int kGrid = 16;
  double best = d_top, best_t = duration(d_top);
  int best_k = kGrid;
  for (int i = 1; i < kGrid; ++i) {
    const double x = d_top * i / kGrid, t = duration(x);
    if (t < best_t) best = x, best_t = t, best_k = i;
  }
  const double lo = d_top * std::max(best_k - 1, 1) / kGrid / (best_k == 1 ? 4.0 : 1.0);
  const double hi = d_top * std::min(best_k + 1, kGrid) / kGrid;
  const auto [x1, t1, x2, t2] = control_detail::golden_section(lo, hi, duration);
  if (t1 < best_t) best = x1, best_t = t1;
  if (t2 < best_t) best = x2, best_t = t2;
  if (!std::isfinite(best_t)) return false;
  return std::isfinite(stop_with(k, best, &out));
}

}  // namespace rotrax
