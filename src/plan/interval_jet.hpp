// Interval jets for the certified peaks (peaks.cpp): midpoint-radius intervals, Taylor jets of
// order N (value and N derivatives in one variable u) whose components are intervals, the same
// for quaternions, and power series evaluated on jets with a bound of the omitted tail.
// Private to src/plan. Invariant of a jet x: x.c[k] encloses d^k x / du^k over the box of u it
// was evaluated on (every operation below keeps that: it is the exact rule on the midpoints, with
// the radii grown by the interval rules and by every rounding).
//
// Intervals are midpoint and radius (Rump, "Fast and parallel interval arithmetic", BIT 1999): a
// product is m = m_a m_b, r = |m_a| r_b + r_a |m_b| + r_a r_b, so no min/max of four products;
// every result's radius also absorbs the rounding of m (kU |m|, kU one unit roundoff with margin)
// and of its own sum (the factor 1 + 4 kU), plus the smallest normal.
// Jet rules: Leibniz (ab)^(k) = sum_i C(k, i) a^(i) b^(k-i), each sum fused (the midpoints' sum and
// one bound for its radii and its rounding, below); composition f(x(u)) by Faa di Bruno (written
// out to fourth order where used; power series through their derivatives on the value's range). Order 3 certifies omega and alpha, order 4 the c2 jerk
// (whose u-derivative is the fourth derivative of q).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "rotrax/plan/peaks.hpp"

