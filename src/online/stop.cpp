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

// The same step for omega(t) = w_par u + w_perp e1 + s(t) u with any s, from its values s1, s2, s3
// at the Gauss nodes: a2 = sqrt(15)/3 dt (s3 - s1) u, a3 = 10/3 dt (s3 - 2 s2 + s1) u (the general
// formulas of stop.hpp; for the settle's quadratic s they are beta and gamma above). The turn uses
// it within one phase of its speed change, where s is a quadratic (exact node differences).
inline Half half_exponent_nodes(const Basis& b, double dt, double s1, double s2, double s3) noexcept {
  const double p = dt * (b.w_par + s2), qq = dt * b.w_perp;
  const double beta = (1.2909944487358056 * dt) * (s3 - s1);
  const double gamma = (10.0 / 3.0 * dt) * (s3 - 2.0 * s2 + s1);
  const double X0 = -20.0 * p - gamma, X1 = -20.0 * qq, X2 = -qq * beta;
  const double Y0 = beta + qq * qq * beta / 60.0, Y1 = -p * qq * beta / 60.0, Y2 = qq * gamma / 30.0;
  const double t0c = 0.5 * (p + gamma / 12.0 + (X1 * Y2 - X2 * Y1) / 240.0);
  const double t1c = 0.5 * (qq + (X2 * Y0 - X0 * Y2) / 240.0);
  const double t2c = 0.5 * ((X0 * Y1 - X1 * Y0) / 240.0);
  return {t0c * b.u.x() + t1c * b.e1.x() + t2c * b.e2.x(), t0c * b.u.y() + t1c * b.e1.y() + t2c * b.e2.y(),
          t0c * b.u.z() + t1c * b.e1.z() + t2c * b.e2.z()};
}

inline Quat exp_of(const Half& v) noexcept {
  if (v.x * v.x + v.y * v.y + v.z * v.z <= kSeriesZ) return exp_series(v.x, v.y, v.z);
  return exp_libm(v.x, v.y, v.z);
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

// The turn's basis: u = d, e1 along the part of ws across d.
Basis basis_of_turn(const Stop& s) noexcept {
  Basis b;
  b.u = s.d;
  b.w_par = s.ws.dot(s.d);
  const Eigen::Vector3d perp = s.ws - b.w_par * s.d;
  b.w_perp = perp.norm();
  b.e1 = b.w_perp > 0.0 ? Eigen::Vector3d(perp / b.w_perp) : s.d.unitOrthogonal();
  b.e2 = s.d.cross(b.e1);
  return b;
}

// Step j of the turn: its phase, start time and length (the steps of a phase are equal and never
// straddle a phase switch, so s is one quadratic over each step).
struct TurnStep {
  int k;          // phase
  double t0, dt;  // start (turn time) and length
};
inline TurnStep turn_step(const Stop& s, int j) noexcept {
  int k = 0;
  while (k + 1 < s.turn.n && j >= s.turn_first[k + 1]) ++k;
  return {k, s.turn.t[k] + (j - s.turn_first[k]) * s.turn_h[k], s.turn_h[k]};
}

// One Magnus step of the turn over [t0, t0 + dt] within phase k, Exp(theta) q; s at the nodes
// from the phase's own quadratic, v_k + a_k tau + j_k tau^2 / 2.
inline Quat turn_exp(const Stop& s, const Basis& b, int k, double t0, double dt) noexcept {
  const double tm = t0 + 0.5 * dt - s.turn.t[k], x = 0.38729833462074170 * dt;  // sqrt(15) / 10
  const double v = s.turn.v[k], a = s.turn.a[k], j = s.turn.j[k];
  const auto at = [&](double tau) { return v + tau * (a + 0.5 * tau * j); };
  return exp_of(half_exponent_nodes(b, dt, at(tm - x), at(tm), at(tm + x)));
}

// Integrates the turn from qs with its steps (turn_first, turn_h): the knots and qe; with `error`,
// the same with steps twice as long (pairs within each phase: every phase has an even count) and
// the step-doubling estimate |q_h - q_2h| / 63.
void integrate_turn(Stop& s, double* error) noexcept {
  const Basis b = basis_of_turn(s);
  const int n = s.turn_first[s.turn.n];
  Eigen::Quaterniond q = s.qs, coarse = s.qs;
  for (int j = 0; j < n; ++j) {
    if (j % Stop::kStride == 0) s.turn_knots[j / Stop::kStride] = q = q.normalized();
    const TurnStep st = turn_step(s, j);
    if (error != nullptr && j % 2 == 0) coarse = times(turn_exp(s, b, st.k, st.t0, 2.0 * st.dt), coarse);
    q = times(turn_exp(s, b, st.k, st.t0, st.dt), q);
  }
  s.qe = q.normalized();
  if (error != nullptr) *error = angular_distance(s.qe, coarse.normalized()) / 63.0;
}

// Sets the turn's steps: each phase k gets an even count >= 2 of equal steps, about its sweep
// (duration times the larger end |omega|) over kStepAngle times `factor`; false above kMaxSteps.
bool set_turn_steps(Stop& s, double factor) noexcept {
  const double w = std::max(s.ws.norm(), s.we.norm());
  int first = 0;
  for (int k = 0; k < s.turn.n; ++k) {
    const double T = s.turn.t[k + 1] - s.turn.t[k];
    const double want = std::ceil(factor * T * w / kStepAngle);
    if (!(want <= Stop::kMaxSteps)) return false;
    int m = std::max(2, static_cast<int>(want));
    m += m & 1;
    s.turn_first[k] = first;
    s.turn_h[k] = T / m;
    first += m;
    if (first > Stop::kMaxSteps) return false;
  }
  s.turn_first[s.turn.n] = first;
  return true;
}

}  // namespace

