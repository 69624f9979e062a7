// C2 orientation spline in rotation-vector space (the construction of
// scipy.spatial.transform.RotationSpline, scipy 1.10; derivation and code written here).
//
// Per segment n (knots t_n, t_{n+1}, duration h_n [s], u = (t - t_n) / h_n in [0, 1]):
//   q(t) = q_n exp(r(u)),  r(u) = c_1 u + c_2 u^2 + ... + c_5 u^5  (a rotation vector [rad]),
//   r(0) = 0, r(1) = rho_n = rotvec(q_n^* q_{n+1}) on the shortest arc (so the sign of a waypoint
//   does not matter), r'(0) = h_n w_n, r'(1) = h_n A(rho_n) w_{n+1},
// where w_n is the body-frame angular velocity at knot n and A = J_r^-1 (below). Interior
// segments are cubics (c_4 = c_5 = 0); with `rest` ends the first and last are quartics (the extra
// condition alpha = 0 at the end), and a single rest-to-rest segment is the quintic
// rho (10 u^3 - 15 u^4 + 6 u^5).
//
// Rotation-vector kinematics (body frame; e.g. Barfoot, "State Estimation for Robotics", 2017,
// sec. 7.1.5 for J_r; the higher derivatives are differentiated here). With theta = |r|,
// K = [r]x, V = [v]x, v = dr/dt:
//   omega = J v,   J = J_r(r) = I - a K + b K^2,   a = (1 - cos theta) / theta^2,
//                                                 b = (theta - sin theta) / theta^3
//   alpha = d omega/dt = J v' + J' v
//   jerk  = d alpha/dt (body) = J v'' + 2 J' v' + J'' v
//   J'  = -a' K - a V + b' K^2 + b (V K + K V)
//   J'' v = -a'' (r x v) - a (v' x v) + b'' r x (r x v) + 2 b' v x (r x v) + b (v' x (r x v) + r x (v' x v))
// with a' = A1 s, a'' = A2 s^2 + A1 s', b' = B1 s, b'' = B2 s^2 + B1 s', s = r . v = theta theta',
// s' = v . v + r . v', and A1 = (da/dtheta) / theta, A2 = (dA1/dtheta) / theta (B likewise):
//   A1 = (theta sin - 2 (1 - cos)) / theta^4           B1 = (3 sin - 2 theta - theta cos) / theta^5
//   A2 = (theta^2 cos - 5 theta sin + 8 (1 - cos)) / theta^6
//   B2 = (theta^2 sin + 7 theta cos + 8 theta - 15 sin) / theta^7
// Small-angle branch: a and b are even power series in theta, a = sum (-1)^k x^k / (2k+2)!,
// b = sum (-1)^k x^k / (2k+3)! with x = theta^2, so A1 = 2 da/dx, A2 = 4 d2a/dx2 (B likewise) are
// the same series differentiated term by term; below theta = 1 [rad] they are summed to x^10
// (the omitted terms are below 1e-19 relative), above it the closed forms lose at most
// ~1e-15 relative to cancellation. No 0/0 at r = 0; nothing is singular for any |r|.
// Inverse: A(r) = J_r^-1 = I + K/2 + g K^2, g = 1/theta^2 - cot(theta/2) / (2 theta), finite on
// [0, 2 pi) (at theta = pi: g = 1/pi^2); below theta = 0.1 g = 1/12 + x/720 + x^2/30240 + x^3/1209600.
// The world-frame quantities are R(q) times the body ones (R^T jerk_world = jerk_body + omega x alpha
// in body axes; State's body jerk is R^T jerk_world, so that both frames hold the same vector).
//
// The rate equations: alpha continuous at interior knot k, with alpha at the end of segment k-1
// J(rho) r''(1)/h^2 + Delta(rho, A w_k), Delta(r, v) = J' v = -A1 s (r x v) + B1 s r x (r x v) + b v x (r x v),
// and at the start of segment k r''(0)/h^2 (J = I, J' v = 0 at r = 0). For cubics (J rho = rho, J A = I):
//   (2/h_{k-1}) J_{k-1} w_{k-1} + 4 (1/h_{k-1} + 1/h_k) w_k + (2/h_k) A_k w_{k+1}
//        = 6 rho_{k-1} / h_{k-1}^2 + 6 rho_k / h_k^2 - Delta(rho_{k-1}, A_{k-1} w_k)
// (rest quartic neighbours: 6 instead of 4 on the diagonal, 12 instead of 6 on the right, no
// coupling to the end rate). natural adds the rows alpha(0) = 0 and alpha(T) = 0 for w_0 and w_N;
// scipy fixes w_0 = rho_0 / h_0 and w_N = rho_{N-1} / h_{N-1}; rest fixes w_0 = w_N = 0.
// Solve: block tridiagonal (3x3 blocks), block Thomas elimination without pivoting (block
// diagonally dominant: |J| <= 1 and |A| <= pi/2 for theta <= pi, against a diagonal of 4/h + 4/h).
// The nonlinear term is handled by Newton's method on the residual F(w) of the rate equations:
// each iteration is one O(N) forward pass (residual, and when refactoring the blocks
// S_j = D_j + G_j - L_j C_{j-1} with G_j = d Delta / d w_j in closed form, S_j^-1, C_j = S_j^-1 U_j)
// and one O(N) back substitution. Newton steps (refactor) while the largest change is above
// kNewtonUntil times the largest chord rate |rho|/h or shrank by less than 4x; after that chord
// steps with the same factors (each costs about a third of a Newton step and contracts the
// error by the change ratio, ~1e-3 on a random walk). Converged when the largest change of any
// rate, or its a-posteriori estimate of the error left, change * q / (1 - q) with q the ratio of
// the last two changes, is below kRateTolerance times the largest chord rate (then the alpha
// jump it leaves is of the same relative order); after kMaxIterations the build throws
// std::invalid_argument. Typically 2 Newton and 3 chord steps (100 000 random-walk knots);
// memory: one row of 27 doubles per unknown rate, allocated once, nothing per iteration.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

