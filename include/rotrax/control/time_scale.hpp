// Speed scaling along a path (issue 14): plan time tau advances at a rate s(t), dtau/dt = s, so the
// commanded orientation q(t) = q_p(tau(t)) stays on the plan's curve whatever s does. With the
// plan's own derivatives omega_p, alpha_p, jerk_p at tau (chain rule, s' = ds/dt, s'' = d2s/dt2):
//   omega = omega_p s
//   alpha = alpha_p s^2 + omega_p s'
//   jerk  = jerk_p s^3 + 3 alpha_p s s' + omega_p s''
// A change of s (a new speed factor, or 0 for a stop along the path) is a time-optimal profile of
// s with |s'| <= D and |s''| <= J (ScaleProfile), where D and J are chosen from the plan's peaks over
// the stretch of path the change will cover so that, by the triangle inequality on the lines above,
//   |alpha| <= Ap s_hi^2 + W D <= A   and   |jerk| <= Jp s_hi^3 + 3 Ap s_hi D + W J <= Jmax
// (W, Ap, Jp: peak |omega_p|, |alpha_p|, |jerk_p| over that stretch; s_hi the larger of the two
// speeds; A, Jmax the limits). On a great circle swept at constant speed (alpha_p = jerk_p = 0)
// this is the 1-D time-optimal jerk-limited profile of |omega| itself, so a stop takes the minimal
// time for the limits (to the safety margin kMargin).
#pragma once

#include <cstdint>

#include "rotrax/hal/command.hpp"

namespace rotrax {

class SetpointSource;

// [rad/s], [rad/s^2], [rad/s^3] of the commanded motion; 0 = no limit (a stop without an
// acceleration limit uses the controller's stop_deceleration; without a jerk limit the change of
// s' is not limited, a step of acceleration).
struct PathLimits {
  double max_velocity = 0.0;
  double max_acceleration = 0.0;
  double max_jerk = 0.0;
};

// Upper bounds of a path's |omega_p| [rad/s], |alpha_p| [rad/s^2], |jerk_p| [rad/s^3] over a
// stretch of plan time (SetpointSource::rate_bounds).
struct RateBounds {
  double omega = 0.0, alpha = 0.0, jerk = 0.0;
};

// A stop braked in phases (no jerk limit; SetpointSource::brake_schedule): s' = -rate[k] while s
// falls from s[k] to s[k + 1], s[0] = s0 > 0, s[phases] = 0, every rate > 0. s' steps between
// phases (no jerk limit: the ticks see the step), s is continuous. While phase k runs at rate b from
// plan time tau_k, s^2 = s[k]^2 - 2 b (tau - tau_k) (d(s^2)/dtau = 2 s'), so it covers
// (s[k]^2 - s[k + 1]^2) / (2 b) of plan time in (s[k] - s[k + 1]) / b of loop time.
struct BrakeSchedule {
  static constexpr int kMaxPhases = 16;
  int phases = 0;  // 0: none
  double s[kMaxPhases + 1] = {};
  double rate[kMaxPhases] = {};  // [1/s]
};

// Pieces of constant s'' (a stop with a jerk limit: phased_jerk_stop, SetpointSource::jerk_stop):
// dds[i] [1/s^2] for duration[i] [s], in order.
struct ProfilePieces {
  static constexpr int kMax = 32;
  int count = 0;  // 0: none
  double dds[kMax] = {};
  double duration[kMax] = {};
};

// A time-optimal change of s from (s0, s0') to (s1, 0) under |s'| <= D, |s''| <= J: three phases,
// s'' = +-J toward a peak rate v, cruise at v (|v| <= D), s'' = -+J down to s' = 0 on arrival.
// Derivation (mirrored so that s1 - s0 >= the stopping distance s0' |s0'| / (2 J)): with
// d(v0 -> v) = (v0 + v) |v - v0| / (2 J) the distance of a ramp, the cruise covers
// (s1 - s0) - d(v0 -> D) - D^2 / (2 J) at v = D when that is >= 0; otherwise there is no cruise and
// v^2 = (2 J (s1 - s0) + v0^2) / 2 (the two ramps meet). Evaluated in closed form at any time, with
// the integral of s (the plan time covered), so nothing accumulates.
class ScaleProfile {
 public:
  struct Point {
    double s = 0.0, ds = 0.0, dds = 0.0;  // s, s' [1/s], s'' [1/s^2]
    double integral = 0.0;                // int_0^t s dt [s of plan time]
  };
  // A constant s (no change).
  explicit ScaleProfile(double s = 1.0) noexcept : s1_(s) {
    for (Start& p : phase_) p = {s, 0.0, 0.0};
  }
  // D, J > 0 and finite; s0, ds0, s1 finite (else: a constant s1).
  ScaleProfile(double s0, double ds0, double s1, double d_max, double j_max) noexcept;
  // A braking in phases (BrakeSchedule), from (s[0], 0) to rest: one piece of constant s' per phase.
  // A schedule with no phases (or a bad one: a rate not > 0, s not falling to 0): s = 0 at once.
  explicit ScaleProfile(const BrakeSchedule& brake) noexcept;
  // From (s0, ds0) through `pieces`, then s1 (a finite s0, ds0, s1, every duration >= 0 and finite;
  // else a constant s1).
  ScaleProfile(double s0, double ds0, const ProfilePieces& pieces, double s1) noexcept;

