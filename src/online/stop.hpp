// The online generator's fallback, "stop, then go" (used when the chart plan of generator.hpp
// cannot be certified: fast starts across the line to the target, or |omega x alpha| large
// against the jerk limit, where every chart plan with bounded chart jerk truly exceeds J: at the
// chart origin the SO(3) jerk is e''' + (omega x alpha) / 2, whatever e''' the profiles give).
// Two phases planned in the world frame, where alpha = d omega/dt and jerk = d alpha/dt exactly,
// so their peaks are exact, not bounds of bounds:
//
// Settle (only if alpha_0 != 0): constant world jerk -J u, u = alpha_0 / |alpha_0|, for
// tau = |alpha_0| / J: alpha(t) = (|alpha_0| - J t) u, omega(t) = omega_0 + (|alpha_0| t - J t^2 / 2) u.
// |jerk| = J, |alpha| <= |alpha_0|, and omega moves monotonically along the segment from omega_0
// to omega_s = omega_0 + alpha_0 tau / 2 (the scalar |alpha_0| t - J t^2/2 increases on [0, tau]),
// so |omega| <= max(|omega_0|, |omega_s|) (a norm is convex): <= V whenever the start is within
// the limits (the generator's `recovering` test is exactly |omega_s| > V). q' = omega q / 2 has no
// closed form here; it is integrated with the sixth-order Magnus method on three Gauss nodes (Blanes,
// Casas, Ros, "Improved high order integrators based on the Magnus expansion", BIT 40, 2000; in
// rotation vectors, where the bracket of so(3) is the cross product): with w1, w2, w3 at
// t_k + h (1/2 - sqrt(15)/10, 1/2, 1/2 + sqrt(15)/10), a1 = h w2, a2 = sqrt(15)/3 h (w3 - w1),
// a3 = 10/3 h (w3 - 2 w2 + w1), c1 = a1 x a2, c2 = -(a1 x (2 a3 + c1))/60,
// q_{k+1} = Exp(a1 + a3/12 + ((-20 a1 - a3 + c1) x (a2 + c2))/240) q_k. At most kMaxSteps steps of equal length, the knots
// stored; at(t) is one partial step from the knot before t (equal to the next knot at its time).
// Evaluated in the basis (u, e1, e2), e1 along omega_0's part across u: the nodes' omega differ only
// along u, so a2 and a3 lie along u and every term is a closed form in a few scalars (stop.cpp);
// Exp by the even series of cos(h) and sin(h)/h in h^2 (h = half the step angle <= 1: truncation
// below 1e-17). For omega_0 along u the step is exact (everything commutes): stop_test.cpp checks
// it against the closed form Exp(theta(t) u) q_0 on sweeps up to 400 rad.
// Measured cost (scratch harness, CPU time, 300 settles of 100-400 rad): 17.7 ns per step, was 58
// (the exponents of all steps in one vectorised loop, then the products; stop.cpp).
// The integration error is estimated by step doubling (order 6: error ~ |q_h - q_2h| / 63) and
// the stop is refused above kIntegrationTol times the angle swept (at least 1 rad; so 1e-9
// relative), or when the sweep exceeds kMaxSweep (then the generator says `uncertified`).
//
// Brake: from q_s, omega_s (alpha = 0) a rotation about the fixed world axis n = omega_s / |omega_s|,
// q = Exp(phi(t) n) q_s, phi the time-optimal 1-D velocity change |omega_s| -> 0 (profile.hpp):
// omega = phi' n, alpha = phi'' n, jerk = phi''' n exactly, |omega| decreasing, |alpha| <= A,
// |jerk| <= J. It ends at rest, from where the chart plan is on the line through the target.
//
// Aimed brake (aim_brake, session 7): the brake may instead cruise on, about the same axis n, to
// the point of its great circle nearest the chart plan's goal g (the target, or q_pre) and brake
// there. Exp(phi n) q_s is nearest g where |cos(phi/2) c + sin(phi/2) s| is largest (c, s the scalar
// part of g q_s^-1 and its vector part along n): phi/2 = atan2(s, c) mod pi, so phi is periodic in
// 2 pi; the first such phi at or past the brake's own angle is taken. The profile there is a
// cruise at |omega_s| then the brake, or the velocity change up to V, a cruise at V and the
// brake (profile.hpp, plan_cruise_profile: closed forms); it is kept only when it and the
// rest-to-rest that follows (the double S over the remaining angle: the chart plan from rest on
// a line is exactly that) are faster than the brake alone and its rest-to-rest. Its peaks are
// exact as the brake's: |omega| <= max(|omega_s|, V) = V (it is not used when |omega_s| > V,
// a start outside the limits), |alpha| <= A, |jerk| <= J, all about the fixed axis n, and it
// ends at rest. Nothing else changes: q = Exp(phi(t) n) q_s, sampled and bounded (window.cpp,
// profile_peaks) as the brake.
#pragma once

#include "rotrax/online/generator.hpp"

namespace rotrax::online::detail {

inline constexpr double kIntegrationTol = 1e-9;  // [rad per rad swept] refused above (step doubling)
inline constexpr double kMaxSweep = 400.0;       // [rad] refused above without trying
inline constexpr double kStepAngle = 1.0;        // [rad] target rotation per Magnus step

struct StopPeaks {
  double omega = 0.0, alpha = 0.0, jerk = 0.0;
};

// Plans the stop from (q0, omega0, alpha0) (world) with the limits A, J. False if the settle
// integration would exceed kIntegrationTol or a value is not finite.
[[nodiscard]] bool plan_stop(const Eigen::Quaterniond& q0, const Eigen::Vector3d& omega0, const Eigen::Vector3d& alpha0,
                             double A, double J, Stop& out, StopPeaks& peaks) noexcept;

// Replaces the brake of `s` by the aimed brake above when that is faster (goal: the chart plan's
// goal, either sign; V, A, J the limits); updates s.duration and `peaks`. True when it did.
bool aim_brake(Stop& s, const Eigen::Quaterniond& goal, double V, double A, double J, StopPeaks& peaks) noexcept;

// The state at t in [0, out.duration] (clamped); the end orientation (rest) at t >= duration.
[[nodiscard]] State sample_stop(const Stop& s, double t) noexcept;

}  // namespace rotrax::online::detail
