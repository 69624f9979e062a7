// Certified joint ratios of a segment or a time-warped grid interval (joint_timing.hpp): the
// pieces' enclosures of c2 = R(q) e_C, omega and alpha (per method), the chain's rates on them
// (joint_bounds.hpp) and the branch and bound (certify_ratio).
//
// Enclosures of a piece [u0, u1] (midpoint m, plan or nominal time t = u h):
//   - c2: |d c2/dt| = |omega x c2| <= |omega|, so |c2(u) - c2(m)| <= |u - m| h sup |omega|: a ball
//     around the evaluated c2(m), sup |omega| from the omega enclosure, plus 1e-13 for the
//     evaluation's rounding (a unit quaternion's matrix, a few ulp);
//   - bezier and c2 segments: omega and alpha from enclose_segment (peaks.hpp, interval jets of the
//     same curve);
//   - slerp: omega = s'(t) a_w and alpha = s''(t) a_w along the segment's fixed world axis a_w
//     (q = q_n exp(x v): the tangent keeps its world direction; trajectory.cpp), with the speed s'
//     constant (v) or, point-to-point, the trapezoid min(a t, v, a (h - t)): concave, so on [t0, t1]
//     it lies between its end values' minimum and its value at the point of [t0, t1] nearest
//     h / 2; s'' is a on [0, ta], 0 on [ta, h - ta], -a on [h - ta, h], enclosed by the hull of the
//     phases [t0, t1] meets (widened by 1e-9 h at the phase ends);
//   - a time-warped grid interval (time_warp.hpp): joint rate = v_g r, joint acceleration
//     = a_g x + v_g k with v_g, a_g the geometry's chain rates per nominal second (enclosed as the
//     bezier segment above), x = r^2 = x_i + 2 k dtau linear in the nominal time dtau since the
//     grid point and k = d2tau/dt2 constant, exactly as warp_at evaluates them (relative slack 1e-12).
// Each joint's rate and acceleration on a piece of half-width r (in time) is bounded by the
// centered form (joint_bounds.hpp, centered_mag: O(r^2) excess, so few pieces near a maximum) on
// first-order interval derivatives (Dual) of the same formulas, with the inputs' derivatives
// d c2/dt = omega x c2, d omega/dt = alpha, d alpha/dt = jerk (enclose_segment's d alpha/du / h;
// slerp: 0 inside a phase, and a piece that meets a phase end, where alpha jumps, gets only the
// direct enclosure). Point values (the lower bound and the singularity test) are the same formulas
// on the evaluated state.
#include <algorithm>
#include <cmath>
#include <limits>

