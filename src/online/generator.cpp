// The online generator: chart mapping, axis frame, limit allocation, synchronisation and the
// certify-and-scale loop (the math is in include/rotrax/online/generator.hpp).
#include "rotrax/online/generator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "bound.hpp"
#include "profile.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/c2_spline.hpp"
#include "stop.hpp"

namespace rotrax::online {
namespace {

constexpr int kAttempts = 1;            // plans tried per update
constexpr double kShrink = 0.8;         // chart A and J scale per failed attempt
constexpr double kShrinkV = 0.9;        // chart V scale per failed attempt
constexpr int kSyncRounds = 6;          // synchronisation rounds per plan
constexpr double kHopeless = 1.3;       // a failed bound this far over a limit ends the scaling
constexpr double kTol = 1e-10;          // relative slack of the certificate (rounding of the bound)
constexpr double kLateralFloor = 0.25;  // least share of an axis that has something to do

bool finite(const Eigen::Quaterniond& q) noexcept { return q.coeffs().allFinite(); }

// Component of x across the unit n, zeroed when it is rounding noise of x along n.
Eigen::Vector3d across(const Eigen::Vector3d& x, const Eigen::Vector3d& n) noexcept {
  const Eigen::Vector3d l = x - x.dot(n) * n;
  return l.norm() <= 1e-12 * x.norm() ? Eigen::Vector3d::Zero() : l;
}

// Right-handed orthonormal frame: n1 along the first non-zero of the candidates, n2 along the
// first non-zero component across n1 of the others.
Eigen::Matrix3d make_frame(const Eigen::Vector3d& e0, const Eigen::Vector3d& v0, const Eigen::Vector3d& a0,
                           const Eigen::Vector3d& vT) noexcept {
  const std::array<const Eigen::Vector3d*, 4> c{&e0, &v0, &a0, &vT};
  Eigen::Vector3d n1 = Eigen::Vector3d::UnitX();
  int first = 4;
  for (int i = 0; i < 4; ++i) {
    if (c[i]->norm() > 0.0) {
      n1 = c[i]->normalized();
      first = i;
      break;
    }
  }
  Eigen::Vector3d n2 = Eigen::Vector3d::Zero();
  for (int i = first + 1; i < 4 && n2.isZero(0.0); ++i) n2 = across(*c[i], n1);
  if (n2.isZero(0.0)) n2 = n1.unitOrthogonal();
  n2.normalize();
  Eigen::Matrix3d m;
  m.col(0) = n1;
  m.col(1) = n2;
  m.col(2) = n1.cross(n2);
  return m;
}

struct Chart {
  Eigen::Vector3d x0, v0, a0, vT;  // start and target rate in the profile frame
};

// Chart limits: the limits times these factors (in (0, 1]).
struct Scale {
  double v = 1.0, a = 1.0, j = 1.0;
};

// Plans the three axes with the scaled chart limits; synchronised. Returns the duration, or -1 if
// the axes could not be made to meet the target together.
double plan_axes(const Chart& c, const Limits& lim, const Scale& sc, std::array<detail::Profile, 3>& axes) noexcept {
  const double V = std::max(lim.max_velocity * sc.v, c.vT.norm() * (1.0 + 1e-6));
  const double A = lim.max_acceleration * sc.a, J = lim.max_jerk * sc.j;
  std::array<double, 3> u{};
  const double dist = c.x0.norm();
  for (int i = 0; i < 3; ++i) {
    double ui = std::max({std::abs(c.v0(i)) / V, std::abs(c.vT(i)) * (1.0 + 1e-6) / V, std::abs(c.a0(i)) / A,
                          dist > 0.0 ? std::abs(c.x0(i)) / dist : 0.0});
    if (ui > 0.0) ui = std::max(ui, kLateralFloor);
    u[i] = ui;
  }
  const double un = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  std::array<detail::Request, 3> req{};
  std::array<double, 3> T{};
  for (int i = 0; i < 3; ++i) {
    axes[i] = detail::Profile{};
    if (u[i] == 0.0) continue;  // nothing to do on this axis: at rest at 0
    const double g = u[i] / un;
    detail::Request& r = req[i];
    r.p0 = c.x0(i);
    r.v0 = c.v0(i);
    r.a0 = c.a0(i);
    r.pT = 0.0;
    r.vT = c.vT(i);
    // The cruise bound holds the target rate with room to follow it (the certificate decides).
    r.vhi = std::max(V * g, std::abs(c.vT(i)) * (1.0 + 1e-3) + 1e-9 * V);
    r.vlo = -r.vhi;
    r.A = A * g;
    r.J = J * g;
    if (!detail::plan_profile(r, axes[i])) return -1.0;
    T[i] = axes[i].duration();
  }
  double total = std::max({T[0], T[1], T[2]});
  // An axis with a target rate that ends early would drift past 0: plan it to meet the point
  // moving at its rate that is at 0 at `total`, and follow it.
  // planned_for[i]: the total a relative plan was made for (-1: absolute, valid iff it ends at total).
  std::array<double, 3> planned_for{-1.0, -1.0, -1.0};
  for (int round = 0; round < kSyncRounds; ++round) {
    bool changed = false;
    for (int i = 0; i < 3; ++i) {
      if (u[i] == 0.0 || c.vT(i) == 0.0) continue;
      const bool valid = planned_for[i] < 0.0 ? T[i] == total : planned_for[i] == total && T[i] <= total;
      if (valid) continue;
      detail::Request r = req[i];
      r.v0 -= c.vT(i);
      r.pT = -c.vT(i) * total;
      r.vT = 0.0;
      // Room to catch up whatever the target rate (the absolute bound is the certificate's job).
      r.vhi = std::max(req[i].vhi - c.vT(i), 0.5 * req[i].vhi);
      r.vlo = std::min(req[i].vlo - c.vT(i), 0.5 * req[i].vlo);
      axes[i].drift = c.vT(i);
      if (!detail::plan_profile(r, axes[i])) return -1.0;
      planned_for[i] = total;
      T[i] = axes[i].duration();
      total = std::max(total, T[i]);
      changed = true;
    }
    if (!changed) break;
  }
  // Every axis must be at 0 with its target rate at `total`.
  for (int i = 0; i < 3; ++i) {
    const detail::Sample s = detail::sample(axes[i], total);
    double scale = 1.0 + std::abs(c.vT(i)) * total;  // rounding grows with the largest |p| on the way
    for (int k = 0; k <= axes[i].n; ++k) scale = std::max(scale, std::abs(axes[i].p[k]));
    if (!(std::abs(s.p) <= 1e-12 * scale) || !(std::abs(s.v - c.vT(i)) <= 1e-9 * (1.0 + std::abs(c.vT(i))))) {
      return -1.0;
    }
  }
  return total;
}

}  // namespace

const char* to_string(Result r) noexcept {
  switch (r) {
    case Result::ok: return "ok";
    case Result::recovering: return "recovering";
    case Result::invalid_input: return "invalid_input";
    case Result::target_clamped: return "target_clamped";
    case Result::uncertified: return "uncertified";
  }
  return "unknown";
}

Generator::Generator(const Limits& limits) : limits_(limits) {
  const auto ok = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!ok(limits.max_velocity) || !ok(limits.max_acceleration) || !ok(limits.max_jerk)) {
    throw std::invalid_argument(
        "online::Generator: max_velocity, max_acceleration and max_jerk must be finite and > 0 (got " +
        std::to_string(limits.max_velocity) + ", " + std::to_string(limits.max_acceleration) + ", " +
        std::to_string(limits.max_jerk) + ")");
  }
}

