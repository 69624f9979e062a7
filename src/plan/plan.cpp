// Planning: validate the request once, time the segments, build the spline, then check the
// curve's certified peaks (rotrax/plan/peaks.hpp: bounds that cannot miss a maximum) against the
// limits and stretch time until it complies to limit * (1 + 1e-9) (or refuse given times).
// Bezier under limits (derived times, or given times with enforce: stretch): time warping inside
// segments (time_warp.hpp, src/plan/time_warp.cpp), certified by its construction; the stretching
// below is its fallback (a segment without an enclosure) and the timing of slerp and c2.
// Timing: without times, h_n = max(theta_n / w_max, 2 sqrt(theta_n / a_max)) (the rest-to-rest
// bang-bang time for a_max), then per-segment stretching by r_n = max(peak_w / w_max,
// sqrt(peak_a / a_max)); if that has not converged after a few rounds, all durations are scaled
// by the largest r, which is exact: scaling every h by k keeps the shape in u (k_a, k_b depend on
// ratios of durations only) and divides omega by k and alpha by k^2.
#include "rotrax/plan/plan.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>

#include "joint_timing.hpp"
#include "plan_p2p.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/bounds.hpp"
#include "rotrax/plan/c2_bounds.hpp"
#include "rotrax/plan/peaks.hpp"
#include "warp_detail.hpp"

namespace rotrax {
namespace {

constexpr int kStretchRounds = 8;
// c2: per-segment stretching rounds before the uniform scaling (stretch()). Measured on the
// 100 000-waypoint bench walk (w = 2, a = 8, rest ends): the worst ratio after 0, 1, 2 rounds is
// 1.369, 1.024, 1.006 with derived times and 12.0, 1.16, 1.003 with given times 0.05 s apart, so
// after 2 rounds the uniform scaling costs under 1 % of duration, and 4 to 7 rounds were needed to
// converge without it.
constexpr int kC2Rounds = 2;
// c2 at the model's durations (C2Model below): a real worst ratio up to this is scaled away at once
// (measured after the model: 1.0007 on that walk with derived times, 1.003 with given ones); above
// it, the per-segment rounds follow as without the model (on a walk with mean steps of 0.64 rad and
// given times: 1.3 % shorter than those rounds from the given durations).
constexpr double kModelTrust = 1.03;
constexpr double kAntipodal = 1e-12;    // |q_n . q_{n+1}| below this: 180 degrees apart
constexpr double kAccept = 1.0 + 1e-9;  // the contract: every limit holds to limit * (1 + 1e-9)
constexpr double kMargin = 1.0 + 1e-5;  // the final uniform scaling aims this far below the limits

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string prefix(const Waypoint& w) { return w.origin.empty() ? std::string() : w.origin + ": "; }

// Certified peaks of one segment (rotrax/plan/peaks.hpp) and where they are.
struct Peak {
  double omega = 0.0, t_omega = 0.0;  // [rad/s], [s]: upper bound, and where the lower bound is attained
  double alpha = 0.0, t_alpha = 0.0;  // [rad/s^2], [s]
  double jerk = 0.0, t_jerk = 0.0;    // [rad/s^3], [s] (c2 only)
};

// What the planner stretches by. Certified beyond the limit (decide mode stopped on a lower bound
// above it): that lower bound, which the true peak reaches, so stretching by it never over-slows
// (the next round checks again). Otherwise the certified upper bound; where a box had no finite
// bound when the budget ran out, 4 x the limit. Acceptance is only ever on a finite upper bound.
double estimate(const PeakResult& r, double limit) {
  if (!std::isfinite(limit)) return r.upper;
  if (r.lower > limit) return r.lower;
  return std::isfinite(r.upper) ? r.upper : 4.0 * limit;
}

bool limits_alpha(const Limits& l, Method m) { return l.max_angular_acceleration > 0.0 && m != Method::slerp; }

// Which rates segment_peak finds (a bit mask).
constexpr int kOmega = 1, kAlpha = 2, kJerk = 4, kAllRates = 7;

// decide: stop refining once a peak is certified on one side of limit * kAccept (planning);
// otherwise refine to 1e-7 relative (for messages, which print 6 significant digits; a flat
// maximum to 1e-9 took the branch and bound ~80 ms), only the rates in `rates`.
Peak segment_peak(const Trajectory& tr, std::size_t n, const Limits& l, bool decide, int rates = kAllRates) {
  const double t0 = tr.knot_times()[n], h = tr.knot_times()[n + 1] - t0;
  // One rate's certified peak against its limit (0: none), and where it is.
  const auto peak = [&](Rate rate, double limit, double& value, double& at) {
    PeakQuery q;
    q.abs_tol = 1e-12 * std::max(1.0, limit);
    if (decide && limit > 0.0) q.limit = limit * kAccept;
    if (!decide) q.rel_tol = 1e-7;
    const PeakResult r = certified_peak(tr, n, rate, q);
    value = estimate(r, q.limit);
    at = t0 + h * r.u;
  };
  Peak p;
  if ((l.max_angular_velocity > 0.0 || !decide) && (rates & kOmega)) {
    peak(Rate::omega, l.max_angular_velocity, p.omega, p.t_omega);
  }
  if ((limits_alpha(l, tr.method()) || (!decide && tr.method() != Method::slerp)) && (rates & kAlpha)) {
    peak(Rate::alpha, l.max_angular_acceleration, p.alpha, p.t_alpha);
  }
  if ((l.max_angular_jerk > 0.0 || (!decide && tr.method() == Method::c2)) && (rates & kJerk)) {
    peak(Rate::jerk, l.max_angular_jerk, p.jerk, p.t_jerk);
  }
  return p;
}

// c2 while planning: the cheap certified bounds of c2_bounds.hpp (one call per segment, from the
// segment's polynomial; a few percent above the peaks) instead of the branch and bound.
Peak c2_bound_peak(const Trajectory& tr, std::size_t n) {
  const c2::RateBounds b = c2::rate_bounds(tr.c2_segment(n));
  const double t0 = tr.knot_times()[n];
  return Peak{b.omega, t0, b.alpha, t0, b.jerk, t0};
}

// Ratio of the segment's certified peaks to the limits (> 1: too fast). slerp: velocity only, its
// acceleration is zero inside segments and unbounded at waypoints.
double ratio(const Peak& p, const Limits& l, Method m) {
  double r = 0.0;
  if (l.max_angular_velocity > 0.0) r = std::max(r, p.omega / l.max_angular_velocity);
  if (limits_alpha(l, m)) r = std::max(r, std::sqrt(p.alpha / l.max_angular_acceleration));
  // Scaling time by k divides the jerk by k^3.
  if (l.max_angular_jerk > 0.0 && m == Method::c2) r = std::max(r, std::cbrt(p.jerk / l.max_angular_jerk));
  return r;
}

std::vector<double> times_from(double t0, const std::vector<double>& h) {
  std::vector<double> t(h.size() + 1);
  t[0] = t0;
  for (std::size_t i = 0; i < h.size(); ++i) t[i + 1] = t[i] + h[i];
  return t;
}

// c2: durations from a cheap model of the spline, so that the certified rounds of stretch() start
// next to the limits and one build of the real spline usually suffices (each build costs about
// 45 ms at 100 000 waypoints). An estimate only: the plan is certified on the real spline built
// at these durations afterwards (stretch()), so nothing depends on the model being right.
// The model: c2_spline.hpp's rate equations in world axes without Delta (second order in the
// chord), the chords P_n = R(q_n) rho_n (a rotation leaves its own axis as it is, so P_n is also
// R(q_{n+1}) rho_n) and world-frame knot rates v_k, with J_l and J_l^-1 to first order in |P|^2
// (solve() below). Its rows are those of c2_spline.cpp (6 and 12 next to a rest quartic; natural's
// end rows; chord's and rest's fixed end rates), solved by Thomas' elimination of their scalar part
// (diagonally dominant: 4/h + 4/h against 2/h + 2/h) with the rest iterated; the segments are
// c2_spline.cpp's polynomials with a = h v_n, b = h J_l^-1(P_n) v_{n+1}. Their peaks: c2::rate_bounds
// of those polynomials (the interior cubics by the same formulas on a coarser grid, ratio() below).
// Rounds as stretch()'s: every segment over a limit by r is made r x 1.01 longer, until the worst
// is within kModelDone (at most kModelRounds); a round re-rates only the segments within kReach
// knots of a change (the rates' response to a change falls by about 2 - sqrt(3) = 0.27 per knot).
// Measured on the bench's 100 000-waypoint walk (steps of about 0.26 rad): the real spline's
// certified ratios at the model's durations are within 0.5 % of the model's, within 2 % on steps
// of about 0.9 rad.
constexpr int kModelRounds = 8;
constexpr double kModelDone = 1.005;  // the model's rounds stop at this worst ratio (the scaling does the rest)
constexpr std::size_t kReach = 6;
// The model is used only when the mean step is at most this [rad]. Measured on random walks of 2000
// and 20 000 waypoints (derived times and given ones 0.05 s apart): with mean steps of 0.32 to 0.64
// rad the plans came out 0.0 to 0.6 % shorter than without the model; with larger steps its
// estimate is high for given times (mean steps of 1.1, 1.4 and 1.6 rad: 7, 17 and 34 % longer,
// which the certification cannot see, as the model only stretches), and about 0.5 % longer at 0.8.
constexpr double kModelStep = 0.75;
// The model's worst ratio at the durations as they come is scaled down to this first (stretch()).
// On uniform given times the model's rounds came within 1 % of the real rounds' durations from
// starting ratios of 7 and below (given times 0.05 s apart, 0.2-0.7 rad steps).
constexpr double kModelFar = 4.0;
class C2Model {
 public:
  C2Model(const std::vector<Eigen::Quaterniond>& q, Ends ends)
      : n_(q.size() - 1),
        rest_(ends == Ends::rest),
        natural_(ends == Ends::natural),
        chord_(!rest_ && !natural_),
        keep_(n_ * kScratchBytes <= kKeep),
        chord_of_(std::move(scratch().chord)),
        v_(std::move(scratch().v)),
        rates_(std::move(scratch().rates)),
        row_(std::move(scratch().row)) {
    chord_of_.resize(n_);  // every field is written below
    v_.assign(n_ + 1, Eigen::Vector3d::Zero());
    row_.resize(n_ + 1);  // every field of a row is written (solve()) before it is read
    for (std::size_t i = 0; i < n_; ++i) {
      Eigen::Quaterniond d = q[i].conjugate() * q[i + 1];
      if (d.w() < 0.0) d.coeffs() = -d.coeffs();
      Chord& c = chord_of_[i];
      c.p = q[i] * (2.0 * rotrax::log(d));
      const double x = c.p.squaredNorm();
      c.a = 0.5 - x / 24.0;
      c.b = 1.0 / 6.0 - x / 120.0;
      c.g = 1.0 / 12.0 + x / 720.0;
      mean_step_ += std::sqrt(x) / static_cast<double>(n_);
    }
  }

