// The equivalent of an Euler triple nearest to a previous one: whole turns per angle, and the
// second triple of the same rotation. Private to src/math (euler.cpp).
// Away from gimbal lock the two triples of one rotation are (a1, a2, a3) and
// (a1 + pi, pi - a2, a3 + pi) for Tait-Bryan, (a1 + pi, -a2, a3 + pi) for proper Euler, each angle
// also mod 2 pi; the nearer to p wins (the first on a tie).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "rotrax/math/euler.hpp"
#include "rotrax/math/pair.hpp"

namespace rotrax::euler_detail {

// std::round(y) (halves away from zero) for |y| < 2^52, where the truncation by conversion is
// exact and so is f = y - t; inline and without a branch on y (the second triple sits half a turn
// from the previous angles, so |y| crosses 1/2 back and forth there: a branch mispredicts, and
// glibc's round is a call on the x86-64 baseline). 0 for |y| < 1/2, +-0 as std::round otherwise.
inline double round_half_away(double y) noexcept {
  const double t = static_cast<double>(static_cast<std::int64_t>(y));
  const double f = y - t;
  return t + std::copysign(std::abs(f) >= 0.5 ? 1.0 : 0.0, f);
}

// The equivalent of x (mod 2 pi) nearest to p: x + 2 pi round((p - x) / (2 pi)) (for |y| < 1/2
// that adds +0, the same bits as not rounding). Huge or NaN differences go to std::round.
inline double nearest(double x, double p) noexcept {
  using std::numbers::pi;
  const double y = (p - x) * (0.5 / pi);
  return x + 2.0 * pi * (std::abs(y) < 0x1p52 ? round_half_away(y) : std::round(y));
}

// The pair constants below in both lanes, read through simd::opaque (pair.hpp: loaded as they are).
namespace pairs {
inline constexpr std::size_t kHalf = 0, kOne = 1, kTurn = 2, kPerTurn = 3, kLimit31 = 4, kLimit20 = 5, kFirst = 6;
inline constexpr std::array<simd::Pair, 7> kTable = {
    simd::broadcast(0.5),
    simd::broadcast(1.0),
    simd::broadcast(2.0 * std::numbers::pi),
    simd::broadcast(0.5 / std::numbers::pi),
    simd::broadcast(0x1p31),
    simd::broadcast(0x1p20),
    simd::broadcast(2.0 * std::numbers::pi * std::numbers::pi - 1e-3)};  // kFirst: nearest_first's bound
[[gnu::always_inline]] inline const simd::Pair* table() noexcept { return simd::opaque(kTable.data()); }
}  // namespace pairs

// The same for two angles at once, lane by lane, given y = (p - x) / (2 pi) with |y| < 2^31
// (where the truncation is exact): the same bits as nearest() per lane. k: pairs::table().
inline simd::Pair nearest_small(simd::Pair x, simd::Pair y, const simd::Pair* k) noexcept {
  const simd::Pair t = simd::trunc_small(y), f = y - t;
  const simd::Pair half_or_more = simd::and_mask(simd::less_equal(k[pairs::kHalf], simd::abs(f)), k[pairs::kOne]);
  return x + k[pairs::kTurn] * (t + simd::copysign(half_or_more, f));
}

// Both triples of principal angles a, each angle nearest to p: lane 0 of k[n] is angle n of the
// first triple, lane 1 that of the second.
struct Candidates {
  std::array<simd::Pair, 3> k;
};

// The second triple's angle n before the whole turns.
inline double second_angle(const Eigen::Vector3d& a, EulerConvention c, int n) noexcept {
  using std::numbers::pi;
  if (n == 1) return c.proper() ? -a[1] : pi - a[1];
  return a[n] + pi;
}

// Out of line: a previous angle some 2^31 turns away, or NaN (never on a continuous stream).
[[gnu::noinline, gnu::cold]] inline Candidates candidates_far(const std::array<simd::Pair, 3>& x,
                                                              const Eigen::Vector3d& p) noexcept {
  Candidates k;
  for (int n = 0; n < 3; ++n) k.k[n] = simd::pair(nearest(x[n][0], p[n]), nearest(x[n][1], p[n]));
  return k;
}

inline Candidates candidates(const Eigen::Vector3d& a, EulerConvention c, const Eigen::Vector3d& p) noexcept {
  const simd::Pair* t = pairs::table();
  std::array<simd::Pair, 3> x, y;
  for (int n = 0; n < 3; ++n) {
    x[n] = simd::pair(a[n], second_angle(a, c, n));
    y[n] = (simd::broadcast(p[n]) - x[n]) * t[pairs::kPerTurn];
  }
  const simd::Pair limit = t[pairs::kLimit31];
  if (!simd::all(simd::less(simd::abs(y[0]), limit) & simd::less(simd::abs(y[1]), limit) &
                 simd::less(simd::abs(y[2]), limit))) {
    return candidates_far(x, p);
  }
  Candidates k;
  for (int n = 0; n < 3; ++n) k.k[n] = nearest_small(x[n], y[n], t);
  return k;
}

// The nearer of the two to p (the first on a tie); `second` tells which was taken. The squared
// distances of both triples in the two lanes, summed in Eigen's squaredNorm order.
inline EulerAngles choose(const Candidates& k, const Eigen::Vector3d& p, bool& second) noexcept {
  const simd::Pair e0 = k.k[0] - simd::broadcast(p[0]), e1 = k.k[1] - simd::broadcast(p[1]),
                   e2 = k.k[2] - simd::broadcast(p[2]);
  const simd::Pair d = e0 * e0 + e1 * e1 + e2 * e2;
  second = !(d[0] <= d[1]);
  EulerAngles e;
  for (int n = 0; n < 3; ++n) e.angles[n] = second ? k.k[n][1] : k.k[n][0];
  return e;
}

// The common case of choose(candidates(a, c, p), p, second) for two previous triples p_a, p_b at
// once (lanes 0 and 1): the first triple's candidates and their residuals u, m, w (angles 1, 2, 3)
// to both; where m^2 + 2 pi (u + w) <= 2 pi^2 - kMargin the first triple is the nearer, so choose()
// would take it, and this returns true with the same bits (the same arithmetic, lane by lane).
// Proof: the residuals of candidates are circle distances (at most pi); the second triple adds pi
// to a1 and a3, so its residuals there are pi - u and pi - w, and whatever its middle one m',
//   d2 - d1 = (pi - u)^2 + (pi - w)^2 + m'^2 - u^2 - w^2 - m^2 >= 2 pi^2 - 2 pi (u + w) - m^2 >= kMargin.
// kMargin = 1e-3 is far above the rounding of these sums: below 2^20 turns (checked) each residual
// is exact to a few ulp of 2 pi 2^20, ~4e-9, so the computed d2 - d1 is off by less than 1e-7.
// False (nothing decided) otherwise, e.g. a dropped third joint angle near pi: choose() decides.
inline bool nearest_first(const Eigen::Vector3d& a, const Eigen::Vector3d& pa, const Eigen::Vector3d& pb,
                          Eigen::Vector3d& ea, Eigen::Vector3d& eb) noexcept {
  const simd::Pair* t = pairs::table();  // t[kFirst] = 2 pi^2 - kMargin, kMargin = 1e-3
  std::array<simd::Pair, 3> p, y;
  for (int n = 0; n < 3; ++n) {
    p[n] = simd::pair(pa[n], pb[n]);
    y[n] = (p[n] - simd::broadcast(a[n])) * t[pairs::kPerTurn];
  }
  const simd::Pair limit = t[pairs::kLimit20];
  if (!simd::all(simd::less(simd::abs(y[0]), limit) & simd::less(simd::abs(y[1]), limit) &
                 simd::less(simd::abs(y[2]), limit))) {
    return false;
  }
  std::array<simd::Pair, 3> k;
  for (int n = 0; n < 3; ++n) k[n] = nearest_small(simd::broadcast(a[n]), y[n], t);
  const simd::Pair u = simd::abs(k[0] - p[0]), m = simd::abs(k[1] - p[1]), w = simd::abs(k[2] - p[2]);
  if (!simd::all(simd::less_equal(m * m + t[pairs::kTurn] * (u + w), t[pairs::kFirst]))) {
    return false;
  }
  for (int n = 0; n < 3; ++n) {
    ea[n] = k[n][0];
    eb[n] = k[n][1];
  }
  return true;
}

// The sines and cosines of the chosen triple from those of the principal one: whole turns leave
// them as they are; the second triple adds pi to a1 and a3 and takes pi - a2 (Tait-Bryan) or -a2
// (proper).
inline EulerTrig chosen_trig(const EulerTrig& principal_trig, EulerConvention c, bool second) noexcept {
  EulerTrig trig = principal_trig;
  if (second) {
    for (int n : {0, 2}) {
      trig.s[n] = -trig.s[n];
      trig.c[n] = -trig.c[n];
    }
    if (c.proper()) {
      trig.s[1] = -trig.s[1];
    } else {
      trig.c[1] = -trig.c[1];
    }
  }
  return trig;
}

}  // namespace rotrax::euler_detail
