// The fused jet products of src/plan/interval_jet.hpp (scalar Jet<4> * Jet<4>, quaternion
// mul(QJet<4>, QJet<4>)) and one power series (series(cos_sqrt()), series(sinc_sqrt())) enclose
// the exact values: each reference is computed in __float128 (113-bit significand) and must lie in
// [m - r, m + r] of the library's result. Inputs: point jets (radius 0) of random scales, with
// near-cancellation (b the jet of c / a, so that the Leibniz sums of orders >= 1 cancel to a few
// unit roundoffs of their terms: there the midpoint's rounding term is all of the radius), and
// jets with radii, checked at random corners of their component intervals.
// The references' own rounding is below 1000 * 2^-113 (< 1e-31) of the sum of the terms'
// magnitudes S (at most a few hundred roundings, each relative to S); the check allows 1e-30 S for
// it, far below the library's rounding terms (16 or 24 kU S, kU ~ 1e-16).
// Mutants (by hand, 2026-12-17): the products' rounding terms cut to 1 kU (or 2 kU) fail the two
// product tests; the series test fails on a wrong Faa di Bruno coefficient, not on rounding-level
// cuts in the series (its enclosures are dominated by the input jets' radii).
// Seeded: ROTRAX_TEST_SEED; the numbers of jets from ROTRAX_TEST_COUNT (default 3000 per product
// property, a twelfth of that for the series).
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

// d^k/du^k f(s(u)) at u = v, k = 0..4, for f(z) = cos(sqrt z) (which = 0) or sin(sqrt z) / sqrt z (1)
// and s(u) = sum_k p_k u^k (degree 4), in __float128: the Taylor series in t of s(v + t), then
// sum_n c_n s^n truncated at t^4 (c_n by the functions' recurrences in __float128, 80 terms). The
// omitted terms: |t^k coefficient of s^n| <= A^n, A = sum_j |a_j| <= sum_k |p_k| (1 + v)^k < 450 here
// (|p_0| <= 20, |p_k| <= 4, v < 1.9), |c_n| <= 1 / (2n)!, and k! <= 24, so all together they are
// below 2 * 24 * 450^80 / 160! < 1e-70. abs: the same sums on |c_n| and |a_j| (the bound of the
// reference's rounding is relative to it).
void composed_reference(const double* p, Q v, int which, Q out[N + 1], Q abs[N + 1]) {
  Q a[N + 1] = {0, 0, 0, 0, 0};  // s(v + t) = sum_j a_j t^j
  for (int k = 0; k <= N; ++k) {
    Q binom = 1, vp[N + 1];
    vp[0] = 1;
    for (int i = 1; i <= N; ++i) vp[i] = vp[i - 1] * v;
    for (int j = 0; j <= k; ++j) {
      a[j] += static_cast<Q>(p[k]) * binom * vp[k - j];
      binom = binom * (k - j) / (j + 1);
    }
  }
  Q aa[N + 1];
  for (int j = 0; j <= N; ++j) aa[j] = qabs(a[j]);
  Q res[N + 1] = {0, 0, 0, 0, 0}, mag[N + 1] = {0, 0, 0, 0, 0}, pw[N + 1] = {1, 0, 0, 0, 0},
            pa[N + 1] = {1, 0, 0, 0, 0};
  Q c = 1;
  for (int n = 0; n < 80; ++n) {
    if (n > 0) c = which == 0 ? -c / (static_cast<Q>(2 * n - 1) * (2 * n)) : -c / (static_cast<Q>(2 * n) * (2 * n + 1));
    for (int k = 0; k <= N; ++k) res[k] += c * pw[k], mag[k] += qabs(c) * pa[k];
    Q np[N + 1] = {0, 0, 0, 0, 0}, na[N + 1] = {0, 0, 0, 0, 0};
    for (int i = 0; i <= N; ++i) {
      for (int j = 0; i + j <= N; ++j) np[i + j] += pw[i] * a[j], na[i + j] += pa[i] * aa[j];
    }
    for (int k = 0; k <= N; ++k) pw[k] = np[k], pa[k] = na[k];
  }
  Q fact = 1;  // the k-th derivative is k! times the t^k coefficient
  for (int k = 0; k <= N; ++k) {
    out[k] = res[k] * fact, abs[k] = mag[k] * fact;
    fact *= k + 1;
  }
}

TEST(IntervalJet, power_series_on_jets_enclose_the_exact_derivatives) {
  const std::uint64_t seed = test::Random().seed();
  Draw d(seed + 93);
  const std::size_t n = test::Random::count(test::sanitized(3000, 300)) / 12;  // about 1 ms each
  Misses m;
  std::size_t used = 0;
  for (std::size_t it = 0; it < n; ++it) {
    // s(u) on [u0, u1] within |s| <= 25 (the series' largest level), either sign; boxes 0 or 2^-12 .. 1 wide.
    const double smax = std::abs(d.u()) * 20.0;
    double p[N + 1];
    p[0] = d.u() * smax;
    for (int k = 1; k <= N; ++k) p[k] = d.u() * smax * 0.2;
    // Every other box a point (u1 = u0): there the radii are the roundings', the coefficients' and the tail's.
    const double u0 = std::abs(d.u()) * 0.9;
    const double u1 = it % 2 == 0 ? u0 : u0 + std::ldexp(1.0, -static_cast<int>(std::abs(d.u()) * 12));
    const ia::Jet<N> uu = ia::variable<N>(u0, u1);
    ia::Jet<N> s = ia::constant<N>(p[N]);
    for (int k = N - 1; k >= 0; --k) s = s * uu + ia::constant<N>(p[k]);
    bool ok = true;
    const ia::Jet<N> f[2] = {ia::series(ia::cos_sqrt(), s, ok), ia::series(ia::sinc_sqrt(), s, ok)};
    if (!ok) continue;  // s's enclosure beyond the largest level
    ++used;
    for (int sample = 0; sample < 2; ++sample) {  // an end of the box (u0 or u1), a point inside
      const Q t = sample == 0 ? static_cast<Q>((it / 2) % 2) : static_cast<Q>(0.5 + 0.5 * d.u());
      const Q v = static_cast<Q>(u0) + (static_cast<Q>(u1) - static_cast<Q>(u0)) * t;
      for (int which = 0; which < 2; ++which) {
        Q ref[N + 1], abs[N + 1];
        composed_reference(p, v, which, ref, abs);
        for (int k = 0; k <= N; ++k)
          m.check(which == 0 ? "cos(sqrt s)" : "sinc(sqrt s)", it, k, ref[k], abs[k], f[which].c[k]);
      }
    }
  }
  std::printf("series: %zu of %zu outside (%zu of %zu jets within the levels; seed %llu)\n", m.missed, m.checked, used,
              n, static_cast<unsigned long long>(seed));
  EXPECT_GE(used, n / 2) << "seed " << seed;
  EXPECT_EQ(m.missed, 0U) << "seed " << seed;
}

}  // namespace
}  // namespace rotrax
