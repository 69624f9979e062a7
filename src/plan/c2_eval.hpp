// Evaluation of one c2 segment (the formulas of include/rotrax/plan/c2_spline.hpp), inline so that
// the sampler's hot path (Trajectory::eval) keeps the results in registers. Private to src/plan.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>

#include "rotrax/math/pair.hpp"
#include "rotrax/math/trig_kernels.hpp"
#include "rotrax/plan/c2_spline.hpp"

namespace rotrax::c2::detail {

// Taylor coefficients in x = theta^2 of a = sum (-1)^k x^k / (2k+2)! and b = sum (-1)^k x^k / (2k+3)!.
constexpr int kTerms = 11;  // to x^10: the omitted terms are below 1e-19 relative (header)
constexpr std::array<double, kTerms> series(int offset) {
  std::array<double, kTerms> c{};
  double f = 1.0;
  for (int i = 2; i <= offset; ++i) f *= i;  // offset!
  for (int k = 0; k < kTerms; ++k) {
    c[k] = (k % 2 == 0 ? 1.0 : -1.0) / f;
    f *= (2.0 * k + offset + 1) * (2.0 * k + offset + 2);
  }
  return c;
}
constexpr auto kA = series(2);
constexpr auto kB = series(3);

// a (lane 0) and b (lane 1) side by side, and the coefficients of their first and second
// derivatives in x: f = sum c_k x^k, f' = sum (k+1) c_{k+1} x^k, f'' = sum (k+2)(k+1) c_{k+2} x^k.
constexpr std::array<simd::Pair, kTerms> kAB = [] {
  std::array<simd::Pair, kTerms> t{};
  for (std::size_t k = 0; k < kTerms; ++k) t[k] = simd::pair(kA[k], kB[k]);
  return t;
}();
constexpr std::array<simd::Pair, kTerms - 1> kAB1 = [] {
  std::array<simd::Pair, kTerms - 1> t{};
  for (std::size_t k = 0; k + 1 < kTerms; ++k) t[k] = static_cast<double>(k + 1) * kAB[k + 1];
  return t;
}();
constexpr std::array<simd::Pair, kTerms - 2> kAB2 = [] {
  std::array<simd::Pair, kTerms - 2> t{};
  for (std::size_t k = 0; k + 2 < kTerms; ++k) t[k] = static_cast<double>((k + 2) * (k + 1)) * kAB[k + 2];
  return t;
}();

// The scalar functions of theta in J_r and its derivatives.
struct Coefficients {
  double a, b, A1, A2, B1, B2;
  double half_cos;   // cos(theta/2)
  double sinc_half;  // sin(theta/2) / theta
};

[[gnu::always_inline]] inline Coefficients coefficients(double x) noexcept {
  Coefficients k;
  if (x < 1.0) {
    // The three series by Estrin (kernel::estrin), a and b in the two lanes of each; the half
    // angle's sine and cosine from (theta/2)^2 = x/4 by the kernel's series (no square root).
    const simd::Pair xx = simd::pair(x, x);
    const simd::Pair f = kernel::estrin(kAB, xx), f1 = kernel::estrin(kAB1, xx), f2 = kernel::estrin(kAB2, xx);
    k.a = f[0];
    k.b = f[1];
    k.A1 = 2.0 * f1[0];
    k.B1 = 2.0 * f1[1];
    k.A2 = 4.0 * f2[0];
    k.B2 = 4.0 * f2[1];
    const simd::Pair h = kernel::sinc_cos_sq(0.25 * x);  // {sin(theta/2) / (theta/2), cos(theta/2)}
    k.sinc_half = 0.5 * h[0];
    k.half_cos = h[1];
    return k;
  }
  const double theta = std::sqrt(x);
  const double half = 0.5 * theta;
  double half_sin;
  if (half <= 0.5 * std::numbers::pi) {
    kernel::sin_cos_small(half, half_sin, k.half_cos);
  } else {
    half_sin = std::sin(half);
    k.half_cos = std::cos(half);
  }
  const double s = 2.0 * half_sin * k.half_cos;  // sin theta
  const double omc = 2.0 * half_sin * half_sin;  // 1 - cos theta
  const double c = 1.0 - omc;
  // One division: the powers of 1/theta by products (theta >= 1 here, no overflow).
  const double i1 = 1.0 / theta, i2 = i1 * i1, i3 = i2 * i1, i4 = i2 * i2;
  const double i5 = i4 * i1, i6 = i4 * i2, i7 = i6 * i1;
  k.a = omc * i2;
  k.b = (theta - s) * i3;
  k.A1 = (theta * s - 2.0 * omc) * i4;
  k.A2 = (x * c - 5.0 * theta * s + 8.0 * omc) * i6;
  k.B1 = (3.0 * s - 2.0 * theta - theta * c) * i5;
  k.B2 = (x * s + 7.0 * theta * c + 8.0 * theta - 15.0 * s) * i7;
  k.sinc_half = half_sin * i1;
  return k;
}

// The header's formulas with every double cross product expanded (a x (b x c) = b (a.c) - c (a.b)),
// so only r x v, r x v', r x v'', v x v' remain (4 cross products instead of 21):
//   J w = (1 - b x) w - a (r x w) + b (r.w) r                                     (x = |r|^2)
//   J' w = -a' (r x w) - a (v x w) + b' ((r.w) r - x w) + b ((v.w) r + (r.w) v - 2 s w)
//   J'' v = -a'' (r x v) + a (v x v') + b'' (s r - x v) + 2 b' ((v.v) r - s v)
//           + b ((v'.v) r - 2 (r.v') v + s v')
// Returns omega = J v, alpha = J v' + J' v and d alpha/dt = J v'' + 2 J' v' + J'' v. With k's
// a, A1, A2 as they are, J = J_r (body frame, rotvec_motion); negated, J = J_l (the world frame; sampling
// uses the equivalent quaternion form below, evaluate_world).
[[gnu::always_inline]] inline Motion derivatives(const Eigen::Vector3d& r, const Eigen::Vector3d& v,
                                                 const Eigen::Vector3d& vd, const Eigen::Vector3d& vdd,
                                                 const Coefficients& k) noexcept {
  const double x = r.squaredNorm(), one_bx = 1.0 - k.b * x;
  const double s = r.dot(v), r_vd = r.dot(vd), r_vdd = r.dot(vdd), vv = v.squaredNorm(), v_vd = v.dot(vd);
  const double sd = vv + r_vd;
  const double ad = k.A1 * s, bd = k.B1 * s;
  const double add = k.A2 * s * s + k.A1 * sd, bdd = k.B2 * s * s + k.B1 * sd;
  const Eigen::Vector3d rv = r.cross(v), rvd = r.cross(vd), rvdd = r.cross(vdd), v_x_vd = v.cross(vd);
  Motion m;
  m.omega = one_bx * v - k.a * rv + (k.b * s) * r;
  // alpha = J v' + J' v, where J' v has v x v = 0 and (v.v) r + s v - 2 s v = (v.v) r - s v.
  m.alpha = one_bx * vd - k.a * rvd + (k.b * r_vd) * r  // J v'
            - ad * rv + bd * (s * r - x * v) + k.b * (vv * r - s * v);
  const Eigen::Vector3d j_vdd = one_bx * vdd - k.a * rvdd + (k.b * r_vdd) * r;
  const Eigen::Vector3d jd_vd =
      -ad * rvd - k.a * v_x_vd + bd * (r_vd * r - x * vd) + k.b * (v_vd * r + r_vd * v - 2.0 * s * vd);
  const Eigen::Vector3d jdd_v = -add * rv + k.a * v_x_vd + bdd * (s * r - x * v) + 2.0 * bd * (vv * r - s * v) +
                                k.b * (v_vd * r - 2.0 * r_vd * v + s * vd);
  m.jerk = j_vdd + 2.0 * jd_vd + jdd_v;
  return m;
}

// Body frame: jerk = R^T d(alpha_world)/dt = d(alpha_body)/dt + omega x alpha.
[[gnu::always_inline]] inline Motion motion(const Eigen::Vector3d& r, const Eigen::Vector3d& v,
                                            const Eigen::Vector3d& vd, const Eigen::Vector3d& vdd,
                                            const Coefficients& k) noexcept {
  Motion m = derivatives(r, v, vd, vdd, k);
  m.jerk += m.omega.cross(m.alpha);
  return m;
}

// The world-frame kinematics of q = e base, e = exp(r) = (C, S r) with C = cos(theta/2),
// S = sin(theta/2) / theta, theta = |r|: the same quantities as the left-Jacobian formulas above
// (derivatives() with a, A1, A2 negated), derived from the quaternion instead, with fewer
// operations (no a, b and their derivatives). base is constant, so q' q^* = e' e^*:
//   omega = 2 vec(e' e^*),  alpha = 2 vec(e'' e^*)  (e' e'^* = |e'|^2 is real),
//   jerk = 2 vec(e''' e^* + e'' e'^*),  with vec(p q^*) = q_w p_v - p_w q_v - p_v x q_v.
// C and S are functions of x = r.r with dC/dx = -S/4; S1, S2, S3 are S's x-derivatives. With
// x' = y1 = 2 r.v, x'' = y2 = 2 (v.v + r.v'), x''' = y3 = 2 (3 v.v' + r.v'') the chain rule gives
// the time derivatives T1 = S' = S1 y1, T2 = S'' = S2 y1^2 + S1 y2, T3 = S''' = S3 y1^3 + 3 S2 y1 y2
// + S1 y3 and C' = -S y1 / 4, C'' = -(S1 y1^2 + S y2) / 4, C''' = -(S2 y1^3 + 3 S1 y1 y2 + S y3) / 4:
//   e' = (C', T1 r + S v),  e'' = (C'', T2 r + 2 T1 v + S v'),  e''' = (C''', T3 r + 3 T2 v + 3 T1 v' + S v''),
// and expanding the products (e^*'s vector part is -S r):
//   omega / 2 = (C T1 - C' S) r + C S v - S^2 (v x r)
//   alpha / 2 = (C T2 - C'' S) r + 2 C T1 v + C S v' - 2 S T1 (v x r) - S^2 (v' x r)
//   jerk / 2  = (C T3 - C''' S + C' T2 - C'' T1) r + (3 C T2 + 2 C' T1 - C'' S) v + (3 C T1 + C' S) v'
//               + C S v'' - 2 (S T2 + T1^2) (v x r) - 4 S T1 (v' x r) - S^2 (v'' x r + v' x v).
// At r = 0 (C = 1, S = 1/2, T1 = C' = 0): omega = v, alpha = v', jerk = v'' + v x v' / 2.
//
// C, S, S1, S2, S3 for theta <= pi (x <= pi^2) by their Taylor series in x,
//   C = sum_k (-1)^k x^k / (4^k (2k)!),  S = sum_k (-1)^k x^k / (2 4^k (2k+1)!),
// S1, S2, S3 term by term. Each alternates in sign and, for x <= pi^2, its terms decrease in
// magnitude (C's from the second term on: the ratio of successive terms is x / (4 (2k+1)(2k+2))
// for C, and (k+n+1) / (k+1) x / (4 (2k+2n+2)(2k+2n+3)) for S's n-th derivative, < 1 for every
// k >= 0 but C's first), so the error is below the first omitted term; at x = pi^2:
//   C to x^11: 8.3e-20 (absolute; 0 <= C <= 1)   S to x^11: 1.7e-21 (S >= 1/pi: 5e-21 relative)
//   S1 to x^10: 2.0e-21 (|S1| >= 0.016: 1.3e-19)  S2 to x^10: 9.3e-24 (S2 >= 4.3e-4: 2.2e-20)
//   S3 to x^9: 1.1e-23 (|S3| >= 8.0e-6: 1.3e-18 relative),
// far below an ulp; the rounding of the Estrin sums adds a few ulp. No 0/0 at r = 0.
// Above pi (a segment's rotation vector passes pi only beyond the shortest arc: rare) the closed
// forms, from 4 x S1 = C - 2 S differentiated: 4 x S2 = -S/4 - 6 S1, 4 x S3 = -S1/4 - 10 S2
// (x >= pi^2: no small divisor; the cancellation costs some 100 ulp in S3 near pi).
namespace half {
// The Taylor coefficients in x of C, S and S's n-th x-derivative.
constexpr double c_coefficient(std::size_t k) {
  double f = 1.0;  // 4^k (2k)!
  for (std::size_t i = 1; i <= k; ++i) f *= 4.0 * static_cast<double>(2 * i - 1) * static_cast<double>(2 * i);
  return (k % 2 == 0 ? 1.0 : -1.0) / f;
}
constexpr double s_coefficient(std::size_t k) {
  double f = 2.0;  // 2 4^k (2k+1)!
  for (std::size_t i = 1; i <= k; ++i) f *= 4.0 * static_cast<double>(2 * i) * static_cast<double>(2 * i + 1);
  return (k % 2 == 0 ? 1.0 : -1.0) / f;
}
constexpr double s_derivative(std::size_t n, std::size_t k) {
  double f = 1.0;  // (k+n)! / k!
  for (std::size_t i = k + 1; i <= k + n; ++i) f *= static_cast<double>(i);
  return f * s_coefficient(k + n);
}
inline constexpr auto kCS = [] {  // {C, S}, to x^11
  std::array<simd::Pair, 12> t{};
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = simd::pair(c_coefficient(k), s_coefficient(k));
  return t;
}();
inline constexpr auto kS12 = [] {  // {S1, S2}, to x^10
  std::array<simd::Pair, 11> t{};
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = simd::pair(s_derivative(1, k), s_derivative(2, k));
  return t;
}();
inline constexpr auto kS3 = [] {  // S3, to x^9
  std::array<double, 10> t{};
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = s_derivative(3, k);
  return t;
}();
}  // namespace half

struct HalfAngle {
  double c, s, s1, s2, s3;  // C, S, S1, S2, S3 above
};

[[gnu::noinline, gnu::cold]] inline HalfAngle half_angle_closed(double x) noexcept {
  const double theta = std::sqrt(x), ix = 1.0 / x;
  HalfAngle h;
  h.c = std::cos(0.5 * theta);
  h.s = std::sin(0.5 * theta) / theta;
  h.s1 = 0.25 * (h.c - 2.0 * h.s) * ix;
  h.s2 = 0.25 * (-0.25 * h.s - 6.0 * h.s1) * ix;
  h.s3 = 0.25 * (-0.25 * h.s1 - 10.0 * h.s2) * ix;
  return h;
}

// C, S, S1, S2, S3 at x = theta^2 (NaN and infinity go to the closed forms).
[[gnu::always_inline]] inline HalfAngle half_angle(double x) noexcept {
  if (!(x <= std::numbers::pi * std::numbers::pi)) return half_angle_closed(x);
  const simd::Pair xx = simd::broadcast(x);
  const simd::Pair cs = kernel::estrin(half::kCS, xx), s12 = kernel::estrin(half::kS12, xx);
  return {cs[0], cs[1], s12[0], s12[1], kernel::estrin(half::kS3, x)};
}

// Three-vectors as {x, y} in a pair and z apart (two instructions per vector operation instead of
// three on SSE2), for the sampling kernel below. The same arithmetic per component as Eigen's.
namespace v3 {
struct V {
  simd::Pair xy;
  double z;
};
[[gnu::always_inline]] inline V load(const Eigen::Vector3d& a) noexcept { return {simd::pair(a.x(), a.y()), a.z()}; }
[[gnu::always_inline]] inline Eigen::Vector3d store(const V& a) noexcept {
  return Eigen::Vector3d(a.xy[0], a.xy[1], a.z);
}
[[gnu::always_inline]] inline V operator+(const V& a, const V& b) noexcept { return {a.xy + b.xy, a.z + b.z}; }
[[gnu::always_inline]] inline V operator-(const V& a, const V& b) noexcept { return {a.xy - b.xy, a.z - b.z}; }
// k a, with k given in both lanes of a pair (its lane 0 scales z).
[[gnu::always_inline]] inline V operator*(simd::Pair k, const V& a) noexcept { return {k * a.xy, k[0] * a.z}; }
[[gnu::always_inline]] inline double dot(const V& a, const V& b) noexcept {
  const simd::Pair p = a.xy * b.xy;
  return (p[0] + p[1]) + a.z * b.z;
}
// a x b = (a_y b_z - a_z b_y, a_z b_x - a_x b_z, a_x b_y - a_y b_x): with the swapped pairs
// (a_y, a_x), (b_y, b_x) the first two are (a_y b_z - a_z b_y, a_x b_z - a_z b_x) with the second
// negated (exact), the third the difference of the lanes of (a_x b_y, a_y b_x). `flip` = {1, -1}.
[[gnu::always_inline]] inline V cross(const V& a, const V& b, simd::Pair flip) noexcept {
  const simd::Pair sa = simd::pair(a.xy[1], a.xy[0]), sb = simd::pair(b.xy[1], b.xy[0]);
  const simd::Pair xy = (sa * simd::broadcast(b.z) - sb * simd::broadcast(a.z)) * flip;
  const simd::Pair p = a.xy * sb;
  return {xy, p[0] - p[1]};
}
// The constants the kernel scales by, in both lanes (read through simd::opaque, pair.hpp).
inline constexpr std::array<simd::Pair, 11> kConstants = {
    simd::broadcast(2.0),  simd::broadcast(3.0),  simd::broadcast(4.0),  simd::broadcast(5.0),
    simd::broadcast(6.0),  simd::broadcast(12.0), simd::broadcast(20.0), simd::broadcast(24.0),
    simd::broadcast(60.0), simd::pair(1.0, -1.0), simd::broadcast(-0.25)};
}  // namespace v3

// Segment s at u in the world frame (c2_spline.hpp, Segment): q = exp(r_w) base, omega, alpha and
// jerk by the formulas above, on v3 vectors; r and its first three time derivatives from the
// coefficients c (r = sum c_k u^(k+1)) by Horner.
[[gnu::always_inline]] inline Motion evaluate_world(const Segment& seg, double u) noexcept {
  using simd::broadcast;
  using v3::V;
  const simd::Pair* k = simd::opaque(v3::kConstants.data());  // 2, 3, 4, 5, 6, 12, 20, 24, 60, {1, -1}, -1/4
  const V c0 = v3::load(seg.c[0]), c1 = v3::load(seg.c[1]), c2 = v3::load(seg.c[2]), c3 = v3::load(seg.c[3]),
          c4 = v3::load(seg.c[4]);
  const simd::Pair uu = broadcast(u);
  const V r = uu * (c0 + uu * (c1 + uu * (c2 + uu * (c3 + uu * c4))));
  const V r1 = c0 + uu * (k[0] * c1 + uu * (k[1] * c2 + uu * (k[2] * c3 + uu * (k[3] * c4))));
  const V r2 = k[0] * c1 + uu * (k[4] * c2 + uu * (k[5] * c3 + uu * (k[6] * c4)));
  const V r3 = k[4] * c2 + uu * (k[7] * c3 + uu * (k[8] * c4));
  const double ih = 1.0 / seg.h, ih2 = ih * ih;
  const V v = broadcast(ih) * r1, vd = broadcast(ih2) * r2, vdd = broadcast(ih2 * ih) * r3;
  const HalfAngle h = half_angle(v3::dot(r, r));
  const double y1 = 2.0 * v3::dot(r, v), y2 = 2.0 * (v3::dot(v, v) + v3::dot(r, vd));
  const double y3 = 2.0 * (3.0 * v3::dot(v, vd) + v3::dot(r, vdd));
  const double C = h.c, S = h.s, y11 = y1 * y1, y111 = y11 * y1, y12 = y1 * y2;
  const double t1 = h.s1 * y1, t2 = h.s2 * y11 + h.s1 * y2, t3 = h.s3 * y111 + 3.0 * h.s2 * y12 + h.s1 * y3;
  const double c1s = -0.25 * (S * y1), c2s = -0.25 * (h.s1 * y11 + S * y2);
  const double c3s = -0.25 * (h.s2 * y111 + 3.0 * h.s1 * y12 + S * y3);
  // The coefficients times 2 (omega = 2 vec(e' e^*), ...; exact).
  const double cs = 2.0 * (C * S), ss = 2.0 * (S * S);
  const simd::Pair flip = k[9];
  const V vr = v3::cross(v, r, flip), vdr = v3::cross(vd, r, flip);
  Motion m;
  m.omega = v3::store(broadcast(2.0 * (C * t1 - c1s * S)) * r + broadcast(cs) * v - broadcast(ss) * vr);
  m.alpha = v3::store(broadcast(2.0 * (C * t2 - c2s * S)) * r + broadcast(4.0 * C * t1) * v + broadcast(cs) * vd -
                      broadcast(4.0 * S * t1) * vr - broadcast(ss) * vdr);
  const V tail = v3::cross(vdd, r, flip) + v3::cross(vd, v, flip);
  m.jerk = v3::store(broadcast(2.0 * (C * t3 - c3s * S + c1s * t2 - c2s * t1)) * r +
                     broadcast(2.0 * (3.0 * C * t2 + 2.0 * c1s * t1 - c2s * S)) * v +
                     broadcast(2.0 * (3.0 * C * t1 + c1s * S)) * vd + broadcast(cs) * vdd -
                     broadcast(4.0 * (S * t2 + t1 * t1)) * vr - broadcast(8.0 * S * t1) * vdr - broadcast(ss) * tail);
  // q = e base by components, e = (C, S r).
  const double ew = C, ex = S * r.xy[0], ey = S * r.xy[1], ez = S * r.z;
  const double bw = seg.base.w(), bx = seg.base.x(), by = seg.base.y(), bz = seg.base.z();
  m.q = Eigen::Quaterniond(ew * bw - ex * bx - ey * by - ez * bz, ew * bx + ex * bw + ey * bz - ez * by,
                           ew * by - ex * bz + ey * bw + ez * bx, ew * bz + ex * by - ey * bx + ez * bw);
  return m;
}

// The same in the body frame (c2::evaluate): R(q)^T times the world vectors.
[[gnu::always_inline]] inline Motion evaluate(const Segment& s, double u) noexcept {
  Motion m = evaluate_world(s, u);
  const Eigen::Matrix3d rt = m.q.toRotationMatrix().transpose();
  m.omega = rt * m.omega;
  m.alpha = rt * m.alpha;
  m.jerk = rt * m.jerk;
  return m;
}

}  // namespace rotrax::c2::detail
