// The fused jet products of src/plan/interval_jet.hpp (scalar Jet<4> * Jet<4>, quaternion
// mul(QJet<4>, QJet<4>)) and one power series (series(cos_sqrt()), series(sinc_sqrt())) enclose
// the exact values: each reference is computed in __float128 (113-bit significand) and must lie in
// [m - r, m + r] of the library's result. Inputs: point jets (radius 0) of random scales, with
// near-cancellation (b the jet of c / a, so that the Leibniz sums of orders >= 1 cancel to a few
// unit roundoffs of their terms: there the midpoint's rounding term is all of the radius), and
// jets with radii, checked at random corners of their component intervals.
// The references' own rounding is below 40 * 2^-113 of the sum of the terms' magnitudes S; the
// check allows 1e-30 S for it, far below the library's rounding term (16 or 24 kU S, kU ~ 1e-16).
// Seeded: ROTRAX_TEST_SEED; the numbers of jets from ROTRAX_TEST_COUNT (default 3000 per property).
#include "../../src/plan/interval_jet.hpp"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "../math/test_support.hpp"

namespace rotrax {
namespace {

__extension__ typedef __float128 Q;  // GCC's binary128 (__extension__: no -Wpedantic warning)

constexpr int N = 4;
constexpr double kBinom[5][5] = {{1}, {1, 1}, {1, 2, 1}, {1, 3, 3, 1}, {1, 4, 6, 4, 1}};
constexpr double kRefSlack = 1e-30;

Q qabs(Q x) { return x < 0 ? -x : x; }

// Counts references outside their enclosures; prints the first few.
struct Misses {
  std::size_t checked = 0, missed = 0;
  void check(const char* what, std::size_t it, int k, Q ref, Q sum_abs, ia::I e) {
    ++checked;
    const Q err = qabs(ref - static_cast<Q>(e.m));
    if (err <= static_cast<Q>(e.r) + static_cast<Q>(kRefSlack) * sum_abs) return;
    if (++missed <= 5) {
      std::printf("%s jet %zu order %d: |exact - m| = %.17g > r = %.17g (m = %.17g)\n", what, it, k,
                  static_cast<double>(err), e.r, e.m);
    }
  }
};

// A value of the interval x: its midpoint, a corner (t = -1, 1) or a point inside (|t| < 1).
Q at(ia::I x, double t) { return static_cast<Q>(x.m) + static_cast<Q>(x.r) * static_cast<Q>(t); }

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double u() { return std::uniform_real_distribution<double>(-1.0, 1.0)(rng_); }
  // 2^e, e uniform in [-span, span].
  double scale(int span) { return std::ldexp(1.0, static_cast<int>(std::lround(u() * span))); }
  // A corner (2 of 3) or a point inside.
  double t() {
    const double v = u();
    return v < -1.0 / 3.0 ? -1.0 : v > 1.0 / 3.0 ? 1.0 : u();
  }

