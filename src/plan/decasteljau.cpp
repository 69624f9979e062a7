// De Casteljau of one quaternion Bezier segment (see rotrax/plan/decasteljau.hpp).
#include "rotrax/plan/decasteljau.hpp"

#include <cmath>
#include <type_traits>

#include "jet.hpp"
#include "rotrax/math/pair.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/math/trig_kernels.hpp"

namespace rotrax::bezier {
namespace {

using plan_detail::Jet;
using plan_detail::Quat;
using plan_detail::QuatJet;

Quat to_quat(const Eigen::Quaterniond& q) noexcept { return {q.w(), q.x(), q.y(), q.z()}; }
Eigen::Quaterniond to_eigen(const Quat& q) noexcept { return Eigen::Quaterniond(q.w, q.x, q.y, q.z); }
Quat difference(const Quat& a, const Quat& b) noexcept { return {a.w - b.w, a.x - b.x, a.y - b.y, a.z - b.z}; }

// Level 1: p exp(u v) with angle = |v| [rad/2] <= pi/2, so u angle is in the kernel's range;
// exp(u v) = (cos(u angle), u sinc(u angle) v) needs no division and no case at angle = 0.
[[gnu::always_inline]] inline Quat chord(const Quat& p, const Eigen::Vector3d& v, double angle, double u) noexcept {
  const simd::Pair sc = kernel::sinc_cos(u * angle);
  const double k = u * sc[0];
  return p * Quat{sc[1], k * v.x(), k * v.y(), k * v.z()};
}

// Levels 2 and 3: S(a, b, u) = w0 a + w1 b' by the header's weights, theta = the angle between a
// and b' in [0, pi/2].
// For c = a . b' >= 1/2 (theta <= pi/3): with e = |b' - a|^2 = 4 sin^2(theta/2) <= 1,
//   theta = sqrt(e) R(e/4), R(z) = asin(sqrt z) / sqrt z (kernel::asin_ratio, no inverse
//   trigonometric call), sin(theta) = sqrt(e) cos(theta/2), cos(theta/2) = sqrt(1 - e/4), so
//   w1 = sin(u theta) / sin(theta) = u sinc(u theta) R / cos(theta/2): no 0/0 at theta = 0
//   (w1 = u, w0 = 1 - u), and the only division, by cos(theta/2) in [0.86, 1], runs beside the
//   sine polynomial instead of after it.
// Below c = 1/2: theta = acos(c) (accurate there), sin(theta) = sqrt(1 - c^2).
// T is double (one slerp) or simd::Pair (two, lane by lane, the same operations in the same order).
template <class T>
struct Weights {
  T w0, w1;
};
template <class T>
[[gnu::always_inline]] inline Weights<T> near_weights(T c, T e, double u) noexcept {
  using simd::sqrt;
  using std::sqrt;
  const T ratio = kernel::asin_ratio(0.25 * e);
  const T theta_over_sin = ratio / sqrt(1.0 - 0.25 * e);
  T sc, cut;
  if constexpr (std::is_same_v<T, double>) {
    const simd::Pair p = kernel::sinc_cos(u * (sqrt(e) * ratio));
    sc = p[0];
    cut = p[1];
  } else {
    kernel::sinc_cos(u * (sqrt(e) * ratio), sc, cut);
  }
  const T w1 = u * sc * theta_over_sin;
  return {cut - c * w1, w1};
}

[[gnu::always_inline]] inline Quat slerp_plain(const Quat& a, Quat b, double u) noexcept {
  double c = plan_detail::dot(a, b);
  if (c < 0.0) {
    b = -1.0 * b;
    c = -c;
  }
  if (c >= 0.5) {
    const Quat diff = difference(b, a);
    const Weights<double> w = near_weights(c, plan_detail::dot(diff, diff), u);
    return w.w0 * a + w.w1 * b;
  }
  const double theta = std::acos(c);
  const simd::Pair sc = kernel::sinc_cos(u * theta);
  const double w1 = u * theta * sc[0] / std::sqrt(1.0 - c * c);
  return (sc[1] - c * w1) * a + w1 * b;
}

// Level 2: the two slerps S(r0, r1, u), S(r1, r2, u) in two lanes (component by component).
struct QuatPair {
  simd::Pair w, x, y, z;
};
[[gnu::always_inline]] inline QuatPair lanes(const Quat& a, const Quat& b) noexcept {
  return {simd::pair(a.w, b.w), simd::pair(a.x, b.x), simd::pair(a.y, b.y), simd::pair(a.z, b.z)};
}
[[gnu::always_inline]] inline Quat lane(const QuatPair& q, int i) noexcept { return {q.w[i], q.x[i], q.y[i], q.z[i]}; }

[[gnu::always_inline]] inline void slerp_level2(const Quat& r0, const Quat& r1, const Quat& r2, double u, Quat& s0,
                                                Quat& s1) noexcept {
  const QuatPair a = lanes(r0, r1);
  QuatPair b = lanes(r1, r2);
  simd::Pair c = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (!(c[0] >= 0.5 && c[1] >= 0.5)) {  // a lane with theta > pi/3 or b on the far side
    s0 = slerp_plain(r0, r1, u);
    s1 = slerp_plain(r1, r2, u);
    return;
  }
  const simd::Pair dw = b.w - a.w, dx = b.x - a.x, dy = b.y - a.y, dz = b.z - a.z;
  const Weights<simd::Pair> w = near_weights(c, dw * dw + dx * dx + dy * dy + dz * dz, u);
  const QuatPair s{w.w0 * a.w + w.w1 * b.w, w.w0 * a.x + w.w1 * b.x, w.w0 * a.y + w.w1 * b.y, w.w0 * a.z + w.w1 * b.z};
  s0 = lane(s, 0);
  s1 = lane(s, 1);
}

// The same slerp of two jets at u (u the variable, du/du = 1): the weights' identity holds for
// every u with a(u), b(u) unit, so its jets are the exact derivatives. Here theta from
// x = |b' - a| = 2 sin(theta/2): theta = 2 atan((x/2) / cos(theta/2)), cos(theta/2) = sqrt(1 - x^2/4),
// c = a . b' = cos(theta) = 1 - x^2/2 and sin(theta) = x cos(theta/2).
// For e = x^2 < 1e-8 (theta < 1e-4 [rad]): theta^2 = e (1 + e/12) + O(e^3) and
// w1 = u (1 + (1 - u^2) theta^2 / 6), w0 = (1-u) (1 + (1 - (1-u)^2) theta^2 / 6) + O(theta^4),
// so the omitted terms are below 1e-16 relative (no 0/0 for holds and tiny segments).
QuatJet slerp_jet(const QuatJet& a, QuatJet b, double u) noexcept {
  using plan_detail::chain;
  if (plan_detail::dot(a.v, b.v) < 0.0) b = plan_detail::negate(b);
  const Jet e = plan_detail::norm2(plan_detail::difference(b, a));
  const Jet uu{u, 1.0, 0.0};
  const Jet one{1.0, 0.0, 0.0};
  Jet w0, w1;
  if (e.v < 1e-8) {
    const Jet t2 = e * (one + (1.0 / 12.0) * e);
    const Jet vv = one - uu;
    w1 = uu * (one + (1.0 / 6.0) * ((one - uu * uu) * t2));
    w0 = vv * (one + (1.0 / 6.0) * ((one - vv * vv) * t2));
  } else {
    // x = sqrt(e): from e = x^2, x' = e' / (2x) and x'' = (e''/2 - x'^2) / x.
    // theta = 2 asin(x/2): d theta/dx = 1 / cos(theta/2) = rh, d2 theta/dx2 = (x/4) rh^3.
    const double x = std::sqrt(e.v), rx = 1.0 / x;
    const double h = std::sqrt(1.0 - 0.25 * e.v), rh = 1.0 / h;  // cos(theta/2), its inverse
    const double x1 = 0.5 * e.d * rx;
    const double x2 = (0.5 * e.dd - x1 * x1) * rx;
    const Jet theta = chain(2.0 * kernel::atan_ratio(0.5 * x, h), rh, 0.25 * x * rh * rh * rh, Jet{x, x1, x2});
    const Jet ut = uu * theta;
    double sut, cut;
    kernel::sin_cos_small(ut.v, sut, cut);
    const double st = x * h, ct = 1.0 - 0.5 * e.v;
    // w1 = sin(u theta) / sin(theta), dividing by the reciprocal 1 / sin(theta) = rx rh.
    w1 = plan_detail::quotient(chain(sut, cut, -sut, ut), chain(st, ct, -st, theta), rx * rh);
    // c = cos(theta) as a jet, from c = 1 - e/2.
    w0 = chain(cut, -sut, -cut, ut) - Jet{ct, -0.5 * e.d, -0.5 * e.dd} * w1;
  }
  return plan_detail::add(plan_detail::scale(w0, a), plan_detail::scale(w1, b));
}

// decasteljau_jet at two parameters, lane by lane (see the header).
namespace pairs {
using simd::Pair;
struct J {
  Pair v, d, dd;
};
[[gnu::always_inline]] inline J operator-(J a, J b) noexcept { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }
[[gnu::always_inline]] inline J operator*(J a, J b) noexcept {
  return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * a.d * b.d + a.v * b.dd};
}
[[gnu::always_inline]] inline J quotient(J a, J b, Pair r) noexcept {
  const Pair q = a.v * r;
  const Pair q1 = (a.d - q * b.d) * r;
  return {q, q1, (a.dd - 2.0 * q1 * b.d - q * b.dd) * r};
}
[[gnu::always_inline]] inline J chain(Pair f, Pair f1, Pair f2, J x) noexcept {
  return {f, f1 * x.d, f2 * x.d * x.d + f1 * x.dd};
}
struct Q {
  Pair w, x, y, z;
};
[[gnu::always_inline]] inline Q operator+(const Q& a, const Q& b) noexcept {
  return {a.w + b.w, a.x + b.x, a.y + b.y, a.z + b.z};
}
[[gnu::always_inline]] inline Q operator-(const Q& a, const Q& b) noexcept {
  return {a.w - b.w, a.x - b.x, a.y - b.y, a.z - b.z};
}
[[gnu::always_inline]] inline Q operator*(Pair k, const Q& a) noexcept { return {k * a.w, k * a.x, k * a.y, k * a.z}; }
[[gnu::always_inline]] inline Pair dot(const Q& a, const Q& b) noexcept {
  return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
}
struct QJ {
  Q v, d, dd;
};
[[gnu::always_inline]] inline QJ scale(J k, const QJ& a) noexcept {
  return {k.v * a.v, k.d * a.v + k.v * a.d, k.dd * a.v + (2.0 * k.d) * a.d + k.v * a.dd};
}
[[gnu::always_inline]] inline Q lanes(const Quat& a, const Quat& b) noexcept {
  return {simd::pair(a.w, b.w), simd::pair(a.x, b.x), simd::pair(a.y, b.y), simd::pair(a.z, b.z)};
}
[[gnu::always_inline]] inline Quat lane(const Q& q, int i) noexcept { return {q.w[i], q.x[i], q.y[i], q.z[i]}; }

// kernel::sin_cos_small in both lanes (its operations lane by lane: the same bits).
inline constexpr auto kSinPair = kernel::detail::broadcast_all(kernel::detail::kSin);
inline constexpr auto kCosPair = kernel::detail::broadcast_all(kernel::detail::kCos);
[[gnu::always_inline]] inline void sin_cos_small(Pair x, Pair& sn, Pair& cs) noexcept {
  const Pair x2 = x * x;
  sn = x + (x * x2) * kernel::detail::estrin_tail(kSinPair, x2);
  cs = 1.0 + x2 * kernel::detail::estrin_tail(kCosPair, x2);
}

// slerp_jet's large-angle branch in both lanes, lane by lane the same operations in the same order
// (so the same bits; false when a lane needs the small-angle branch: the caller then evaluates
// both points one by one).
[[gnu::always_inline]] inline bool slerp_jet(const QJ& a, QJ b, Pair u, QJ& out) noexcept {
  const simd::Mask flip = simd::less(dot(a.v, b.v), simd::broadcast(0.0));
  for (Q* q : {&b.v, &b.d, &b.dd}) {
    q->w = simd::negate_where(flip, q->w);
    q->x = simd::negate_where(flip, q->x);
    q->y = simd::negate_where(flip, q->y);
    q->z = simd::negate_where(flip, q->z);
  }
  const Q dv = b.v - a.v, dd = b.d - a.d, ddd = b.dd - a.dd;
  const J e{dot(dv, dv), 2.0 * dot(dv, dd), 2.0 * (dot(dd, dd) + dot(dv, ddd))};
  if (!simd::all(simd::less_equal(simd::broadcast(1e-8), e.v))) return false;
  const Pair x = simd::sqrt(e.v), rx = 1.0 / x;
  const Pair h = simd::sqrt(1.0 - 0.25 * e.v), rh = 1.0 / h;
  const Pair x1 = 0.5 * e.d * rx;
  const Pair x2 = (0.5 * e.dd - x1 * x1) * rx;
  const J theta = chain(2.0 * kernel::atan_ratio(0.5 * x, h), rh, 0.25 * x * rh * rh * rh, J{x, x1, x2});
  const J ut = J{u, simd::broadcast(1.0), simd::broadcast(0.0)} * theta;
  Pair sut, cut;
  sin_cos_small(ut.v, sut, cut);
  const Pair st = x * h, ct = 1.0 - 0.5 * e.v;
  const J w1 = quotient(chain(sut, cut, -sut, ut), chain(st, ct, -st, theta), rx * rh);
  const J w0 = chain(cut, -sut, -cut, ut) - J{ct, -0.5 * e.d, -0.5 * e.dd} * w1;
  const QJ p = scale(w0, a), q = scale(w1, b);
  out = {p.v + q.v, p.d + q.d, p.dd + q.dd};
  return true;
}
}  // namespace pairs

}  // namespace

