// Quaternion Bezier (Shoemake 1985) and piecewise slerp with analytic derivatives.
// Control points (tests/data/README.md, the lecture's formulas, shortest-path slerp S):
//   interior  a_bar = S(S(q_{n-1}, q_n, 2), q_{n+1}, 1/2), a_n = S(q_n, a_bar, k_a / 3), b_n = S(q_n, a_bar, -k_b / 3)
//   ends      a_0 = S(q_0, S(q_2, q_1, 2), 1/3),  b_N = S(q_N, S(q_{N-2}, q_{N-1}, 2), 1/3)  (Ends::lecture)
//             a_0 = q_0, b_N = q_N  (Ends::rest: the end derivatives 3 log(q_0^-1 a_0) / h_0 and
//             3 log(b_N^-1 q_N) / h_{N-1} below vanish, so omega = 0 at both ends)
// with k_a = 2 h_n / (h_{n-1} + h_n), k_b = 2 h_{n-1} / (h_{n-1} + h_n) for segment durations h [s]:
// both are exactly 1 for equal durations (the lecture's construction). The derivative of a
// segment at its ends is 3 log(q_n^-1 a_n) / h_n and 3 log(b_{n+1}^-1 q_{n+1}) / h_n (body frame);
// with a_n = q_n exp(k_a T/3), b_n = q_n exp(-k_b T/3), T = log(q_n^-1 a_bar), both sides of q_n
// give the velocity 2 T / (h_{n-1} + h_n): omega is continuous at interior waypoints.
// Holds (q_n = q_{n+1}): the segment is constant and the velocity at both its ends is zero.
// Evaluation: De Casteljau of six shortest-path slerps; the first three have fixed ends, so
// p_i exp(u v_i) with v_i = log(p_i^* p_{i+1}) precomputed; the other three by slerp weights.
// Derivatives: the same evaluation on jets (value, d/du, d2/du2), then omega = vec(2 dq/dt q^*), alpha = vec(2 d2q/dt2 q^*) in the world frame
// (q^* on the left for the body frame), since d/dt (2 q' q^*) = 2 q'' q^* + 2 |q'|^2 and the last
// term is real.
#include "rotrax/plan/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "jet.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/math/slerp.hpp"

namespace rotrax {
namespace {

using plan_detail::Jet;
using plan_detail::Quat;
using plan_detail::QuatJet;

constexpr double kHold = 1e-15;  // [rad] waypoints closer than this are a repeated waypoint (hold)

Quat to_quat(const Eigen::Quaterniond& q) noexcept { return {q.w(), q.x(), q.y(), q.z()}; }
Eigen::Quaterniond to_eigen(const Quat& q) noexcept { return Eigen::Quaterniond(q.w, q.x, q.y, q.z); }

// sin and cos for |x| <= pi/2 [rad] (every angle the spline evaluates: half angles of shortest
// arcs times u in [0, 1]) by their Taylor series to x^21 / x^22, Horner in x^2: the first
// omitted terms are below (pi/2)^23 / 23! = 1.3e-18, so the error is rounding only (a few ulp).
constexpr std::array<double, 11> sin_taylor() {
  std::array<double, 11> c{};
  c[0] = 1.0;
  for (int k = 1; k < 11; ++k) c[k] = -c[k - 1] / ((2.0 * k) * (2.0 * k + 1));
  return c;
}
constexpr std::array<double, 12> cos_taylor() {
  std::array<double, 12> c{};
  c[0] = 1.0;
  for (int k = 1; k < 12; ++k) c[k] = -c[k - 1] / ((2.0 * k - 1) * (2.0 * k));
  return c;
}
constexpr auto kSinT = sin_taylor();
constexpr auto kCosT = cos_taylor();

// Estrin's scheme (independent partial sums instead of one Horner chain of 11 dependent steps).
template <std::size_t N>
double estrin(const std::array<double, N>& c, double y) noexcept {
  static_assert(N == 11 || N == 12);
  const double y2 = y * y, y4 = y2 * y2, y8 = y4 * y4;
  const double q0 = c[0] + c[1] * y, q1 = c[2] + c[3] * y, q2 = c[4] + c[5] * y, q3 = c[6] + c[7] * y;
  const double q4 = c[8] + c[9] * y;
  const double q5 = N == 12 ? c[10] + c[N - 1] * y : c[10];
  return (q0 + q1 * y2) + (q2 + q3 * y2) * y4 + (q4 + q5 * y2) * y8;
}

[[gnu::always_inline]] inline void sincos_small(double x, double& sn, double& cs) noexcept {
  const double x2 = x * x;
  sn = x * estrin(kSinT, x2);
  cs = estrin(kCosT, x2);
}

// Shortest-path slerp of two jets at u (u the variable, du/du = 1), by the weights of
// slerp_plain below applied to jets: S = w0 a + w1 b', w1 = sin(u theta) / sin(theta),
// w0 = cos(u theta) - c w1, theta = 2 asin(x / 2) in [0, pi/2] with x = |b' - a| = 2 sin(theta/2).
// The identity holds for every u with a(u), b(u) unit, so its jets are the exact derivatives; for
// unit a, b also c = a . b' = cos(theta) = 1 - x^2/2 and sin(theta) = x cos(theta/2), with
// cos(theta/2) = sqrt(1 - x^2/4): no trigonometry beyond the asin and sin, cos of u theta.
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
    const Jet theta = chain(2.0 * std::asin(0.5 * x), rh, 0.25 * x * rh * rh * rh, Jet{x, x1, x2});
    const Jet ut = uu * theta;
    double sut, cut;
    sincos_small(ut.v, sut, cut);
    const double st = x * h, ct = 1.0 - 0.5 * e.v;
    // w1 = sin(u theta) / sin(theta), dividing by the reciprocal 1 / sin(theta) = rx rh.
    w1 = plan_detail::quotient(chain(sut, cut, -sut, ut), chain(st, ct, -st, theta), rx * rh);
    // c = cos(theta) as a jet, from c = 1 - e/2.
    w0 = chain(cut, -sut, -cut, ut) - Jet{ct, -0.5 * e.d, -0.5 * e.dd} * w1;
  }
  return plan_detail::add(plan_detail::scale(w0, a), plan_detail::scale(w1, b));
}

