// Evaluation of one c2 segment (the formulas of include/rotrax/plan/c2_spline.hpp), inline so that
// the sampler's hot path (Trajectory::eval) keeps the results in registers. Private to src/plan.
#pragma once

#include <array>
#include <cmath>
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
// a, A1, A2 as they are, J = J_r (body frame); negated, J = J_l (world frame, WorldSegment).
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

// r and its first three time derivatives at u from the coefficients c (r = sum c_k u^(k+1)) of a
// segment of duration h [s], by Horner.
struct Rotvec {
  Eigen::Vector3d r, v, vd, vdd;
};
[[gnu::always_inline]] inline Rotvec rotvec(const std::array<Eigen::Vector3d, 5>& c, double h, double u) noexcept {
  const Eigen::Vector3d r = u * (c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * c[4]))));
  const Eigen::Vector3d r1 = c[0] + u * (2.0 * c[1] + u * (3.0 * c[2] + u * (4.0 * c[3] + u * 5.0 * c[4])));
  const Eigen::Vector3d r2 = 2.0 * c[1] + u * (6.0 * c[2] + u * (12.0 * c[3] + u * 20.0 * c[4]));
  const Eigen::Vector3d r3 = 6.0 * c[2] + u * (24.0 * c[3] + u * 60.0 * c[4]);
  const double ih = 1.0 / h;
  return {r, ih * r1, (ih * ih) * r2, (ih * ih * ih) * r3};
}

// Segment s at u in the world frame (c2_spline.hpp, Segment): q = exp(r_w) base.
[[gnu::always_inline]] inline Motion evaluate_world(const Segment& s, double u) noexcept {
  const Rotvec rv = rotvec(s.c, s.h, u);
  const Coefficients k = coefficients(rv.r.squaredNorm());
  Coefficients left = k;  // J_l = J_r(-r): a and its derivatives change sign, b's do not
  left.a = -k.a;
  left.A1 = -k.A1;
  left.A2 = -k.A2;
  Motion m = derivatives(rv.r, rv.v, rv.vd, rv.vdd, left);
  // exp(r_w) = (cos(theta/2), sin(theta/2)/theta r_w), times base by components.
  const double ew = k.half_cos, ex = k.sinc_half * rv.r.x(), ey = k.sinc_half * rv.r.y(), ez = k.sinc_half * rv.r.z();
  const double bw = s.base.w(), bx = s.base.x(), by = s.base.y(), bz = s.base.z();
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
