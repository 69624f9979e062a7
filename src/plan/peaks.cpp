// Interval enclosures of a bezier, slerp or c2 segment's omega, alpha and their u-derivatives: the
// construction of trajectory.cpp (Shoemake's De Casteljau of slerps, chords p_i exp(u v_i) at
// level 1, slerp weights w1 = sin(u theta) / sin(theta), w0 = cos(u theta) - cos(theta) w1 above)
// evaluated on third-order jets whose components are intervals, u ranging over the box.
// omega = (2/h) vec(q' q^*), d omega/du = (2/h) vec(q'' q^*), alpha = (2/h^2) vec(q'' q^*),
// d alpha/du = (2/h^2) vec(q''' q^* + q'' q'^*) (world frame, ' = d/du; vec(q' q'^*) = 0 exactly
// since q' q'^* = |q'|^2 is real). Unit length of q is an identity of the construction.
// Small-angle branches (angles below 1e-4 rad) use the series of trajectory.cpp and add a bound of
// the omitted terms (stated where used), so the enclosure stays valid there too.
#include "rotrax/plan/peaks.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include "rotrax/plan/trajectory.hpp"
#include "warp_detail.hpp"

namespace rotrax {
namespace {

// Inside the jets intervals are kept as midpoint and radius (Rump, "Fast and parallel interval
// arithmetic", BIT 1999): a product is m = m_a m_b, r = |m_a| r_b + r_a |m_b| + r_a r_b, so no
// min/max of four products; every result's radius also absorbs the rounding of m (kU |m|, kU one
// unit roundoff with margin) and of its own sum (the factor 1 + 4 kU), plus the smallest normal.
constexpr double kU = 1.2e-16;
constexpr double kTiny = std::numeric_limits<double>::min();
constexpr double kLibm = 3.0 * 2.3e-16;  // libm results (glibc: < 1 ulp) widened by 3 ulp (relative)

struct I {
  double m = 0.0, r = 0.0;
};
inline double rnd(double r, double m) noexcept { return r * (1.0 + 4.0 * kU) + kU * std::abs(m) + kTiny; }
inline I pt(double x) noexcept { return {x, 0.0}; }
inline I from_lohi(double lo, double hi) noexcept {
  const double m = 0.5 * (lo + hi);
  return {m, rnd(std::max(hi - m, m - lo), m)};
}
inline double lo(I a) noexcept { return interval_detail::down(a.m - a.r); }
inline double hi(I a) noexcept { return interval_detail::up(a.m + a.r); }
inline double mag(I a) noexcept { return interval_detail::up(std::abs(a.m) + a.r); }
inline bool contains_zero(I a) noexcept { return std::abs(a.m) <= a.r; }
inline I operator+(I a, I b) noexcept {
  const double m = a.m + b.m;
  return {m, rnd(a.r + b.r, m)};
}
inline I operator-(I a, I b) noexcept {
  const double m = a.m - b.m;
  return {m, rnd(a.r + b.r, m)};
}
inline I operator-(I a) noexcept { return {-a.m, a.r}; }
inline I operator*(I a, I b) noexcept {
  const double m = a.m * b.m;
  return {m, rnd(std::abs(a.m) * b.r + a.r * std::abs(b.m) + a.r * b.r, m)};
}
inline I operator*(double k, I a) noexcept {
  const double m = k * a.m;
  return {m, rnd(std::abs(k) * a.r, m)};
}
inline I operator+(double k, I a) noexcept { return pt(k) + a; }
inline Interval to_interval(I a) noexcept { return {lo(a), hi(a)}; }

I widen(double l, double h) noexcept {
  return from_lohi(l - std::abs(l) * kLibm - kTiny, h + std::abs(h) * kLibm + kTiny);
}
I isqrt(I a, bool& ok) noexcept {
  if (!(lo(a) > 0.0)) ok = false;
  return widen(std::sqrt(std::max(lo(a), 0.0)), std::sqrt(std::max(hi(a), 0.0)));
}
I irecip(I a, bool& ok) noexcept {
  if (contains_zero(a) || !(lo(a) * hi(a) > 0.0)) {
    ok = false;
    return {0.0, 1.0};
  }
  return from_lohi(interval_detail::down(1.0 / hi(a)), interval_detail::up(1.0 / lo(a)));
}
I iasin(I a, bool& ok) noexcept {
  if (lo(a) < -1.0 || hi(a) > 1.0) {
    ok = false;
    return {0.0, 2.0};
  }
  return widen(std::asin(lo(a)), std::asin(hi(a)));
}
I sq(I a) noexcept {
  const double l = contains_zero(a) ? 0.0 : std::min(lo(a) * lo(a), hi(a) * hi(a));
  const double h = std::max(lo(a) * lo(a), hi(a) * hi(a));
  return from_lohi(interval_detail::down(l), interval_detail::up(h));
}

// Third-order jet: value and d/du, d2/du2, d3/du3.
struct J {
  I v, d, dd, ddd;
};
J operator+(const J& a, const J& b) noexcept { return {a.v + b.v, a.d + b.d, a.dd + b.dd, a.ddd + b.ddd}; }
J operator*(double k, const J& a) noexcept { return {k * a.v, k * a.d, k * a.dd, k * a.ddd}; }
// Leibniz to third order.
J operator*(const J& a, const J& b) noexcept {
  return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * (a.d * b.d) + a.v * b.dd,
          a.ddd * b.v + 3.0 * (a.dd * b.d) + 3.0 * (a.d * b.dd) + a.v * b.ddd};
}
// f(x(u)) from f, f', f'', f''' at x: Faa di Bruno to third order.
J chain(I f, I f1, I f2, I f3, const J& x) noexcept {
  return {f, f1 * x.d, f2 * sq(x.d) + f1 * x.dd, f3 * (sq(x.d) * x.d) + 3.0 * (f2 * (x.d * x.dd)) + f1 * x.ddd};
}
J constant(double k) noexcept { return {pt(k), pt(0), pt(0), pt(0)}; }

J jsqrt(const J& x, bool& ok) noexcept {
  const I s = isqrt(x.v, ok), r = irecip(s, ok);  // 1/sqrt
  const I r2 = r * r;
  const I f1 = 0.5 * r, f2 = -0.25 * (r2 * r), f3 = 0.375 * (r2 * r2 * r);
  return chain(s, f1, f2, f3, x);
}
J jrecip(const J& x, bool& ok) noexcept {
  const I r = irecip(x.v, ok), r2 = r * r;
  return chain(r, -r2, 2.0 * (r2 * r), -6.0 * (r2 * r2), x);
}
// asin(y): f' = (1 - y^2)^(-1/2), f'' = y (1 - y^2)^(-3/2), f''' = (1 + 2 y^2) (1 - y^2)^(-5/2).
J jasin(const J& y, bool& ok) noexcept {
  const I one_m = 1.0 + (-sq(y.v));
  const I s = isqrt(one_m, ok), r = irecip(s, ok), r2 = r * r;
  const I f1 = r, f3r = r2 * r2 * r;
  return chain(iasin(y.v, ok), f1, y.v * (r2 * r), (1.0 + 2.0 * sq(y.v)) * f3r, y);
}
// Adds [-b, b] per component, b from the magnitudes of jet e (bounds of omitted series terms).
J pad(const J& a, const J& bound) noexcept {
  auto p = [](I x, I m) { return I{x.m, rnd(x.r + mag(m), x.m)}; };
  return {p(a.v, bound.v), p(a.d, bound.d), p(a.dd, bound.dd), p(a.ddd, bound.ddd)};
}

struct IQ {
  I w, x, y, z;
};
IQ operator*(const IQ& a, const IQ& b) noexcept {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
IQ operator+(const IQ& a, const IQ& b) noexcept { return {a.w + b.w, a.x + b.x, a.y + b.y, a.z + b.z}; }
IQ operator*(double k, const IQ& a) noexcept { return {k * a.w, k * a.x, k * a.y, k * a.z}; }

// A quaternion function of u with three derivatives.
struct QJ {
  IQ v, d, dd, ddd;
};
QJ negate(const QJ& a) noexcept { return {-1.0 * a.v, -1.0 * a.d, -1.0 * a.dd, -1.0 * a.ddd}; }
IQ iq(const Eigen::Quaterniond& q) noexcept { return {pt(q.w()), pt(q.x()), pt(q.y()), pt(q.z())}; }
IQ conj(const IQ& a) noexcept { return {a.w, -a.x, -a.y, -a.z}; }
QJ conj(const QJ& a) noexcept { return {conj(a.v), conj(a.d), conj(a.dd), conj(a.ddd)}; }
// Leibniz to third order for the quaternion product.
QJ mul(const QJ& a, const QJ& b) noexcept {
  return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * (a.d * b.d) + a.v * b.dd,
          a.ddd * b.v + 3.0 * (a.dd * b.d) + 3.0 * (a.d * b.dd) + a.v * b.ddd};
}
// The scalar jets of the components.
J comp(const QJ& q, int i) noexcept {
  auto c = [i](const IQ& x) { return i == 0 ? x.w : i == 1 ? x.x : i == 2 ? x.y : x.z; };
  return {c(q.v), c(q.d), c(q.dd), c(q.ddd)};
}
QJ from_comps(const J& w, const J& x, const J& y, const J& z) noexcept {
  return {{w.v, x.v, y.v, z.v}, {w.d, x.d, y.d, z.d}, {w.dd, x.dd, y.dd, z.dd}, {w.ddd, x.ddd, y.ddd, z.ddd}};
}

// A power series f(s) = sum_k c_k s^k, |s| <= s_max, on a jet s (Horner), plus a bound of the
// omitted tail and of its s-derivatives: T_j = sum_{k >= K} |c_k| k^j s_max^(k-j) (the terms up to
// k = 600, doubled; the coefficients used here fall at least geometrically, so the doubling covers
// the rest), computed once per level s_max (the tail grows with |s|), chained through the
// magnitudes of the jet s like Faa di Bruno.
struct Level {
  std::size_t terms = 0;
  double s_max = 0.0;
  double tail[4] = {0, 0, 0, 0};
};
struct Series {
  std::vector<double> c;      // coefficients of the largest level
  std::vector<Level> levels;  // increasing s_max: the first with |s| <= s_max is used
};
// Per level: the fewest terms whose tail bounds T_0..T_3 are all below 1e-19.
Series make_series(std::vector<double> s_maxes, double (*next)(double c_prev, int k)) {
  constexpr int kAll = 600;
  Series s;
  double c = 1.0;
  for (int k = 0; k < kAll; ++k) {
    if (k > 0) c = next(c, k);
    s.c.push_back(c);
  }
  for (double sm : s_maxes) {
    for (std::size_t K = 2; K < 200; ++K) {
      Level l;
      l.terms = K;
      l.s_max = sm;
      for (std::size_t k = K; k < s.c.size(); ++k) {
        const double kk = static_cast<double>(k), a = std::abs(s.c[k]), p = std::pow(sm, kk - 3.0);
        l.tail[0] += a * p * sm * sm * sm;
        l.tail[1] += a * kk * p * sm * sm;
        l.tail[2] += a * kk * (kk - 1) * p * sm;
        l.tail[3] += a * kk * (kk - 1) * (kk - 2) * p;
      }
      for (double& x : l.tail) x = 2.0 * x + 1e-300;
      if (l.tail[0] < 1e-19 && l.tail[1] < 1e-19 && l.tail[2] < 1e-19 && l.tail[3] < 1e-19) {
        s.levels.push_back(l);
        break;
      }
    }
  }
  return s;
}
J series(const Series& f, const J& s, bool& ok) noexcept {
  const double m = mag(s.v);
  const Level* l = nullptr;
  for (const Level& x : f.levels) {
    if (m <= x.s_max) {
      l = &x;
      break;
    }
  }
  if (l == nullptr) {
    ok = false;
    return s;
  }
  const std::size_t K = l->terms;
  J r = constant(f.c[K - 1]);
  for (std::size_t k = K - 1; k-- > 0;) r = r * s + constant(f.c[k]);
  const double* t = l->tail;
  const double d1 = mag(s.d), d2 = mag(s.dd), d3 = mag(s.ddd);
  const J bound{pt(t[0]), pt(t[1] * d1), pt(t[2] * d1 * d1 + t[1] * d2),
                pt(t[3] * d1 * d1 * d1 + 3.0 * t[2] * d1 * d2 + t[1] * d3)};
  return pad(r, bound);
}
// cos(sqrt z) and sin(sqrt z) / sqrt z (entire in z), for z <= 2.4674 = (pi/2)^2.
const Series& cos_sqrt() {
  static const Series s =
      make_series({1e-3, 1e-2, 0.1, 0.5, 2.4674}, [](double c, int k) { return -c / ((2.0 * k - 1) * (2.0 * k)); });
  return s;
}
const Series& sinc_sqrt() {
  static const Series s =
      make_series({1e-3, 1e-2, 0.1, 0.5, 2.4674}, [](double c, int k) { return -c / ((2.0 * k) * (2.0 * k + 1)); });
  return s;
}
// asin(sqrt s) / sqrt s = sum c_k s^k, c_k = c_{k-1} (2k - 1)^2 / (2k (2k + 1)), for s <= 0.3.
const Series& asin_sqrt() {
  static const Series s = make_series({1e-3, 1e-2, 0.05, 0.3}, [](double c, int k) {
    return c * (2.0 * k - 1) * (2.0 * k - 1) / ((2.0 * k) * (2.0 * k + 1));
  });
  return s;
}

// exp of a pure quaternion jet (vector jets x, y, z): (cos |v|, sin|v|/|v| v), by the series in
// z = |v|^2, so there is no branch and no cancellation at small angles. Needs |v| <= pi/2.
QJ exp_pure(const J& x, const J& y, const J& z, bool& ok) noexcept {
  const J n2 = x * x + y * y + z * z;
  const J c = series(cos_sqrt(), n2, ok), k = series(sinc_sqrt(), n2, ok);
  return from_comps(c, k * x, k * y, k * z);
}

// Level 1: r(u) = p exp(u v) with v constant [rad/2].
QJ chord(const Eigen::Quaterniond& p, const Eigen::Vector3d& v, const J& uu, bool& ok) noexcept {
  const QJ e = exp_pure(v.x() * uu, v.y() * uu, v.z() * uu, ok);
  const QJ pq{iq(p), {pt(0), pt(0), pt(0), pt(0)}, {pt(0), pt(0), pt(0), pt(0)},
              {pt(0), pt(0), pt(0), pt(0)}};
  return mul(pq, e);
}

// Shortest-path slerp of two jets at u: a exp(u log(a^* b)) (the same curve as trajectory.cpp's
// weights form). log of the unit c = a^* b with c_w > 0: asin(|c_v|) / |c_v| c_v, with
// asin(sqrt s) / sqrt s by its series for s = |c_v|^2 <= 0.3 and in closed form above 0.25.
QJ slerp_j(const QJ& a, QJ b, const J& uu, bool& ok) noexcept {
  QJ c = mul(conj(a), b);
  if (hi(c.v.w) < 0.0) {
    c = negate(c);
  } else if (lo(c.v.w) <= 0.0) {
    ok = false;  // sign ambiguous on this box (control points 180 degrees apart)
    return a;
  }
  const J cx = comp(c, 1), cy = comp(c, 2), cz = comp(c, 3);
  const J s = cx * cx + cy * cy + cz * cz;
  J h;
  if (hi(s.v) <= 0.3) {
    h = series(asin_sqrt(), s, ok);
  } else if (lo(s.v) >= 0.25) {
    const J r = jsqrt(s, ok);
    h = jasin(r, ok) * jrecip(r, ok);
  } else {
    ok = false;
    return a;
  }
  const J hu = h * uu;
  return mul(a, exp_pure(hu * cx, hu * cy, hu * cz, ok));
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
IVec3 scaled(double k, const IV3& a) noexcept { return {{to_interval(k * a.c[0]), to_interval(k * a.c[1]), to_interval(k * a.c[2])}}; }
IV3 sum(const IV3& a, const IV3& b) noexcept { return {{a.c[0] + b.c[0], a.c[1] + b.c[1], a.c[2] + b.c[2]}}; }

}  // namespace

SegmentEnclosure enclose_segment(const Trajectory& tr, std::size_t n, double u0, double u1) noexcept {
  SegmentEnclosure out;
  bool ok = true;
  const I u = from_lohi(u0, u1);
  const J uu{u, pt(1.0), pt(0.0), pt(0.0)};
  const Eigen::Quaterniond& p0 = tr.waypoints()[n];
  QJ q;
  if (tr.method() == Method::slerp) {
    q = chord(p0, tr.segment_chord(n, 0), uu, ok);
  } else if (tr.method() == Method::c2) {
    // q(u) = base exp(r(u)), r = sum_k c_k u^(k+1) [rad] (c2_spline.hpp): the polynomial by Horner
    // on jets, then the quaternion exp(r/2) by the series above.
    const c2::Segment& sg = tr.c2_segment(n);
    J r[3];
    for (int j = 0; j < 3; ++j) {
      J p = constant(sg.c[4][j]);
      for (int k = 3; k >= 0; --k) p = p * uu + constant(sg.c[static_cast<std::size_t>(k)][j]);
      r[j] = 0.5 * (p * uu);
    }
    const QJ base{iq(sg.base), {pt(0), pt(0), pt(0), pt(0)}, {pt(0), pt(0), pt(0), pt(0)}, {pt(0), pt(0), pt(0), pt(0)}};
    q = mul(base, exp_pure(r[0], r[1], r[2], ok));
  } else {
    const QJ r0 = chord(p0, tr.segment_chord(n, 0), uu, ok);
    const QJ r1 = chord(tr.control_a(n), tr.segment_chord(n, 1), uu, ok);
    const QJ r2 = chord(tr.control_b(n), tr.segment_chord(n, 2), uu, ok);
    const QJ s0 = slerp_j(r0, r1, uu, ok);
    const QJ s1 = slerp_j(r1, r2, uu, ok);
    q = slerp_j(s0, s1, uu, ok);
  }
  const double h = tr.nominal_duration(n);  // the geometry's (warped: not the plan's)
  const double k1 = 2.0 / h, k2 = 2.0 / (h * h);
  out.omega = scaled(k1, vec_conj(q.d, q.v));
  const IV3 ddq = vec_conj(q.dd, q.v);
  out.domega = scaled(k1, ddq);
  out.alpha = scaled(k2, ddq);
  out.dalpha = scaled(k2, sum(vec_conj(q.ddd, q.v), vec_conj(q.dd, q.d)));
  for (const IVec3* v : {&out.omega, &out.domega, &out.alpha, &out.dalpha}) {
    for (const Interval& c : v->c) ok = ok && std::isfinite(c.lo) && std::isfinite(c.hi);
  }
  out.ok = ok;
  return out;
}

namespace {

// c2 (see peaks.hpp): the largest sample of |v| at u = k/256, then golden-section search for the
// maximum within one sample spacing of it. Not a certificate: a narrower peak between samples
// than the spacing could be missed.
PeakResult c2_sampled_peak(const Trajectory& tr, std::size_t n, Rate rate) {
  const auto norm_at = [&](double u) {
    const State s = tr.segment_state(n, u);
    return rate == Rate::omega ? s.omega.norm() : rate == Rate::alpha ? s.alpha.norm() : s.jerk.norm();
  };
  constexpr int kSamples = 256;
  PeakResult r;
  for (int k = 0; k <= kSamples; ++k) {
    const double u = static_cast<double>(k) / kSamples, v = norm_at(u);
    if (v > r.lower) {
      r.lower = v;
      r.u = u;
    }
  }
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = std::max(0.0, r.u - 1.0 / kSamples), b = std::min(1.0, r.u + 1.0 / kSamples);
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = norm_at(x1), f2 = norm_at(x2);
  for (int i = 0; i < 60; ++i) {
    if (f1 > f2) {
      b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = norm_at(x1);
    } else {
      a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = norm_at(x2);
    }
  }
  if (std::max(f1, f2) > r.lower) {
    r.lower = std::max(f1, f2);
    r.u = f1 > f2 ? x1 : x2;
  }
  r.upper = r.lower;
  r.converged = false;
  return r;
}

}  // namespace

PeakResult certified_peak(const Trajectory& tr, std::size_t n, Rate rate, const PeakQuery& query) {
  // c2: omega and alpha are certified by the enclosure above; only jerk is still sampled.
  if (tr.warped()) return certified_warped_peak(tr, n, rate, query);
  if (tr.method() == Method::c2 && rate == Rate::jerk) return c2_sampled_peak(tr, n, rate);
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