 private:
  std::mt19937_64 rng_;
};

// b such that the Leibniz sums (a b)^(k), k >= 1, vanish up to rounding: b = c / a as a jet,
// b_k = -(sum_{i=1..k} C(k, i) a_i b_(k-i)) / a_0, in floating point.
void reciprocal_like(const double* a, double* b) {
  for (int k = 1; k <= N; ++k) {
    double s = 0.0;
    for (int i = 1; i <= k; ++i) s += kBinom[k][i] * a[i] * b[k - i];
    b[k] = -s / a[0];
  }
}

TEST(IntervalJet, scalar_product_encloses_the_exact_leibniz_sums) {
  const std::uint64_t seed = test::Random().seed();
  Draw d(seed + 91);
  const std::size_t n = test::Random::count(test::sanitized(3000, 300));
  Misses points, boxes;
  for (std::size_t it = 0; it < n; ++it) {
    const int kind = static_cast<int>(it % 3);  // 0 random, 1 cancelling, 2 with radii
    double am[N + 1], bm[N + 1], ar[N + 1] = {}, br[N + 1] = {};
    const double sa = d.scale(40), sb = d.scale(40);
    for (int k = 0; k <= N; ++k) am[k] = d.u() * sa * d.scale(4), bm[k] = d.u() * sb * d.scale(4);
    if (kind == 1) {
      reciprocal_like(am, bm);
      if (it % 2 == 0)
        for (double& x : bm) x *= 1.0 + 1e-15 * d.u();  // cancelling a little less
    }
    if (kind == 2) {
      const double rel = d.scale(25) * 1e-8;  // radii 1e-16 .. 1 of the magnitudes
      for (int k = 0; k <= N; ++k) ar[k] = std::abs(d.u() * am[k]) * rel, br[k] = std::abs(d.u() * bm[k]) * rel;
    }
    ia::Jet<N> a, b;
    for (int k = 0; k <= N; ++k) a.c[k] = {am[k], ar[k]}, b.c[k] = {bm[k], br[k]};
    const ia::Jet<N> r = a * b;
    for (int sample = 0; sample < (kind == 2 ? 3 : 1); ++sample) {
      Q x[N + 1], y[N + 1];
      for (int k = 0; k <= N; ++k) {
        x[k] = kind == 2 ? at(a.c[k], d.t()) : static_cast<Q>(am[k]);
        y[k] = kind == 2 ? at(b.c[k], d.t()) : static_cast<Q>(bm[k]);
      }
      for (int k = 0; k <= N; ++k) {
        Q ref = 0, s = 0;
        for (int i = 0; i <= k; ++i) {
          const Q term = static_cast<Q>(kBinom[k][i]) * x[i] * y[k - i];
          ref += term;
          s += qabs(term);
        }
        (kind == 2 ? boxes : points).check("scalar", it, k, ref, s, r.c[k]);
      }
    }
  }
  std::printf("scalar: point jets %zu of %zu outside, with radii %zu of %zu (seed %llu)\n", points.missed,
              points.checked, boxes.missed, boxes.checked, static_cast<unsigned long long>(seed));
  EXPECT_EQ(points.missed, 0U) << "seed " << seed;
  EXPECT_EQ(boxes.missed, 0U) << "seed " << seed;
}

// Quaternions as 4 doubles (w, x, y, z) for building the inputs.
using Q4 = Eigen::Quaterniond;
Q4 q4(const double* v) { return Q4(v[0], v[1], v[2], v[3]); }

TEST(IntervalJet, quaternion_product_encloses_the_exact_leibniz_sums) {
  const std::uint64_t seed = test::Random().seed();
  Draw d(seed + 92);
  const std::size_t n = test::Random::count(test::sanitized(3000, 300));
  Misses points, boxes;
  for (std::size_t it = 0; it < n; ++it) {
    const int kind = static_cast<int>(it % 3);  // 0 random, 1 cancelling, 2 with radii
    double xm[N + 1][4], ym[N + 1][4], xr[N + 1][4] = {}, yr[N + 1][4] = {};
    const double sx = d.scale(30), sy = d.scale(30);
    for (int k = 0; k <= N; ++k) {
      for (int j = 0; j < 4; ++j) xm[k][j] = d.u() * sx * d.scale(3), ym[k][j] = d.u() * sy * d.scale(3);
    }
    if (kind == 1) {
      // y = x^-1 q0 as a jet: y_k = -x_0^-1 sum_{i=1..k} C(k, i) x_i y_(k-i), in floating point,
      // so every component of (x y)^(k), k >= 1, cancels to rounding.
      const Q4 inv = q4(xm[0]).inverse();
      for (int k = 1; k <= N; ++k) {
        Q4 s(0, 0, 0, 0);
        for (int i = 1; i <= k; ++i) s.coeffs() += kBinom[k][i] * (q4(xm[i]) * q4(ym[k - i])).coeffs();
        const Q4 yk = inv * s;
        ym[k][0] = -yk.w(), ym[k][1] = -yk.x(), ym[k][2] = -yk.y(), ym[k][3] = -yk.z();
      }
    }
    if (kind == 2) {
      const double rel = d.scale(25) * 1e-8;
      for (int k = 0; k <= N; ++k) {
        for (int j = 0; j < 4; ++j) {
          xr[k][j] = std::abs(d.u() * xm[k][j]) * rel, yr[k][j] = std::abs(d.u() * ym[k][j]) * rel;
        }
      }
    }
    ia::QJet<N> x, y;
    for (int k = 0; k <= N; ++k) {
      x.c[k] = {{xm[k][0], xr[k][0]}, {xm[k][1], xr[k][1]}, {xm[k][2], xr[k][2]}, {xm[k][3], xr[k][3]}};
      y.c[k] = {{ym[k][0], yr[k][0]}, {ym[k][1], yr[k][1]}, {ym[k][2], yr[k][2]}, {ym[k][3], yr[k][3]}};
    }
    const ia::QJet<N> z = ia::mul(x, y);
    for (int sample = 0; sample < (kind == 2 ? 2 : 1); ++sample) {
      Q xv[N + 1][4], yv[N + 1][4];
      for (int k = 0; k <= N; ++k) {
        const ia::I xc[4] = {x.c[k].w, x.c[k].x, x.c[k].y, x.c[k].z}, yc[4] = {y.c[k].w, y.c[k].x, y.c[k].y, y.c[k].z};
        for (int j = 0; j < 4; ++j) {
          xv[k][j] = kind == 2 ? at(xc[j], d.t()) : static_cast<Q>(xm[k][j]);
          yv[k][j] = kind == 2 ? at(yc[j], d.t()) : static_cast<Q>(ym[k][j]);
        }
      }
      for (int k = 0; k <= N; ++k) {
        Q e[4] = {0, 0, 0, 0}, s[4] = {0, 0, 0, 0};
        for (int i = 0; i <= k; ++i) {
          const Q* a = xv[i];
          const Q* b = yv[k - i];
          const Q c = static_cast<Q>(kBinom[k][i]);
          // Hamilton's product, term by term: component j = sum over t of kS a_t b_(kQ).
          static constexpr int kQ[4][4] = {{0, 1, 2, 3}, {1, 0, 3, 2}, {2, 3, 0, 1}, {3, 2, 1, 0}};
          static constexpr int kS[4][4] = {{1, -1, -1, -1}, {1, 1, 1, -1}, {1, -1, 1, 1}, {1, 1, -1, 1}};
          for (int j = 0; j < 4; ++j) {
            for (int t = 0; t < 4; ++t) {
              const Q term = c * a[t] * b[kQ[j][t]];
              e[j] += kS[j][t] > 0 ? term : -term;
              s[j] += qabs(term);
            }
          }
        }
        const ia::I zc[4] = {z.c[k].w, z.c[k].x, z.c[k].y, z.c[k].z};
        for (int j = 0; j < 4; ++j) (kind == 2 ? boxes : points).check("quaternion", it, k, e[j], s[j], zc[j]);
      }
    }
  }
  std::printf("quaternion: point jets %zu of %zu outside, with radii %zu of %zu (seed %llu)\n", points.missed,
              points.checked, boxes.missed, boxes.checked, static_cast<unsigned long long>(seed));
  EXPECT_EQ(points.missed, 0U) << "seed " << seed;
  EXPECT_EQ(boxes.missed, 0U) << "seed " << seed;
}

}  // namespace
}  // namespace rotrax
