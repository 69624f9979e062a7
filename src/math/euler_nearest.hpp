// The equivalent of an Euler triple nearest to a previous one: whole turns per angle, and the
// second triple of the same rotation. Private to src/math (euler.cpp).
// Away from gimbal lock the two triples of one rotation are (a1, a2, a3) and
// (a1 + pi, pi - a2, a3 + pi) for Tait-Bryan, (a1 + pi, -a2, a3 + pi) for proper Euler, each angle
// also mod 2 pi; the nearer to p wins (the first on a tie).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "rotrax/math/euler.hpp"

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

// Both triples of principal angles a, each angle nearest to p.
struct Candidates {
  Eigen::Vector3d one, two;
};

// The second triple's angle n before the whole turns.
inline double second_angle(const Eigen::Vector3d& a, EulerConvention c, int n) noexcept {
  using std::numbers::pi;
  if (n == 1) return c.proper() ? -a[1] : pi - a[1];
  return a[n] + pi;
}

inline Candidates candidates(const Eigen::Vector3d& a, EulerConvention c, const Eigen::Vector3d& p) noexcept {
  Candidates k;
  for (int n = 0; n < 3; ++n) {
    k.one[n] = nearest(a[n], p[n]);
    k.two[n] = nearest(second_angle(a, c, n), p[n]);
  }
  return k;
}

// The same for p, given `known` = candidates(a, c, known_p): an angle whose previous value has the
// same bits in p and known_p is taken from `known` (nearest is a function of its two arguments).
inline Candidates candidates(const Eigen::Vector3d& a, EulerConvention c, const Eigen::Vector3d& p,
                             const Candidates& known, const Eigen::Vector3d& known_p) noexcept {
  Candidates k;
  for (int n = 0; n < 3; ++n) {
    if (std::bit_cast<std::uint64_t>(p[n]) == std::bit_cast<std::uint64_t>(known_p[n])) {
      k.one[n] = known.one[n];
      k.two[n] = known.two[n];
    } else {
      k.one[n] = nearest(a[n], p[n]);
      k.two[n] = nearest(second_angle(a, c, n), p[n]);
    }
  }
  return k;
}

// The nearer of the two to p (the first on a tie); `second` tells which was taken. Component by
// component (the squared distances summed in Eigen's squaredNorm order), so the candidates are
// not reloaded as 16-byte vectors from 8-byte stores (a store-forwarding stall per call).
inline EulerAngles choose(const Candidates& k, const Eigen::Vector3d& p, bool& second) noexcept {
  double d1 = 0.0, d2 = 0.0;
  for (int n = 0; n < 3; ++n) {
    const double e1 = k.one[n] - p[n], e2 = k.two[n] - p[n];
    d1 = n == 0 ? e1 * e1 : d1 + e1 * e1;
    d2 = n == 0 ? e2 * e2 : d2 + e2 * e2;
  }
  second = !(d1 <= d2);
  EulerAngles e;
  for (int n = 0; n < 3; ++n) e.angles[n] = second ? k.two[n] : k.one[n];
  return e;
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
