// Speed scaling along a path: the plan time per tick, the bounds on s' and s'' (derivations in
// rotrax/control/time_scale.hpp; the s profile itself in scale_profile.cpp).
#include "rotrax/control/time_scale.hpp"

#include "golden_section.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rotrax/control/loop.hpp"

namespace rotrax {

namespace {

// Share of each limit a change of s may plan with: what lies between the sampled points of the
// path (scale_bounds) is covered by the rest.
constexpr double kMargin = 0.97;
// With certified peaks nothing falls between samples: the margin only covers the rounding of the
// profile's closed forms (a few operations, relative 1e-15 each).
constexpr double kCertifiedMargin = 1.0 - 1e-12;
// The check of the result against the limits: between the budget's margin and the limit, so the
// budget's own rounding passes it and the motion stays within the limits.
constexpr double kCheckMargin = 1.0 - 1e-13;
// Sampled points over the stretch a change covers (sources without certified bounds), and rounds
// of finding that stretch (then as many again over the whole rest of the plan).
constexpr int kSamples = 48;
constexpr int kRounds = 8;
// Without a jerk limit: how many times faster than one tick s' may reach D (budget()).
constexpr double kStepPerTick = 1000.0;

}  // namespace

TimeScale::TimeScale(double rate_hz, double s0, double duration, std::uint64_t end_tick) noexcept
    : rate_hz_(rate_hz), duration_(duration), end_tick_(end_tick), profile_(s0) {}

TimeScale::Tick TimeScale::at(std::uint64_t tick) const noexcept {
  if (!changed_) {
    // The constant rate of the start, computed as the loop always did (tick x speed / rate).
    const double s = profile_.target();
    if (tick >= end_tick_) return {duration_, 0.0, 0.0, 0.0, true};
    return {std::min(static_cast<double>(tick) * s / rate_hz_, duration_), s, 0.0, 0.0, false};
  }
  const double dt = tick > ref_tick_ ? static_cast<double>(tick - ref_tick_) / rate_hz_ : 0.0;
  const ScaleProfile::Point p = profile_.at(dt);
  const double tau = ref_tau_ + p.integral;
  if (tau >= duration_) return {duration_, 0.0, 0.0, 0.0, true};
  return {tau, p.s, p.ds, p.dds, false};
}

void TimeScale::retarget(std::uint64_t tick, double target, double d_max, double j_max) noexcept {
  const Tick now = at(tick);
  ref_tick_ = tick;
  ref_tau_ = now.tau;
  profile_ = now.end ? ScaleProfile(0.0) : ScaleProfile(now.s, now.ds, std::max(0.0, target), d_max, j_max);
  changed_ = true;
}

void TimeScale::retarget(std::uint64_t tick, const ScaleProfile& change) noexcept {
  const Tick now = at(tick);
  ref_tick_ = tick;
  ref_tau_ = now.tau;
  profile_ = now.end ? ScaleProfile(0.0) : change;
  changed_ = true;
}

void TimeScale::finish_at(std::uint64_t tick) noexcept {
  const Tick now = at(tick);
  ref_tick_ = tick;
  ref_tau_ = now.tau;
  duration_ = now.tau;
  profile_ = ScaleProfile(0.0);
  changed_ = true;
}

namespace {

// The path's peaks over plan time [t0, t1]: the source's certified bounds, else kSamples samples
// (false).
bool stretch_peaks(const SetpointSource& source, double t0, double t1, RateBounds& p) noexcept {
  if (source.rate_bounds(t0, t1, p)) {
    // A bound that is not a number bounds nothing.
    constexpr double kInf = std::numeric_limits<double>::infinity();
    if (std::isnan(p.omega)) p.omega = kInf;
    if (std::isnan(p.alpha)) p.alpha = kInf;
    if (std::isnan(p.jerk)) p.jerk = kInf;
    return true;
  }
  p = {};
  const int n = t1 > t0 ? kSamples : 1;
  for (int i = 0; i < n; ++i) {
    const double tau = n == 1 ? t0 : std::min(t1, t0 + (t1 - t0) * i / (n - 1));
    const Setpoint sp = source.at(tau, nullptr);
    p.omega = std::max(p.omega, sp.omega.norm());
    p.alpha = std::max(p.alpha, sp.alpha.norm());
    p.jerk = std::max(p.jerk, sp.jerk.norm());
  }
  return false;
}

// The change a budget is for: from (s_from, ds_from) to s_to.
struct Change {
  double s_from, ds_from, s_to;
};

// D and J from the peaks p at the highest speed s_hi, within a_lim and j_lim (module comment).
// Any D works with its J (the bounds hold for every s' within D and s'' within J): without a jerk
// limit D is the acceleration's room, the largest; with one, a larger D leaves less jerk room for
// s'' (the cross term 3 alpha_p s s'), so D is the one whose change ends first: a grid of 16 over
// [|s'_0|, D_max], then a golden-section search around the best (about 40 closed-form profiles,
// no allocation). D_max: the acceleration's room, and where the cross term leaves 5 % of the jerk.
ScaleBounds budget(const RateBounds& p, double s_hi, double a_lim, double j_lim, double max_jerk, double rate_hz,
                   const Change& change) noexcept {
  ScaleBounds b;
  const double w = std::max(p.omega, 1e-12);
  const double ap = p.alpha;
  const double jp = std::isfinite(p.jerk) ? p.jerk : 0.0;  // unbounded: not the change's to keep
  const double d_cap = std::max(s_hi * rate_hz, 1e-9);     // no change of s faster than one tick
  // Where the path alone uses (nearly) all of a limit, D and J are floored at 5 % of it: the stop
  // must still end (flagged `saturated`; the limits can then be exceeded by the cross terms).
  const double d_floor = 0.05 * a_lim / w;
  const double room_a = a_lim - ap * s_hi * s_hi;
  b.saturated = room_a <= 0.05 * a_lim;
  const double d_a = std::clamp(std::max(room_a / w, d_floor), 1e-9, d_cap);
  if (!(max_jerk > 0.0)) {
    // Without a jerk limit s' may step: J reaches D within a thousandth of a tick, so the ticks
    // see the step (a ramp over a whole tick made every stop about half a tick longer at each end).
    b.d_max = d_a;
    b.j_max = std::max(d_a * rate_hz * kStepPerTick, 1e-9);
    return b;
  }
  const double room = j_lim - jp * s_hi * s_hi * s_hi;
  b.saturated = b.saturated || room <= 0.05 * j_lim;
  bool floored = false;
  const auto jerk_for = [&](double d) {
    const double room_j = room - 3.0 * ap * s_hi * d;
    floored = room_j <= 0.05 * j_lim;
    const double j = floored ? 0.05 * j_lim / w : room_j / w;
    return std::max(std::min(j, d * rate_hz), 1e-9);  // a jerk-limited s' takes at least a tick to reach D
  };
  double d = d_a;
  if (!b.saturated && ap > 0.0) {
    const double d_top = std::min(d_a, std::max(1e-9, (room - 0.05 * j_lim) / (3.0 * ap * s_hi)));
    const auto duration = [&](double x) {
      return ScaleProfile(change.s_from, change.ds_from, change.s_to, x, jerk_for(x)).duration();
    };
    // An s' already beyond a smaller D (a change planned again while it runs) keeps its size
    // for a while: the cross term must have room for it (scale_bounds checks), so D >= |s'_0|.
    const double d_low = std::min(std::abs(change.ds_from), d_top);
    constexpr int kGridCount = 16;
    const auto grid = [&](int k) { return d_low + (d_top - d_low) * k / kGridCount; };
    double best = d_top, best_t = duration(d_top);
    int best_k = kGridCount;
    for (int k = d_low > 0.0 ? 0 : 1; k < kGridCount; ++k) {
      const double x = grid(k), t = duration(x);
      if (t < best_t) best = x, best_t = t, best_k = k;
    }
    const double lo = grid(std::max(best_k - 1, 0)), hi = grid(std::min(best_k + 1, kGridCount));
    const auto [x1, t1, x2, t2] = control_detail::golden_section(lo, hi, duration);
    if (t1 < best_t && x1 > 0.0) best = x1, best_t = t1;
    if (t2 < best_t && x2 > 0.0) best = x2, best_t = t2;
    d = std::max(best, 1e-9);
  }
  b.j_max = jerk_for(d);
  b.saturated = b.saturated || floored;
  b.d_max = d;
  return b;
}

}  // namespace

ScaleBounds scale_bounds(const SetpointSource& source, double tau0, double s_from, double ds_from, double s_to,
                         double max_acceleration, double max_jerk, double rate_hz, double max_velocity,
                         bool path_may_change) noexcept {
  // s must not fall below 0 on the way (plan time would run back): an s' < 0 needs
  // J >= s'^2 / (2 s) to come to rest first. Above the budget's J that is not certified.
  const double j_keep = ds_from < 0.0 && s_from > 0.0 ? ds_from * ds_from / (2.0 * s_from) * (1.0 + 1e-9) : 0.0;
  const double duration = source.duration();
  const double rest = std::max(0.0, duration - tau0);
  double length = 0.0;                           // [s] of plan time the bounds cover
  double s_hi = std::max({s_from, s_to, 1e-9});  // the highest speed they assume
  ScaleBounds b;
  bool certified_source = false;
  bool covered = false;
  double trough = 0.0;
  RateBounds p;
  for (int round = 0; round < 2 * kRounds && !covered; ++round) {
    if (round == kRounds) length = rest;  // no fixed point yet: bound the whole rest of the plan
    certified_source = stretch_peaks(source, tau0, tau0 + length, p);
    RateBounds envelope;
    if (path_may_change && source.replan_envelope(envelope)) {
      p.omega = std::max(p.omega, envelope.omega);
      p.alpha = std::max(p.alpha, envelope.alpha);
      p.jerk = std::max(p.jerk, envelope.jerk);
    }
    const double m = certified_source ? kCertifiedMargin : kMargin;
    b = budget(p, s_hi, m * max_acceleration, m * max_jerk, max_jerk, rate_hz, Change{s_from, ds_from, s_to});
    b.j_max = std::max(b.j_max, j_keep);
    const ScaleProfile change(s_from, ds_from, s_to, b.d_max, b.j_max);
    trough = change.trough();
    const double need_length = std::min(rest, change.covered());
    const double need_hi = std::max(s_hi, change.peak());
    covered = need_length <= length && need_hi <= s_hi;
    if (round < kRounds) length = std::min(rest, std::max(need_length, 1.5 * length));
    s_hi = need_hi;
  }
  // A stop from rest in s' without a jerk limit may brake harder where the path's own alpha points
  // along its omega (braking cancels it), and harder as s falls (the path's own alpha s^2 shrinks):
  // the source's brake_schedule, certified phase by phase on the stretch each covers, with the
  // direction of alpha_p (SetpointSource::brake_schedule). Every phase brakes at least at the norm
  // bounds' D, so the schedule never takes longer than braking at D.
  bool braked = false;
  if (!(max_jerk > 0.0) && s_to == 0.0 && ds_from == 0.0 && s_from > 0.0 && !path_may_change && certified_source) {
    BrakeSchedule brake;
    if (source.brake_schedule(tau0, s_from, max_acceleration * kCertifiedMargin, b.d_max,
                              std::max(s_from * rate_hz, 1e-9), brake) &&
        brake.phases > 0) {
      double top = 0.0;
      for (int k = 0; k < brake.phases; ++k) top = std::max(top, brake.rate[k]);
      b.brake = brake;
      b.d_max = top;
      b.j_max = std::max(top * rate_hz * kStepPerTick, 1e-9);
      b.saturated = false;
      braked = true;
      trough = 0.0;
    }
  }
  // A stop from rest in s' with a jerk limit: s'' phase by phase within the room the norm bounds
  // leave it (phased_jerk_stop), on the same peaks when that stop covers no more plan time than
  // they were taken over, and ends sooner.
  bool phased = false;
  if (max_jerk > 0.0 && s_to == 0.0 && ds_from == 0.0 && s_from > 0.0 && !path_may_change && certified_source &&
      covered && !b.saturated) {
    // |alpha| over the box s in [0, s_from], s' in [-D, 0]: the norm bound, or (larger) the
    // source's with the direction of alpha_p on the stretch the bounds cover.
    const double a_lim = kCertifiedMargin * max_acceleration;
    double d_alpha = (a_lim - p.alpha * s_from * s_from) / std::max(p.omega, 1e-12), d_box = 0.0;
    if (d_alpha > 0.0 &&
        source.brake_box(tau0, tau0 + length, s_from, a_lim, d_alpha, std::max(s_from * rate_hz, d_alpha), d_box)) {
      d_alpha = std::max(d_alpha, d_box);
    }
    ProfilePieces pieces;
    if (d_alpha > 0.0 && phased_jerk_stop(p, s_from, d_alpha, kCertifiedMargin * max_jerk, rate_hz, pieces)) {
      const ScaleProfile stop(s_from, 0.0, pieces, 0.0);
      if (stop.covered() <= length && stop.duration() < ScaleProfile(s_from, 0.0, 0.0, b.d_max, b.j_max).duration()) {
        double j_top = 0.0, cruise = 0.0;  // the largest |s''|, and the s' the ramp down reaches
        for (int k = 0; k < pieces.count; ++k) {
          j_top = std::max(j_top, std::abs(pieces.dds[k]));
          if (pieces.dds[k] < 0.0) cruise -= pieces.dds[k] * pieces.duration[k];
        }
        b.pieces = pieces;
        b.d_max = cruise;
        b.j_max = j_top;
        trough = stop.trough();
        phased = true;
      }
    }
  }
  // An s' already beyond D when the change starts (a previous change planned with a larger D) is
  // still within the bounds only if they have room for it.
  const double w = std::max(p.omega, 1e-12);
  const double jp = std::isfinite(p.jerk) ? p.jerk : 0.0;
  const auto in_bounds = [&](const ScaleBounds& x, bool own_proof) {
    const double ds = std::max(x.d_max, std::abs(ds_from));
    const bool in_alpha = braked || own_proof || p.alpha * s_hi * s_hi + w * ds <= max_acceleration * kCheckMargin;
    const bool in_jerk = !(max_jerk > 0.0) || own_proof ||
                         jp * s_hi * s_hi * s_hi + 3.0 * p.alpha * s_hi * ds + w * x.j_max <= max_jerk * kCheckMargin;
    return in_alpha && in_jerk;
  };
  // A stop from rest in s' with a jerk limit planned and certified by the source with the
  // directions of the path's own omega, alpha and jerk (SetpointSource::jerk_stop): taken when it
  // ends sooner than the stop above (or that one is not certified). Its proof covers every
  // instant of it on its own (no stretch of peaks needed): s' <= 0 throughout, so s stays within
  // [0, s_from] and |omega| within the path's own.
  bool jerked = false;
  if (max_jerk > 0.0 && s_to == 0.0 && ds_from == 0.0 && s_from > 0.0 && !path_may_change && certified_source) {
    const bool now_certified = (covered || braked) && !b.saturated && in_bounds(b, phased) && trough >= -1e-12;
    const double now_t = profile_of(b, s_from, 0.0, 0.0).duration();
    ProfilePieces pieces;
    if (source.jerk_stop(tau0, s_from, kCertifiedMargin * max_acceleration, kCertifiedMargin * max_jerk,
                         now_certified ? now_t : 1.0, pieces)) {
      const ScaleProfile stop(s_from, 0.0, pieces, 0.0);
      if (!now_certified || stop.duration() < now_t) {
        double j_top = 0.0, d_top = 0.0, ds = 0.0;  // the largest |s''| and |s'| (s' is linear in each piece)
        for (int k = 0; k < pieces.count; ++k) {
          j_top = std::max(j_top, std::abs(pieces.dds[k]));
          ds += pieces.dds[k] * pieces.duration[k];
          d_top = std::max(d_top, std::abs(ds));
        }
        b.brake = BrakeSchedule{};
        b.pieces = pieces;
        b.d_max = d_top;
        b.j_max = j_top;
        b.saturated = false;
        trough = stop.trough();
        jerked = true;
      }
    }
  }
  // A stop that would end after the plan does, where the plan itself comes to rest at its end
  // (|omega_p| within 1e-9 of its bound, |alpha_p| within 1e-10 x the limit, as the jerk stop's
  // own rest check: rounding of 0): following the plan at s_from (s' = 0, one
  // piece of s'' = 0 until plan time passes the end, where TimeScale holds the end at rest) stops
  // when the plan ends. Taken when that is sooner than the stop above (or that one is not
  // certified), with the path's certified bounds over the rest of the plan at s_from within the
  // limits: |alpha| = |alpha_p| s^2, |jerk| = |jerk_p| s^3 (s' = s'' = 0), |omega| = |omega_p| s
  // within the path's own (s <= 1).
  bool followed = false;
  if (s_to == 0.0 && ds_from == 0.0 && s_from > 0.0 && s_from <= 1.0 && !path_may_change && certified_source &&
      rest > 0.0) {
    const bool now_certified =
        (covered || braked || jerked) && !b.saturated && in_bounds(b, phased || jerked) && trough >= -1e-12;
    const double follow_t = rest / s_from;
    RateBounds q;
    if ((!now_certified || follow_t < profile_of(b, s_from, 0.0, 0.0).duration()) &&
        source.rate_bounds(tau0, duration, q)) {
      const Setpoint end = source.at(duration, nullptr);
      const double s2 = s_from * s_from;
      const bool within = q.alpha * s2 <= max_acceleration * kCheckMargin &&
                          (!(max_jerk > 0.0) || q.jerk * s2 * s_from <= max_jerk * kCheckMargin);
      const bool at_rest = end.omega.norm() <= 1e-9 * q.omega && end.alpha.norm() <= 1e-10 * max_acceleration;
      if (within && at_rest) {
        b = ScaleBounds{};
        b.pieces.count = 1;
        b.pieces.dds[0] = 0.0;
        b.pieces.duration[0] = follow_t * (1.0 + 1e-9) + 1e-9;  // plan time passes the end: TimeScale holds it
        trough = s_from;
        followed = true;
      }
    }
  }
  const bool in_limits = in_bounds(b, phased || jerked || followed);
  // s above 1 (a change that overshoots) raises |omega| = |omega_p| s above the path's own.
  // A change that stays at or below the larger of its two speeds and 1 adds nothing to a path
  // planned within the limit (its own |omega_p| s is the plan's, or the run's --speed).
  // A path that may change (a followed stream) is not known to be within max_velocity (a target
  // followed from a state outside the limits): its own bound is checked, to rounding.
  const bool in_velocity =
      !(max_velocity > 0.0) || (path_may_change ? p.omega * s_hi <= max_velocity * (1.0 + 1e-9)
                                                : s_hi <= std::max({1.0, s_from, s_to}) * (1.0 + 1e-12) ||
                                                      p.omega * s_hi <= max_velocity * kCheckMargin);
  b.certified = certified_source && (covered || braked || jerked || followed) && !b.saturated && in_limits &&
                in_velocity && trough >= -1e-12 && !(ds_from < 0.0 && s_from <= 0.0);
  return b;
}

ScaleProfile profile_of(const ScaleBounds& b, double s_from, double ds_from, double s_to) noexcept {
  if (b.brake.phases > 0) return ScaleProfile(b.brake);
  if (b.pieces.count > 0) return {s_from, ds_from, b.pieces, s_to};
  return {s_from, ds_from, s_to, b.d_max, b.j_max};
}

void scale_setpoint(Setpoint& sp, const TimeScale::Tick& k) noexcept {
  const Eigen::Vector3d omega_p = sp.omega;
  const Eigen::Vector3d alpha_p = sp.alpha;
  sp.omega = omega_p * k.s;
  sp.alpha = alpha_p * (k.s * k.s) + omega_p * k.ds;
  sp.jerk = sp.jerk * (k.s * k.s * k.s) + alpha_p * (3.0 * k.s * k.ds) + omega_p * k.dds;
  sp.euler_vel *= k.s;
  for (std::size_t i = 0; i < sp.joint_count && i < kMaxAxes; ++i) sp.joint_vel[i] *= k.s;
}

double minimal_stop_time(double v, double a0, double a_max, double j_max) noexcept {
  if (!(v > 0.0)) return 0.0;
  if (!(j_max > 0.0)) return v / a_max;
  const double a = std::clamp(std::isfinite(a0) ? a0 : 0.0, -a_max, a_max), j = j_max;
  if (a < 0.0 && a * a / (2.0 * j) > v) return -a / j;
  const double am = -std::sqrt(0.5 * a * a + j * v);
  if (am >= -a_max) return (a - 2.0 * am) / j;
  return (a + a_max) / j + (v + (a * a - 2.0 * a_max * a_max) / (2.0 * j)) / a_max + a_max / j;
}

}  // namespace rotrax