  C2Model(const C2Model&) = delete;
  C2Model& operator=(const C2Model&) = delete;
  ~C2Model() {
    if (!keep_) return;
    Scratch& s = scratch();
    s.chord = std::move(chord_of_);
    s.v = std::move(v_);
    s.rates = std::move(rates_);
    s.row = std::move(row_);
  }

  // Stretches h (one per segment) by the model's rounds; h unchanged where the model fails.
  // Whether h changed.
  bool stretch(std::vector<double>& h, const Limits& l) {
    if (!(mean_step_ <= kModelStep)) return false;
    inv_w_ = l.max_angular_velocity > 0.0 ? 1.0 / l.max_angular_velocity : 0.0;
    inv_a_ = l.max_angular_acceleration > 0.0 ? 1.0 / l.max_angular_acceleration : 0.0;
    inv_j_ = l.max_angular_jerk > 0.0 ? 1.0 / l.max_angular_jerk : 0.0;
    Scratch& s = scratch();
    Borrowed<double> trial_of(s.trial, keep_), r_of(s.r, keep_);
    Borrowed<char> dirty_of(s.dirty, keep_);
    std::vector<double>& trial = trial_of.v;
    std::vector<double>& r = r_of.v;
    std::vector<char>& dirty = dirty_of.v;
    trial = h;
    r.assign(n_, 0.0);
    dirty.assign(n_, 1);
    for (int round = 0; round < kModelRounds; ++round) {
      solve_dirty(trial, dirty, round == 0);
      double worst = 0.0;
      for (std::size_t n = 0; n < n_; ++n) {
        if (dirty[n]) r[n] = ratio(n, trial[n], l);
        if (!std::isfinite(r[n])) return false;  // the model failed: keep h
        worst = std::max(worst, r[n]);
      }
      // Durations far too short (given times, enforce: stretch): the per-segment rounds would
      // compound from there into very uneven durations (the session-9 review measured given times
      // 2 ms apart, 0.5-0.7 rad steps, 300 waypoints: plans 32-164 % longer than the real rounds'),
      // so the worst ratio is first brought down to kModelFar by one uniform scaling (durations only
      // grow: given times are never shortened). The model's rows are homogeneous in 1 / h (diagonal
      // and couplings ~ 1/h, right-hand side ~ 1/h^2, chord end rates ~ 1/h), so scaling every h by k
      // divides its rates by k, and its ratios (~ 1/h at fixed h v) too, to rounding: no new solve.
      if (round == 0 && worst > kModelFar) {
        const double k = worst / kModelFar;
        for (double& d : trial) d *= k;
        for (Eigen::Vector3d& v : v_) v /= k;
        for (double& x : r) x /= k;
        worst /= k;
      }
      std::fill(dirty.begin(), dirty.end(), 0);
      for (std::size_t n = 0; n < n_; ++n) {
        if (r[n] > 1.0) {
          trial[n] *= r[n] * 1.01;
          for (std::size_t k = n > kReach ? n - kReach : 0; k <= std::min(n + kReach, n_ - 1); ++k) dirty[k] = 1;
        }
      }
      if (worst <= kModelDone) break;
    }
    for (std::size_t n = 0; n < n_; ++n) {
      if (!(std::isfinite(trial[n]) && trial[n] >= h[n])) return false;
    }
    solve_dirty(trial, dirty, false);  // the rates at the durations returned (rates())
    const bool changed = trial != h;
    h = trial;
    return changed;
  }

