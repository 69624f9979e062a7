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

int degree(const Poly& p) noexcept {
  int d = kDegree;
  while (d > 0 && p[d].isZero(0.0)) --d;
  return d;
}

// sup over [0, 1] of |p| (c2_bounds.hpp): grid values plus D^2/8 sup |p''|, sup |p''| bounded the
// same way (recursively), and degree <= 1 exactly by its ends (a norm is convex); never above
// the sum of the coefficients' norms; plus the rounding margin.
double poly_sup(const Poly& p) noexcept {
  double sum = 0.0;
  for (int j = 0; j <= kDegree; ++j) sum += p[j].norm();
  const int deg = degree(p);
  const int pieces = deg <= 1 ? 1 : kGrid;
  double grid = 0.0;
  for (int i = 0; i <= pieces; ++i) {
    const double u = static_cast<double>(i) / pieces;
    V3 v = p[deg];
    for (int j = deg - 1; j >= 0; --j) v = v * u + p[j];
    grid = std::max(grid, v.squaredNorm());
  }
  double bound = std::sqrt(grid);
  if (deg > 1) {
    const double d = 1.0 / pieces;
    bound += d * d / 8.0 * poly_sup(derivative(derivative(p)));
  }
  // Horner's rounding: at most 2 d + 2 ulps of sum |a_j| per component, the norm a few more.
  return std::min(sum, bound) * (1.0 + 1e-14) + 4e-15 * sum;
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
  const double s1 = poly_sup(r1), s2 = poly_sup(r2), s3 = poly_sup(r3);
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
