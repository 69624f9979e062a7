// Inline trigonometric kernels for the per-tick paths (spline evaluation, Euler decomposition):
// sin and cos on |x| <= pi/2, atan on [0, 1] and atan2, by Taylor series after an exact or
// nearly exact argument reduction (the textbook method, e.g. Muller, "Elementary Functions",
// 3rd ed. 2016, ch. 11: reduce, then a short polynomial). No table, no branch on the data beyond
// the reduction. Accurate to 4 ulp (tests/math/trig_kernels_test.cpp, against long-double libm:
// worst 2.8 ulp over 3e6 arguments each).
// Why: glibc's atan2, asin and acos cost ~20 ns a call here, several times these kernels.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <type_traits>

#include "rotrax/math/pair.hpp"

namespace rotrax::kernel {

namespace detail {

// Taylor coefficients of sin(x)/x, cos(x) and atan(x)/x in y = x^2.
constexpr std::array<double, 11> sin_taylor() {
  std::array<double, 11> c{};
  c[0] = 1.0;
  for (int k = 1; k < 11; ++k) c[k] = -c[k - 1] / ((2.0 * k) * (2.0 * k + 1));
  return c;
}
constexpr std::array<double, 12> cos_taylor() {
  std::array<double, 12> c{};
  c[0] = 1.0;
  for (int k = 1; k < 12; ++k) c[k] = -c[k - 1] / ((2.0 * k - 1) * (2.0 * k));
  return c;
}
constexpr std::array<double, 10> atan_taylor() {
  std::array<double, 10> c{};
  for (int k = 0; k < 10; ++k) c[k] = (k % 2 == 0 ? 1.0 : -1.0) / (2.0 * k + 1);
  return c;
}
// Taylor coefficients of asin(y)/y in z = y^2 after the leading 1: c_1 .. c_22 with c_0 = 1,
// c_k = c_{k-1} (2k-1)^2 / (2k (2k+1)).
constexpr std::array<double, 22> asin_taylor_tail() {
  std::array<double, 22> t{};
  double c = 1.0;
  for (int k = 1; k <= 22; ++k) {
    c *= ((2.0 * k - 1) * (2.0 * k - 1)) / ((2.0 * k) * (2.0 * k + 1));
    t[static_cast<std::size_t>(k - 1)] = c;
  }
  return t;
}
inline constexpr auto kSin = sin_taylor();
inline constexpr auto kCos = cos_taylor();
inline constexpr auto kAtan = atan_taylor();
inline constexpr auto kAsinTail = asin_taylor_tail();

// sum_{k >= 1} c[k] y^(k-1) by Estrin's scheme (independent partial sums instead of one Horner
// chain). The callers add the leading term c[0] last, so the rounding of the tail, a small
// correction, moves the result by well under an ulp.
// T is double or simd::Pair (lane by lane, the same arithmetic: the same bits per lane); the
// coefficients C are doubles, or for a pair T their broadcasts (broadcast_all: constants the
// compiler loads as they are, instead of broadcasting each double at run time).
template <class C>
[[gnu::always_inline]] inline const C* constants(const C* c) noexcept {
  if constexpr (std::is_same_v<C, simd::Pair>) {
    return simd::opaque(c);  // pair tables from memory (pair.hpp, opaque)
  } else {
    return c;
  }
}

template <class T, class C, std::size_t N>
[[gnu::always_inline]] inline T estrin_tail(const std::array<C, N>& table, T y) noexcept {
  static_assert(N >= 10 && N <= 12);
  const C* c = constants(table.data());
  const T y2 = y * y, y4 = y2 * y2, y8 = y4 * y4;
  const T q0 = c[1] + c[2] * y, q1 = c[3] + c[4] * y, q2 = c[5] + c[6] * y, q3 = c[7] + c[8] * y;
  T q4 = T{} + c[9];  // c[9] in every lane
  if constexpr (N >= 11) q4 = q4 + c[10] * y;
  if constexpr (N >= 12) q4 = q4 + c[N - 1] * y2;
  return (q0 + q1 * y2) + (q2 + q3 * y2) * y4 + q4 * y8;
}

// Every coefficient in both lanes.
template <std::size_t N>
constexpr std::array<simd::Pair, N> broadcast_all(const std::array<double, N>& c) {
  std::array<simd::Pair, N> t{};
  for (std::size_t k = 0; k < N; ++k) t[k] = simd::broadcast(c[k]);
  return t;
}

// c as a T: a double as is, or both lanes of a pair.
template <class T, class C>
[[gnu::always_inline]] constexpr T lift(C c) noexcept {
  if constexpr (std::is_same_v<T, C>) {
    return c;
  } else {
    return T{c, c};
  }
}
}  // namespace detail

// sum_k c[k] y^k by Estrin's scheme for any length: pairs c[2i] + c[2i+1] y, then the same on
// those in y^2, and so on (depth log2 N instead of a chain of N). T is double or simd::Pair (two
// polynomials at once); the coefficients C are doubles or pairs (one polynomial per lane).
namespace detail {
template <class T, class C, std::size_t N>
[[gnu::always_inline]] inline T estrin_from(const C* c, T y) noexcept {
  if constexpr (N == 1) {
    return lift<T>(c[0]);
  } else {
    std::array<T, (N + 1) / 2> p{};
#pragma GCC unroll 16
    for (std::size_t i = 0; i < N / 2; ++i) p[i] = c[2 * i] + c[2 * i + 1] * y;
    if constexpr (N % 2 == 1) p[N / 2] = lift<T>(c[N - 1]);
    return estrin_from<T, T, (N + 1) / 2>(p.data(), y * y);
  }
}
}  // namespace detail

template <class T, class C, std::size_t N>
[[gnu::always_inline]] inline T estrin(const std::array<C, N>& c, T y) noexcept {
  return detail::estrin_from<T, C, N>(detail::constants(c.data()), y);
}

namespace detail {

// The Taylor tails of sin(x)/x and cos x in y = x^2 side by side, lane 0 and lane 1: c_1 .. c_11
// of each (one more term of sin than sin_cos_small uses: the same length for both lanes).
constexpr std::array<simd::Pair, 11> sinc_cos_tail() {
  std::array<simd::Pair, 11> t{};
  double s = 1.0, c = 1.0;
  for (int k = 1; k <= 11; ++k) {
    s = -s / ((2.0 * k) * (2.0 * k + 1));
    c = -c / ((2.0 * k - 1) * (2.0 * k));
    t[static_cast<std::size_t>(k - 1)] = simd::pair(s, c);
  }
  return t;
}
inline constexpr auto kSincCosTail = sinc_cos_tail();
// The same tails one at a time (for two arguments in two lanes), by the same arithmetic as
// sinc_cos_tail (so the same bits); not read back from the pairs: Clang does not evaluate a
// vector-extension element access in a constant expression.
constexpr std::array<double, 11> lane_tail(int lane) {
  std::array<double, 11> t{};
  double v = 1.0;
  for (int k = 1; k <= 11; ++k) {
    v = lane == 0 ? -v / ((2.0 * k) * (2.0 * k + 1)) : -v / ((2.0 * k - 1) * (2.0 * k));
    t[static_cast<std::size_t>(k - 1)] = v;
  }
  return t;
}
inline constexpr auto kSincTail = lane_tail(0);
inline constexpr auto kCosTail = lane_tail(1);
inline constexpr auto kSincTailPair = broadcast_all(kSincTail);
inline constexpr auto kCosTailPair = broadcast_all(kCosTail);
inline constexpr auto kAsinTailPair = broadcast_all(kAsinTail);

}  // namespace detail

// sin x and cos x for |x| <= pi/2 [rad]: Taylor series to x^21 / x^22 in x^2. The series
// alternate with decreasing terms there, so the error is below the first omitted term,
// (pi/2)^23 / 23! = 1.3e-18: rounding only (a few ulp).
[[gnu::always_inline]] inline void sin_cos_small(double x, double& sn, double& cs) noexcept {
  const double x2 = x * x;
  sn = x + (x * x2) * detail::estrin_tail(detail::kSin, x2);
  cs = 1.0 + x2 * detail::estrin_tail(detail::kCos, x2);
}

// {sin(x) / x, cos x} for |x| <= pi/2 [rad], from x (sinc_cos) or from x^2 (sinc_cos_sq, no square
// root needed where the square is at hand): the Taylor series to x^22 (sin x / x) and x^22
// (cos x), both in one Estrin evaluation on a pair. The series alternate with decreasing terms
// there, so the error is below the first omitted term, (pi/2)^24 / 24! < 3e-19, plus rounding;
// no division and no special case at x = 0 (exactly {1, 1}).
[[gnu::always_inline]] inline simd::Pair sinc_cos_sq(double x2) noexcept {
  return 1.0 + x2 * estrin(detail::kSincCosTail, simd::pair(x2, x2));
}
[[gnu::always_inline]] inline simd::Pair sinc_cos(double x) noexcept { return sinc_cos_sq(x * x); }
// The same for two arguments, lane by lane: sinc = {sin x0 / x0, sin x1 / x1}, cos likewise.
[[gnu::always_inline]] inline void sinc_cos(simd::Pair x, simd::Pair& sinc, simd::Pair& cos) noexcept {
  const simd::Pair x2 = x * x;
  sinc = 1.0 + x2 * estrin(detail::kSincTailPair, x2);
  cos = 1.0 + x2 * estrin(detail::kCosTailPair, x2);
}

// asin(sqrt z) / sqrt z for 0 <= z <= 1/4 (the angle over its sine, for sines up to 1/2), by its
// Taylor series sum c_k z^k, c_k = (2k)! / (4^k (k!)^2 (2k+1)), to z^22. The terms are positive
// and each is at most z times the one before, so the omitted tail is below
// c_23 z^23 / (1 - z) <= 4/3 * 2.5e-3 * 4^-23 = 4.7e-17 (0.2 ulp of the result, which is in
// [1, pi/3 / (1/2)] = [1, 1.05]); rounding adds a few ulp (tests/math/trig_kernels_test.cpp).
// Why not libm: asin is ~20 ns a call here and this needs no square root before it (the caller
// has z = sin^2, e.g. from a chord length).
// T is double or simd::Pair (lane by lane).
template <class T>
[[gnu::always_inline]] inline T asin_ratio(T z) noexcept {
  if constexpr (std::is_same_v<T, simd::Pair>) {
    return 1.0 + z * estrin(detail::kAsinTailPair, z);
  } else {
    return 1.0 + z * estrin(detail::kAsinTail, z);
  }
}

// atan(y / x) [rad] in [0, pi/4] for 0 <= y <= x, x > 0, with one division: the ratio is reduced
// to the nearest of tan(j pi/12), j = 0..3, by atan t = j pi/12 + atan z with
// z = (t - c_j) / (1 + c_j t) = (y - c_j x) / (x + c_j y), |z| <= tan(pi/24) = 0.13165; then
// atan z = z sum (-1)^k z^2k / (2k+1) to z^19: alternating and decreasing, the error is below the
// first omitted term z^21/21 < 1.2e-19 |z|. j = 0 is no reduction (small results keep their
// relative accuracy); for j > 0 the result is >= pi/24 and the rounding of c_j (1e-17) is far below
// an ulp of it.
namespace detail {
// The edges tan(pi/24), tan(3 pi/24), tan(5 pi/24) between the tan(j pi/12), and per j the
// reduction {c_j, j pi/12} (c_0 = 0 leaves y and x exact).
inline constexpr double kAtanEdge[3] = {0.13165249758739583, 0.41421356237309515, 0.76732698797896040};
inline constexpr double kAtanTan[4] = {0.0, 0.26794919243112270, 0.57735026918962576,
                                       1.0};  // 0, 2 - sqrt 3, 1/sqrt 3, 1
inline constexpr double kAtanBase[4] = {0.0, std::numbers::pi / 12.0, std::numbers::pi / 6.0, std::numbers::pi / 4.0};
inline constexpr std::array<simd::Pair, 4> kAtanReduction = {
    simd::pair(kAtanTan[0], kAtanBase[0]), simd::pair(kAtanTan[1], kAtanBase[1]), simd::pair(kAtanTan[2], kAtanBase[2]),
    simd::pair(kAtanTan[3], kAtanBase[3])};
inline constexpr auto kAtanPair = broadcast_all(kAtan);
// The pair kernels' other constants: the three edges, kTiny (below), pi/2 and pi in both lanes.
inline constexpr std::array<simd::Pair, 6> kAtanPairConstants = {
    simd::broadcast(kAtanEdge[0]),           simd::broadcast(kAtanEdge[1]),
    simd::broadcast(kAtanEdge[2]),           simd::broadcast(4.9406564584124654e-324),
    simd::broadcast(std::numbers::pi / 2.0), simd::broadcast(std::numbers::pi)};
// The smallest positive double: the denominator x + c_j y is at least x, so for x > 0 max() leaves
// it as it is; for x = y = 0 (j = 0, numerator +0) it makes z = +0 instead of 0/0.
inline constexpr double kTiny = 4.9406564584124654e-324;

// atan_ratio for 0 <= y <= x, also x = y = 0 (then +0).
[[gnu::always_inline]] inline double atan_ratio_nonnegative(double y, double x) noexcept {
  // j without branches (the j of consecutive calls is unpredictable).
  const int j = static_cast<int>(y > kAtanEdge[0] * x) + static_cast<int>(y > kAtanEdge[1] * x) +
                static_cast<int>(y > kAtanEdge[2] * x);
  const double den = x + kAtanTan[j] * y;
  const double z = (y - kAtanTan[j] * x) / (den > kTiny ? den : kTiny);
  const double z2 = z * z;
  return kAtanBase[j] + (z + (z * z2) * estrin_tail(kAtan, z2));
}
}  // namespace detail

[[gnu::always_inline]] inline double atan_ratio(double y, double x) noexcept {
  return detail::atan_ratio_nonnegative(y, x);
}

// atan_ratio for two (y, x) in the two lanes, also x = y = 0 (then +0): the same arithmetic lane
// by lane (the same bits as atan_ratio per lane), the reduction's j as an integer per lane (from
// the same edges) and {c_j, j pi/12} from one table row per lane.
[[gnu::always_inline]] inline simd::Pair atan_ratio(simd::Pair y, simd::Pair x) noexcept {
  using simd::less;
  using namespace detail;
  int j0, j1;
  const simd::Pair* k = constants(kAtanPairConstants.data());
  simd::count_true(less(k[0] * x, y), less(k[1] * x, y), less(k[2] * x, y), j0, j1);
  const simd::Pair r0 = kAtanReduction[static_cast<std::size_t>(j0)], r1 = kAtanReduction[static_cast<std::size_t>(j1)];
  const simd::Pair tan = simd::pair(r0[0], r1[0]), base = simd::pair(r0[1], r1[1]);
  const simd::Pair z = (y - tan * x) / simd::max(x + tan * y, k[3]);  // k[3] = kTiny
  const simd::Pair z2 = z * z;
  return base + (z + (z * z2) * estrin_tail(kAtanPair, z2));
}

// atan t [rad] for 0 <= t <= 1.
[[gnu::always_inline]] inline double atan_unit(double t) noexcept { return atan_ratio(t, 1.0); }

// atan2(y, x) [rad] in [-pi, pi] for finite y, x, with std::atan2's values at signed zeros
// (atan2(+-0, +0) = +-0, atan2(+-0, -0) = +-pi). The octant by |y| <= |x|, atan2 = pi/2 - atan(x/y)
// above the diagonal, pi - that for x < 0, and the sign of y; written as selects, since the octant
// of consecutive calls is unpredictable.
[[gnu::always_inline]] inline double atan2(double y, double x) noexcept {
  using std::numbers::pi;
  const double ax = std::abs(x), ay = std::abs(y);
  const bool above = ay > ax;
  const double lo = above ? ax : ay, hi = above ? ay : ax;
  const double a = detail::atan_ratio_nonnegative(lo, hi);  // +0 for y = x = 0
  double r = above ? pi / 2.0 - a : a;
  r = std::signbit(x) ? pi - r : r;
  return std::copysign(r, y);
}

// atan2(y, x) for y, x >= +0 (e.g. two norms): the same bits, without the sign steps.
[[gnu::always_inline]] inline double atan2_nonnegative(double y, double x) noexcept {
  using std::numbers::pi;
  const bool above = y > x;
  const double lo = above ? x : y, hi = above ? y : x;
  const double a = detail::atan_ratio_nonnegative(lo, hi);
  return above ? pi / 2.0 - a : a;
}

// atan2 for two (y, x) in the two lanes: the same arithmetic lane by lane, so the same bits as
// atan2(y[i], x[i]) (signed zeros included); one division for both. lo and hi by min and max (the
// same choice as above ? ax : ay), and c ? k - a : a as (c ? k : +0) + (c ? -a : a): the same
// value, a being >= +0 (never -0) at both steps.
[[gnu::always_inline]] inline simd::Pair atan2(simd::Pair y, simd::Pair x) noexcept {
  using simd::and_mask, simd::negate_where;
  const simd::Pair ax = simd::abs(x), ay = simd::abs(y);
  const simd::Mask above = simd::less(ax, ay), negative = simd::signbit(x);
  const simd::Pair a = atan_ratio(simd::min(ax, ay), simd::max(ay, ax));
  const simd::Pair* k = detail::constants(detail::kAtanPairConstants.data());  // k[4] = pi/2, k[5] = pi
  simd::Pair r = and_mask(above, k[4]) + negate_where(above, a);
  r = and_mask(negative, k[5]) + negate_where(negative, r);
  return simd::copysign(r, y);
}

}  // namespace rotrax::kernel