  // The model's knot rates at the durations stretch() returned, in the body frame (R(q_k)^T v_k):
  // c2::build's first guess.
  // (Valid while the model lives.)
  const std::vector<Eigen::Vector3d>& rates(const std::vector<Eigen::Quaterniond>& q) {
    rates_.resize(n_ + 1);
    for (std::size_t k = 0; k <= n_; ++k) rates_[k] = q[k].conjugate() * v_[k];
    return rates_;
  }

 private:
  // A segment's world chord P_n and the coefficients of J_l(P_n) = I + a K + b K^2 and
  // J_l^-1(P_n) = I - K/2 + g K^2 (K = [P_n]x), to their x^1 terms (x = |P_n|^2: a model).
  struct Chord {
    Eigen::Vector3d p;
    double a, b, g;
  };
  // One unknown rate's row and its elimination.
  struct Row {
    Eigen::Vector3d rhs;  // the fixed right-hand side
    Eigen::Vector3d fwd;  // Thomas' d'
    double lower, upper;  // the scalar couplings (0 where fixed or none)
    double inv, pivot;    // 1 / Thomas' pivot, Thomas' c'
  };

  bool rest_start(std::size_t i) const { return rest_ && i == 0; }
  bool rest_end(std::size_t i) const { return rest_ && i + 1 == n_; }

  // J_l(P_n) v - v and J_l^-1(P_n) v - v.
  Eigen::Vector3d left_part(std::size_t n, const Eigen::Vector3d& v) const {
    const Chord& c = chord_of_[n];
    const Eigen::Vector3d pv = c.p.cross(v);
    return c.a * pv + c.b * c.p.cross(pv);
  }
  Eigen::Vector3d right_part(std::size_t n, const Eigen::Vector3d& v) const {
    const Chord& c = chord_of_[n];
    const Eigen::Vector3d pv = c.p.cross(v);
    return -0.5 * pv + c.g * c.p.cross(pv);
  }

  // The rates of the knots of each run of dirty segments (all of them in the first round), the
  // knots next to a run fixed: outside the runs they changed by about 0.27^kReach of a change at most.
  void solve_dirty(const std::vector<double>& h, const std::vector<char>& dirty, bool cold) {
    end_rates(h);
    const std::size_t lo = natural_ ? 0 : 1, hi = natural_ ? n_ : n_ - 1;
    if (hi < lo) return;
    for (std::size_t n = 0; n < n_;) {
      if (!dirty[n]) {
        ++n;
        continue;
      }
      std::size_t e = n;
      while (e + 1 < n_ && dirty[e + 1]) ++e;
      const std::size_t k0 = std::max(n, lo), k1 = std::min(e + 1, hi);
      if (k0 <= k1) solve(h, k0, k1, cold ? kColdSweeps : kWarmSweeps, cold);
      n = e + 1;
    }
  }

  // The end rule's fixed rates.
  void end_rates(const std::vector<double>& h) {
    v_.front().setZero();
    v_.back().setZero();
    if (chord_) {
      v_.front() = chord_of_.front().p / h.front();
      v_.back() = chord_of_.back().p / h.back();
    }
  }