namespace rotrax::ia {

constexpr double kU = 1.2e-16;
constexpr double kTiny = std::numeric_limits<double>::min();
constexpr double kLibm = 3.0 * 2.3e-16;  // libm results (glibc: < 1 ulp) widened by 3 ulp (relative)

struct I {
  double m = 0.0, r = 0.0;
};
[[gnu::always_inline]] inline double rnd(double r, double m) noexcept {
  return r * (1.0 + 4.0 * kU) + kU * std::abs(m) + kTiny;
}
[[gnu::always_inline]] inline I pt(double x) noexcept { return {x, 0.0}; }
[[gnu::always_inline]] inline I from_lohi(double lo, double hi) noexcept {
  const double m = 0.5 * (lo + hi);
  return {m, rnd(std::max(hi - m, m - lo), m)};
}
[[gnu::always_inline]] inline double lo(I a) noexcept { return interval_detail::down(a.m - a.r); }
[[gnu::always_inline]] inline double hi(I a) noexcept { return interval_detail::up(a.m + a.r); }
[[gnu::always_inline]] inline double mag(I a) noexcept { return interval_detail::up(std::abs(a.m) + a.r); }
[[gnu::always_inline]] inline bool contains_zero(I a) noexcept { return std::abs(a.m) <= a.r; }
[[gnu::always_inline]] inline I operator+(I a, I b) noexcept {
  const double m = a.m + b.m;
  return {m, rnd(a.r + b.r, m)};
}
[[gnu::always_inline]] inline I operator-(I a, I b) noexcept {
  const double m = a.m - b.m;
  return {m, rnd(a.r + b.r, m)};
}
[[gnu::always_inline]] inline I operator-(I a) noexcept { return {-a.m, a.r}; }
[[gnu::always_inline]] inline I operator*(I a, I b) noexcept {
  const double m = a.m * b.m;
  return {m, rnd(std::abs(a.m) * b.r + a.r * std::abs(b.m) + a.r * b.r, m)};
}
[[gnu::always_inline]] inline I operator*(double k, I a) noexcept {
  const double m = k * a.m;
  return {m, rnd(std::abs(k) * a.r, m)};
}
[[gnu::always_inline]] inline I operator+(double k, I a) noexcept { return pt(k) + a; }
[[gnu::always_inline]] inline Interval to_interval(I a) noexcept { return {lo(a), hi(a)}; }

[[gnu::always_inline]] inline I widen(double l, double h) noexcept {
  return from_lohi(l - std::abs(l) * kLibm - kTiny, h + std::abs(h) * kLibm + kTiny);
}
inline I isqrt(I a, bool& ok) noexcept {
  if (!(lo(a) > 0.0)) ok = false;
  return widen(std::sqrt(std::max(lo(a), 0.0)), std::sqrt(std::max(hi(a), 0.0)));
}
inline I irecip(I a, bool& ok) noexcept {
  if (contains_zero(a) || !(lo(a) * hi(a) > 0.0)) {
    ok = false;
    return {0.0, 1.0};
  }
  return from_lohi(interval_detail::down(1.0 / hi(a)), interval_detail::up(1.0 / lo(a)));
}
inline I iasin(I a, bool& ok) noexcept {
  if (lo(a) < -1.0 || hi(a) > 1.0) {
    ok = false;
    return {0.0, 2.0};
  }
  return widen(std::asin(lo(a)), std::asin(hi(a)));
}
[[gnu::always_inline]] inline I sq(I a) noexcept {
  const double l = contains_zero(a) ? 0.0 : std::min(lo(a) * lo(a), hi(a) * hi(a));
  const double h = std::max(lo(a) * lo(a), hi(a) * hi(a));
  return from_lohi(interval_detail::down(l), interval_detail::up(h));
}

// Scalar jet of order N: c[k] = d^k / du^k.
template <int N>
struct Jet {
  I c[N + 1];
};
template <int N>
[[gnu::always_inline]] inline Jet<N> operator+(const Jet<N>& a, const Jet<N>& b) noexcept {
  Jet<N> r;
  for (int k = 0; k <= N; ++k) r.c[k] = a.c[k] + b.c[k];
  return r;
}
template <int N>
[[gnu::always_inline]] inline Jet<N> operator*(double s, const Jet<N>& a) noexcept {
  Jet<N> r;
  for (int k = 0; k <= N; ++k) r.c[k] = s * a.c[k];
  return r;
}
// The product of two scalar jets (Leibniz), fused like the quaternion one above: per derivative k
// the midpoint is the floating-point sum of the k + 1 products C(k, i) a_i.m b_(k-i).m, the radius
// the intervals' sum C (|a_i.m| b.r + a_i.r (|b.m| + b.r)) scaled up by 1 + 64 kU, plus 16 kU
// times the sum of |products| for the midpoint's rounding (at most 5 terms, each rounded twice).
template <int N>
[[gnu::always_inline]] inline Jet<N> operator*(const Jet<N>& a, const Jet<N>& b) noexcept {
  static_assert(N >= 0 && N <= 4);
  constexpr double kBinom[5][5] = {{1}, {1, 1}, {1, 2, 1}, {1, 3, 3, 1}, {1, 4, 6, 4, 1}};
  double am[N + 1], aa[N + 1], ar[N + 1], bm[N + 1], ba[N + 1], br[N + 1], bar[N + 1];
  for (int k = 0; k <= N; ++k) {
    am[k] = a.c[k].m, aa[k] = std::abs(am[k]), ar[k] = a.c[k].r;
    bm[k] = b.c[k].m, ba[k] = std::abs(bm[k]), br[k] = b.c[k].r, bar[k] = ba[k] + br[k];
  }
  Jet<N> r;
  for (int k = 0; k <= N; ++k) {
    double m = 0.0, s = 0.0, rad = 0.0;
    for (int i = 0; i <= k; ++i) {
      const double c = kBinom[k][i];
      m += c * (am[i] * bm[k - i]);
      s += c * (aa[i] * ba[k - i]);
      rad += c * (aa[i] * br[k - i] + ar[i] * bar[k - i]);
    }
    r.c[k] = {m, rad * (1.0 + 64.0 * kU) + 16.0 * kU * s + kTiny};
  }
  return r;
}
template <int N>
[[gnu::always_inline]] inline Jet<N> constant(double k) noexcept {
  Jet<N> r;
  r.c[0] = pt(k);
  return r;
}
// The variable u itself over [u0, u1].
template <int N>
[[gnu::always_inline]] inline Jet<N> variable(double u0, double u1) noexcept {
  Jet<N> r;
  r.c[0] = from_lohi(u0, u1);
  if constexpr (N >= 1) r.c[1] = pt(1.0);
  return r;
}
// Adds [-b, b] per component, b the magnitudes of jet bound (bounds of omitted series terms).
template <int N>
[[gnu::always_inline]] inline Jet<N> pad(const Jet<N>& a, const Jet<N>& bound) noexcept {
  Jet<N> r;
  for (int k = 0; k <= N; ++k) r.c[k] = I{a.c[k].m, rnd(a.c[k].r + mag(bound.c[k]), a.c[k].m)};
  return r;
}

struct IQ {
  I w, x, y, z;
};
[[gnu::always_inline]] inline IQ operator*(const IQ& a, const IQ& b) noexcept {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
[[gnu::always_inline]] inline IQ operator+(const IQ& a, const IQ& b) noexcept {
  return {a.w + b.w, a.x + b.x, a.y + b.y, a.z + b.z};
}
[[gnu::always_inline]] inline IQ operator*(double k, const IQ& a) noexcept {
  return {k * a.w, k * a.x, k * a.y, k * a.z};
}
[[gnu::always_inline]] inline IQ iq(const Eigen::Quaterniond& q) noexcept {
  return {pt(q.w()), pt(q.x()), pt(q.y()), pt(q.z())};
}
[[gnu::always_inline]] inline IQ conj(const IQ& a) noexcept { return {a.w, -a.x, -a.y, -a.z}; }

// A quaternion function of u with N derivatives.
template <int N>
struct QJet {
  IQ c[N + 1];
};
template <int N>
[[gnu::always_inline]] inline QJet<N> negate(const QJet<N>& a) noexcept {
  QJet<N> r;
  for (int k = 0; k <= N; ++k) r.c[k] = -1.0 * a.c[k];
  return r;
}
template <int N>
[[gnu::always_inline]] inline QJet<N> conj(const QJet<N>& a) noexcept {
  QJet<N> r;
  for (int k = 0; k <= N; ++k) r.c[k] = conj(a.c[k]);
  return r;
}
// A constant quaternion (derivatives zero).
template <int N>
[[gnu::always_inline]] inline QJet<N> constant_q(const Eigen::Quaterniond& q) noexcept {
  QJet<N> r{};
  r.c[0] = iq(q);
  return r;
}
// The product of two quaternion jets (Leibniz), fused: per derivative k and component, the
// midpoint is the floating-point sum of the n = 4 (k + 1) signed products C(k, i) a_i.m b_(k-i).m of
// the quaternion rule, and the radius covers (1) the intervals: sum C |a.m| b.r + a.r (|b.m| + b.r)
// over the same products (|xy - x.m y.m| <= |x.m| y.r + x.r |y.m| + x.r y.r), computed upward by a
// factor 1 + 128 kU (at most 60 nonnegative terms, each rounded: gamma_60 < 61 u), and (2) the
// midpoint's rounding: |fl(sum) - sum| <= gamma_(n+1) sum |terms| (Higham, Accuracy and Stability of
// Numerical Algorithms, 2002, eq. 3.5, with each term's two roundings), n + 1 <= 21, bounded by
// 24 kU times the floating-point sum of |terms| (itself within gamma_21 of the exact one). Tighter
// than operation by operation (one rounding term per sum) and about half the work.
namespace fused {
// The quaternion product of midpoints, its all-plus counterpart of magnitudes, and of radii.
struct Acc {
  double m[4] = {0, 0, 0, 0}, a[4] = {0, 0, 0, 0}, r[4] = {0, 0, 0, 0};
};
[[gnu::always_inline]] inline void qmul_m(const double* x, const double* y, double k, double* o) noexcept {
  o[0] += k * (x[0] * y[0] - x[1] * y[1] - x[2] * y[2] - x[3] * y[3]);
  o[1] += k * (x[0] * y[1] + x[1] * y[0] + x[2] * y[3] - x[3] * y[2]);
  o[2] += k * (x[0] * y[2] - x[1] * y[3] + x[2] * y[0] + x[3] * y[1]);
  o[3] += k * (x[0] * y[3] + x[1] * y[2] - x[2] * y[1] + x[3] * y[0]);
}
[[gnu::always_inline]] inline void qmul_a(const double* x, const double* y, double k, double* o) noexcept {
  o[0] += k * (x[0] * y[0] + x[1] * y[1] + x[2] * y[2] + x[3] * y[3]);
  o[1] += k * (x[0] * y[1] + x[1] * y[0] + x[2] * y[3] + x[3] * y[2]);
  o[2] += k * (x[0] * y[2] + x[1] * y[3] + x[2] * y[0] + x[3] * y[1]);
  o[3] += k * (x[0] * y[3] + x[1] * y[2] + x[2] * y[1] + x[3] * y[0]);
}
struct Split {
  double m[4], a[4], r[4], ar[4];  // midpoints, |midpoints|, radii, |midpoints| + radii
};
[[gnu::always_inline]] inline Split split(const IQ& q) noexcept {
  Split s;
  const I c[4] = {q.w, q.x, q.y, q.z};
  for (int i = 0; i < 4; ++i) {
    s.m[i] = c[i].m;
    s.a[i] = std::abs(c[i].m);
    s.r[i] = c[i].r;
    s.ar[i] = s.a[i] + c[i].r;  // rounded: the radius sum below is scaled up for all roundings
  }
  return s;
}
[[gnu::always_inline]] inline void term(const Split& x, const Split& y, double k, Acc& o) noexcept {
  qmul_m(x.m, y.m, k, o.m);
  qmul_a(x.a, y.a, k, o.a);
  qmul_a(x.a, y.r, k, o.r);
  qmul_a(x.r, y.ar, k, o.r);
}
[[gnu::always_inline]] inline IQ finish(const Acc& o) noexcept {
  I c[4];
  for (int i = 0; i < 4; ++i) c[i] = {o.m[i], o.r[i] * (1.0 + 128.0 * kU) + 24.0 * kU * o.a[i] + kTiny};
  return {c[0], c[1], c[2], c[3]};
}
}  // namespace fused

template <int N>
[[gnu::always_inline]] inline QJet<N> mul(const QJet<N>& a, const QJet<N>& b) noexcept {
  static_assert(N >= 0 && N <= 4);
  constexpr double kBinom[5][5] = {{1}, {1, 1}, {1, 2, 1}, {1, 3, 3, 1}, {1, 4, 6, 4, 1}};
  fused::Split sa[N + 1], sb[N + 1];
  for (int k = 0; k <= N; ++k) {
    sa[k] = fused::split(a.c[k]);
    sb[k] = fused::split(b.c[k]);
  }
  QJet<N> r;
  for (int k = 0; k <= N; ++k) {
    fused::Acc o;
    for (int i = 0; i <= k; ++i) fused::term(sa[i], sb[k - i], kBinom[k][i], o);
    r.c[k] = fused::finish(o);
  }
  return r;
}
// The scalar jet of component i (0 = w).
template <int N>
[[gnu::always_inline]] inline Jet<N> comp(const QJet<N>& q, int i) noexcept {
  Jet<N> r;
  for (int k = 0; k <= N; ++k) r.c[k] = i == 0 ? q.c[k].w : i == 1 ? q.c[k].x : i == 2 ? q.c[k].y : q.c[k].z;
  return r;
}
template <int N>
[[gnu::always_inline]] inline QJet<N> from_comps(const Jet<N>& w, const Jet<N>& x, const Jet<N>& y,
                                                 const Jet<N>& z) noexcept {
  QJet<N> r;
  for (int k = 0; k <= N; ++k) r.c[k] = {w.c[k], x.c[k], y.c[k], z.c[k]};
  return r;
}

// A power series f(s) = sum_k c_k s^k, |s| <= s_max, on a jet s, plus a bound of the omitted tail
// and of its s-derivatives: T_j = sum_{k >= K} |c_k| k (k-1) .. (k-j+1) s_max^(k-j) (the terms up
// to k = 600, doubled; the terms used here fall at least geometrically from there, so the doubling
// covers the rest), computed once per level s_max (the tail grows with |s|). K is the fewest terms
// whose T_0..T_3 are all below 1e-19; T_4 (for order-4 jets) is the bound at that K, whatever its size.
// The jet is f o s by Faa di Bruno from the derivatives f^(j) over the range of s (its value's
// interval): each the kept terms' derivative polynomial sum_{k >= j} c_k k! / (k-j)! s^(k-j) by
// Horner on that interval, padded by T_j (about a third of the work of Horner on jets). The c_k
// come from a recurrence in floating point (make_series): each is stored as an interval with a
// radius of (6 k + 8) unit roundoffs of it (a few roundings per step), times the exact k! / (k-j)!.
struct SeriesLevel {
  std::size_t terms = 0;
  double s_max = 0.0;
  double tail[5] = {0, 0, 0, 0, 0};
};
struct Series {
  std::vector<double> c;            // coefficients of the largest level
  std::vector<I> d[5];              // d[j][k] = c_(k+j) (k+j)! / k! (the j-th derivative's), intervals
  std::vector<SeriesLevel> levels;  // increasing s_max: the first with |s| <= s_max is used
};
Series make_series(const std::vector<double>& s_maxes, double (*next)(double c_prev, int k));

// f o s from enclosures f[j] of f^(j) over the range of s, and the jet s (Faa di Bruno to order N <= 4).
template <int N>
[[gnu::always_inline]] inline Jet<N> compose(const I* f, const Jet<N>& s) noexcept {
  static_assert(N >= 1 && N <= 4);
  Jet<N> r;
  const I d = s.c[1];
  r.c[0] = f[0];
  r.c[1] = f[1] * d;
  if constexpr (N >= 2) {
    const I dd = s.c[2], d2 = sq(d);
    r.c[2] = f[2] * d2 + f[1] * dd;
    if constexpr (N >= 3) r.c[3] = f[3] * (d2 * d) + 3.0 * (f[2] * (d * dd)) + f[1] * s.c[3];
    if constexpr (N >= 4) {
      // (g o s)'''' = g'''' s'^4 + 6 g''' s'^2 s'' + g'' (3 s''^2 + 4 s' s''') + g' s''''.
      r.c[4] = f[1] * s.c[4] + f[2] * (4.0 * (d * s.c[3]) + 3.0 * sq(dd)) + 6.0 * (f[3] * (d2 * dd)) + f[4] * sq(d2);
    }
  }
  return r;
}

template <int N>
Jet<N> series(const Series& f, const Jet<N>& s, bool& ok) noexcept {
  static_assert(N >= 3 && N <= 4);
  const double m = mag(s.c[0]);
  const SeriesLevel* l = nullptr;
  for (const SeriesLevel& x : f.levels) {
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
  const I z = s.c[0];
  // The N + 1 Horner chains side by side (independent: their latencies overlap); chain j runs over
  // d[j][K - 1 - j] .. d[j][0], all starting at t = K - 1 (none when K <= j).
  I fd[N + 1];
  for (int j = 0; j <= N; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    fd[j] = K > jj ? f.d[j][K - 1 - jj] : I{};
  }
  std::size_t t = K - 1;
  for (; t-- > static_cast<std::size_t>(N);) {
    for (int j = 0; j <= N; ++j) fd[j] = fd[j] * z + f.d[j][t - static_cast<std::size_t>(j)];
  }
  for (++t; t-- > 0;) {
    for (int j = 0; j <= N; ++j) {
      if (t >= static_cast<std::size_t>(j)) fd[j] = fd[j] * z + f.d[j][t - static_cast<std::size_t>(j)];
    }
  }
  for (int j = 0; j <= N; ++j) fd[j] = I{fd[j].m, rnd(fd[j].r + l->tail[j], fd[j].m)};
  return compose<N>(fd, s);
}

// cos(sqrt z) and sin(sqrt z) / sqrt z (entire in z), for z <= 25 (levels up to (pi/2)^2 for the
// bezier chords and slerps, and to 25 for c2, whose |r(u)| may pass pi inside a segment).
const Series& cos_sqrt();
const Series& sinc_sqrt();
// asin(sqrt s) / sqrt s = sum c_k s^k, c_k = c_{k-1} (2k - 1)^2 / (2k (2k + 1)), for s <= 0.6
// (the levels above 0.3 need about 60 and 95 terms: only where s straddles 0.3).
const Series& asin_sqrt();

// exp of a pure quaternion jet (vector jets x, y, z): (cos |v|, sin|v|/|v| v), by the series in
// z = |v|^2, so there is no branch and no cancellation at small angles. Needs |v|^2 <= 25.
// n2: an enclosure of x^2 + y^2 + z^2 (the caller may have a tighter or cheaper one).
template <int N>
QJet<N> exp_pure(const Jet<N>& x, const Jet<N>& y, const Jet<N>& z, const Jet<N>& n2, bool& ok) noexcept {
  const Jet<N> c = series(cos_sqrt(), n2, ok), k = series(sinc_sqrt(), n2, ok);
  return from_comps(c, k * x, k * y, k * z);
}
template <int N>
QJet<N> exp_pure(const Jet<N>& x, const Jet<N>& y, const Jet<N>& z, bool& ok) noexcept {
  return exp_pure(x, y, z, x * x + y * y + z * z, ok);
}

}  // namespace rotrax::ia