#include "joint_timing.hpp"
#include "rotrax/control/joint_mapping.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {
namespace {

using interval_detail::up;
using joint_bounds::ChainIn;
using joint_bounds::ChainOut;
using joint_bounds::Dual;
using joint_bounds::RatioQuery;
using joint_bounds::RatioResult;
using I3 = std::array<Interval, 3>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRound = 1e-13;  // c2's evaluation rounding allowance

// The joints' ratio from bounds of |rate| and |accel| per joint.
double ratio_of(const JointRateLimits& j, const std::array<double, 3>& rate, const std::array<double, 3>& acc) {
  double rho = 0.0;
  for (std::size_t i = 0; i < j.joints; ++i) {
    if (j.velocity[i] > 0.0) rho = std::max(rho, up(rate[i] / j.velocity[i]));
    if (j.acceleration[i] > 0.0) rho = std::max(rho, up(std::sqrt(up(acc[i] / j.acceleration[i]))));
  }
  return std::isfinite(rho) ? up(rho) : kInf;
}

// Upper bound on a piece: the box's Duals and, when `at` is given (f differentiable on the piece),
// the centered form around the midpoint's Duals with half-width r.
double piece_upper(const JointRateLimits& j, const ChainOut<Dual>& box, const ChainOut<Dual>* at, double r) {
  if (!box.ok) return kInf;
  const bool centered = at != nullptr && at->ok;
  std::array<double, 3> rate{}, acc{};
  for (std::size_t i = 0; i < 3; ++i) {
    rate[i] = centered ? joint_bounds::centered_mag(box.rate[i], at->rate[i], r) : mag(box.rate[i].v);
    acc[i] = centered ? joint_bounds::centered_mag(box.accel[i], at->accel[i], r) : mag(box.accel[i].v);
  }
  return ratio_of(j, rate, acc);
}

// The joints' ratio from below at a point's (rounding-wide) rates.
double lower_ratio(const JointRateLimits& j, const ChainOut<Dual>& p) {
  double rho = 0.0;
  for (std::size_t i = 0; i < j.joints; ++i) {
    if (j.velocity[i] > 0.0) rho = std::max(rho, joint_bounds::lower_mag(p.rate[i].v) / j.velocity[i]);
    if (j.acceleration[i] > 0.0) {
      rho = std::max(rho, std::sqrt(joint_bounds::lower_mag(p.accel[i].v) / j.acceleration[i]));
    }
  }
  return rho;
}

double sine_of(const JointRateLimits& j, const Eigen::Quaterniond& q) {
  return singularity_sine(to_euler(q, j.chain).angles[1], j.chain);
}

// The chain's inputs as Duals: c2's box (value) with d c2/dt = omega x c2, omega with alpha,
// alpha with the jerk.
ChainIn<Dual> inputs(const I3& c, const I3& omega, const I3& alpha, const I3& jerk) {
  ChainIn<Dual> in;
  const I3 cu = joint_bounds::clip_unit(c), dc = joint_bounds::cross(omega, cu);
  for (std::size_t i = 0; i < 3; ++i) {
    in.c[i] = {cu[i], dc[i]};
    in.omega[i] = {omega[i], alpha[i]};
    in.alpha[i] = {alpha[i], jerk[i]};
  }
  return in;
}

I3 arr(const IVec3& v) { return {v.c[0], v.c[1], v.c[2]}; }

// A segment enclosure's inputs (bezier, c2, or a warped trajectory's geometry: time unit h the
// segment's nominal duration), with c2's box the ball of radius rad around c.
ChainIn<Dual> segment_inputs(const SegmentEnclosure& e, const Eigen::Vector3d& c, double rad, double h) {
  I3 jerk = arr(e.dalpha);
  for (Interval& v : jerk) v = (1.0 / h) * v;
  return inputs(joint_bounds::ball(c, rad), arr(e.omega), arr(e.alpha), jerk);
}

// Bounds of an unwarped bezier or c2 segment, or of a geometry's (per nominal second), on
// [u0, u1]: the box's Duals and the midpoint's, r the half-width in time.
struct SegmentPiece {
  ChainOut<Dual> box, at;
  double r = 0.0;
  bool ok = false;
};
SegmentPiece segment_piece(const Trajectory& tr, std::size_t n, const JointRateLimits& j, double u0, double u1) {
  SegmentPiece p;
  const double h = tr.nominal_duration(n), m = 0.5 * (u0 + u1);
  const SegmentEnclosure e = enclose_segment(tr, n, u0, u1), em = enclose_segment(tr, n, m, m);
  if (!e.ok || !em.ok) return p;
  const Eigen::Vector3d c = joint_bounds::last_axis(j.chain, tr.geometry_state(n, m).q);
  p.r = 0.5 * (u1 - u0) * h;
  p.box = joint_bounds::chain_rates_of(j.chain,
                                       segment_inputs(e, c, p.r * interval_detail::norm_upper(e.omega) + kRound, h));
  p.at = joint_bounds::chain_rates_of(j.chain, segment_inputs(em, c, kRound, h));
  p.ok = p.box.ok;
  return p;
}

// slerp (constant speed or point-to-point) segment n.
RatioResult arc_ratio(const Trajectory& tr, std::size_t n, const JointRateLimits& j, const RatioQuery& q) {
  const double h = tr.knot_times()[n + 1] - tr.knot_times()[n];
  const State mid = tr.segment_state(n, 0.5);
  const double v = mid.omega.norm();
  if (!(v > 0.0)) {  // a hold: no motion, no joint rate
    RatioResult r;
    r.sine = sine_of(j, mid.q);
    r.singular = r.sine < q.singular_below;
    return r;
  }
  const Eigen::Vector3d axis = mid.omega / v;
  const double a = tr.point_to_point() ? tr.p2p_acceleration(n) : 0.0;
  const double ta = a > 0.0 ? std::min(0.5 * h, v / a) : 0.0, tol = 1e-9 * h;
  const auto speed = [&](double t) { return a > 0.0 ? std::min({a * t, v, a * (h - t)}) : v; };
  const auto along = [&](Interval x, double slack) {
    I3 out;
    for (std::size_t i = 0; i < 3; ++i) out[i] = axis[static_cast<Eigen::Index>(i)] * x + Interval{-slack, slack};
    return out;
  };
  const I3 zero{};
  // The phase of [t0, t1] (0: ramp up, 1: cruise, 2: ramp down), -1 when it meets a phase end.
  const auto phase = [&](double t0, double t1) {
    if (!(a > 0.0)) return 1;
    if (t1 < ta - tol) return 0;
    if (t0 > ta + tol && t1 < h - ta - tol) return 1;
    if (t0 > h - ta + tol) return 2;
    return -1;
  };
  const auto upper = [&](double u0, double u1) {
    const double t0 = u0 * h, t1 = u1 * h, tm = 0.5 * (t0 + t1), r = 0.5 * (t1 - t0);
    const double pad = 1e-12 * v;
    const Interval s{std::max(0.0, std::min(speed(t0), speed(t1)) - pad), speed(std::clamp(0.5 * h, t0, t1)) + pad};
    double lo = kInf, hi = -kInf;
    const auto include = [&](double x) { lo = std::min(lo, x), hi = std::max(hi, x); };
    if (a > 0.0 && t0 <= ta + tol) include(a);
    if (a > 0.0 && t1 >= h - ta - tol) include(-a);
    if (!(a > 0.0) || (t1 >= ta - tol && t0 <= h - ta + tol)) include(0.0);
    const double sa = 1e-15 * a + 1e-300;
    const Interval acc{lo - 1e-12 * a, hi + 1e-12 * a};
    const Eigen::Vector3d c = joint_bounds::last_axis(j.chain, tr.segment_state(n, tm / h).q);
    const ChainOut<Dual> box = joint_bounds::chain_rates_of(
        j.chain, inputs(joint_bounds::ball(c, r * s.hi + kRound), along(s, 1e-15 * v), along(acc, sa), zero));
    const int ph = phase(t0, t1);
    if (ph < 0) return piece_upper(j, box, nullptr, r);
    const double am = ph == 0 ? a : ph == 2 ? -a : 0.0;
    const Interval sm{speed(tm) - pad, speed(tm) + pad}, accm{am - 1e-12 * a, am + 1e-12 * a};
    const ChainOut<Dual> at = joint_bounds::chain_rates_of(
        j.chain, inputs(joint_bounds::ball(c, kRound), along(sm, 1e-15 * v), along(accm, sa), zero));
    return piece_upper(j, box, &at, r);
  };
  const auto at = [&](double u) -> std::pair<double, double> {
    const State st = tr.segment_state(n, u);
    const ChainOut<Dual> p = joint_bounds::chain_rates_of(
        j.chain, inputs(joint_bounds::ball(joint_bounds::last_axis(j.chain, st.q), kRound),
                        joint_bounds::ball(st.omega, 0.0), joint_bounds::ball(st.alpha, 0.0), zero));
    return {p.ok ? lower_ratio(j, p) : 0.0, p.ok ? sine_of(j, st.q) : 0.0};
  };
  return joint_bounds::certify_ratio(upper, at, q);
}

}  // namespace