bool plan_turn(Stop& s, const Eigen::Quaterniond& goal, double V, double A, double J, double budget,
               StopPeaks& peaks) noexcept {
  s.turned = false;
  s.ws = s.w0 + (0.5 * s.a * s.tau) * s.u;  // the end of the settle (w0 itself without one)
  const double w = s.ws.norm();
  if (!(w > 0.0 && w <= V * (1.0 + 1e-10))) return false;
  Eigen::Quaterniond g = goal.normalized();
  // The world axis m of the geodesic from q to the goal (q_goal = Exp(dist m) q).
  const auto axis_to_goal = [&](const Eigen::Quaterniond& q, double* dist) {
    Eigen::Quaterniond r = g * q.conjugate();
    if (r.w() < 0.0) r.coeffs() = -r.coeffs();
    const Eigen::Vector3d v = to_rotvec(r);
    *dist = v.norm();
    return *dist > 0.0 ? Eigen::Vector3d(v / *dist) : Eigen::Vector3d::Zero();
  };
  double dist = 0.0;
  Eigen::Vector3d m = axis_to_goal(s.qs, &dist);
  // The end's line m solves m = F(m) (F: plan and integrate the turn to c m, c = ws . m, and take
  // the axis from its end to the goal). Broyden's method on x in R^3 (m = x / |x|, the residual
  // G(x) = F(m) - x), started as the fixed-point iteration (inverse Jacobian -I), at most
  // kTurnIterations evaluations of F.
  bool converged = false;
  double factor = 1.0;
  Eigen::Vector3d x = m, x_prev = m, g_prev = Eigen::Vector3d::Zero();
  Eigen::Matrix3d H = -Eigen::Matrix3d::Identity();
  for (int it = 0; it < kTurnIterations && !converged; ++it) {
    m = x.normalized();
    const double c = s.ws.dot(m);
    if (!(c > 0.0) || !(dist > 0.0)) return false;  // moving away from the goal: the brake
    s.we = c * m;
    const Eigen::Vector3d dw = s.we - s.ws;
    const double change = dw.norm();
    if (!(change > 1e-12 * w)) return false;  // already on the line (the chart plan takes it)
    s.d = dw / change;
    plan_velocity_change(0.0, 0.0, change, A, J, s.turn);
    if (it == 0) {
      // The steps: from the sweep, then as the step-doubling estimate asks (order 6), at most twice.
      const double tol = kIntegrationTol * std::max(1.0, s.turn.duration() * w);
      double error = INFINITY;
      for (int round = 0; round < 3 && !(error <= tol); ++round) {
        if (round > 0) factor *= 1.25 * std::pow(error / tol, 1.0 / 6.0);
        if (!set_turn_steps(s, factor)) return false;
        integrate_turn(s, &error);
      }
      if (!(error <= tol)) return false;
    } else {
      if (!set_turn_steps(s, factor)) return false;
      integrate_turn(s, nullptr);
    }
    const Eigen::Vector3d m_new = axis_to_goal(s.qe, &dist);
    if (it == 0) {
      // Not worth iterating when the settle, this turn and the time-optimal 1-D motion from its
      // end (dist, c) to rest already take the budget (the iteration changes them a little).
      Request r;
      r.p0 = -dist;
      r.v0 = c;
      r.vlo = -V;
      r.vhi = V;
      r.A = A;
      r.J = J;
      Profile line;
      if (!plan_profile(r, line) || !(s.tau + s.turn.duration() + line.duration() < budget)) return false;
    }
    converged = (m_new - m).norm() <= 1e-13;
    const Eigen::Vector3d res = m_new - x;
    if (it > 0) {
      const Eigen::Vector3d dx = x - x_prev, dg = res - g_prev;
      const double dd = dg.squaredNorm();
      if (dd > 0.0) H += (dx - H * dg) * (dg.transpose() / dd);
    }
    x_prev = x;
    g_prev = res;
    x = x - H * res;
    if (!x.allFinite() || !(x.norm() > 0.0)) return false;
  }
  if (!converged) return false;
  // The end on the line: we along the axis from qe to the goal (to 1e-13; plan_chart removes the
  // rest as rounding noise, 1e-12 relative), and a final step-doubling check of these steps.
  double error = INFINITY;
  integrate_turn(s, &error);
  if (!(error <= kIntegrationTol * std::max(1.0, s.turn.duration() * w))) return false;
  // Peaks (exact): |omega| <= max(|w0|, |ws|) over the settle, then |ws + s d| over the turn is
  // at most max(|ws|, |we|) = |ws| (s increases from 0 to |we - ws|: one segment, a norm is
  // convex); alpha = s' d, jerk = s'' d.
  peaks = {std::max(s.w0.norm(), w), s.a, s.a > 0.0 ? J : 0.0};
  for (int k = 0; k <= s.turn.n; ++k) peaks.alpha = std::max(peaks.alpha, std::abs(s.turn.a[k]));
  if (s.turn.n > 0) peaks.jerk = J;
  s.turned = std::isfinite(s.turn.duration()) && s.qe.coeffs().allFinite();
  return s.turned;
}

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
  out.turned = false;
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
  if (s.turned) {
    // The turn: from the knot before t, the steps update() took (the same arithmetic), then one
    // partial step within the phase of t.
    const double tt = t - s.tau;
    int k = 0;
    while (k + 1 < s.turn.n && tt >= s.turn.t[k + 1]) ++k;
    const int in_phase = s.turn_first[k + 1] - s.turn_first[k];
    const int j = s.turn_first[k] + std::clamp(static_cast<int>((tt - s.turn.t[k]) / s.turn_h[k]), 0, in_phase - 1);
    const Basis b = basis_of_turn(s);
    int i = j - j % Stop::kStride;
    Eigen::Quaterniond q = s.turn_knots[i / Stop::kStride];
    for (; i < j; ++i) {
      const TurnStep st = turn_step(s, i);
      q = times(turn_exp(s, b, st.k, st.t0, st.dt), q);
    }
    const TurnStep st = turn_step(s, j);
    r.q = times(turn_exp(s, b, st.k, st.t0, tt - st.t0), q).normalized();
    const Sample p = sample(s.turn, tt);
    r.omega = s.ws + p.v * s.d;
    r.alpha = p.a * s.d;
    r.jerk = p.j * s.d;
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
