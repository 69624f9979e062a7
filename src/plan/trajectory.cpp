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
// Evaluation: De Casteljau of six shortest-path slerps (rotrax/plan/decasteljau.hpp), with its
// derivatives in u on jets; then omega = vec(2 dq/dt q^*), alpha = vec(2 d2q/dt2 q^*) in the world frame
// (q^* on the left for the body frame), since d/dt (2 q' q^*) = 2 q'' q^* + 2 |q'|^2 and the last
// term is real.
#include "rotrax/plan/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "c2_eval.hpp"
#include "jet.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/math/slerp.hpp"

namespace rotrax {
namespace {

using plan_detail::Quat;

constexpr double kHold = 1e-15;  // [rad] waypoints closer than this are a repeated waypoint (hold)

// Level-1 slerp with a fixed chord: p exp(u v), angle = |v| [rad/2].
Quat chord(const Eigen::Quaterniond& p, const Eigen::Vector3d& v, double angle, double u) noexcept {
  const Eigen::Quaterniond q = bezier::geodesic(p, v, angle, u);
  return {q.w(), q.x(), q.y(), q.z()};
}
Eigen::Quaterniond to_eigen(const Quat& q) noexcept { return Eigen::Quaterniond(q.w, q.x, q.y, q.z); }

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
    : Trajectory(method, std::move(waypoints), std::move(times), ends, nullptr) {}

Trajectory::Trajectory(std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times, Ends ends,
                       const std::vector<Eigen::Vector3d>& c2_rates)
    : Trajectory(Method::c2, std::move(waypoints), std::move(times), ends, &c2_rates) {}

Trajectory::Trajectory(Method method, std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times, Ends ends,
                       const std::vector<Eigen::Vector3d>* c2_rates)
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
    c2_ = c2::build(q_, times_, rule, nullptr, c2_rates);
    sign_.assign(n_seg, 1.0);  // q_n exp(rho_n) = q_{n+1} with its aligned sign: continuous as is
    return;
  }
  if (ends_ == Ends::natural || ends_ == Ends::scipy) {
    throw std::invalid_argument("trajectory ends natural and scipy need method c2");
  }
  seg_.reserve(n_seg);  // filled once below (no value-initialization of a large array)
  if (method_ == Method::slerp) {
    // The one chord v = log(q_n^* q_{n+1}) per segment; the control points describe it: q_n exp(v/3)
    // and q_n exp(2v/3) are the slerps at 1/3 and 2/3 of the arc, chords v/3 between them.
    for (std::size_t n = 0; n < n_seg; ++n) {
      const Eigen::Quaterniond d = q_[n].conjugate() * q_[n + 1];
      Segment& s = seg_.emplace_back();
      s.v[0] = rotrax::log(d.w() < 0.0 ? Eigen::Quaterniond(-d.coeffs()) : d);
      s.angle[0] = s.v[0].norm();
      s.v[1] = s.v[2] = s.v[0] / 3.0;
      s.angle[1] = s.angle[2] = s.angle[0] / 3.0;
      s.p = {q_[n], q_[n] * rotrax::exp(s.v[1]), q_[n] * rotrax::exp(2.0 * s.v[1]), q_[n + 1]};
    }
  } else {
    build_bezier();
  }
  // Sign continuity across knots: segment n starts at sign_[n] q_n; its De Casteljau end may be -q_{n+1}.
  sign_.resize(n_seg);
  double sign = 1.0;
  for (std::size_t n = 0; n < n_seg; ++n) {
    sign_[n] = sign;
    if (segment_orientation(n, 1.0).dot(q_[n + 1]) < 0.0) sign = -sign;
  }
}