Polygon polygon(const Eigen::Quaterniond& p0, const Eigen::Quaterniond& p1, const Eigen::Quaterniond& p2,
                const Eigen::Quaterniond& p3) noexcept {
  Polygon s;
  s.p = {p0, p1, p2, p3};
  for (int i = 0; i < 3; ++i) {
    const Eigen::Quaterniond d = s.p[i].conjugate() * s.p[i + 1];
    s.v[i] = rotrax::log(d.w() < 0.0 ? Eigen::Quaterniond(-d.coeffs()) : d);
    s.angle[i] = s.v[i].norm();
  }
  return s;
}

Eigen::Quaterniond geodesic(const Eigen::Quaterniond& p, const Eigen::Vector3d& v, double angle, double u) noexcept {
  return to_eigen(chord(to_quat(p), v, angle, u));
}

Eigen::Quaterniond decasteljau(const Polygon& s, double u) noexcept {
  const Quat r0 = chord(to_quat(s.p[0]), s.v[0], s.angle[0], u);
  const Quat r1 = chord(to_quat(s.p[1]), s.v[1], s.angle[1], u);
  const Quat r2 = chord(to_quat(s.p[2]), s.v[2], s.angle[2], u);
  Quat s0, s1;
  slerp_level2(r0, r1, r2, u, s0, s1);
  return to_eigen(slerp_plain(s0, s1, u));
}

