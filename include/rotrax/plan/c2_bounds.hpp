// Cheap certified bounds of a c2 segment's |omega|, |alpha| and |jerk| (for the planner's
// stretching: one call per segment instead of an interval branch and bound), from the
// polynomial r(u) of c2_spline.hpp alone. Exact-polynomial, no sampling decides.
//
// Segment: q(u) = base exp(r(u)), u = (t - t_n) / h, r = sum_k c_k u^(k+1) (degree <= 5). Write
// r', r'', r''' for d/du and S_k >= sup_[0,1] |r^(k)|, R = sum_k |c_k| >= sup |r|. Body frame:
//   h omega = J r',   J = J_r(r) = int_0^1 exp(-s [r]x) ds   (c2_spline.hpp: I - a K + b K^2).
// (a) |J| <= 1: J is a mean of rotation matrices (each of norm 1).
// (b) First derivative of J along delta (d exp(A)[E] = int_0^1 exp(sig A) E exp((1 - sig) A) dsig,
//     Duhamel/Wilcox 1967; here A = -s [r]x, E = -s [delta]x, exp(sig A) a rotation):
//       |DJ[delta] v| <= int_0^1 s ds |delta| |v| = |delta| |v| / 2,
//     and for v = delta: [delta]x R delta = delta x (R delta - delta), |R delta - delta| <= phi |delta|
//     with phi <= s (1 - sig) |r| the angle of R = exp((1 - sig) A), so
//       |DJ[delta] delta| <= min(1/2, |r| / 6) |delta|^2   (int_0^1 int_0^1 s^2 (1 - sig) = 1/6).
// (c) Second derivative along delta, applied to delta: d2 exp(A)[E, E] = 2 int_simplex exp(s0 A) E
//     exp(s1 A) E exp(s2 A) (area 1/2); the last E exp(s2 A) delta has norm <= s |delta|^2 min(1, s2 s |r|)
//     (as in (b)), the rest <= s |delta|, int_simplex s2 = 1/6, so
//       |D2J[delta, delta] delta| <= int_0^1 2 s^2 min(1/2, s |r| / 6) ds |delta|^3 = min(1/3, |r| / 12) |delta|^3.
// (d) Near r = 0: |exp(t A) - I| <= t |A| (a rotation by the angle t |A|), so
//       |exp(sig A) X exp((1 - sig) A) - X| <= s |r| |X|, hence
//       |DJ[delta] v + (delta x v) / 2| <= int_0^1 s^2 ds |r| |delta| |v| = |r| |delta| |v| / 3, and
//       |J - I| <= int_0^1 s ds |r| = |r| / 2.
// Hence, with c1 = min(1/2, R/6), c2 = min(1/3, R/12):
//   h |omega| <= S1                                                        (a)
//   h^2 |alpha| = |J r'' + DJ[r'] r'| <= S2 + c1 S1^2                      (a, b)
//   h^3 |d alpha_body/dt| = |J r''' + 2 DJ[r'] r'' + DJ[r''] r' + D2J[r', r'] r'|
//                         <= S3 + 1.5 S1 S2 + c2 S1^3                      (a, b, c)
// and the world-frame jerk R (d alpha_body/dt + omega x alpha) (c2_spline.hpp) adds |omega| |alpha|:
//   h^3 |jerk| <= S3 + 2.5 S1 S2 + (c1 + c2) S1^3.
// The S1 S2 terms nearly cancel at small r: X = 2 DJ[r'] r'' + DJ[r''] r' + (J r') x (J r'') is,
// by (d), -(r' x r'') + (r' x r'') / 2 + r' x r'' = (r' x r'') / 2 up to 2 R S1 S2 / 3 + R S1 S2 / 3
// (the DJ terms) + R S1 S2 (the two J - I in the cross product), so the 2.5 becomes
// min(2.5, 1/2 + 2 R); the rest of omega x alpha, (J r') x (DJ[r'] r'), is within c1 S1^3.
// |omega| and |alpha| are the same in both frames (world = R body, and d(R omega)/dt = R alpha).
// Every bound holds for any r (no small-angle assumption; near and beyond pi too).
//
// S_k (poly_sup in c2_bounds.cpp): for a vector polynomial p of degree d on the grid u_i = i / m
// (m = 16), the linear interpolant between grid values has norm <= the larger end (a norm is
// convex) and the interpolation error on a piece of width D = 1/m is at most D^2/8 sup |p''|
// (Peano kernel of linear interpolation, valid for vector values), with sup |p''| bounded the same
// way, recursively; degree <= 1 is exact at its two ends. Also sup |p| <= sum_j |a_j| (triangle
// inequality on the monomials over [0, 1]). The smaller of the two is used, plus a relative
// margin for the rounding of Horner's scheme (2 d ulp of sum |a_j|). The grid only decides how
// tight the bound is (within 2 % of the sampled |omega| peak on small steps: c2_bounds_test).
#pragma once

#include "rotrax/plan/c2_spline.hpp"

namespace rotrax::c2 {

// Certified upper bounds of one segment's peaks per second (above).
struct RateBounds {
  double omega = 0.0;  // [rad/s]
  double alpha = 0.0;  // [rad/s^2]
  double jerk = 0.0;   // [rad/s^3] (world frame, the one the limit applies to)
};

[[nodiscard]] RateBounds rate_bounds(const Segment& s) noexcept;

}  // namespace rotrax::c2