// bezier's control points a_n, b_n (the construction at the top) and its polygons into seg_.
void Trajectory::build_bezier() {
  const std::size_t n_seg = q_.size() - 1;
  std::vector<bool> hold(n_seg);
  for (std::size_t i = 0; i < n_seg; ++i) hold[i] = angular_distance(q_[i], q_[i + 1]) < kHold;

  // a[n] for n = 0..N-1, b[n] for n = 1..N.
  const std::size_t last = n_seg;
  std::vector<Eigen::Quaterniond> a(q_.size()), b(q_.size());
  if (n_seg == 1 && ends_ == Ends::lecture) {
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
  for (std::size_t n = 0; n < n_seg; ++n) seg_.push_back(bezier::polygon(q_[n], a[n], b[n + 1], q_[n + 1]));
}

Trajectory::Trajectory(Method method, std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times,
                       double max_acceleration)
    : Trajectory(method, std::move(waypoints), std::move(times), Ends::rest) {
  build_p2p(std::vector<double>(seg_.size(), max_acceleration));
}

Trajectory::Trajectory(Method method, std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times,
                       const std::vector<double>& accelerations)
    : Trajectory(method, std::move(waypoints), std::move(times), Ends::rest) {
  if (accelerations.size() != seg_.size()) {
    throw std::invalid_argument("point-to-point timing needs one acceleration per segment");
  }
  build_p2p(accelerations);
}

void Trajectory::build_p2p(const std::vector<double>& accelerations) {
  warp_.resize(seg_.size());
  for (std::size_t n = 0; n < seg_.size(); ++n) {
    const double a = accelerations[n];
    if (method_ != Method::slerp || !(a > 0.0) || !std::isfinite(a)) {
      throw std::invalid_argument("point-to-point timing is for slerp with a finite acceleration > 0");
    }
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

void Trajectory::scale_times(double k) {
  if (warped() || !(k > 0.0) || !std::isfinite(k)) {
    throw std::invalid_argument("scale_times: an unwarped trajectory and a finite k > 0");
  }
  // Each segment at least k times as long as before, to rounding upward: k t_n rounded twice can
  // make a short segment late in a long plan shorter than k h_n by about 2^-52 t / h relative
  // (and its rates higher by 1/h^3 of that), so every end is nudged up by ulps until it is not.
  const std::vector<double> before = times_;
  times_[0] = before[0] * k;
  for (std::size_t n = 0; n + 1 < before.size(); ++n) {
    const double h = k * (before[n + 1] - before[n]) * (1.0 + 4.0 * std::numeric_limits<double>::epsilon());
    double t = std::max(before[n + 1] * k, times_[n]);
    // Each end may sit up to an ulp above k t (the nudges add up along the plan), so k t falls
    // behind by about n ulps: start one ulp below the rounded sum instead of stepping up from k t
    // (an ulp at a time that was O(n^2): 5 s at 100 000 segments).
    if (t - times_[n] < h) t = std::max(t, std::nextafter(times_[n] + h, -std::numeric_limits<double>::infinity()));
    while (t - times_[n] < h) t = std::nextafter(t, std::numeric_limits<double>::infinity());
    times_[n + 1] = t;
  }
  for (std::size_t n = 0; n < c2_.size(); ++n) c2_[n].h = times_[n + 1] - times_[n];
  for (Warp& w : warp_) {
    w.ta *= k;
    w.v /= k;
    w.a /= k * k;
  }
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
  if (method_ == Method::slerp) return bezier::geodesic(s.p[0], s.v[0], s.angle[0], u);
  return bezier::decasteljau(s, u);
}

Eigen::Quaterniond Trajectory::orientation(double t) const noexcept {
  if (!(t > 0.0)) return q_.front();
  if (t >= duration()) return Eigen::Quaterniond(sign_.back() * segment_orientation(segment_count() - 1, 1.0).coeffs());
  const std::size_t n = segment_at(t);
  const double u = (t - times_[n]) / (times_[n + 1] - times_[n]);
  return Eigen::Quaterniond(sign_[n] * segment_orientation(n, u).coeffs());
}

void Trajectory::geometry_states(std::size_t n, double u0, double u1, State& a, State& b) const noexcept {
  if (method_ != Method::bezier || !warp_.empty()) {
    a = eval(n, u0, Frame::world);
    b = eval(n, u1, Frame::world);
    return;
  }
  bezier::PointJet j[2];
  bezier::decasteljau_jet2(seg_[n], u0, u1, j[0], j[1]);
  const double h = nominal_duration(n), sg = sign_[n];
  State* out[2] = {&a, &b};
  for (int i = 0; i < 2; ++i) {  // as eval's
    const Quat q{j[i].q.w(), j[i].q.x(), j[i].q.y(), j[i].q.z()};
    const Quat dq{j[i].dq.w(), j[i].dq.x(), j[i].dq.y(), j[i].dq.z()};
    const Quat ddq{j[i].ddq.w(), j[i].ddq.x(), j[i].ddq.y(), j[i].ddq.z()};
    State& st = *out[i];
    st = State{};
    st.q = to_eigen(sg * q);
    st.omega = (2.0 / h) * vec_times_conj(dq, q, Frame::world);
    st.alpha = (2.0 / (h * h)) * vec_times_conj(ddq, q, Frame::world);
  }
}

State Trajectory::eval(std::size_t n, double u, Frame frame) const noexcept {
  if (method_ == Method::c2) {
    // Inline (c2_eval.hpp); the segment is in world axes, so the world frame needs no rotation.
    const c2::Motion m = frame == Frame::body ? c2::detail::evaluate(c2_[n], u) : c2::detail::evaluate_world(c2_[n], u);
    State st;
    st.q = m.q;
    st.omega = m.omega;
    st.alpha = m.alpha;
    st.jerk = m.jerk;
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
    const Quat val = chord(s.p[0], s.v[0], s.angle[0], x);
    const Quat tangent = val * Quat{0.0, s.v[0].x(), s.v[0].y(), s.v[0].z()};
    const Eigen::Vector3d dir = vec_times_conj(tangent, val, frame);
    State st;
    st.q = to_eigen(sign_[n] * val);
    st.omega = (2.0 * dx) * dir;
    st.alpha = (2.0 * ddx) * dir;
    return st;
  }
  Quat q, dq, ddq;  // q(u) and its u-derivatives
  if (method_ == Method::bezier) {
    const bezier::PointJet j = bezier::decasteljau_jet(s, u);
    q = {j.q.w(), j.q.x(), j.q.y(), j.q.z()};
    dq = {j.dq.w(), j.dq.x(), j.dq.y(), j.dq.z()};
    ddq = {j.ddq.w(), j.ddq.x(), j.ddq.y(), j.ddq.z()};
  } else {
    // slerp: q = q_n exp(u v) with the fixed chord v: q' = q v, q'' = q v v = -|v|^2 q.
    q = chord(s.p[0], s.v[0], s.angle[0], u);
    dq = q * Quat{0.0, s.v[0].x(), s.v[0].y(), s.v[0].z()};
    ddq = -(s.angle[0] * s.angle[0]) * q;
  }
  const double sg = sign_[n];
  // The sign sg cancels in dq/dt q^* (sg^2 = 1); dq/dt = dq / h [1/s], d2q/dt2 = ddq / h^2 [1/s^2].
  State st;
  st.q = to_eigen(sg * q);
  st.omega = (2.0 / h) * vec_times_conj(dq, q, frame);
  st.alpha = (2.0 / (h * h)) * vec_times_conj(ddq, q, frame);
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
