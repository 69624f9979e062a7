// The stop of the online generator's fallback; the derivation is in stop.hpp.
#include "stop.hpp"

#include <algorithm>
#include <cmath>

#include "profile.hpp"
#include "rotrax/math/rotation.hpp"

namespace rotrax::online::detail {
namespace {

Eigen::Vector3d settle_omega(const Stop& s, double t) noexcept { return s.w0 + (s.a * t - 0.5 * s.j * t * t) * s.u; }

// One sixth-order Magnus step of length dt from (t0, q) (stop.hpp). Rotation vectors: the Lie
// bracket of so(3) is the cross product.
Eigen::Quaterniond magnus(const Stop& s, double t0, double dt, const Eigen::Quaterniond& q) noexcept {
  constexpr double c = 0.38729833462074170;  // sqrt(15) / 10
  const Eigen::Vector3d w1 = settle_omega(s, t0 + dt * (0.5 - c)), w2 = settle_omega(s, t0 + 0.5 * dt),
                        w3 = settle_omega(s, t0 + dt * (0.5 + c));
  const Eigen::Vector3d a1 = dt * w2, a2 = (dt * 1.2909944487358056) * (w3 - w1),  // sqrt(15) / 3
      a3 = (dt * 10.0 / 3.0) * (w3 - 2.0 * w2 + w1);
  const Eigen::Vector3d c1 = a1.cross(a2), c2 = (-1.0 / 60.0) * a1.cross(2.0 * a3 + c1);
  const Eigen::Vector3d theta = a1 + a3 / 12.0 + (1.0 / 240.0) * (-20.0 * a1 - a3 + c1).cross(a2 + c2);
  return (from_rotvec(theta) * q).normalized();
}

}  // namespace

bool plan_stop(const Eigen::Quaterniond& q0, const Eigen::Vector3d& omega0, const Eigen::Vector3d& alpha0, double A,
               double J, Stop& out, StopPeaks& peaks) noexcept {
  // Every field is set (the knots up to `steps` below): no zeroing of the knots per update.
  out.w0 = omega0;
  out.u = Eigen::Vector3d::UnitX();
  out.a = out.j = out.tau = out.h = 0.0;
  out.steps = 0;
  out.n = Eigen::Vector3d::UnitX();
  out.brake = Profile{};
  out.spin = Profile{};
  out.knots[0] = q0;
  const double a = alpha0.norm();
  Eigen::Quaterniond qs = q0;
  Eigen::Vector3d ws = omega0;
  peaks = {omega0.norm(), 0.0, 0.0};
  if (a > 0.0) {
    out.u = alpha0 / a;
    out.a = a;
    out.j = J;
    out.tau = a / J;
    ws = omega0 + (0.5 * a * out.tau) * out.u;
    // Steps: a first guess from the sweep, then (order 6: error ~ h^6 over the settle) the count
    // the step-doubling estimate asks for, at most twice, at most kMaxSteps.
    const double sweep = out.tau * std::max(omega0.norm(), ws.norm());
    if (!(sweep <= kMaxSweep)) return false;  // beyond what kMaxSteps steps hold (measured)
    const double tol = kIntegrationTol * std::max(1.0, sweep);
    double want = sweep / kStepAngle;
    double error = INFINITY;
    for (int round = 0; round < 3 && !(error <= tol); ++round) {
      if (round > 0) {
        if (out.steps == Stop::kMaxSteps) break;
        want = out.steps * 1.25 * std::pow(error / tol, 1.0 / 6.0);
        if (want > 1.2 * Stop::kMaxSteps) break;  // the error model says kMaxSteps will not do
      }
      int n = static_cast<int>(std::min(std::ceil(want), double{Stop::kMaxSteps}));
      n = std::clamp(n + (n & 1), 2, Stop::kMaxSteps);
      out.steps = n;
      out.h = out.tau / n;
      Eigen::Quaterniond q = q0, coarse = q0;
      for (int k = 0; k < n; ++k) {
        if (k % Stop::kStride == 0) out.knots[k / Stop::kStride] = q;
        if (k % 2 == 0) coarse = magnus(out, out.h * k, 2.0 * out.h, coarse);
        q = magnus(out, out.h * k, out.h, q);
      }
      out.qs = q;
      error = angular_distance(q, coarse) / 63.0;
    }
    if (!(error <= tol)) return false;
    qs = out.qs;
    peaks = {std::max(omega0.norm(), ws.norm()), a, J};
  }
  out.qs = qs;
  const double w = ws.norm();
  if (w > 0.0) {
    out.n = ws / w;
    plan_velocity_change(w, 0.0, 0.0, A, J, out.brake);
    for (int k = 0; k <= out.brake.n; ++k) peaks.alpha = std::max(peaks.alpha, std::abs(out.brake.a[k]));
    if (out.brake.n > 0) peaks.jerk = std::max(peaks.jerk, J);
  }
  out.duration = out.tau + out.brake.duration();
  return std::isfinite(out.duration) && out.qs.coeffs().allFinite() && std::isfinite(out.brake.p[out.brake.n]);
}

State sample_stop(const Stop& s, double t) noexcept {
  State r;
  t = std::clamp(t, 0.0, s.duration);
  if (t < s.tau) {
    // From the stored knot before t: the full steps update() took (the same arithmetic, so the
    // same values), then one partial step.
    const int k = std::min(static_cast<int>(t / s.h), s.steps - 1);
    int i = k - k % Stop::kStride;
    Eigen::Quaterniond q = s.knots[i / Stop::kStride];
    for (; i < k; ++i) q = magnus(s, s.h * i, s.h, q);
    r.q = magnus(s, s.h * k, t - s.h * k, q);
    r.omega = settle_omega(s, t);
    r.alpha = (s.a - s.j * t) * s.u;
    r.jerk = -s.j * s.u;
    return r;
  }
  const Sample p = sample(s.brake, t - s.tau);
  r.q = from_rotvec(p.p * s.n) * s.qs;
  r.omega = p.v * s.n;
  r.alpha = p.a * s.n;
  r.jerk = p.j * s.n;
  return r;
}

}  // namespace rotrax::online::detail
