// De Casteljau of one quaternion Bezier segment (see rotrax/plan/decasteljau.hpp).
#include "rotrax/plan/decasteljau.hpp"

#include <cmath>

#include "jet.hpp"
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

// Level 1: p exp(u v) with angle = |v| [rad/2] <= pi/2, so u angle is in the kernel's range.
[[gnu::always_inline]] inline Quat chord(const Quat& p, const Eigen::Vector3d& v, double angle, double u) noexcept {
  const double x = u * angle;
  double k, cx;
  if (angle < 1e-4) {
    k = u * sinc(x);
    cx = 1.0 - 0.5 * x * x;  // next term x^4 / 24 < 5e-18
  } else {
    const double inv = 1.0 / angle;  // issued before the polynomial, off the critical path
    double sx;
    kernel::sin_cos_small(x, sx, cx);
    k = sx * inv;
  }
  return p * Quat{cx, k * v.x(), k * v.y(), k * v.z()};
}

// Levels 2 and 3: S(a, b, u) = w0 a + w1 b' by the header's weights, theta = the angle between a
// and b' in [0, pi/2]. For c = a . b' < 1/2: theta = acos(c) and sin(theta) = sqrt(1 - c^2), both
// accurate there; above, with x = |b' - a| = 2 sin(theta/2): theta = 2 asin(x/2) (asin of <= 1/2
// is accurate) and sin(theta) = x sqrt(1 - x^2/4). (Measured: libm's acos/asin here were faster
// than theta = 2 atan(|b'-a|/|b'+a|) by the atan kernel, which needs a second square root.)
[[gnu::always_inline]] inline Quat slerp_plain(const Quat& a, Quat b, double u) noexcept {
  double c = plan_detail::dot(a, b);
  if (c < 0.0) {
    b = -1.0 * b;
    c = -c;
  }
  double theta, st;
  if (c < 0.5) {
    theta = std::acos(c);
    st = std::sqrt(1.0 - c * c);
  } else {
    const Quat diff = difference(b, a);
    const double x = std::sqrt(plan_detail::dot(diff, diff));
    theta = 2.0 * std::asin(0.5 * x);
    st = x * std::sqrt(1.0 - 0.25 * x * x);
  }
  const double ut = u * theta;
  double w1, cut;
  if (theta < 1e-4) {
    w1 = u * sinc(ut) / sinc(theta);
    cut = 1.0 - 0.5 * ut * ut;  // next term (u theta)^4 / 24 < 5e-18
  } else {
    double sut;
    kernel::sin_cos_small(ut, sut, cut);
    w1 = sut / st;
  }
  const double w0 = cut - c * w1;
  return w0 * a + w1 * b;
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
  return to_eigen(slerp_plain(slerp_plain(r0, r1, u), slerp_plain(r1, r2, u), u));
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

}  // namespace rotrax::bezier