  // The knot rates v_k0 .. v_k1 for durations h, v_{k0-1} and v_{k1+1} fixed (the end rule's, or
  // the last round's next to a run). The world-frame rows: lower J_l(P_{k-1}) v_{k-1} + diag v_k +
  // upper J_l^-1(P_k) v_{k+1} = rhs (c2_spline.hpp's rows times R(q_k): R_k J_r(rho_{k-1}) R_{k-1}^T
  // = J_l(P_{k-1}) and R_k J_r^-1(rho_k) R_{k+1}^T = J_l^-1(P_k), as J_l = exp(K) J_r; Delta left
  // out). Solved by Thomas' elimination of the scalar part (the I of both); the rest (left_part,
  // right_part: about |P| / 4 of a row) on the right-hand side from the last iterate, `sweeps`
  // times (cold: the first solve without it).
  static constexpr int kColdSweeps = 3, kWarmSweeps = 2;
  void solve(const std::vector<double>& h, std::size_t k0, std::size_t k1, int sweeps, bool cold) {
    for (std::size_t k = k0; k <= k1; ++k) {
      Row& w = row_[k];
      double diag = 0.0;
      w.lower = w.upper = 0.0;
      w.rhs.setZero();
      if (k >= 1) {  // left segment k-1
        const bool q4 = rest_start(k - 1);
        const double ih = 1.0 / h[k - 1];
        diag += (q4 ? 6.0 : 4.0) * ih;
        w.rhs += ((q4 ? 12.0 : 6.0) * ih * ih) * chord_of_[k - 1].p;
        if (!q4) w.lower = 2.0 * ih;
      }
      if (k + 1 <= n_) {  // right segment k
        const bool q4 = rest_end(k);
        const double ih = 1.0 / h[k];
        diag += (q4 ? 6.0 : 4.0) * ih;
        w.rhs += ((q4 ? 12.0 : 6.0) * ih * ih) * chord_of_[k].p;
        if (!q4) w.upper = 2.0 * ih;
      }
      // Fixed neighbours move to the right-hand side.
      if (k == k0 && w.lower != 0.0) {
        w.rhs -= w.lower * (v_[k - 1] + left_part(k - 1, v_[k - 1]));
        w.lower = 0.0;
      }
      if (k == k1 && w.upper != 0.0) {
        w.rhs -= w.upper * (v_[k + 1] + right_part(k, v_[k + 1]));
        w.upper = 0.0;
      }
      w.inv = 1.0 / (diag - (k > k0 ? w.lower * row_[k - 1].pivot : 0.0));
      w.pivot = w.upper * w.inv;  // c'_k
    }
    for (int sweep = 0; sweep < sweeps; ++sweep) {
      const bool parts = !cold || sweep > 0;  // the non-scalar parts from the last iterate
      for (std::size_t k = k0; k <= k1; ++k) {
        Row& w = row_[k];
        Eigen::Vector3d f = w.rhs;
        if (parts && w.lower != 0.0) f -= w.lower * left_part(k - 1, v_[k - 1]);
        if (parts && w.upper != 0.0) f -= w.upper * right_part(k, v_[k + 1]);
        if (k > k0) f -= w.lower * row_[k - 1].fwd;
        w.fwd = w.inv * f;  // d'_k
      }
      v_[k1] = row_[k1].fwd;
      for (std::size_t k = k1; k-- > k0;) v_[k] = row_[k].fwd - row_[k].pivot * v_[k + 1];
    }
  }

  // Segment n's ratio to the limits (ratio()'s), from its model polynomial.
  double ratio(std::size_t n, double h, const Limits& l) const {
    const Eigen::Vector3d& P = chord_of_[n].p;
    const Eigen::Vector3d a = h * v_[n], b = h * (v_[n + 1] + right_part(n, v_[n + 1]));
    // r = sum_k c_k u^(k+1) (c2_spline.cpp's polynomials), c[4] only for a single rest segment.
    std::array<Eigen::Vector3d, 5> c;
    for (auto& x : c) x.setZero();
    if (rest_start(n) && rest_end(n)) {
      c[2] = 10.0 * P;
      c[3] = -15.0 * P;
      c[4] = 6.0 * P;
    } else if (rest_start(n)) {
      c[2] = 4.0 * P - b;
      c[3] = b - 3.0 * P;
    } else if (rest_end(n)) {
      c[0] = a;
      c[1] = 6.0 * P - 3.0 * a;
      c[2] = 3.0 * a - 8.0 * P;
      c[3] = 3.0 * P - a;
    } else {
      // The Hermite cubic (every segment but the ends): S1 from r' = c0 + 2 c1 u + 3 c2 u^2 on 8
      // pieces plus (1/8)^2 / 8 |r'''| (c2_bounds.hpp's grid bound on a coarser grid), S2 exactly
      // (r'' is linear: its larger end), S3 = |r'''| = 6 |c2|; ratio()'s ratios without its
      // divisions (inv_: 1 / the limits, 0 for none).
      const Eigen::Vector3d d1 = 2.0 * (3.0 * P - 2.0 * a - b), d2 = 3.0 * (a + b - 2.0 * P);
      double grid = 0.0;
      for (int i = 0; i <= 8; ++i) {
        const double u = 0.125 * i;
        grid = std::max(grid, (a + u * (d1 + u * d2)).squaredNorm());
      }
      const double s3 = 2.0 * d2.norm();
      const double s1 = std::sqrt(grid) + s3 / 512.0;
      const double s2 = std::sqrt(std::max(d1.squaredNorm(), (d1 + 2.0 * d2).squaredNorm()));
      const double big_r = a.norm() + 0.5 * d1.norm() + d2.norm() / 3.0;
      const double k1 = std::min(0.5, big_r / 6.0);
      const double ih = 1.0 / h;
      double r = s1 * ih * inv_w_;
      r = std::max(r, std::sqrt((s2 + k1 * s1 * s1) * inv_a_) * ih);
      if (inv_j_ > 0.0) {
        const double k2 = std::min(1.0 / 3.0, big_r / 12.0), cross = std::min(2.5, 0.5 + 2.0 * big_r);
        r = std::max(r, std::cbrt((s3 + cross * s1 * s2 + (k1 + k2) * s1 * s1 * s1) * inv_j_) * ih);
      }
      return r;
    }
    c2::Segment sg;
    sg.c = c;
    sg.h = h;
    const c2::RateBounds rb = c2::rate_bounds(sg);
    return rotrax::ratio(Peak{rb.omega, 0.0, rb.alpha, 0.0, rb.jerk, 0.0}, l, Method::c2);
  }

  // The model's working memory, kept per thread between plans as c2::build's (fresh pages for its
  // ~190 bytes per waypoint, page faults): moved into the model's vectors for a plan and back after
  // it, unless the plan needed more than kKeep bytes of it (then released).
  struct Scratch {
    std::vector<Chord> chord;
    std::vector<Eigen::Vector3d> v, rates;
    std::vector<Row> row;
    std::vector<double> trial, r;
    std::vector<char> dirty;
  };
  static constexpr std::size_t kScratchBytes = sizeof(Chord) + 2 * sizeof(Eigen::Vector3d) + sizeof(Row) + 17;
  static constexpr std::size_t kKeep = std::size_t{64} << 20;
  static Scratch& scratch() {
    thread_local Scratch s;
    return s;
  }
  // A scratch vector moved out for a scope and back at its end (when kept).
  template <class T>
  struct Borrowed {
    Borrowed(std::vector<T>& home, bool keep) : home_(home), keep_(keep), v(std::move(home)) {}
    Borrowed(const Borrowed&) = delete;
    Borrowed& operator=(const Borrowed&) = delete;
    ~Borrowed() {
      if (keep_) home_ = std::move(v);
    }
    std::vector<T>& home_;
    bool keep_;
    std::vector<T> v;
  };