  [[nodiscard]] Point at(double t) const noexcept;  // t [s] from the start; past duration(): s1
  [[nodiscard]] double duration() const noexcept { return end_[count_ - 1]; }
  [[nodiscard]] double target() const noexcept { return s1_; }
  // The largest s on the way, and the plan time covered from the start to the end of the change
  // [s]: exact (s is quadratic in each phase), for the stretch scale_bounds bounds.
  [[nodiscard]] double peak() const noexcept { return extreme(1.0); }
  [[nodiscard]] double trough() const noexcept { return extreme(-1.0); }  // the smallest s on the way
  [[nodiscard]] double covered() const noexcept { return phase_[count_].integral; }

 private:
  static constexpr int kMaxPieces = ProfilePieces::kMax;  // >= 3
  static_assert(kMaxPieces >= BrakeSchedule::kMaxPhases);
  [[nodiscard]] double extreme(double sign) const noexcept;
  struct Start {
    double s, ds, integral;
  };
  double s1_ = 1.0;
  int count_ = 3;                     // pieces of constant s''
  double dds_[kMaxPieces] = {};       // s'' per piece
  double end_[kMaxPieces] = {};       // [s] end time of each piece
  Start phase_[kMaxPieces + 1] = {};  // state at the start of each piece (and at the end)
};

// The plan time of each tick of the loop, and the rate s with its derivatives there. Starts at a
// constant s (RunnerOptions::speed); retarget() starts a ScaleProfile from the state at a tick.
// Ticks are asked for in non-decreasing order from the last retarget.
class TimeScale {
 public:
  struct Tick {
    double tau = 0.0;                     // [s] plan time, clamped to the duration
    double s = 0.0, ds = 0.0, dds = 0.0;  // 0 once the plan's end is reached
    bool end = false;                     // tau is the plan's end
  };
  // rate_hz > 0, s0 > 0, duration >= 0; end_tick: the first tick at constant s0 whose plan time
  // reaches the duration (ControlLoop computes it with its rounding guard).
  TimeScale(double rate_hz, double s0, double duration, std::uint64_t end_tick) noexcept;

  [[nodiscard]] Tick at(std::uint64_t tick) const noexcept;
  // From the state at `tick` on, s moves to `target` (>= 0) as fast as D and J allow.
  void retarget(std::uint64_t tick, double target, double d_max, double j_max) noexcept;
  // From `tick` on, s follows `change` (which starts from the state at `tick`: a stop's
  // profile_of(), planned from that state).
  void retarget(std::uint64_t tick, const ScaleProfile& change) noexcept;
  // The plan ends at the plan time of `tick`: from there on every tick is the end (held).
  void finish_at(std::uint64_t tick) noexcept;
  [[nodiscard]] double target() const noexcept { return profile_.target(); }
  // [s] loop time the current change takes (0 for a constant s).
  [[nodiscard]] double change_duration() const noexcept { return profile_.duration(); }
  [[nodiscard]] bool changed() const noexcept { return changed_; }

