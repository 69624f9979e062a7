// Certified upper bounds of |omega|, |alpha|, |jerk| (SO(3), world frame) of the chart motion
// q(t) = q_T Exp(M x(t)) over [0, T], x the three axis profiles, M orthonormal (norms and cross
// products of x and of M x agree). A proof, not sampling; the derivation:
//
// On an interval between phase switches each component of x, x', x'', x''' is a polynomial of
// degree <= 3 in t; its exact range comes from its values at the ends and at its critical points
// in the interval. Cross products r x v (r = x, v = x', w = x'', z = x''') are enclosed by interval
// products of the component ranges; |.| by the root sum of the squared magnitudes. theta = |r|.
//
// For theta <= pi the series of a, b (J_r = I - a K + b K^2) and of A1 = a_theta / theta, A2, B1, B2
// (rotrax/plan/c2_spline.hpp) alternate with decreasing terms (term ratio <= pi^2 / 12 < 1), so
// each lies between 0 and its first term: 0 < a <= 1/2, 0 < b <= 1/6, |A1| <= 1/12,
// |B1| <= 1/60, |A2| <= 1/90, |B2| <= 1/630. With s = r.v (|s| <= theta V), s' = V^2 + r.w:
//   |a'| <= theta V / 12, |b'| <= theta V / 60, |a''| <= theta^2 V^2 / 90 + (V^2 + theta W) / 12,
//   |b''| <= theta^2 V^2 / 630 + (V^2 + theta W) / 60, |E y| <= (1/2 + theta/6) |r x y| (J = I + E),
// and with rho = |r x v|, rho_w = |r x w|, mu = |v x w|, k1 = 1/6 + theta/12 + theta^2/60:
//   |omega|^2 = |J v|^2 = V^2 - (1 - sigma^2) |v_perp|^2 <= V^2 - (1 - sigma(theta_lo)^2) (rho_lo / theta)^2
//              (sigma = 2 sin(theta/2) / theta, the singular value of J across r; |v_perp| = rho / theta)
//   |alpha| <= W + rho V k1                                      (|J' v| <= rho V k1)
// The jerk is bounded in the world frame, where it has no omega x alpha term. The chart motion
// q_T Exp(r) is Exp(R_T r) q_T with R_T fixed, so with the left Jacobian J_l(r) = I + a K + b K^2
// (K = [r]x, the same a and b; Barfoot sec. 7.1.5) world omega = J_l v, world alpha = J_l w + J_l' v
// and world jerk = J_l z + 2 J_l' w + J_l'' v (the norms and cross products are those of r, v, w, z:
// R_T M is orthonormal). Written out, with K' = [v]x, K'' = [w]x (and K' K' v = K K' v = 0):
//   2 J_l' w = 2a' r x w + 2a v x w + 2b' K^2 w + 2b (r x (v x w) + v x (r x w))
//   J_l'' v  = a'' r x v + a w x v + b'' K^2 v + 2b' v x (r x v) + b (r x (w x v) + w x (r x v))
// The v x w terms are collected before norms are taken (2a v x w + a w x v = a v x w, and
// 2b r x (v x w) + b r x (w x v) = b r x (v x w)); the others are bounded one by one:
//   |jerk| <= Z + mu (a + b theta) + 2 rho_w V k1 + (|a''| + |b''| theta + 2 |b'| V + b W) rho.
// At r = 0 this is Z + mu / 2, and the jerk there is z + (v x w) / 2 (generator.hpp's
// "(omega x alpha) / 2"): the bound is attained when z is along v x w. The body-frame form
// R^T jerk = J z + 2 J' w + J'' v + omega x alpha, bounded term by term as before session 7, gave
// Z + 5 mu / 2 there; on 2e5 random states it was 2.6 times this bound at the median, up to 5
// times (scratch harness, session 7). tests/online/bound_test.cpp
// checks the bound against the exact jerk of c2::rotvec_motion on random states and its
// exactness at r = 0.
// Every curvature term carries rho, rho_w or mu: on a line through the target all vanish and the
// bounds are the chart's |x'|, |x''|, |x'''| exactly. Where theta exceeds pi the coefficients are
// bounded by their closed forms with |sin|, |cos| <= 1 (a <= 2/theta^2, b <= (theta+1)/theta^3,
// |A1| <= (theta+4)/theta^4, |B1| <= 3(1+theta)/theta^5, |A2| <= (theta^2+5theta+16)/theta^6,
// |B2| <= (theta^2+15theta+15)/theta^7, all decreasing, taken at the least theta of the piece),
// and |omega| uses sigma <= min(1, 2/theta).
// An interval whose bound exceeds a limit is halved, to depth 2 (at most 4 pieces per interval).
// A line through the target (axes 1, 2 at rest at 0) is a rotation about a fixed axis: its peaks
// are those of axis 0, read from the profile (exact, no pieces).
#pragma once

#include <array>

#include "rotrax/online/generator.hpp"

namespace rotrax::online::detail {

struct Peaks {
  double omega = 0.0, alpha = 0.0, jerk = 0.0;
};

// Bounds over [0, T] of the motion of the three profiles; `limit` decides where to refine. When a
// piece at the full depth is over the limit the result is that piece's bound (over the limit:
// the certificate failed; the rest of [0, T] is not looked at).
[[nodiscard]] Peaks certify(const std::array<Profile, 3>& axes, double T, const Peaks& limit) noexcept;

// The same bound over the window [t0, t1] of chart time (0 <= t0 <= t1), on the pieces between the
// phase switches inside it. With stop_at_failure false every piece is looked at (a piece still
// over `limit` at the full depth adds its own bound): the result bounds the whole window.
[[nodiscard]] Peaks certify_window(const std::array<Profile, 3>& axes, double t0, double t1, const Peaks& limit,
                                   bool stop_at_failure) noexcept;

// The exact peaks of |v|, |a|, |j| of one 1-D profile over [t0, t1] (0 <= t0 <= t1; past its end
// it moves at its final velocity).
[[nodiscard]] Peaks profile_peaks(const Profile& p, double t0, double t1) noexcept;

// The bound at the chart state (x, x', x'') without the chart jerk (Z = 0): at the start, the
// curvature terms fixed by the start state whatever the chart limits. A piece containing that
// instant has a bound at least this (its ranges contain these points and the bound grows with
// every range; Z >= 0), so above a limit no chart plan from this start can be certified.
[[nodiscard]] Peaks curvature_at(const Eigen::Vector3d& x, const Eigen::Vector3d& v, const Eigen::Vector3d& a) noexcept;

}  // namespace rotrax::online::detail
