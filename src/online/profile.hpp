// 1-D jerk-limited profiles for the online generator (derivation in
// include/rotrax/online/generator.hpp; the standard constant-jerk kinematics, e.g. Biagiotti and
// Melchiorri, "Trajectory Planning for Automatic Machines and Robots", 2008, sec. 3.4).
//
// velocity change (v0, a0) -> (v1, 0) under |a| <= A, |j| <= J, time-optimal: bringing a to 0 at
// once ends at v_stop = v0 + a0 |a0| / (2 J); if v1 >= v_stop the profile is jerk +, (hold), jerk -
// (mirror it otherwise). Mirrored to s = +1 with b0 = s a0: the peak acceleration
// a_p = sqrt(J (w1 - w0) + b0^2 / 2) (>= b0), capped at A, then a hold of
// (w1 - w0 - dv1 - A^2/(2J)) / A, dv1 = (a_p^2 - b0^2) / (2J) for a_p >= b0 (else (b0^2 - a_p^2)/(2J),
// the case |a0| > A that first ramps a down to A). |a0| > A is allowed (recovery).
//
// position profile (p0, v0, a0) -> (pT, vT, 0), cruise velocity within [vlo, vhi] (vlo < 0 < vhi):
// change to vc, cruise at vc for tc >= 0, change vc -> vT. D(vc) = distance of the two changes
// (tc = 0) is continuous in vc; if pT - p0 >= D(vhi) it cruises at vhi, if <= D(vlo) at vlo, else
// vc is a root of D(vc) = pT - p0 in (vlo, vhi) (it exists: intermediate values). D is not
// monotone in general, so the roots of every sign change on a grid of 12 points (the kinks
// v_stop, vT and their thirds, 0, and uniform points) are found by Illinois steps
// (bisecting when two steps did not halve the bracket, <= 100 steps) and the fastest is kept. From rest to rest D is monotone: the unique root, the double S, in closed form: D(vp) = vp T_a(vp),
// T_a = vp/A + A/J for vp >= A^2/J (d >= 2 A^3/J^2; a quadratic in vp), else 2 sqrt(vp/J) (vp = (d^2 J/4)^(1/3)).
#pragma once

#include "rotrax/online/generator.hpp"

namespace rotrax::online::detail {

struct Kinematics {
  double p = 0.0, v = 0.0, a = 0.0;
};

// Constant jerk j for t seconds from s.
[[nodiscard]] inline Kinematics advance(const Kinematics& s, double j, double t) noexcept {
  return {s.p + t * (s.v + t * (0.5 * s.a + t * j / 6.0)), s.v + t * (s.a + 0.5 * t * j), s.a + j * t};
}

struct Request {
  double p0 = 0.0, v0 = 0.0, a0 = 0.0;  // start
  double pT = 0.0, vT = 0.0;            // target (a = 0 there)
  double vlo = -1.0, vhi = 1.0;         // cruise velocity bounds, vlo < 0 < vhi
  double A = 1.0, J = 1.0;              // > 0
};

// Plans `r` into `out` (phases, start states, times). Returns false only for non-finite results.
bool plan_profile(const Request& r, Profile& out) noexcept;

// The time-optimal velocity change (v0, a0) -> (v1, 0) under A, J alone (the first half of a
// position profile, see above), as a profile from p = 0 that ends at v1 and then moves at v1.
void plan_velocity_change(double v0, double a0, double v1, double A, double J, Profile& out) noexcept;

// The position profile of `r` through the cruise velocity vc (r.vlo <= vc <= r.vhi, vc != 0): the
// velocity change to vc, a cruise that covers the rest of the distance, the change to r.vT. False
// (out untouched) when the two changes alone overshoot the distance (the cruise would run
// backwards) or a value is not finite. Closed form, no root search.
bool plan_cruise_profile(const Request& r, double vc, Profile& out) noexcept;

// The duration of the time-optimal rest-to-rest profile over the distance d >= 0 (the double S;
// the closed form of plan_profile's rest-to-rest case).
[[nodiscard]] double rest_to_rest_time(double d, double V, double A, double J) noexcept;

// State and jerk of a profile at t (>= 0); past its end it moves at its final velocity.
struct Sample {
  double p, v, a, j;
};
[[nodiscard]] Sample sample(const Profile& pr, double t) noexcept;

}  // namespace rotrax::online::detail
