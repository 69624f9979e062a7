// Cheap certified bounds of a c2 segment's peaks (the derivation is in rotrax/plan/c2_bounds.hpp).
#include "rotrax/plan/c2_bounds.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace rotrax::c2 {
namespace {

using V3 = Eigen::Vector3d;
constexpr int kGrid = 16;  // grid pieces on [0, 1] (tightness only: the bound holds for any)

// A vector polynomial sum_j a_j u^j of degree D (its last coefficient non-zero, or D = 0). The
// degree is a template argument so that every loop below has a fixed count (the recursion and the
// derivatives unroll); the operations and their order are those of the generic code this replaced
// (the same bounds to the bit: zero coefficients above D only added 0).
template <int D>
using Poly = std::array<V3, D + 1>;

// d/du; the derivative of a constant is the zero constant.
template <int D>
Poly<(D > 0 ? D - 1 : 0)> derivative(const Poly<D>& p) noexcept {
  Poly<(D > 0 ? D - 1 : 0)> d;
  if constexpr (D == 0) {
    d[0] = V3::Zero();
  } else {
    for (int j = 0; j < D; ++j) d[j] = static_cast<double>(j + 1) * p[j + 1];
  }
  return d;
}

// sup over [0, 1] of |p| (c2_bounds.hpp): grid values plus D^2/8 sup |p''|, sup |p''| bounded the
// same way (recursively), and degree <= 1 exactly by its ends (a norm is convex); never above
// the sum of the coefficients' norms; plus the rounding margin.
template <int D>
double poly_sup(const Poly<D>& p) noexcept {
  double sum = 0.0;
  for (int j = 0; j <= D; ++j) sum += p[j].norm();
  constexpr int pieces = D <= 1 ? 1 : kGrid;
  double grid = 0.0;
  for (int i = 0; i <= pieces; ++i) {
    const double u = static_cast<double>(i) / pieces;
    V3 v = p[D];
    for (int j = D - 1; j >= 0; --j) v = v * u + p[j];
    grid = std::max(grid, v.squaredNorm());
  }
  double bound = std::sqrt(grid);
  if constexpr (D > 1) {
    const double d = 1.0 / pieces;
    bound += d * d / 8.0 * poly_sup<D - 2>(derivative<D - 1>(derivative<D>(p)));
  }
  // Horner's rounding: at most 2 d + 2 ulps of sum |a_j| per component, the norm a few more.
  return std::min(sum, bound) * (1.0 + 1e-14) + 4e-15 * sum;
}

// The bounds (c2_bounds.hpp) for a segment whose r' has degree D1.
template <int D1>
RateBounds bounds_of(const Segment& s) noexcept {
  Poly<D1> r1;  // r' = sum_k (k + 1) c_k u^k
  for (int k = 0; k <= D1; ++k) r1[k] = static_cast<double>(k + 1) * s.c[static_cast<std::size_t>(k)];
  const auto r2 = derivative<D1>(r1);
  const auto r3 = derivative<(D1 > 0 ? D1 - 1 : 0)>(r2);
  // R only scales the small terms c1, c2: the coefficients' sum bounds it (triangle inequality).
  double big_r = 0.0;
  for (const V3& c : s.c) big_r += c.norm();
  big_r *= 1.0 + 1e-14;
  const double s1 = poly_sup<D1>(r1);
  const double s2 = poly_sup<(D1 > 0 ? D1 - 1 : 0)>(r2);
  const double s3 = poly_sup<(D1 > 1 ? D1 - 2 : 0)>(r3);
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

}  // namespace

RateBounds rate_bounds(const Segment& s) noexcept {
  // r = sum_k c_k u^(k+1): the degree of r' is the index of the last non-zero c_k.
  int d1 = 4;
  while (d1 > 0 && s.c[static_cast<std::size_t>(d1)].isZero(0.0)) --d1;
  switch (d1) {
    case 0: return bounds_of<0>(s);
    case 1: return bounds_of<1>(s);
    case 2: return bounds_of<2>(s);
    case 3: return bounds_of<3>(s);
    default: return bounds_of<4>(s);
  }
}

}  // namespace rotrax::c2