// Shortest-path slerp of plain quaternions with weights S(a, b, u) = w0 a + w1 b',
// w1 = sin(u theta) / sin(theta), w0 = sin((1-u) theta) / sin(theta) = cos(u theta) - cos(theta) w1,
// theta = the angle between a and b' in [0, pi/2]. For c = a . b' < 1/2: theta = acos(c) and
// sin(theta) = sqrt(1 - c^2), both accurate there; above, with x = |b' - a| = 2 sin(theta/2):
// theta = 2 asin(x/2) (asin of <= 1/2 is accurate) and sin(theta) = x sqrt(1 - x^2/4).
// Below theta = 1e-4 [rad] the ratio w1 = u sinc(u theta) / sinc(theta) by series (no 0/0).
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
    const Quat diff{b.w - a.w, b.x - a.x, b.y - a.y, b.z - a.z};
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
    sincos_small(ut, sut, cut);
    w1 = sut / st;
  }
  const double w0 = cut - c * w1;
  return w0 * a + w1 * b;
}

// Level-1 slerp with a fixed chord: p exp(u v), angle = |v| [rad/2].
[[gnu::always_inline]] inline Quat chord(const Quat& p, const Eigen::Vector3d& v, double angle, double u) noexcept {
  const double x = u * angle;
  double k, cx;
  if (angle < 1e-4) {
    k = u * sinc(x);
    cx = 1.0 - 0.5 * x * x;  // next term x^4 / 24 < 5e-18
  } else {
    double sx;
    sincos_small(x, sx, cx);
    k = sx / angle;
  }
  return p * Quat{cx, k * v.x(), k * v.y(), k * v.z()};
}

// The vector part of a b^* (world frame) or b^* a (body frame): with b^* = (b_w, -b_v),
// b_w a_v - a_w b_v -+ a_v x b_v (the real part is not needed).
Eigen::Vector3d vec_times_conj(const Quat& a, const Quat& b, Frame frame) noexcept {
  const Eigen::Vector3d av(a.x, a.y, a.z), bv(b.x, b.y, b.z);
  const Eigen::Vector3d cross = av.cross(bv);
  const Eigen::Vector3d common = b.w * av - a.w * bv;
  return frame == Frame::world ? Eigen::Vector3d(common - cross) : Eigen::Vector3d(common + cross);
}

}  // namespace

Trajectory::Trajectory(Method method, std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times)
    : Trajectory(method, std::move(waypoints), std::move(times), Ends::lecture) {}