RatioResult segment_joint_ratio(const Trajectory& tr, std::size_t n, const JointRateLimits& j, const RatioQuery& q) {
  if (tr.method() == Method::slerp) return arc_ratio(tr, n, j, q);
  const auto upper = [&](double u0, double u1) {
    const SegmentPiece p = segment_piece(tr, n, j, u0, u1);
    return p.ok ? piece_upper(j, p.box, &p.at, p.r) : kInf;
  };
  const auto at = [&](double u) -> std::pair<double, double> {
    const SegmentPiece p = segment_piece(tr, n, j, u, u);
    const double sine = sine_of(j, tr.geometry_state(n, u).q);
    return {p.ok ? lower_ratio(j, p.at) : 0.0, p.ok ? sine : 0.0};
  };
  return joint_bounds::certify_ratio(upper, at, q);
}

RatioResult warped_joint_ratio(const Trajectory& g, const TimeMap& m, std::size_t i, const JointRateLimits& j,
                               const RatioQuery& q) {
  const std::size_t k = m.per_segment, n = i / k, jj = i % k;
  const double hn = g.nominal_duration(n), d = 1.0 / static_cast<double>(k);
  const double span = m.t[i + 1] - m.t[i];
  const double kk = span > 0.0 ? (m.rate[i + 1] - m.rate[i]) / span : 0.0;  // d2tau/dt2, as warp_at
  const double x0 = m.rate[i] * m.rate[i];
  const auto x_at = [&](double s) { return std::max(0.0, x0 + 2.0 * kk * s * hn * d); };
  const auto u_at = [&](double s) { return std::min(1.0, (static_cast<double>(jj) + s) * d); };
  // x (relative slack 1e-12 for the map's rounding) with dx/dtau = 2 k; k with derivative 0.
  const auto x_dual = [&](double lo, double hi) {
    return Dual{{std::max(0.0, interval_detail::down(lo - 1e-12 * lo)), up(hi + 1e-12 * hi)}, point(2.0 * kk)};
  };
  const Dual kd{point(kk), point(0.0)};
  // The warped joint rates v_g r and accelerations a_g x + v_g k, per nominal second (tau).
  const auto warp = [&](const ChainOut<Dual>& gc, const Dual& x, bool& differentiable) {
    ChainOut<Dual> out;
    out.ok = gc.ok;
    differentiable = x.v.lo > 0.0;
    const Dual rr = differentiable ? joint_bounds::sqrt_of(x) : Dual{joint_bounds::sqrt_of(x.v), point(0.0)};
    for (std::size_t c = 0; c < 3; ++c) {
      out.rate[c] = gc.rate[c] * rr;
      out.accel[c] = gc.accel[c] * x + gc.rate[c] * kd;
    }
    return out;
  };
  const auto upper = [&](double s0, double s1) {
    const SegmentPiece p = segment_piece(g, n, j, u_at(s0), u_at(s1));
    if (!p.ok) return kInf;
    const double xa = x_at(s0), xb = x_at(s1), xm = x_at(0.5 * (s0 + s1));
    bool db = false, dm = false;
    const ChainOut<Dual> box = warp(p.box, x_dual(std::min(xa, xb), std::max(xa, xb)), db);
    const ChainOut<Dual> at = warp(p.at, x_dual(xm, xm), dm);
    return piece_upper(j, box, db && dm ? &at : nullptr, p.r);
  };
  const auto at = [&](double s) -> std::pair<double, double> {
    const SegmentPiece p = segment_piece(g, n, j, u_at(s), u_at(s));
    if (!p.ok) return {0.0, 0.0};
    bool dm = false;
    const double x = x_at(s);
    return {lower_ratio(j, warp(p.at, x_dual(x, x), dm)), sine_of(j, g.geometry_state(n, u_at(s)).q)};
  };
  return joint_bounds::certify_ratio(upper, at, q);
}

}  // namespace rotrax