 private:
  double rate_hz_;
  double duration_;
  std::uint64_t end_tick_;  // valid while !changed_
  bool changed_ = false;    // a retarget happened: the end is where tau reaches the duration
  std::uint64_t ref_tick_ = 0;
  double ref_tau_ = 0.0;
  ScaleProfile profile_;
};

// D and J for a change of s from (s_from, ds_from) to s_to, starting at plan time tau0 (module
// comment). The peaks W, Ap, Jp come from the source's certified rate_bounds over the stretch of
// plan time the change can cover; that stretch and the change's highest speed s_hi (s_from plus
// the overshoot of an s' that still points away from s_to) depend on D and J, so they are
// iterated to a fixed point: the result is `certified` when the last bounds were taken over a
// stretch at least as long, and at an s_hi at least as high, as the change with that D and J needs
// (else over the whole rest of the plan). A source without rate_bounds is sampled at 48 points
// per stretch with a 3 % margin for what falls between them (`certified` false). The path's own
// jerk, where unbounded (bezier, slerp), is left out of the jerk budget: only the terms the change
// adds are kept within it. max_acceleration > 0; max_jerk 0 = none (J then reaches D within one
// tick). A speed change (`path_may_change`) also takes the source's replan_envelope: a followed
// stream replaces its path ahead during the change, within that envelope. No allocation.
struct ScaleBounds {
  double d_max = 0.0;      // [1/s]
  double j_max = 0.0;      // [1/s^2]
  bool saturated = false;  // the plan alone uses (nearly) all of a limit there: D or J was floored at
                           // 5 % of the limit so the change still ends, and the cross terms may then
                           // exceed the limit by about that much
  bool certified = false;  // the bounds hold at every instant of the change (see above), |omega| stays
                           // within max_velocity (0: none) and s never falls below 0
  BrakeSchedule brake;     // a stop without a jerk limit braked in phases (phases > 0): the change
                           // follows it instead of D and J (profile_of); d_max is then its largest rate
  ProfilePieces pieces;    // a stop with a jerk limit in phases (count > 0: phased_jerk_stop, or the
                           // source's jerk_stop where it ends sooner): the change follows them
                           // (profile_of); d_max is its largest |s'|, j_max its largest |s''|
};

// A stop with a jerk limit from (s0 > 0, s' = 0) to rest whose s'' follows the room the norm bounds
// leave it phase by phase, on the path's peaks p (over the whole stretch the stop covers): s''
// falls to -D in kDown steps, each at the jerk left by the cross term 3 alpha_p s s' at that
// step's largest |s'| (not at D), cruises at s' = -D, and rises back to 0 as s reaches 0 at the
// jerk left where s is at most the distance D^2 / (2 J_up) that rise covers (found by a
// non-decreasing fixed-point iteration: each iterate's s range is within the previous one's, so
// it keeps its own bound). Every phase keeps, by the triangle inequality on (s, s', s'') ranges,
//   Jp s^3 + 3 Ap s |s'| + W |s''| <= j_lim,   s in [0, s0], s' in [-D, 0], D <= d_alpha
// (W, Ap, Jp: p's omega, alpha, jerk; an unbounded Jp is left out, as in scale_bounds; d_alpha:
// the largest D that keeps |alpha| within its limit over that box of (s, s'), the caller's). D is
// the cruise rate with the shortest stop (a grid of 16 and a golden-section search, closed forms).
// false (out untouched): the path leaves less than 5 % of the jerk limit. No allocation.
[[nodiscard]] bool phased_jerk_stop(const RateBounds& p, double s0, double d_alpha, double j_lim, double rate_hz,
                                    ProfilePieces& out) noexcept;
[[nodiscard]] ScaleBounds scale_bounds(const SetpointSource& source, double tau0, double s_from, double ds_from,
                                       double s_to, double max_acceleration, double max_jerk, double rate_hz,
                                       double max_velocity = 0.0, bool path_may_change = false) noexcept;

// The change `b` plans from (s_from, ds_from) to s_to: its brake schedule if it has one, else the
// time-optimal profile under b.d_max and b.j_max.
[[nodiscard]] ScaleProfile profile_of(const ScaleBounds& b, double s_from, double ds_from, double s_to) noexcept;

// The plan's setpoint `sp` (sampled at tick.tau) as commanded at rate s: the chain rule above on
// omega, alpha, jerk, and the Euler and joint feed-forward scaled by s.
void scale_setpoint(Setpoint& sp, const TimeScale::Tick& tick) noexcept;

// The time-optimal jerk-limited stop of a 1-D speed v >= 0 [rad/s] starting at acceleration a0
// [rad/s^2] (clamped to [-a_max, a_max]), to v = 0 and acceleration 0, |a| <= a_max,
// |jerk| <= j_max (j_max 0: none, v / a_max). From a0 = 0: v / a + a / j if v >= a^2 / j, else
// 2 sqrt(v / j). In general jerk -j down to a_m, a hold at a_m = -a_max if needed, jerk +j up to 0:
// without the hold a_m = -sqrt(a0^2 / 2 + j v), T = (a0 - 2 a_m) / j; with it
// T = (a0 + a_max) / j + (v + (a0^2 - 2 a_max^2) / (2 j)) / a_max + a_max / j. An a0 < 0 that
// would pass rest on its way back to 0 (a0^2 / (2 j) > v) gives |a0| / j, the time alpha needs to
// reach 0 (a stop at rest cannot be faster).
// It bounds any rotation's stop from below, with v = |omega| and a0 = the along-track acceleration
// omega/|omega| . alpha: d|omega|/dt = that, d2|omega|/dt2 = omega/|omega| . jerk +
// |alpha across omega|^2 / |omega| >= -j_max, |d|omega|/dt| <= |alpha| <= a_max, and alpha must
// fall to 0 at rest at a rate <= j_max.
[[nodiscard]] double minimal_stop_time(double v, double a0, double a_max, double j_max) noexcept;
[[nodiscard]] inline double minimal_stop_time(double v, double a_max, double j_max) noexcept {
  return minimal_stop_time(v, 0.0, a_max, j_max);
}

}  // namespace rotrax