Trajectory::Trajectory(Method method, std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times, Ends ends)
    : method_(method), ends_(ends), times_(std::move(times)), q_(std::move(waypoints)) {
  if (q_.size() < 2 || times_.size() != q_.size()) {
    throw std::invalid_argument("a trajectory needs at least 2 waypoints and one time per waypoint");
  }
  for (std::size_t i = 0; i < times_.size(); ++i) {
    if (!std::isfinite(times_[i]) || (i > 0 && !(times_[i] > times_[i - 1]))) {
      throw std::invalid_argument("trajectory times must be finite and strictly increasing");
    }
  }
  const std::size_t n_seg = q_.size() - 1;
  const double t0 = times_.front();
  for (double& t : times_) t -= t0;
  for (auto& q : q_) q.normalize();
  for (std::size_t i = 1; i < q_.size(); ++i) {
    if (q_[i - 1].dot(q_[i]) < 0.0) q_[i].coeffs() = -q_[i].coeffs();
  }
  if (method_ == Method::c2) {
    const c2::EndRule rule = ends_ == Ends::rest      ? c2::EndRule::rest
                             : ends_ == Ends::natural ? c2::EndRule::natural
                                                      : c2::EndRule::chord;
    c2_ = c2::build(q_, times_, rule);
    sign_.assign(n_seg, 1.0);  // q_n exp(rho_n) = q_{n+1} with its aligned sign: continuous as is
    return;
  }
  if (ends_ == Ends::natural || ends_ == Ends::scipy) {
    throw std::invalid_argument("trajectory ends natural and scipy need method c2");
  }
  std::vector<bool> hold(n_seg);
  for (std::size_t i = 0; i < n_seg; ++i) hold[i] = angular_distance(q_[i], q_[i + 1]) < kHold;

  // a[n] for n = 0..N-1, b[n] for n = 1..N.
  const std::size_t last = n_seg;
  std::vector<Eigen::Quaterniond> a(q_.size()), b(q_.size());
  if (method_ == Method::slerp || (n_seg == 1 && ends_ == Ends::lecture)) {
    for (std::size_t n = 0; n < n_seg; ++n) {
      a[n] = slerp(q_[n], q_[n + 1], 1.0 / 3.0);
      b[n + 1] = slerp(q_[n], q_[n + 1], 2.0 / 3.0);
    }
  } else {
    if (ends_ == Ends::rest) {
      a[0] = q_[0];
      b[last] = q_[last];
    } else {
      a[0] = hold[0] ? q_[0] : slerp(q_[0], slerp(q_[2], q_[1], 2.0), 1.0 / 3.0);
      b[last] = hold[last - 1] ? q_[last] : slerp(q_[last], slerp(q_[last - 2], q_[last - 1], 2.0), 1.0 / 3.0);
    }
    for (std::size_t n = 1; n < last; ++n) {
      if (hold[n - 1] || hold[n]) {
        a[n] = b[n] = q_[n];
        continue;
      }
      const double h_in = times_[n] - times_[n - 1];
      const double h_out = times_[n + 1] - times_[n];
      const double k_a = 2.0 * h_out / (h_in + h_out);
      const double k_b = 2.0 * h_in / (h_in + h_out);
      const Eigen::Quaterniond a_bar = slerp(slerp(q_[n - 1], q_[n], 2.0), q_[n + 1], 0.5);
      a[n] = slerp(q_[n], a_bar, k_a / 3.0);
      b[n] = slerp(q_[n], a_bar, -k_b / 3.0);
    }
  }
  seg_.resize(n_seg);
  for (std::size_t n = 0; n < n_seg; ++n) {
    Segment& s = seg_[n];
    s.p[0] = q_[n];
    s.p[1] = a[n];
    s.p[2] = b[n + 1];
    s.p[3] = q_[n + 1];
    for (int i = 0; i < 3; ++i) {
      // slerp: the one chord q_n -> q_{n+1} (the control points only describe it).
      const Eigen::Quaterniond& to = method_ == Method::slerp && i == 0 ? s.p[3] : s.p[i + 1];
      const Eigen::Quaterniond d = s.p[i].conjugate() * to;
      s.v[i] = rotrax::log(d.w() < 0.0 ? Eigen::Quaterniond(-d.coeffs()) : d);
      s.angle[i] = s.v[i].norm();
    }
  }
  // Sign continuity across knots: segment n starts at sign_[n] q_n; its De Casteljau end may be -q_{n+1}.
  sign_.resize(n_seg);
  double sign = 1.0;
  for (std::size_t n = 0; n < n_seg; ++n) {
    sign_[n] = sign;
    if (segment_orientation(n, 1.0).dot(q_[n + 1]) < 0.0) sign = -sign;
  }
}