  std::size_t n_;
  bool rest_, natural_, chord_;
  double mean_step_ = 0.0;                          // the mean |P_n| [rad]
  double inv_w_ = 0.0, inv_a_ = 0.0, inv_j_ = 0.0;  // 1 / the limits (0: none)
  bool keep_;                                       // whether the vectors go back to scratch()
  std::vector<Chord> chord_of_;                     // per segment
  std::vector<Eigen::Vector3d> v_;                  // world knot rates
  std::vector<Eigen::Vector3d> rates_;              // rates()
  std::vector<Row> row_;
};

// Stretches durations until every segment's certified peaks are within limit * (1 + 1e-9).
// Per-segment rounds first; then uniform scaling by the worst ratio, which is exact (see the top),
// repeated until the certificate holds (the ratios are certified upper bounds, so one pass
// normally suffices). c2 is certified by the cheap bounds of c2_bounds.hpp here.
// Joint rate limits (joint_timing.hpp): scaling time by k divides joint rates by k and their
// accelerations by k^2, so the certified joint ratio scales like the angular ones. slerp: it joins
// each segment's ratio (a slerp segment's path does not depend on the durations). bezier and c2:
// the path does (c2 is a global spline, a bezier segment's control points follow its neighbours'
// durations), and stretching single segments for the joints moves the path itself; near the
// singularity, onto it (measured on the zenith pass of tests/plan/joint_timing_test.cpp with c2:
// the two segments by the zenith needed 2.6 x, and after stretching them 8.2 x, then 49 x). So
// once the angular limits hold, the whole plan is scaled uniformly by the worst certified joint
// ratio (Trajectory::scale_times: the same spline in u with every time times k; 1e-12 over it for
// the times' rounding): every joint ratio falls by that factor to at most 1, and the angular
// peaks only fall.
// first: the trajectory at durations h when the caller has built it already (round 0 uses it);
// given: the given times h came from, when the caller has not (round 0 builds at them, as the caller
// would have: the same trajectory as with first).
Trajectory stretch(const std::vector<Eigen::Quaterniond>& q, std::vector<double> h, Method m, Ends ends,
                   const Limits& l, const std::optional<JointRateLimits>& joints,
                   std::optional<Trajectory> first = std::nullopt, const std::vector<double>* given = nullptr) {
  // A bezier segment's curve depends on its own and its neighbours' durations only (k_a, k_b at
  // both of its ends; slerp: its own), so a round re-certifies only the segments next to a change
  // (c2 is global: all of them).
  std::vector<double> r(h.size(), 0.0);
  std::vector<char> dirty(h.size(), 1);
  // c2 is a global spline: every segment depends on every duration, so after a change all of them
  // are dirty (marked once per round below, not per changed segment: that fill per segment was
  // O(N^2), 14 % of c2's derived planning at 100 000 waypoints).
  auto touch = [&](std::size_t n) {
    if (m == Method::c2) return;
    for (std::size_t k = n == 0 ? 0 : n - 1; k <= std::min(n + 1, h.size() - 1); ++k) dirty[k] = 1;
  };
  // c2: the model's durations first (C2Model). When the real spline built at them is within
  // kModelTrust of the limits, the exact uniform scaling below finishes at once: one build in all.
  // Beyond it, the per-segment rounds follow from the model's durations, as they would without it.
  // The build starts from the model's rates (c2::build's guess: fewer Newton steps).
  bool modelled = false;
  std::optional<C2Model> model;
  const std::vector<Eigen::Vector3d>* guess = nullptr;
  if (m == Method::c2) {
    model.emplace(q, ends);
    modelled = model->stretch(h, l);
    if (modelled) {
      first.reset();  // built at the durations as they came
      given = nullptr;
      guess = &model->rates(q);
    }
  }
  if (given != nullptr && !first) first.emplace(m, q, *given, ends);
  // A Newton iteration from a guess may fail where the usual start converges (a model far off by
  // a turn near 180 degrees): then the build without it.
  const auto build = [&](bool guessed) {
    if (guessed) {
      try {
        return Trajectory(q, times_from(0.0, h), ends, *guess);
      } catch (const std::invalid_argument&) {
      }
    }
    return Trajectory(m, q, times_from(0.0, h), ends);
  };
  for (int round = 0;; ++round) {
    Trajectory tr = round == 0 && first ? std::move(*first) : build(round == 0 && modelled);
    double worst = 0.0;
    for (std::size_t n = 0; n < h.size(); ++n) {
      if (dirty[n]) {
        r[n] = ratio(m == Method::c2 ? c2_bound_peak(tr, n) : segment_peak(tr, n, l, true), l, m);
        if (joints && m == Method::slerp) r[n] = std::max(r[n], joint_scale(tr, n, *joints));
      }
      dirty[n] = 0;
      worst = std::max(worst, r[n]);
    }
    if (round == 0 && worst > kModelTrust) modelled = false;  // the per-segment rounds follow
    // c2 after kC2Rounds per-segment rounds (each one rebuilds the global spline, the cost at 100 000
    // waypoints), or at once at the model's durations when they are close: the rest by the exact
    // uniform scaling, without building again. c2's bounds
    // (c2_bounds.hpp) are S_k / h^k with S_k independent of h, so scaling every h by k divides each
    // segment's ratio by k exactly: at most 1 after k = the worst ratio (1e-12 over it for rounding).
    if (m == Method::c2 && worst > kAccept && (round >= kC2Rounds || (round == 0 && modelled))) {
      tr.scale_times(worst * (1.0 + 1e-12));
      worst = 1.0;
    }
    if (worst <= kAccept) {
      if (!joints || m == Method::slerp) return tr;
      double worst_joint = 0.0;
      for (std::size_t n = 0; n < h.size(); ++n) worst_joint = std::max(worst_joint, joint_scale(tr, n, *joints));
      if (worst_joint <= 1.0) return tr;
      tr.scale_times(worst_joint * (1.0 + 1e-12));
      return tr;
    }
    if (round >= 4 * kStretchRounds) {
      throw PlanError(
          "the timing could not certify the limits on this path (the peak bounds did not "
          "converge: a segment turns by about 180 degrees or more); add waypoints in between");
    }
    if (round >= kStretchRounds) {
      for (double& d : h) d *= worst * kMargin;
      std::fill(dirty.begin(), dirty.end(), 1);
      continue;
    }
    for (std::size_t n = 0; n < h.size(); ++n) {
      if (r[n] > 1.0) {
        h[n] *= r[n] * 1.01;
        touch(n);
      }
    }
    if (m == Method::c2) std::fill(dirty.begin(), dirty.end(), 1);
  }
}

// Whether some segment of q at the given times t certainly breaks the velocity limit, by a lower
// bound of its peak |omega|: any motion from q_n to q_{n+1} turns by at least their angle theta_n
// (the geodesic distance of the bi-invariant metric on SO(3) is the least integral of |omega|), so
// its peak |omega| is at least theta_n / h_n; and theta_n = 2 atan2(|vec d|, |w d|) >= 2 |vec d| / |d|
// for d = q_n^* q_{n+1} (atan2(s, c) >= s / sqrt(s^2 + c^2) on [0, pi/2]). h_n as Trajectory has it
// (times shifted to start at 0). The factor 1 + 1e-12 covers the rounding of |vec d|, |d| and h_n
// (a few ulp each). No velocity limit: false.
bool chord_too_fast(const std::vector<Eigen::Quaterniond>& q, const std::vector<double>& t, const Limits& l) {
  if (!(l.max_angular_velocity > 0.0)) return false;
  const double w = l.max_angular_velocity * kAccept * (1.0 + 1e-12);
  for (std::size_t n = 0; n + 1 < q.size(); ++n) {
    const Eigen::Quaterniond d = q[n].conjugate() * q[n + 1];
    const double h = (t[n + 1] - t[0]) - (t[n] - t[0]);
    if (2.0 * d.vec().norm() > w * h * d.norm()) return true;
  }
  return false;
}

// The documented bounds (bounds.hpp) on what the timing produced: the duration, and the peak
// angular velocity of every segment (certified as the limit check does). Given times are
// checked for the shortest segment before the spline is built.
// certified_omega: a certified bound of every segment's |omega| the caller already has (stretch():
// the velocity limit, to 1e-9); at or below the bound the per-segment check is skipped.
Trajectory within_bounds(Trajectory tr, const std::vector<Waypoint>& wp,
                         double certified_omega = std::numeric_limits<double>::infinity()) {
  const double duration = tr.duration();
  if (!(duration <= bounds::kMaxDuration)) {
    throw PlanError("trajectory: the plan lasts " + num(duration) + " s, above the bound " + num(bounds::kMaxDuration) +
                    " s (README \"Bounds\"); split the job or give fewer, closer waypoint times");
  }
  // A warped plan's time map certifies |omega| <= the bound already (plan_warped caps it there).
  for (std::size_t n = 0; n < tr.segment_count() && !tr.warped() && !(certified_omega <= bounds::kMaxAngularVelocity);
       ++n) {
    // c2: the cheap bound (c2_bounds.hpp) first.
    if (tr.method() == Method::c2 && c2_bound_peak(tr, n).omega <= bounds::kMaxAngularVelocity) continue;
    // Decide mode: stop refining once the peak is certified on one side of the bound; refuse on
    // an attained value (the lower bound) beyond it.
    PeakQuery q;
    q.limit = bounds::kMaxAngularVelocity;
    const PeakResult w = certified_peak(tr, n, Rate::omega, q);
    if (!(w.lower <= bounds::kMaxAngularVelocity)) {
      const double t0 = tr.knot_times()[n], h = tr.knot_times()[n + 1] - t0;
      throw PlanError(prefix(wp[n]) + "segment " + std::to_string(n) + " (waypoints " + std::to_string(n) + " -> " +
                      std::to_string(n + 1) + "): peak angular velocity " + num(w.lower) +
                      " rad/s at t = " + num(t0 + h * w.u) + " s is above the bound " +
                      num(bounds::kMaxAngularVelocity) + " rad/s (README \"Bounds\"); give the segment more time");
    }
  }
  return tr;
}

// Given times under enforce: error keep the joints' max_velocity / max_acceleration or are refused
// naming the segment, the joint, the time and the certified peak (joint_breach); tr unchanged.
Trajectory joints_checked(Trajectory tr, const std::optional<JointRateLimits>& joints, const Limits& l,
                          const std::vector<Waypoint>& wp) {
  if (!joints || l.enforce != Limits::Enforce::error) return tr;
  const std::optional<JointBreach> b = joint_breach(tr, *joints);
  if (!b) return tr;
  const std::size_t n = b->segment;
  const std::string unit = b->acceleration ? " rad/s^2" : " rad/s";
  const std::string kind = b->acceleration ? "acceleration" : "velocity";
  const std::string key = b->acceleration ? "max_acceleration" : "max_velocity";
  const std::string what =
      b->value > b->limit * (1.0 + 1e-9)
          ? "joint '" + joints->name[b->joint] + "' reaches a certified peak " + kind + " " + num(b->value) + unit +
                " at t = " + num(b->t) + " s, beyond its " + key + " = " + num(b->limit) + unit
          : "the joints' rates could not be certified within their limits (certified bound " + num(b->bound) +
                " x a limit, nearest at joint '" + joints->name[b->joint] + "' " + kind + " " + num(b->value) + unit +
                " at t = " + num(b->t) + " s, " + key + " = " + num(b->limit) + unit + ")";
  throw PlanError(prefix(wp[n]) + "segment " + std::to_string(n) + " (waypoints " + std::to_string(n) + " -> " +
                  std::to_string(n + 1) + ", t = " + num(tr.knot_times()[n]) + " .. " + num(tr.knot_times()[n + 1]) +
                  " s): " + what + "; give it more time or set limits.enforce: stretch");
}

// Bezier under limits, by time warping (time_warp.hpp): the geometry is the spline through q at
// the nominal times t (derived: the cumulative angles, so the nominal speed is about 1 rad/s;
// given: the given times), and the time map follows the limits inside every segment, never faster
// than max_rate (1 with given times: stretch only slows). Without a velocity limit the map keeps
// |omega| below the documented bound instead. nullopt when a segment has no enclosure.
// Grid intervals per segment: the certificate's remainder is O(1/K^2) (time_warp.cpp), so 64 keeps
// the plan within a few percent of the limits where they bind (the saturation test).
constexpr std::size_t kGrid = 64;
// With joint rate limits the map keeps them too (joint_timing.hpp).
std::optional<Trajectory> plan_warped(const std::vector<Eigen::Quaterniond>& q, std::vector<double> t, Ends ends,
                                      const Limits& l, double max_rate, const std::optional<JointRateLimits>& joints) {
  const Trajectory geometry(Method::bezier, q, std::move(t), ends);
  const double w = l.max_angular_velocity > 0.0 ? l.max_angular_velocity : bounds::kMaxAngularVelocity;
  std::optional<TimeMap> map =
      joints ? plan_joint_time_map(geometry, w, l.max_angular_acceleration, max_rate, kGrid, *joints)
             : plan_time_map(geometry, w, l.max_angular_acceleration, max_rate, kGrid);
  if (!map) return std::nullopt;
  return Trajectory(geometry, std::move(*map));
}

}  // namespace

Trajectory plan(const PlanRequest& request) {
  const auto& wp = request.waypoints;
  if (wp.size() < 2) {
    throw PlanError("a trajectory needs at least 2 waypoints, got " + std::to_string(wp.size()));
  }
  const Limits& l = request.limits;
  if (!std::isfinite(l.max_angular_velocity) || l.max_angular_velocity < 0.0 ||
      !std::isfinite(l.max_angular_acceleration) || l.max_angular_acceleration < 0.0 ||
      !std::isfinite(l.max_angular_jerk) || l.max_angular_jerk < 0.0) {
    throw PlanError("limits must be finite and >= 0 (0 = no limit)");
  }
  if (l.max_angular_jerk > 0.0 && request.method != Method::c2) {
    throw PlanError(
        "limits.max_angular_jerk needs method: c2 (bezier and slerp are not C2: their angular "
        "acceleration jumps at every waypoint, so their jerk is unbounded)");
  }
  std::vector<Eigen::Quaterniond> q(wp.size());
  for (std::size_t i = 0; i < wp.size(); ++i) {
    const double n = wp[i].q.norm();
    if (!std::isfinite(n) || !(n > 1e-12)) {
      throw PlanError(prefix(wp[i]) + "waypoint " + std::to_string(i) + ": expected a finite non-zero quaternion");
    }
    q[i] = Eigen::Quaterniond(wp[i].q.coeffs() / n);
    if (i > 0 && std::abs(q[i - 1].dot(q[i])) < kAntipodal) {
      throw PlanError(prefix(wp[i]) + "waypoints " + std::to_string(i - 1) + " and " + std::to_string(i) +
                      " are 180 degrees apart: the path between them is ambiguous (any axis is a shortest one); "
                      "add a waypoint in between");
    }
  }
  std::size_t timed = 0;
  for (const auto& w : wp) timed += w.t ? 1 : 0;
  if (timed != 0 && timed != wp.size()) {
    throw PlanError("either every waypoint has a time or none has (" + std::to_string(timed) + " of " +
                    std::to_string(wp.size()) + " have one)");
  }
  const bool limited = l.max_angular_velocity > 0.0 || l.max_angular_acceleration > 0.0 || l.max_angular_jerk > 0.0;
  // Joint rate limits (the mount's, when it has any): bezier's warp keeps them, slerp and c2 scale
  // or stretch their segments (derived times, or given ones with enforce: stretch; plan.hpp).
  const std::optional<JointRateLimits> joints = request.mount ? joint_rate_limits(*request.mount) : std::nullopt;
  const std::size_t segments = wp.size() - 1;
  // What stretch() certifies |omega| to (its velocity limit; none without one).
  const double stretched_omega =
      l.max_angular_velocity > 0.0 ? l.max_angular_velocity * kAccept : std::numeric_limits<double>::infinity();

  if (timed == 0) {
    if (!limited) {
      throw PlanError(
          "the waypoints have no times and there are no limits to derive them from "
          "(give t for every waypoint, or limits.max_angular_velocity / max_angular_acceleration)");
    }
    std::vector<double> h(segments);
    const bool p2p = request.method == Method::slerp && l.max_angular_acceleration > 0.0;
    for (std::size_t n = 0; n < segments; ++n) {
      const double theta = angular_distance(q[n], q[n + 1]);  // [rad]
      if (theta < 1e-15) {
        throw PlanError(prefix(wp[n + 1]) + "waypoint " + std::to_string(n + 1) +
                        " repeats the previous one (a hold), which needs times: give t for every waypoint");
      }
      double d = 0.0;
      if (l.max_angular_velocity > 0.0) d = std::max(d, theta / l.max_angular_velocity);
      if (l.max_angular_acceleration > 0.0) d = std::max(d, 2.0 * std::sqrt(theta / l.max_angular_acceleration));
      // Rest-to-rest with bounded jerk: at least the 1-D time 2 (2 theta / j)^(1/3) (stretching fixes the rest).
      if (l.max_angular_jerk > 0.0) d = std::max(d, 2.0 * std::cbrt(2.0 * theta / l.max_angular_jerk));
      h[n] = d;  // derived from the limits (bounded): no shortest-segment rule here
    }
    if (p2p) return within_bounds(plan_p2p(q, nullptr, wp, l, joints), wp);
    if (request.method == Method::bezier) {
      std::vector<double> nominal(wp.size(), 0.0);
      for (std::size_t n = 0; n < segments; ++n) nominal[n + 1] = nominal[n] + angular_distance(q[n], q[n + 1]);
      if (auto tr =
              plan_warped(q, std::move(nominal), request.ends, l, std::numeric_limits<double>::infinity(), joints)) {
        return within_bounds(std::move(*tr), wp);
      }
    }
    return within_bounds(stretch(q, std::move(h), request.method, request.ends, l, joints), wp, stretched_omega);
  }

  std::vector<double> t(wp.size());
  for (std::size_t i = 0; i < wp.size(); ++i) {
    t[i] = *wp[i].t;
    if (!(std::abs(t[i]) <= bounds::kMaxDuration)) {
      throw PlanError(prefix(wp[i]) + "waypoint " + std::to_string(i) + ": t: expected a time in [-" +
                      num(bounds::kMaxDuration) + ", " + num(bounds::kMaxDuration) + "] s (README \"Bounds\"), got " +
                      num(t[i]));
    }
    if (i > 0 && !(t[i] > t[i - 1])) {
      throw PlanError(prefix(wp[i]) + "waypoint " + std::to_string(i) + ": times must be strictly increasing, got " +
                      num(t[i]) + " s after " + num(t[i - 1]) + " s");
    }
    if (i > 0 && !(t[i] - t[i - 1] >= bounds::kMinSegment)) {
      throw PlanError(prefix(wp[i]) + "waypoint " + std::to_string(i) + ": t: " + num(t[i]) + " s is " +
                      num(t[i] - t[i - 1]) + " s after the previous waypoint, below the shortest segment " +
                      num(bounds::kMinSegment) + " s (README \"Bounds\")");
    }
  }
  if (request.method == Method::slerp && l.max_angular_acceleration > 0.0)
    return within_bounds(joints_checked(plan_p2p(q, &t, wp, l, joints), joints, l, wp), wp);
  const bool joint_stretch = joints && l.enforce == Limits::Enforce::stretch;
  const auto durations = [&] {
    std::vector<double> h(segments);
    for (std::size_t k = 0; k < segments; ++k) h[k] = t[k + 1] - t[k];
    return h;
  };
  // c2 with enforce: stretch and given times some segment of which is certainly too fast for the
  // velocity limit (chord_too_fast): stretch() at once, without building the spline at the given
  // times only to find that (the checks below would reach the same stretch() call with the same
  // arguments; with joints, the joint_stretch branch's call).
  if (request.method == Method::c2 && l.enforce == Limits::Enforce::stretch && chord_too_fast(q, t, l)) {
    if (joint_stretch) {
      return within_bounds(stretch(q, durations(), request.method, request.ends, l, joints), wp, stretched_omega);
    }
    return within_bounds(stretch(q, durations(), request.method, request.ends, l, std::nullopt, std::nullopt, &t), wp,
                         stretched_omega);
  }
  Trajectory tr(request.method, q, t, request.ends);
  if (!limited && !joint_stretch) return within_bounds(joints_checked(std::move(tr), joints, l, wp), wp);
  // With joint rate limits and stretch, given times that break a joint limit (certified) or an
  // angular one are warped (bezier) or stretched (slerp, c2) for both (never faster than given).
  if (joint_stretch) {
    bool angular = true;
    for (std::size_t n = 0; n < segments && angular && limited; ++n) {
      angular = (request.method == Method::c2 && ratio(c2_bound_peak(tr, n), l, request.method) <= kAccept) ||
                ratio(segment_peak(tr, n, l, true), l, request.method) <= kAccept;
    }
    if (angular && joints_within(tr, *joints)) return within_bounds(std::move(tr), wp);
    if (request.method == Method::bezier) {
      if (auto warped = plan_warped(q, t, request.ends, l, 1.0, joints)) return within_bounds(std::move(*warped), wp);
    }
    return within_bounds(stretch(q, durations(), request.method, request.ends, l, joints), wp, stretched_omega);
  }
  for (std::size_t n = 0; n < segments; ++n) {
    // c2: the cheap bound first; where it does not hold, the branch and bound decides.
    if (request.method == Method::c2 && ratio(c2_bound_peak(tr, n), l, request.method) <= kAccept) continue;
    const Peak decided = segment_peak(tr, n, l, true);
    if (ratio(decided, l, request.method) <= kAccept) continue;
    if (l.enforce == Limits::Enforce::stretch) {
      if (request.method == Method::bezier) {
        if (auto warped = plan_warped(q, t, request.ends, l, 1.0, std::nullopt)) {
          return within_bounds(std::move(*warped), wp);
        }
      }
      return within_bounds(stretch(q, durations(), request.method, request.ends, l, std::nullopt, std::move(tr)), wp,
                           stretched_omega);
    }
    // The rate that broke its limit (decided above), refined to 1e-9 for the message (only that one:
    // refining c2's jerk is the costly part).
    const bool by_velocity = l.max_angular_velocity > 0.0 && decided.omega > l.max_angular_velocity * kAccept;
    const bool by_acceleration =
        !by_velocity && limits_alpha(l, request.method) && decided.alpha > l.max_angular_acceleration * kAccept;
    const Peak p = segment_peak(tr, n, l, false, by_velocity ? kOmega : by_acceleration ? kAlpha : kJerk);
    const double t0 = tr.knot_times()[n], t1 = tr.knot_times()[n + 1];
    const std::string what =
        !by_velocity && !by_acceleration
            ? "certified peak angular jerk " + num(p.jerk) + " rad/s^3 at t = " + num(p.t_jerk) +
                  " s exceeds limits.max_angular_jerk = " + num(l.max_angular_jerk) + " rad/s^3"
        : by_velocity
            ? "certified peak angular velocity " + num(p.omega) + " rad/s at t = " + num(p.t_omega) +
                  " s exceeds limits.max_angular_velocity = " + num(l.max_angular_velocity) + " rad/s"
            : "certified peak angular acceleration " + num(p.alpha) + " rad/s^2 at t = " + num(p.t_alpha) +
                  " s exceeds limits.max_angular_acceleration = " + num(l.max_angular_acceleration) + " rad/s^2";
    throw PlanError(prefix(wp[n]) + "segment " + std::to_string(n) + " (waypoints " + std::to_string(n) + " -> " +
                    std::to_string(n + 1) + ", t = " + num(t0) + " .. " + num(t1) + " s): " + what +
                    "; give it more time or set limits.enforce: stretch");
  }
  return within_bounds(joints_checked(std::move(tr), joints, l, wp), wp);
}

}  // namespace rotrax