namespace {

// A certified chart plan from (q0, world omega, world alpha) to the target (qT on the same
// hemisphere as q0, vT = R_T^T omega_T): frame, axes, duration and the certified peaks.
struct ChartPlan {
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();
  std::array<detail::Profile, 3> axes{};
  double T = 0.0;
  detail::Peaks peaks{};
  int attempts = 0;
};

bool plan_chart(const Eigen::Quaterniond& q0, const Eigen::Vector3d& omega, const Eigen::Vector3d& alpha,
                const Eigen::Quaterniond& qT, const Eigen::Vector3d& vT_world, const Limits& limits,
                const detail::Peaks& limit, int attempts, ChartPlan& out) noexcept {
  // Chart at the target (header): e0, e0' = A omega_b, e0'' = A (alpha_b - J' e0').
  const Eigen::Matrix3d R0 = to_matrix(q0);
  const Eigen::Vector3d e0 = to_rotvec(qT.conjugate() * q0);
  const Eigen::Matrix3d Ainv = c2::right_jacobian_inverse(e0);
  const Eigen::Vector3d de0 = Ainv * (R0.transpose() * omega);
  const Eigen::Vector3d curvature = c2::rotvec_motion(e0, de0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()).alpha;
  const Eigen::Vector3d dde0 = Ainv * (R0.transpose() * alpha - curvature);
  const Eigen::Vector3d vT = to_matrix(qT).transpose() * vT_world;

  const Eigen::Matrix3d M = make_frame(e0, de0, dde0, vT);
  Chart c{M.transpose() * e0, M.transpose() * de0, M.transpose() * dde0, M.transpose() * vT};
  // Rounding noise across the line of the target is removed (|change| <= 1e-12 relative).
  for (int i = 1; i < 3; ++i) {
    if (std::abs(c.v0(i)) <= 1e-12 * c.v0.norm()) c.v0(i) = 0.0;
    if (std::abs(c.a0(i)) <= 1e-12 * c.a0.norm()) c.a0(i) = 0.0;
    if (std::abs(c.vT(i)) <= 1e-12 * c.vT.norm()) c.vT(i) = 0.0;
    if (std::abs(c.x0(i)) <= 1e-12 * c.x0.norm()) c.x0(i) = 0.0;
  }
  // Certify and scale: after a failed bound the chart limits are lowered (V by kShrinkV, A and J
  // by kShrink) and the plan redone.
  // The start's own curvature terms over a limit: no chart plan can be certified (bound.hpp).
  const detail::Peaks cs = detail::curvature_at(c.x0, c.v0, c.a0);
  if (!(cs.omega <= limit.omega && cs.alpha <= limit.alpha && cs.jerk <= limit.jerk)) return false;
  std::array<detail::Profile, 3> axes{};
  Scale sc;
  for (int k = 0; k < attempts; ++k) {
    out.attempts = k + 1;
    const double T = plan_axes(c, limits, sc, axes);
    if (T >= 0.0) {
      const detail::Peaks p = detail::certify(axes, T, limit);
      if (p.omega <= limit.omega && p.alpha <= limit.alpha && p.jerk <= limit.jerk) {
        out.frame = M;
        out.axes = axes;
        out.T = T;
        out.peaks = p;
        return true;
      }
      // Lower chart limits do not lower the curvature terms: far over, the fallback is better.
      if (std::max({p.omega / limit.omega, p.alpha / limit.alpha, p.jerk / limit.jerk}) > kHopeless) return false;
    }
    // Larger cuts make the motion longer and its curvature terms larger (measured): modest steps.
    sc.v *= kShrinkV;
    sc.a *= kShrink;
    sc.j *= kShrink;
  }
  return false;
}

}  // namespace