Trajectory::Trajectory(Method method, std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times,
                       double max_acceleration)
    : Trajectory(method, std::move(waypoints), std::move(times), Ends::rest) {
  if (method_ != Method::slerp || !(max_acceleration > 0.0) || !std::isfinite(max_acceleration)) {
    throw std::invalid_argument("point-to-point timing is for slerp with a finite acceleration > 0");
  }
  const double a = max_acceleration;
  warp_.resize(seg_.size());
  for (std::size_t n = 0; n < seg_.size(); ++n) {
    Warp& w = warp_[n];
    const double h = times_[n + 1] - times_[n];
    w.theta = 2.0 * seg_[n].angle[0];
    const double disc = a * a * h * h - 4.0 * a * w.theta;
    if (disc < -1e-12 * a * a * h * h) {
      throw std::invalid_argument("point-to-point slerp: segment " + std::to_string(n) +
                                  " is too short for its angle at this acceleration");
    }
    // v = (a h - sqrt(disc)) / 2 = 2 theta / (h + sqrt(h^2 - 4 theta / a)) (no cancellation).
    w.v = 2.0 * w.theta / (h + std::sqrt(std::max(0.0, disc)) / a);
    w.a = w.theta > 0.0 ? a : 0.0;
    w.ta = w.theta > 0.0 ? std::min(0.5 * h, w.v / a) : 0.0;
  }
}

void Trajectory::warp_at(std::size_t n, double tau, double& x, double& dx, double& ddx) const noexcept {
  const Warp& w = warp_[n];
  const double h = times_[n + 1] - times_[n];
  if (!(w.theta > 0.0)) {
    x = dx = ddx = 0.0;
    return;
  }
  double s, ds, dds;  // arc angle [rad], its rate and acceleration
  tau = std::clamp(tau, 0.0, h);
  if (tau < w.ta) {
    s = 0.5 * w.a * tau * tau, ds = w.a * tau, dds = w.a;
  } else if (tau <= h - w.ta) {
    s = 0.5 * w.a * w.ta * w.ta + w.v * (tau - w.ta), ds = w.v, dds = 0.0;
  } else {
    const double r = h - tau;
    s = w.theta - 0.5 * w.a * r * r, ds = w.a * r, dds = -w.a;
  }
  x = std::clamp(s / w.theta, 0.0, 1.0);
  dx = ds / w.theta;
  ddx = dds / w.theta;
}

std::size_t Trajectory::segment_at(double t) const noexcept {
  const auto it = std::upper_bound(times_.begin() + 1, times_.end() - 1, t);
  return static_cast<std::size_t>(it - times_.begin()) - 1;
}

Eigen::Quaterniond Trajectory::segment_orientation(std::size_t n, double u) const noexcept {
  if (method_ == Method::c2) return c2::evaluate(c2_[n], u).q;
  if (warped()) {
    const double t = times_[n] + u * (times_[n + 1] - times_[n]);
    u = geometry_u(grid_at(n, t), t);
  }
  const Segment& s = seg_[n];
  if (!warp_.empty()) {
    double dx, ddx;
    warp_at(n, u * (times_[n + 1] - times_[n]), u, dx, ddx);
  }
  const Quat p0 = to_quat(s.p[0]), p1 = to_quat(s.p[1]), p2 = to_quat(s.p[2]);
  const Quat r0 = chord(p0, s.v[0], s.angle[0], u);
  if (method_ == Method::slerp) return to_eigen(r0);
  const Quat r1 = chord(p1, s.v[1], s.angle[1], u);
  const Quat r2 = chord(p2, s.v[2], s.angle[2], u);
  return to_eigen(slerp_plain(slerp_plain(r0, r1, u), slerp_plain(r1, r2, u), u));
}

