// Interval enclosures of a bezier, slerp or c2 segment's omega, alpha and their u-derivatives: the
// construction of trajectory.cpp (Shoemake's De Casteljau of slerps, chords p_i exp(u v_i) at
// level 1, slerp weights w1 = sin(u theta) / sin(theta), w0 = cos(u theta) - cos(theta) w1 above)
// evaluated on third-order jets whose components are intervals (interval_jet.hpp), u ranging over
// the box; c2's jerk and its u-derivative the same way on fourth-order jets (enclose_c2_jerk).
// omega = (2/h) vec(q' q^*), d omega/du = (2/h) vec(q'' q^*), alpha = (2/h^2) vec(q'' q^*),
// d alpha/du = (2/h^2) vec(q''' q^* + q'' q'^*) (world frame, ' = d/du; vec(q' q'^*) = 0 exactly
// since q' q'^* = |q'|^2 is real). Unit length of q is an identity of the construction.
// Small-angle branches (angles below 1e-4 rad) use the series of trajectory.cpp and add a bound of
// the omitted terms (stated where used), so the enclosure stays valid there too.
#include "rotrax/plan/peaks.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include "interval_jet.hpp"
#include "rotrax/plan/c2_jerk_enclosure.hpp"
#include "rotrax/plan/trajectory.hpp"
#include "warp_detail.hpp"