Result Generator::update(const State& current, const Target& target) noexcept {
  if (!finite(current.q) || !current.omega.allFinite() || !current.alpha.allFinite() || !finite(target.q) ||
      !target.omega.allFinite() || current.q.norm() == 0.0 || target.q.norm() == 0.0) {
    return Result::invalid_input;
  }
  const double V = limits_.max_velocity, A = limits_.max_acceleration, J = limits_.max_jerk;
  const Eigen::Quaterniond q0 = current.q.normalized();
  Eigen::Quaterniond qT = target.q.normalized();
  if (qT.dot(q0) < 0.0) qT.coeffs() = -qT.coeffs();
  Result result = Result::ok;
  Eigen::Vector3d omega_T = target.omega;
  if (omega_T.norm() > V) {
    omega_T *= V / omega_T.norm();
    result = Result::target_clamped;
  }
  const double w0 = current.omega.norm(), a0n = current.alpha.norm();
  const bool outside = w0 > V * (1.0 + kTol) || a0n > A * (1.0 + kTol) ||
                       (current.omega + current.alpha * (a0n / (2.0 * J))).norm() > V * (1.0 + kTol);
  if (outside) result = Result::recovering;
  const detail::Peaks limit{outside ? INFINITY : V * (1.0 + kTol), std::max(A, a0n) * (1.0 + kTol), J * (1.0 + kTol)};
  ChartPlan plan;
  if (plan_chart(q0, current.omega, current.alpha, qT, omega_T, limits_, limit, kAttempts, plan)) {
    stops_[stop_index_].duration = 0.0;  // no stop, no spin (their other fields are unused then)
    stops_[stop_index_].spin.n = 0;
    chart_q_ = qT;
  } else {
    // Fallback (src/online/stop.hpp): stop in the world frame (exact peaks), then the chart plan
    // from rest, which starts on the line through the target.
    const int tried = plan.attempts;
    detail::Stop& stop = stops_[1 - stop_index_];
    detail::StopPeaks sp;
    if (!detail::plan_stop(q0, current.omega, current.alpha, A, J, stop, sp)) return Result::uncertified;
    const detail::Peaks rest_limit{V * (1.0 + kTol), A * (1.0 + kTol), J * (1.0 + kTol)};
    Eigen::Vector3d w_chart = omega_T;
    stop.spin.n = 0;
    const double wT = omega_T.norm();
    if (wT > 0.0) {
      // A moving target: rest to rest to q_pre, behind the target on its own great circle, then the
      // 1-D spin-up about the target's world axis that ends at (qT, omega_T) (stop.hpp).
      stop.spin_axis = omega_T / wT;
      detail::plan_velocity_change(0.0, 0.0, wT, A, J, stop.spin);
      stop.q_pre = from_rotvec(-stop.spin.p[stop.spin.n] * stop.spin_axis) * qT;
      w_chart = Eigen::Vector3d::Zero();
    }
    // The brake may cruise on to the point of its circle nearest the chart's goal (stop.hpp).
    (void)detail::aim_brake(stop, wT > 0.0 ? stop.q_pre : qT, V, A, J, sp);
    if (!(sp.omega <= limit.omega && sp.alpha <= limit.alpha && sp.jerk <= limit.jerk)) return Result::uncertified;
    Eigen::Quaterniond qb = stop.qs;
    if (stop.brake.n > 0) qb = from_rotvec(stop.brake.p[stop.brake.n] * stop.n) * stop.qs;
    if (qT.dot(qb) < 0.0) qT.coeffs() = -qT.coeffs();
    if (wT > 0.0 && stop.q_pre.dot(qb) < 0.0) stop.q_pre.coeffs() = -stop.q_pre.coeffs();
    const Eigen::Quaterniond q_chart = wT > 0.0 ? stop.q_pre : qT;
    if (!plan_chart(qb, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), q_chart, w_chart, limits_, rest_limit,
                    kAttempts, plan)) {
      return Result::uncertified;
    }
    if (stop.spin.n > 0) {  // the spin-up's exact peaks (|omega| reaches |omega_T| at its end)
      const detail::Peaks spin = detail::profile_peaks(stop.spin, 0.0, stop.spin.duration());
      sp.omega = std::max(sp.omega, spin.omega);
      sp.alpha = std::max(sp.alpha, spin.alpha);
      sp.jerk = std::max(sp.jerk, spin.jerk);
    }
    plan.attempts += tried;
    plan.peaks = {std::max(plan.peaks.omega, sp.omega), std::max(plan.peaks.alpha, sp.alpha),
                  std::max(plan.peaks.jerk, sp.jerk)};
    stop_index_ = 1 - stop_index_;
    chart_q_ = q_chart;
  }
  axis_ = plan.axes;
  chart_duration_ = plan.T;
  const detail::Stop& stop_ = stops_[stop_index_];
  duration_ = stop_.duration + plan.T + stop_.spin.duration();
  frame_ = plan.frame;
  target_q_ = qT;
  target_rate_ = to_matrix(qT).transpose() * omega_T;
  certificate_ = {plan.peaks.omega, plan.peaks.alpha, plan.peaks.jerk, plan.attempts, stop_.duration > 0.0};
  return result;
}

