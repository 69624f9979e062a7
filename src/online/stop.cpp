// The stop of the online generator's fallback; the derivation is in stop.hpp.
#include "stop.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "profile.hpp"
#include "rotrax/math/rotation.hpp"

namespace rotrax::online::detail {
namespace {

Eigen::Vector3d settle_omega(const Stop& s, double t) noexcept { return s.w0 + (s.a * t - 0.5 * s.j * t * t) * s.u; }

// The settle in the orthonormal right-handed basis (u, e1, e2), e1 along the part of omega_0
// across u, e2 = u x e1: omega(t) = (w_par + s(t)) u + w_perp e1, s(t) = a t - j t^2 / 2. A pure
// function of the Stop, so update() and at() build the same basis and step with the same arithmetic.
struct Basis {
  Eigen::Vector3d u, e1, e2;
  double w_par, w_perp;
};

Basis basis_of(const Stop& s) noexcept {
  Basis b;
  b.u = s.u;
  b.w_par = s.w0.dot(s.u);
  const Eigen::Vector3d perp = s.w0 - b.w_par * s.u;
  b.w_perp = perp.norm();
  b.e1 = b.w_perp > 0.0 ? Eigen::Vector3d(perp / b.w_perp) : s.u.unitOrthogonal();
  b.e2 = s.u.cross(b.e1);
  return b;
}

// Exp of a rotation vector theta as a unit quaternion (cos(h), sin(h)/h v), v = theta / 2,
// h = |v|: for h^2 <= kSeriesZ (every full step of at most 1 rad and the step-doubling steps of at
// most 2 rad) by the even series in z = h^2 below, else by sqrt, sin and cos.
constexpr double kSeriesZ = 1.0;

struct Quat {
  double w, x, y, z;
};

// cos(h) and sin(h)/h as series in z = h^2, through z^9 and z^8: for z <= 1 the first terms left
// out, z^10 / 20! < 5e-19 and z^9 / 19! < 9e-18, are below rounding. No sqrt, division or call.
inline Quat exp_series(double vx, double vy, double vz) noexcept {
  const double z = vx * vx + vy * vy + vz * vz;
  constexpr double c2 = -1.0 / 2.0, c4 = 1.0 / 24.0, c6 = -1.0 / 720.0, c8 = 1.0 / 40320.0, c10 = -1.0 / 3628800.0,
                   c12 = 1.0 / 479001600.0, c14 = -1.0 / 87178291200.0, c16 = 1.0 / 20922789888000.0,
                   c18 = -1.0 / 6402373705728000.0;
  constexpr double s2 = -1.0 / 6.0, s4 = 1.0 / 120.0, s6 = -1.0 / 5040.0, s8 = 1.0 / 362880.0, s10 = -1.0 / 39916800.0,
                   s12 = 1.0 / 6227020800.0, s14 = -1.0 / 1307674368000.0, s16 = 1.0 / 355687428096000.0;
  const double cs =
      1.0 + z * (c2 + z * (c4 + z * (c6 + z * (c8 + z * (c10 + z * (c12 + z * (c14 + z * (c16 + z * c18))))))));
  const double k = 1.0 + z * (s2 + z * (s4 + z * (s6 + z * (s8 + z * (s10 + z * (s12 + z * (s14 + z * s16)))))));
  return {cs, k * vx, k * vy, k * vz};
}

Quat exp_libm(double vx, double vy, double vz) noexcept {
  const double h = std::sqrt(vx * vx + vy * vy + vz * vz);
  const double k = std::sin(h) / h;
  return {std::cos(h), k * vx, k * vy, k * vz};
}

// Half the exponent theta of one sixth-order Magnus step of length dt from t0 (stop.hpp), in the
// world frame. Computed in the basis (u, e1, e2), where every term has a closed form: with
// tm = t0 + dt / 2 and x = sqrt(15) / 10 dt (the Gauss nodes are tm and tm -+ x), s is quadratic,
// so w3 - w1 = 2 x s'(tm) u and w3 - 2 w2 + w1 = -j x^2 u: a1 = (p, q, 0), a2 = (beta, 0, 0),
// a3 = (gamma, 0, 0) with p = dt (w_par + s(tm)), q = dt w_perp, beta = sqrt(15)/3 dt 2 x s'(tm),
// gamma = -10/3 dt j x^2; then c1 = a1 x a2 = (0, 0, -q beta),
// c2 = -(a1 x (2 a3 + c1)) / 60 = (q^2 beta, -p q beta, 2 q gamma) / 60 and
// theta = a1 + a3 / 12 + (-20 a1 - a3 + c1) x (a2 + c2) / 240 (X = -20 a1 - a3 + c1, Y = a2 + c2;
// the cross product of coordinates in a right-handed orthonormal basis). The vector formula of
// stop.hpp, to rounding; exact when w_perp = 0 (stop_test.cpp checks the closed form).
struct Half {
  double x, y, z;
};
inline Half half_exponent(const Stop& s, const Basis& b, double t0, double dt) noexcept {
  const double tm = t0 + 0.5 * dt, x = 0.38729833462074170 * dt;  // sqrt(15) / 10
  const double p = dt * (b.w_par + (s.a * tm - 0.5 * s.j * tm * tm)), qq = dt * b.w_perp;
  const double beta = (1.2909944487358056 * dt) * (2.0 * x * (s.a - s.j * tm));  // sqrt(15) / 3
  const double gamma = (-10.0 / 3.0 * dt) * (s.j * x * x);
  const double X0 = -20.0 * p - gamma, X1 = -20.0 * qq, X2 = -qq * beta;
  const double Y0 = beta + qq * qq * beta / 60.0, Y1 = -p * qq * beta / 60.0, Y2 = qq * gamma / 30.0;
  const double t0c = 0.5 * (p + gamma / 12.0 + (X1 * Y2 - X2 * Y1) / 240.0);
  const double t1c = 0.5 * (qq + (X2 * Y0 - X0 * Y2) / 240.0);
  const double t2c = 0.5 * ((X0 * Y1 - X1 * Y0) / 240.0);
  return {t0c * b.u.x() + t1c * b.e1.x() + t2c * b.e2.x(), t0c * b.u.y() + t1c * b.e1.y() + t2c * b.e2.y(),
          t0c * b.u.z() + t1c * b.e1.z() + t2c * b.e2.z()};
}

inline Quat step_exp(const Stop& s, const Basis& b, double t0, double dt) noexcept {
  const Half v = half_exponent(s, b, t0, dt);
  if (v.x * v.x + v.y * v.y + v.z * v.z <= kSeriesZ) return exp_series(v.x, v.y, v.z);
  return exp_libm(v.x, v.y, v.z);
}

inline Eigen::Quaterniond times(const Quat& e, const Eigen::Quaterniond& q) noexcept {
  return Eigen::Quaterniond(e.w, e.x, e.y, e.z) * q;
}

// One Magnus step, Exp(theta) q. Not normalised: update() and at() normalise at the stored knots
// and at the end, and at() redoes the steps update() took with the same arithmetic (update()
// computes their exponents in a vectorised loop: the same operations on each element, and no
// contraction into fused multiply-adds on the baseline x86-64 target, so the same values; a
// target with FMA could contract the two loops differently: then they agree to rounding).
Eigen::Quaterniond magnus(const Stop& s, const Basis& b, double t0, double dt, const Eigen::Quaterniond& q) noexcept {
  return times(step_exp(s, b, t0, dt), q);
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
    const Basis b = basis_of(out);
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
      // The exponents of the n fine and n / 2 coarse steps do not depend on q: computed first, in a
      // loop without branches or calls (the compiler vectorises it; 15 KB of stack), the few over
      // kSeriesZ redone by sin and cos, then the products in order. Measured (scratch harness, CPU
      // time, 300 settles of 100-400 rad): 17.7 ns per step, 34 in one scalar loop, 58 before the basis.
      const int m = n + n / 2;
      std::array<double, Stop::kMaxSteps * 3 / 2> ew, ex, ey, ez, zz;
      for (int i = 0; i < m; ++i) {
        const bool fine = i < n;
        const double t0 = fine ? out.h * i : 2.0 * out.h * (i - n), dt = fine ? out.h : 2.0 * out.h;
        const Half v = half_exponent(out, b, t0, dt);
        const Quat e = exp_series(v.x, v.y, v.z);
        zz[i] = v.x * v.x + v.y * v.y + v.z * v.z;
        ew[i] = e.w;
        ex[i] = e.x;
        ey[i] = e.y;
        ez[i] = e.z;
      }
      for (int i = 0; i < m; ++i) {
        if (zz[i] > kSeriesZ) {
          const bool fine = i < n;
          const Quat e = step_exp(out, b, fine ? out.h * i : 2.0 * out.h * (i - n), fine ? out.h : 2.0 * out.h);
          ew[i] = e.w;
          ex[i] = e.x;
          ey[i] = e.y;
          ez[i] = e.z;
        }
      }
      Eigen::Quaterniond q = q0, coarse = q0;
      for (int k = 0; k < n; ++k) {
        if (k % Stop::kStride == 0) out.knots[k / Stop::kStride] = q = q.normalized();
        if (k % 2 == 0) coarse = times({ew[n + k / 2], ex[n + k / 2], ey[n + k / 2], ez[n + k / 2]}, coarse);
        q = times({ew[k], ex[k], ey[k], ez[k]}, q);
      }
      out.qs = q.normalized();
      error = angular_distance(out.qs, coarse.normalized()) / 63.0;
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

bool aim_brake(Stop& s, const Eigen::Quaterniond& goal, double V, double A, double J, StopPeaks& peaks) noexcept {
  if (s.brake.n == 0) return false;
  const double w = s.brake.v[0], brake_angle = s.brake.p[s.brake.n];
  if (!(w > 0.0 && w <= V * (1.0 + 1e-10))) return false;  // (a start outside the limits brakes at once)
  const Eigen::Quaterniond g = goal.normalized() * s.qs.conjugate();
  const double c = g.w(), sn = s.n.dot(g.vec());
  const auto angle_at = [&](double phi) {
    return 2.0 * std::acos(std::min(1.0, std::abs(std::cos(0.5 * phi) * c + std::sin(0.5 * phi) * sn)));
  };
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const double nearest = 2.0 * std::atan2(sn, c);
  const double phi = nearest + kTwoPi * std::ceil((brake_angle - nearest) / kTwoPi);
  double best = s.brake.duration() + rest_to_rest_time(angle_at(brake_angle), V, A, J);
  // At phi the scalar part is largest, sqrt(c^2 + s^2) (phi / 2 = atan2(s, c) mod pi).
  const double rest = rest_to_rest_time(2.0 * std::acos(std::min(1.0, std::sqrt(c * c + sn * sn))), V, A, J);
  // Any motion from (0, w) to (phi, 0) takes at least the brake alone and phi / V.
  if (!(std::max(s.brake.duration(), phi / V) + rest < best)) return false;
  Request r;
  r.v0 = w;
  r.pT = phi;
  r.vlo = -V;
  r.vhi = V;
  r.A = A;
  r.J = J;
  Profile candidate, chosen;
  double vc_chosen = 0.0;
  for (const double vc : {w, V}) {
    if (plan_cruise_profile(r, vc, candidate) && candidate.duration() + rest < best) {
      best = candidate.duration() + rest;
      chosen = candidate;
      vc_chosen = vc;
    }
  }
  if (vc_chosen == 0.0) return false;
  s.brake = chosen;
  s.duration = s.tau + s.brake.duration();
  peaks.omega = std::max(peaks.omega, vc_chosen);
  for (int k = 0; k <= s.brake.n; ++k) peaks.alpha = std::max(peaks.alpha, std::abs(s.brake.a[k]));
  peaks.jerk = std::max(peaks.jerk, J);
  return true;
}

State sample_stop(const Stop& s, double t) noexcept {
  State r;
  t = std::clamp(t, 0.0, s.duration);
  if (t < s.tau) {
    // From the stored knot before t: the full steps update() took (the same arithmetic, so the
    // same values), then one partial step.
    const int k = std::min(static_cast<int>(t / s.h), s.steps - 1);
    int i = k - k % Stop::kStride;
    const Basis b = basis_of(s);
    Eigen::Quaterniond q = s.knots[i / Stop::kStride];
    for (; i < k; ++i) q = magnus(s, b, s.h * i, s.h, q);
    r.q = magnus(s, b, s.h * k, t - s.h * k, q).normalized();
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