namespace rotrax {
namespace {

using namespace ia;
using J = Jet<3>;
using QJ = QJet<3>;

// f(x(u)) from f and its derivatives f1 .. f4 at x: Faa di Bruno to order N (3 or 4; f4 unused at 3):
// the fourth derivative is f1 x4 + f2 (4 x1 x3 + 3 x2^2) + 6 f3 x1^2 x2 + f4 x1^4.
template <int N>
Jet<N> chain(I f, I f1, I f2, I f3, I f4, const Jet<N>& x) noexcept {
  static_assert(N == 3 || N == 4);
  const I d = x.c[1], dd = x.c[2], d2 = sq(d);
  Jet<N> r;
  r.c[0] = f;
  r.c[1] = f1 * d;
  r.c[2] = f2 * d2 + f1 * dd;
  r.c[3] = f3 * (d2 * d) + 3.0 * (f2 * (d * dd)) + f1 * x.c[3];
  if constexpr (N == 4) {
    r.c[4] = f1 * x.c[4] + f2 * (4.0 * (d * x.c[3]) + 3.0 * sq(dd)) + 6.0 * (f3 * (d2 * dd)) + f4 * sq(d2);
  }
  return r;
}

// sqrt: f^(k) = (1/2)(-1/2)(-3/2)(-5/2) s^(1/2 - k).
template <int N>
Jet<N> jsqrt(const Jet<N>& x, bool& ok) noexcept {
  const I s = isqrt(x.c[0], ok), r = irecip(s, ok);  // 1/sqrt
  const I r2 = r * r, r5 = r2 * r2 * r;
  const I f1 = 0.5 * r, f2 = -0.25 * (r2 * r), f3 = 0.375 * r5, f4 = -0.9375 * (r5 * r2);
  return chain<N>(s, f1, f2, f3, f4, x);
}
template <int N>
Jet<N> jrecip(const Jet<N>& x, bool& ok) noexcept {
  const I r = irecip(x.c[0], ok), r2 = r * r;
  return chain<N>(r, -r2, 2.0 * (r2 * r), -6.0 * (r2 * r2), 24.0 * (r2 * r2 * r), x);
}
// asin(y): f' = (1 - y^2)^(-1/2), f'' = y (1 - y^2)^(-3/2), f''' = (1 + 2 y^2) (1 - y^2)^(-5/2),
// f'''' = 3 y (3 + 2 y^2) (1 - y^2)^(-7/2).
template <int N>
Jet<N> jasin(const Jet<N>& y, bool& ok) noexcept {
  const I v = y.c[0];
  const I one_m = 1.0 + (-sq(v));
  const I s = isqrt(one_m, ok), r = irecip(s, ok), r2 = r * r;
  const I f1 = r, f3r = r2 * r2 * r;
  const I f4 = (3.0 * v) * ((3.0 + 2.0 * sq(v)) * (f3r * r2));
  return chain<N>(iasin(v, ok), f1, v * (r2 * r), (1.0 + 2.0 * sq(v)) * f3r, f4, y);
}

// Level 1: r(u) = p exp(u v) with v constant [rad/2], uu = u or 1 - s (c[1] = +-1, higher terms 0).
// Its derivatives are exact products, r^(k) = r (c1 v)^k (v commutes with exp(u v)), so only the
// value needs an enclosure: exp(u v) = (cos(u theta), sin(u theta) / theta v), theta = |v| <= pi/2
// (a shortest-arc log), by libm's cos and sin at the ends of the range of u theta (both monotone
// on [0, pi/2]; cos's maximum 1 where the range meets 0), widened by kLibm. Outside that range
// (not reached by the stored chords): the series of exp_pure.
template <int N>
QJet<N> chord(const Eigen::Quaterniond& p, const Eigen::Vector3d& v, const Jet<N>& uu, bool& ok) noexcept {
  const double theta = v.norm();
  const I ti{theta, 4.0 * kU * theta};  // |v| (theta is rounded to a few ulps)
  const I t = ti * uu.c[0];
  if (!(theta > 1e-150) || !(lo(t) >= -1.5) || !(hi(t) <= 1.5707)) {
    return mul(constant_q<N>(p), exp_pure(v.x() * uu, v.y() * uu, v.z() * uu, ok));
  }
  const double tl = lo(t), th = hi(t);
  const I c = tl <= 0.0 && th >= 0.0
                  ? widen(std::min(std::cos(tl), std::cos(th)), 1.0)
                  : widen(std::min(std::cos(tl), std::cos(th)), std::max(std::cos(tl), std::cos(th)));
  const I sn = widen(std::sin(tl), std::sin(th));
  // 1 / theta: theta rounded (a few ulps, relative) and the division rounded: a point with radius.
  const double inv = 1.0 / theta;
  const I k = sn * I{inv, 8.0 * kU * inv};
  const IQ e{c, k * pt(v.x()), k * pt(v.y()), k * pt(v.z())};
  // exp(u v) v = (-theta^2 k, c v) (v x v = 0), and v^2 = -theta^2 (real): the even steps scale by
  // it (tighter than quaternion products, whose interval cross terms do not cancel).
  const double sg = uu.c[1].m;  // +-1, exact
  const I m2 = -(ti * ti);
  QJet<N> d;  // exp(u v) (sg v)^k
  d.c[0] = e;
  d.c[1] = {sg * (m2 * k), c * pt(sg * v.x()), c * pt(sg * v.y()), c * pt(sg * v.z())};
  for (int i = 2; i <= N; ++i) {
    const IQ& b = d.c[i - 2];
    d.c[i] = {m2 * b.w, m2 * b.x, m2 * b.y, m2 * b.z};
  }
  const IQ pq = iq(p);
  for (int i = 0; i <= N; ++i) d.c[i] = pq * d.c[i];
  return d;
}

// Shortest-path slerp of two jets at u: a exp(u log(a^* b)) (the same curve as trajectory.cpp's
// weights form). log of the unit c = a^* b with c_w > 0: asin(|c_v|) / |c_v| c_v, with
// asin(sqrt s) / sqrt s by its series for s = |c_v|^2 <= 0.3, in closed form above 0.25, and where
// s straddles both (the closed form's asin(r) / r on a wide r wraps badly) by the series' longer
// levels up to 0.6; a box whose s reaches below 0.25 and above 0.6 has no enclosure (split).
template <int N>
QJet<N> slerp_j(const QJet<N>& a, QJet<N> b, const Jet<N>& uu, bool& ok) noexcept {
  QJet<N> c = mul(conj(a), b);
  if (hi(c.c[0].w) < 0.0) {
    c = negate(c);
  } else if (lo(c.c[0].w) <= 0.0) {
    ok = false;  // sign ambiguous on this box (control points 180 degrees apart)
    return a;
  }
  const Jet<N> cx = comp(c, 1), cy = comp(c, 2), cz = comp(c, 3);
  const Jet<N> s = cx * cx + cy * cy + cz * cz;
  Jet<N> h;
  if (hi(s.c[0]) <= 0.3) {
    h = series(asin_sqrt(), s, ok);
  } else if (lo(s.c[0]) >= 0.25) {
    const Jet<N> r = jsqrt(s, ok);
    h = jasin(r, ok) * jrecip(r, ok);
  } else if (hi(s.c[0]) <= 0.6) {
    h = series(asin_sqrt(), s, ok);  // s straddles [0.25, 0.3]: the series' longer levels
  } else {
    ok = false;
    return a;
  }
  const Jet<N> hu = h * uu;
  // |hu c_v|^2 = hu^2 s (one product instead of three).
  return mul(a, exp_pure(hu * cx, hu * cy, hu * cz, ok));
}

// The bezier segment n's q(u) on jets of order N over [u0, u1] (De Casteljau of slerps).
// Levels 2 and 3 multiply log(a^* b) (whose enclosure is as wide as a's and b's) by u, so a box
// near u = 1 wraps several times wider than one near 0. Boxes in the second half are therefore
// evaluated on the reversed construction in s = 1 - u: slerp(a, b, u) = slerp(b, a, 1 - u) on the
// shortest arc (up to the sign of q, which nothing here depends on: every rate is vec(q^(i) q^(j)*)),
// so q(u) = Q(s) with Q the De Casteljau of the reversed level-1 chords r_i(1 - s) (the same stored
// p_i exp(u v_i), evaluated at u = 1 - s), and d^k q/du^k = (-1)^k d^k Q/ds^k.
template <int N>
QJet<N> bezier_jet(const Trajectory& tr, std::size_t n, double u0, double u1, bool& ok) noexcept {
  const Eigen::Quaterniond* p[3] = {&tr.waypoints()[n], &tr.control_a(n), &tr.control_b(n)};
  if (u0 + u1 <= 1.0) {
    const Jet<N> uu = variable<N>(u0, u1);
    const QJet<N> r0 = chord(*p[0], tr.segment_chord(n, 0), uu, ok);
    const QJet<N> r1 = chord(*p[1], tr.segment_chord(n, 1), uu, ok);
    const QJet<N> r2 = chord(*p[2], tr.segment_chord(n, 2), uu, ok);
    return slerp_j(slerp_j(r0, r1, uu, ok), slerp_j(r1, r2, uu, ok), uu, ok);
  }
  // s over a box containing [1 - u1, 1 - u0] (outward rounded), and u = 1 - s as a jet in s.
  const Jet<N> ss = variable<N>(interval_detail::down(1.0 - u1), interval_detail::up(1.0 - u0));
  Jet<N> us;
  us.c[0] = pt(1.0) + (-ss.c[0]);
  if constexpr (N >= 1) us.c[1] = pt(-1.0);
  const QJet<N> r0 = chord(*p[0], tr.segment_chord(n, 0), us, ok);
  const QJet<N> r1 = chord(*p[1], tr.segment_chord(n, 1), us, ok);
  const QJet<N> r2 = chord(*p[2], tr.segment_chord(n, 2), us, ok);
  QJet<N> q = slerp_j(slerp_j(r2, r1, ss, ok), slerp_j(r1, r0, ss, ok), ss, ok);
  for (int k = 1; k <= N; k += 2) q.c[k] = -1.0 * q.c[k];
  return q;
}

// c2: q(u) = exp(r(u)) base, r = sum_k c_k u^(k+1) [rad] in world axes (c2_spline.hpp): the polynomial by Horner
// on jets of order N over [u0, u1], then the quaternion exp(r/2) by the series above.
template <int N>
QJet<N> c2_jet(const c2::Segment& sg, double u0, double u1, bool& ok) noexcept {
  const Jet<N> uu = variable<N>(u0, u1);
  Jet<N> r[3];
  for (int j = 0; j < 3; ++j) {
    Jet<N> p = constant<N>(sg.c[4][j]);
    for (int k = 3; k >= 0; --k) p = p * uu + constant<N>(sg.c[static_cast<std::size_t>(k)][j]);
    r[j] = 0.5 * (p * uu);
  }
  return mul(exp_pure(r[0], r[1], r[2], ok), constant_q<N>(sg.base));
}

// vec(a b^*) (world frame).
struct IV3 {
  I c[3];
};
IV3 vec_conj(const IQ& a, const IQ& b) noexcept {
  // b_w a_v - a_w b_v - a_v x b_v
  return {{b.w * a.x - a.w * b.x - (a.y * b.z - a.z * b.y), b.w * a.y - a.w * b.y - (a.z * b.x - a.x * b.z),
           b.w * a.z - a.w * b.z - (a.x * b.y - a.y * b.x)}};
}
IVec3 scaled(double k, const IV3& a) noexcept {
  return {{to_interval(k * a.c[0]), to_interval(k * a.c[1]), to_interval(k * a.c[2])}};
}
IV3 sum(const IV3& a, const IV3& b) noexcept { return {{a.c[0] + b.c[0], a.c[1] + b.c[1], a.c[2] + b.c[2]}}; }
IV3 twice(const IV3& a) noexcept { return {{2.0 * a.c[0], 2.0 * a.c[1], 2.0 * a.c[2]}}; }
bool finite(const IVec3& v) noexcept {
  for (const Interval& c : v.c) {
    if (!std::isfinite(c.lo) || !std::isfinite(c.hi)) return false;
  }
  return true;
}

}  // namespace

// c2 jerk on [u0, u1] of segment n (declared in rotrax/plan/c2_jerk_enclosure.hpp): jerk = d alpha/dt = (2/h^3) vec(q''' q^* + q'' q'^*) (world
// frame, ' = d/du), d jerk/du = (2/h^3) vec(q'''' q^* + 2 q''' q'^* + q'' q''^*), and
// vec(q'' q''^*) = 0 (q'' q''^* = |q''|^2 is real): fourth-order jets.
NormEnclosure enclose_c2_jerk(const Trajectory& tr, std::size_t n, double u0, double u1) noexcept {
  NormEnclosure out;
  bool ok = true;
  const QJet<4> q = c2_jet<4>(tr.c2_segment(n), u0, u1, ok);
  const double h = tr.knot_times()[n + 1] - tr.knot_times()[n];
  const double k3 = 2.0 / (h * h * h);
  out.v = scaled(k3, sum(vec_conj(q.c[3], q.c[0]), vec_conj(q.c[2], q.c[1])));
  out.dv = scaled(k3, sum(vec_conj(q.c[4], q.c[0]), twice(vec_conj(q.c[3], q.c[1]))));
  out.ok = ok && finite(out.v) && finite(out.dv);
  return out;
}

// A chart motion q0 Exp(M x(t)) (declared in rotrax/plan/c2_jerk_enclosure.hpp): each axis's
// cubic by Horner on fourth-order jets of its own d = t - t0 over the box (the same t, shifted: d' = 1),
// its drift as drift (d + t0); e = M x and the quaternion q0 exp(e / 2) (right multiplication: the
// world rates are still 2 vec(q' q^*)); then the jerk and its derivative as enclose_c2_jerk's with
// h = 1. The coefficients are exact inputs: j / 6 and a / 2 enter as intervals.
NormEnclosure enclose_chart_jerk(const Eigen::Quaterniond& q0, const Eigen::Matrix3d& M,
                                 const std::array<CubicAxis, 3>& x, double t0, double t1) noexcept {
  NormEnclosure out;
  bool ok = true;
  Jet<4> xs[3];
  for (int i = 0; i < 3; ++i) {
    const CubicAxis& c = x[static_cast<std::size_t>(i)];
    const Jet<4> d = variable<4>(interval_detail::down(t0 - c.t0), interval_detail::up(t1 - c.t0));
    Jet<4> j6 = constant<4>(0.0), v = constant<4>(0.0), p0 = constant<4>(0.0);
    j6.c[0] = from_lohi(interval_detail::down(c.j / 6.0), interval_detail::up(c.j / 6.0));
    v.c[0] = pt(c.v) + pt(c.drift);                 // the drift's own rate
    p0.c[0] = pt(c.p) + pt(c.drift) * pt(c.t0);     // and its value at t0
    Jet<4> poly = j6 * d + constant<4>(0.5 * c.a);  // 0.5 a: exact
    xs[i] = (poly * d + v) * d + p0;
  }
  Jet<4> h[3];
  for (int r = 0; r < 3; ++r) {
    h[r] = (0.5 * M(r, 0)) * xs[0] + (0.5 * M(r, 1)) * xs[1] + (0.5 * M(r, 2)) * xs[2];
  }
  const QJet<4> q = mul(constant_q<4>(q0), exp_pure(h[0], h[1], h[2], ok));
  out.v = scaled(2.0, sum(vec_conj(q.c[3], q.c[0]), vec_conj(q.c[2], q.c[1])));
  out.dv = scaled(2.0, sum(vec_conj(q.c[4], q.c[0]), twice(vec_conj(q.c[3], q.c[1]))));
  out.ok = ok && finite(out.v) && finite(out.dv);
  return out;
}

SegmentEnclosure enclose_segment(const Trajectory& tr, std::size_t n, double u0, double u1) noexcept {
  SegmentEnclosure out;
  bool ok = true;
  const J uu = variable<3>(u0, u1);
  const Eigen::Quaterniond& p0 = tr.waypoints()[n];
  QJ q;
  if (tr.method() == Method::slerp) {
    q = chord(p0, tr.segment_chord(n, 0), uu, ok);
  } else if (tr.method() == Method::c2) {
    q = c2_jet<3>(tr.c2_segment(n), u0, u1, ok);
  } else {
    q = bezier_jet<3>(tr, n, u0, u1, ok);
  }
  const double h = tr.nominal_duration(n);  // the geometry's (warped: not the plan's)
  const double k1 = 2.0 / h, k2 = 2.0 / (h * h);
  out.omega = scaled(k1, vec_conj(q.c[1], q.c[0]));
  const IV3 ddq = vec_conj(q.c[2], q.c[0]);
  out.domega = scaled(k1, ddq);
  out.alpha = scaled(k2, ddq);
  out.dalpha = scaled(k2, sum(vec_conj(q.c[3], q.c[0]), vec_conj(q.c[2], q.c[1])));
  for (const IVec3* v : {&out.omega, &out.domega, &out.alpha, &out.dalpha}) ok = ok && finite(*v);
  out.ok = ok;
  return out;
}

// Bezier geometry on fourth-order jets (warp_detail.hpp): d2 alpha/du2 = (2/h^2) vec(q4 q^* + 2 q3 q1^*)
// (qk = d^k q/du^k; d/du of d alpha/du above, and vec(q2 q2^*) = 0).
GeometryBounds enclose_geometry(const Trajectory& tr, std::size_t n, double u0, double u1) noexcept {
  using interval_detail::norm_upper;
  GeometryBounds out;
  bool ok = tr.method() == Method::bezier;
  if (!ok) {
    out.ok = false;
    return out;
  }
  const QJet<4> q = bezier_jet<4>(tr, n, u0, u1, ok);
  const double h = tr.nominal_duration(n), k1 = 2.0 / h, k2 = 2.0 / (h * h);
  const IVec3 omega = scaled(k1, vec_conj(q.c[1], q.c[0])), alpha = scaled(k2, vec_conj(q.c[2], q.c[0]));
  const IVec3 dalpha = scaled(k2, sum(vec_conj(q.c[3], q.c[0]), vec_conj(q.c[2], q.c[1])));
  const IVec3 ddalpha = scaled(k2, sum(vec_conj(q.c[4], q.c[0]), twice(vec_conj(q.c[3], q.c[1]))));
  for (const IVec3* v : {&omega, &alpha, &dalpha, &ddalpha}) ok = ok && finite(*v);
  out.omega = norm_upper(omega);
  out.alpha = norm_upper(alpha);
  out.dalpha = norm_upper(dalpha);
  out.ddalpha = norm_upper(ddalpha);
  out.ok = ok && std::isfinite(out.omega + out.alpha + out.dalpha + out.ddalpha);
  return out;
}

PeakResult certified_peak(const Trajectory& tr, std::size_t n, Rate rate, const PeakQuery& query) {
  if (tr.warped()) return certified_warped_peak(tr, n, rate, query);
  if (tr.method() == Method::c2 && rate == Rate::jerk) {
    return certify_peak([&](double a, double b) { return enclose_c2_jerk(tr, n, a, b); }, query);
  }
  if (rate == Rate::jerk) {
    PeakResult r;
    r.upper = std::numeric_limits<double>::infinity();
    return r;
  }
  if (tr.method() == Method::slerp) {
    // Closed form: q = q_n exp(u v) has |omega| = 2 |v| / h at every u and alpha = 0 inside;
    // point-to-point: |omega| = v on the cruise (the most), |alpha| = a on the ramps.
    PeakResult r;
    r.converged = true;
    r.u = 0.5;
    if (tr.point_to_point()) {
      const double v = rate == Rate::omega ? tr.p2p_speed(n) : tr.p2p_acceleration(n);
      r.lower = v * (1.0 - 1e-15);
      r.upper = v * (1.0 + 1e-15);
      if (rate == Rate::alpha) r.u = 0.0;
      return r;
    }
    if (rate == Rate::omega) {
      const double h = tr.knot_times()[n + 1] - tr.knot_times()[n];
      const double w = 2.0 * tr.segment_chord(n, 0).norm() / h;
      r.lower = w * (1.0 - 1e-15);
      r.upper = w * (1.0 + 1e-15);
    }
    return r;
  }
  return certify_peak(
      [&](double a, double b) {
        const SegmentEnclosure e = enclose_segment(tr, n, a, b);
        NormEnclosure r;
        r.ok = e.ok;
        r.v = rate == Rate::omega ? e.omega : e.alpha;
        r.dv = rate == Rate::omega ? e.domega : e.dalpha;
        return r;
      },
      query);
}

}  // namespace rotrax
