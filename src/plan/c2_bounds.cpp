// Cheap certified bounds of a c2 segment's peaks (the derivation is in rotrax/plan/c2_bounds.hpp).
#include "rotrax/plan/c2_bounds.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace rotrax::c2 {
namespace {

using V3 = Eigen::Vector3d;
constexpr int kDegree = 5;
using Poly = std::array<V3, kDegree + 1>;  // sum_j a_j u^j
constexpr int kGrid = 16;                  // grid pieces on [0, 1] (tightness only: the bound holds for any)

Poly derivative(const Poly& p) noexcept {
  Poly d;
  for (int j = 0; j < kDegree; ++j) d[j] = static_cast<double>(j + 1) * p[j + 1];
  d[kDegree] = V3::Zero();
  return d;
}

double sup(const V3* a, int n) noexcept;

// sup over [0, 1] of |p| for p = sum_{j <= D} a[j] u^j (c2_bounds.hpp): grid values plus D^2/8
// sup |p''|, sup |p''| bounded the same way (recursively), and degree <= 1 exactly by its ends (a
// norm is convex); never above sum, the coefficients' norms summed; plus the rounding margin. On
// the degree D as a constant, so that the grid and Horner's loops unroll.
template <int D>
double poly_sup(const V3* a, double sum) noexcept {
  constexpr int pieces = D <= 1 ? 1 : kGrid;
  double grid = 0.0;
  for (int i = 0; i <= pieces; ++i) {
    const double u = static_cast<double>(i) / pieces;
    V3 v = a[D];
    for (int j = D - 1; j >= 0; --j) v = v * u + a[j];
    grid = std::max(grid, v.squaredNorm());
  }
  double bound = std::sqrt(grid);
  if constexpr (D > 1) {
    std::array<V3, D - 1> d2;  // p'', as derivative() twice
    for (int j = 0; j + 2 <= D; ++j) d2[j] = static_cast<double>(j + 1) * (static_cast<double>(j + 2) * a[j + 2]);
    constexpr double d = 1.0 / pieces;
    bound += d * d / 8.0 * sup(d2.data(), D - 1);
  }
  // Horner's rounding: at most 2 d + 2 ulps of sum |a_j| per component, the norm a few more.
  return std::min(sum, bound) * (1.0 + 1e-14) + 4e-15 * sum;
}

// The same for n coefficients a[0..n-1], at the degree of the last non-zero one.
double sup(const V3* a, int n) noexcept {
  double sum = 0.0;
  for (int j = 0; j < n; ++j) sum += a[j].norm();
  int deg = n - 1;
  while (deg > 0 && a[deg].isZero(0.0)) --deg;
  switch (deg) {
    case 0: return poly_sup<0>(a, sum);
    case 1: return poly_sup<1>(a, sum);
    case 2: return poly_sup<2>(a, sum);
    case 3: return poly_sup<3>(a, sum);
    default: return poly_sup<4>(a, sum);  // r' of a quintic: the highest degree here
  }
}

}  // namespace

RateBounds rate_bounds(const Segment& s) noexcept {
  Poly r;
  r[0] = V3::Zero();
  for (int k = 0; k < 5; ++k) r[k + 1] = s.c[static_cast<std::size_t>(k)];
  const Poly r1 = derivative(r), r2 = derivative(r1), r3 = derivative(r2);
  // R only scales the small terms c1, c2: the coefficients' sum bounds it (triangle inequality).
  double big_r = 0.0;
  for (const V3& c : s.c) big_r += c.norm();
  big_r *= 1.0 + 1e-14;
  const double s1 = sup(r1.data(), kDegree), s2 = sup(r2.data(), kDegree - 1), s3 = sup(r3.data(), kDegree - 2);
  const double c1 = std::min(0.5, big_r / 6.0), c2 = std::min(1.0 / 3.0, big_r / 12.0);
  const double h = s.h;
  RateBounds b;
  const double al = s2 + c1 * s1 * s1;
  b.omega = s1 / h;
  b.alpha = al / (h * h);
  const double cross = std::min(2.5, 0.5 + 2.0 * big_r);  // the S1 S2 terms (c2_bounds.hpp, d)
  b.jerk = (s3 + cross * s1 * s2 + (c1 + c2) * s1 * s1 * s1) / (h * h * h);
  // The sums and products above round too: a relative hair over them.
  b.omega *= 1.0 + 1e-14;
  b.alpha *= 1.0 + 1e-14;
  b.jerk *= 1.0 + 1e-14;
  return b;
}

}  // namespace rotrax::c2