PointJet decasteljau_jet(const Polygon& s, double u) noexcept {
  // Level 1: r_i = p_i exp(u v_i) with fixed v_i: r' = r v_i, r'' = r v_i v_i = -|v_i|^2 r.
  QuatJet r[3];
  for (int i = 0; i < 3; ++i) {
    const Quat val = chord(to_quat(s.p[i]), s.v[i], s.angle[i], u);
    const Quat vq{0.0, s.v[i].x(), s.v[i].y(), s.v[i].z()};
    r[i] = {val, val * vq, -(s.angle[i] * s.angle[i]) * val};
  }
  QuatJet q = slerp_jet(slerp_jet(r[0], r[1], u), slerp_jet(r[1], r[2], u), u);
  // At the ends the jets reach the tangent only through terms that cancel (to ~1e-15 when
  // p_2 = p_3): use the end chord's, so a zero chord (rest ends) gives exactly zero.
  if (u == 0.0 || u == 1.0) {
    const Eigen::Vector3d& v = s.v[u == 0.0 ? 0 : 2];
    q.d = 3.0 * (q.v * Quat{0.0, v.x(), v.y(), v.z()});
  }
  return {to_eigen(q.v), to_eigen(q.d), to_eigen(q.dd)};
}

void decasteljau_jet2(const Polygon& s, double u0, double u1, PointJet& a, PointJet& b) noexcept {
  pairs::QJ r[3];
  for (int i = 0; i < 3; ++i) {
    const Quat v0 = chord(to_quat(s.p[i]), s.v[i], s.angle[i], u0);
    const Quat v1 = chord(to_quat(s.p[i]), s.v[i], s.angle[i], u1);
    const Quat vq{0.0, s.v[i].x(), s.v[i].y(), s.v[i].z()};
    const double k = -(s.angle[i] * s.angle[i]);
    r[i] = {pairs::lanes(v0, v1), pairs::lanes(v0 * vq, v1 * vq), pairs::lanes(k * v0, k * v1)};
  }
  const simd::Pair u = simd::pair(u0, u1);
  pairs::QJ s0, s1, q;
  if (!pairs::slerp_jet(r[0], r[1], u, s0) || !pairs::slerp_jet(r[1], r[2], u, s1) || !pairs::slerp_jet(s0, s1, u, q)) {
    a = decasteljau_jet(s, u0);
    b = decasteljau_jet(s, u1);
    return;
  }
  PointJet* out[2] = {&a, &b};
  const double us[2] = {u0, u1};
  for (int i = 0; i < 2; ++i) {
    const Quat v = pairs::lane(q.v, i);
    Quat d = pairs::lane(q.d, i);
    if (us[i] == 0.0 || us[i] == 1.0) {  // the end chord's tangent (as decasteljau_jet)
      const Eigen::Vector3d& c = s.v[us[i] == 0.0 ? 0 : 2];
      d = 3.0 * (v * Quat{0.0, c.x(), c.y(), c.z()});
    }
    *out[i] = {to_eigen(v), to_eigen(d), to_eigen(pairs::lane(q.dd, i))};
  }
}

}  // namespace rotrax::bezier
