// De Casteljau evaluation of one quaternion Bezier segment (Shoemake 1985, "Animating rotation
// with quaternion curves", SIGGRAPH '85, sec. 4: the cubic from four control points by three levels
// of slerp, slerp(a, b, u) = a (a^* b)^u on the shortest arc).
//
// Level 1 has fixed ends: r_i(u) = slerp(p_i, p_{i+1}, u) = p_i exp(u v_i) with
// v_i = log(p_i^* p_{i+1}) on the shortest arc, computed once per segment (polygon()), so level 1
// costs one sinc/cos of u |v_i| per point and no inverse trigonometry (a precomputed unit tangent
// p_i (0, v_i/|v_i|) would save the product but costs 96 bytes per segment, over the README's
// memory figure for a million waypoints). Levels 2 and 3 slerp points
// that move with u: s_j = slerp(r_j, r_{j+1}, u), q = slerp(s_0, s_1, u), each by its weights
// q = w0 a + w1 b' (b' = +-b on a's side), w1 = sin(u theta) / sin(theta),
// w0 = cos(u theta) - cos(theta) w1, with theta the angle between a and b' in [0, pi/2]. For
// c = a . b' >= 1/2, from e = |b' - a|^2 = 4 sin^2(theta/2): theta = sqrt(e) asin(s)/s with
// s = sin(theta/2) by a series in s^2 = e/4 (rotrax/math/trig_kernels.hpp: no libm call, no
// 0/0 at theta = 0), w1 = u sinc(u theta) theta / sin(theta); below c = 1/2 theta = acos(c). Sines
// and cosines by the inline Taylor kernels. Level 2's two slerps run side by side in the two
// lanes of a simd::Pair (rotrax/math/pair.hpp: SSE2 on x86-64, a scalar struct elsewhere), one
// lane's arithmetic the same as the one-slerp code's; a lane with c < 1/2 sends both to it.
// Invariants: the result is unit to rounding (~1e-16) and equals the six-slerp De Casteljau of
// the same control points up to sign (tests/plan/decasteljau_test.cpp: 1e-12, at near-identical,
// near-antipodal and random points); q(0) = p_0, q(1) = +-p_3. No allocation, noexcept.
#pragma once

#include <array>

#include <Eigen/Geometry>

namespace rotrax::bezier {

// One segment's control points and the level-1 chords they fix.
struct Polygon {
  std::array<Eigen::Quaterniond, 4> p;  // control points (unit, either sign)
  std::array<Eigen::Vector3d, 3> v;     // log(p_i^* p_{i+1}) on the shortest arc [rad/2]
  std::array<double, 3> angle{};        // |v_i| [rad/2], in [0, pi/2]
};

// The polygon of four unit control points (the chords computed here).
[[nodiscard]] Polygon polygon(const Eigen::Quaterniond& p0, const Eigen::Quaterniond& p1, const Eigen::Quaterniond& p2,
                              const Eigen::Quaterniond& p3) noexcept;

// Level 1 alone: p exp(u v) for angle = |v| <= pi/2 [rad/2], u in [0, 1] (also the segment of
// piecewise slerp).
[[nodiscard]] Eigen::Quaterniond geodesic(const Eigen::Quaterniond& p, const Eigen::Vector3d& v, double angle,
                                          double u) noexcept;

// The segment's orientation at u in [0, 1] (see above).
[[nodiscard]] Eigen::Quaterniond decasteljau(const Polygon& s, double u) noexcept;

// The same point with its first two derivatives in u (the same three levels on second-order dual
// numbers, so the derivatives are exact to rounding). At u = 0 and u = 1 the tangent is the end
// chord's, dq/du = 3 q v_0 and 3 q v_2 (Shoemake's end condition), so a zero chord gives exactly 0.
struct PointJet {
  Eigen::Quaterniond q, dq, ddq;  // q(u), dq/du, d2q/du2 (the last two are not unit)
};
[[nodiscard]] PointJet decasteljau_jet(const Polygon& s, double u) noexcept;
// decasteljau_jet at u0 and u1 at once: the same three levels with the two points in the two lanes
// of a simd::Pair, lane by lane the same operations in the same order as decasteljau_jet (the same
// bits: tests/plan/decasteljau_test.cpp); where a slerp needs the small-angle branch in either
// lane, decasteljau_jet for both. For the time warp's grid points.
void decasteljau_jet2(const Polygon& s, double u0, double u1, PointJet& a, PointJet& b) noexcept;

}  // namespace rotrax::bezier