namespace rotrax::c2 {

inline constexpr double kRateTolerance = 1e-13;  // relative, see above
inline constexpr double kNewtonUntil = 1e-1;     // relative change below which chord steps follow
inline constexpr int kMaxIterations = 60;

enum class EndRule {
  chord,    // w_0 = rho_0 / h_0, w_N = rho_{N-1} / h_{N-1} (scipy's RotationSpline)
  natural,  // alpha = 0 at both ends
  rest,     // omega = 0 and alpha = 0 at both ends
};

// One segment, stored in world axes (for sampling without rotating the results): with
// R = R(base), base exp(r) base^* = exp(R r), so the derivation's q(u) = base exp(r(u)) is
//   q(u) = exp(r_w(u)) base,  r_w = R r = sum_k c[k] u^(k+1)  (c[k]: R times the derivation's c_k),
// u in [0, 1], duration h [s]; base being constant, the world-frame omega, alpha and jerk are the
// left-Jacobian kinematics of r_w: omega = J_l(r_w) v_w with J_l(r) = J_r(-r) = I + a K + b K^2
// (the right-Jacobian formulas above with a, a', a'' negated), alpha and jerk its plain time
// derivatives; the body frame is R(q)^T times those.
struct Segment {
  Eigen::Quaterniond base = Eigen::Quaterniond::Identity();
  std::array<Eigen::Vector3d, 5> c{};  // [rad] world axes
  double h = 1.0;                      // [s]
};

// Body-frame kinematics at one instant.
struct Motion {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();  // [rad/s]
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();  // [rad/s^2]
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();   // [rad/s^3] (R^T times the world jerk)
};

struct BuildReport {
  int iterations = 0;        // substitutions done
  int factorizations = 0;    // matrix factorizations done
  double last_change = 0.0;  // largest rate change in the last iteration [rad/s]
  double remaining = 0.0;    // estimated rate error left after it [rad/s] (see above)
};

// The spline through unit, sign-aligned waypoints q (q_n . q_{n+1} >= 0) at strictly increasing
// times t (same size >= 2). Throws std::invalid_argument if the rate iteration does not converge.
// guess: the iteration's initial rates w_k of the knots the end rule leaves free (body frame, one
// per knot; the others are ignored) instead of the mean chord rates; with it, the first step is
// followed by chord steps when its change is below kNewtonUntil (the same convergence test, so
// the same spline to its tolerance). Ignored unless it has one entry per knot.
[[nodiscard]] std::vector<Segment> build(const std::vector<Eigen::Quaterniond>& q, const std::vector<double>& t,
                                         EndRule ends, BuildReport* report = nullptr,
                                         const std::vector<Eigen::Vector3d>* guess = nullptr);

// Segment s at u in [0, 1]: orientation and body-frame derivatives (R(q)^T times the world ones).
// No allocation.
[[nodiscard]] Motion evaluate(const Segment& s, double u) noexcept;

// Body-frame omega, alpha, jerk of exp(r(t)) from r and its first three time derivatives (the
// kinematics above; q is left at identity). Exposed for tests at the singular points.
[[nodiscard]] Motion rotvec_motion(const Eigen::Vector3d& r, const Eigen::Vector3d& v, const Eigen::Vector3d& vd,
                                   const Eigen::Vector3d& vdd) noexcept;

// J_r(r) and its inverse A(r) (see above).
[[nodiscard]] Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& r) noexcept;
[[nodiscard]] Eigen::Matrix3d right_jacobian_inverse(const Eigen::Vector3d& r) noexcept;

}  // namespace rotrax::c2
