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
// closed form here; it is integrated with the fourth-order Magnus method (Gauss nodes; Iserles and
// Norsett 1999; Blanes, Casas, Oteo, Ros, "The Magnus expansion and some of its applications",
// Phys. Rep. 470, 2009, eq. 4.13): q_{k+1} = Exp(h/2 (w1 + w2) + sqrt(3)/12 h^2 (w2 x w1)) q_k,
// w_i = omega(t_k + h (1/2 -+ sqrt(3)/6)). At most kMaxSteps steps of equal length, the knots
// stored; at(t) is one partial step from the knot before t (equal to the next knot at its time).
// The integration error is estimated by step doubling (order 4: error ~ |q_h - q_2h| / 15) and
// the stop is refused above kIntegrationTol rad (then the generator says `uncertified`).
//
// Brake: from q_s, omega_s (alpha = 0) a rotation about the fixed world axis n = omega_s / |omega_s|,
// q = Exp(phi(t) n) q_s, phi the time-optimal 1-D velocity change |omega_s| -> 0 (profile.hpp):
// omega = phi' n, alpha = phi'' n, jerk = phi''' n exactly, |omega| decreasing, |alpha| <= A,
// |jerk| <= J. It ends at rest, from where the chart plan is on the line through the target.
#pragma once

#include "rotrax/online/generator.hpp"

namespace rotrax::online::detail {

inline constexpr double kIntegrationTol = 1e-9;  // [rad] refused above (step-doubling estimate)
inline constexpr double kMaxSweep = 400.0;  // [rad] refused above without trying
inline constexpr double kStepAngle = 0.3;          // [rad] target rotation per Magnus step

struct StopPeaks {
  double omega = 0.0, alpha = 0.0, jerk = 0.0;
};

// Plans the stop from (q0, omega0, alpha0) (world) with the limits A, J. False if the settle
// integration would exceed kIntegrationTol or a value is not finite.
[[nodiscard]] bool plan_stop(const Eigen::Quaterniond& q0, const Eigen::Vector3d& omega0, const Eigen::Vector3d& alpha0,
                             double A, double J, Stop& out, StopPeaks& peaks) noexcept;

// The state at t in [0, out.duration] (clamped); the end orientation (rest) at t >= duration.
[[nodiscard]] State sample_stop(const Stop& s, double t) noexcept;

}  // namespace rotrax::online::detail