State Generator::at(double t) const noexcept {
  State s;
  if (!(t < duration_)) {
    // The target moving at its rate: q_T Exp(vT (t - T)), world omega constant.
    const double dt = std::isfinite(t) ? t - duration_ : 0.0;
    s.q = target_q_ * from_rotvec(target_rate_ * dt);
    s.omega = to_matrix(s.q) * target_rate_;
    return s;
  }
  const detail::Stop& stop_ = stops_[stop_index_];
  if (t < stop_.duration) return detail::sample_stop(stop_, t);
  const double tc = std::max(t - stop_.duration, 0.0);
  if (stop_.spin.n > 0 && tc >= chart_duration_) {
    const detail::Sample p = detail::sample(stop_.spin, tc - chart_duration_);
    s.q = from_rotvec(p.p * stop_.spin_axis) * stop_.q_pre;
    s.omega = p.v * stop_.spin_axis;
    s.alpha = p.a * stop_.spin_axis;
    s.jerk = p.j * stop_.spin_axis;
    return s;
  }
  Eigen::Vector3d x, v, a, z;
  for (int i = 0; i < 3; ++i) {
    const detail::Sample p = detail::sample(axis_[i], tc);
    x(i) = p.p;
    v(i) = p.v;
    a(i) = p.a;
    z(i) = p.j;
  }
  const Eigen::Vector3d e = frame_ * x;
  const c2::Motion m = c2::rotvec_motion(e, frame_ * v, frame_ * a, frame_ * z);
  s.q = chart_q_ * from_rotvec(e);
  const Eigen::Matrix3d R = to_matrix(s.q);
  s.omega = R * m.omega;
  s.alpha = R * m.alpha;
  s.jerk = R * m.jerk;
  return s;
}

double Generator::duration() const noexcept { return duration_; }
const Limits& Generator::limits() const noexcept { return limits_; }

}  // namespace rotrax::online