Eigen::Quaterniond Trajectory::orientation(double t) const noexcept {
  if (!(t > 0.0)) return q_.front();
  if (t >= duration()) return Eigen::Quaterniond(sign_.back() * segment_orientation(segment_count() - 1, 1.0).coeffs());
  const std::size_t n = segment_at(t);
  const double u = (t - times_[n]) / (times_[n + 1] - times_[n]);
  return Eigen::Quaterniond(sign_[n] * segment_orientation(n, u).coeffs());
}

State Trajectory::eval(std::size_t n, double u, Frame frame) const noexcept {
  if (method_ == Method::c2) {
    const c2::Motion m = c2::evaluate(c2_[n], u);
    State st;
    st.q = m.q;
    if (frame == Frame::body) {
      st.omega = m.omega;
      st.alpha = m.alpha;
      st.jerk = m.jerk;
    } else {
      const Eigen::Matrix3d r = m.q.toRotationMatrix();
      st.omega = r * m.omega;
      st.alpha = r * m.alpha;
      st.jerk = r * m.jerk;
    }
    return st;
  }
  const Segment& s = seg_[n];
  const double h = nominal_duration(n);  // [s] (warped: the geometry's, see warped_state)
  if (!warp_.empty()) {
    // Point-to-point slerp: q = q_n exp(x v) with x(t) the trapezoidal arc fraction; the tangent
    // q v is along the fixed axis, so omega = 2 x' vec(q v q^*), alpha = 2 x'' vec(q v q^*)
    // (the x'^2 term of q'' is -|v|^2 q, real after multiplying by q^*).
    double x, dx, ddx;
    warp_at(n, u * h, x, dx, ddx);
    const Quat val = chord(to_quat(s.p[0]), s.v[0], s.angle[0], x);
    const Quat tangent = val * Quat{0.0, s.v[0].x(), s.v[0].y(), s.v[0].z()};
    const Eigen::Vector3d dir = vec_times_conj(tangent, val, frame);
    State st;
    st.q = to_eigen(sign_[n] * val);
    st.omega = (2.0 * dx) * dir;
    st.alpha = (2.0 * ddx) * dir;
    return st;
  }
  // Level 1: r_i = p_i exp(u v_i) with fixed v_i: r' = r v_i, r'' = r v_i v_i = -|v_i|^2 r.
  QuatJet r[3];
  const int levels = method_ == Method::slerp ? 1 : 3;
  for (int i = 0; i < levels; ++i) {
    const Quat val = chord(to_quat(s.p[i]), s.v[i], s.angle[i], u);
    const Quat vq{0.0, s.v[i].x(), s.v[i].y(), s.v[i].z()};
    r[i] = {val, val * vq, -(s.angle[i] * s.angle[i]) * val};
  }
  QuatJet q = r[0];
  if (method_ == Method::bezier) {
    q = slerp_jet(slerp_jet(r[0], r[1], u), slerp_jet(r[1], r[2], u), u);
    // At the segment's ends the tangent is the end chord's, B'(0) = 3 B(0) v_0 and B'(1) = 3 B(1) v_2
    // (Shoemake 1985; sign free, B(1) may be -q_{n+1}). The jets reach it only through terms that
    // cancel (to ~1e-15 when b_{n+1} = q_{n+1}): use it, so rest ends (v = 0) are exactly at rest.
    if (u == 0.0 || u == 1.0) {
      const Eigen::Vector3d& v = s.v[u == 0.0 ? 0 : 2];
      q.d = 3.0 * (q.v * Quat{0.0, v.x(), v.y(), v.z()});
    }
  }
  const double sg = sign_[n];
  // The sign sg cancels in dq/dt q^* (sg^2 = 1); dq/dt = q.d / h [1/s], d2q/dt2 = q.dd / h^2 [1/s^2].
  State st;
  st.q = to_eigen(sg * q.v);
  st.omega = (2.0 / h) * vec_times_conj(q.d, q.v, frame);
  st.alpha = (2.0 / (h * h)) * vec_times_conj(q.dd, q.v, frame);
  return st;
}

State Trajectory::at(double t, Frame frame) const noexcept {
  if (!(t >= 0.0)) {
    State st;
    st.q = q_.front();
    return st;
  }
  if (t > duration()) {
    State st;
    st.q = orientation(duration());
    return st;
  }
  const std::size_t n = segment_at(t);
  if (warped()) return warped_state(n, std::min(t, times_[n + 1]), frame);
  const double u = std::min(1.0, (t - times_[n]) / (times_[n + 1] - times_[n]));
  return eval(n, u, frame);
}

}  // namespace rotrax
