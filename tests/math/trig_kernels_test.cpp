// The inline trigonometric kernels (rotrax/math/trig_kernels.hpp) against long-double libm
// (64-bit mantissa, so its own error is far below a double ulp): error in ulps of the double
// result, over random arguments (ROTRAX_TEST_SEED / ROTRAX_TEST_COUNT), the reduction edges,
// and the signed zeros and axes where atan2 has defined values.
#include "rotrax/math/trig_kernels.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace rotrax {
namespace {

using std::numbers::pi;

// |got - want| in units of the last place of want (as a double); 0 for an exact zero result.
double ulps(double got, long double want) {
  const double w = static_cast<double>(want);
  if (w == 0.0) return got == 0.0 ? 0.0 : 1e300;
  const double ulp = std::nextafter(std::abs(w), std::numeric_limits<double>::infinity()) - std::abs(w);
  return static_cast<double>(std::abs(static_cast<long double>(got) - want)) / ulp;
}

TEST(TrigKernels, sin_cos_small_is_within_four_ulp_on_the_half_circle) {
  test::Random rng;
  const std::size_t n = test::Random::count(200000);
  double worst_s = 0.0, worst_c = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = i < 4 ? std::array<double, 4>{0.0, 1e-300, pi / 2, -pi / 2}[i] : rng.uniform(-pi / 2, pi / 2);
    double s, c;
    kernel::sin_cos_small(x, s, c);
    worst_s = std::max(worst_s, ulps(s, std::sin(static_cast<long double>(x))));
    // cos: in ulps of 1/2 or of the result, whichever is larger (near pi/2 the result is ~1e-17
    // and the error absolute, ~1e-17).
    const long double want_c = std::cos(static_cast<long double>(x));
    worst_c = std::max(worst_c, ulps(c + 0.5, want_c + 0.5L) / 2.0);
  }
  std::printf("worst: sin %.3g ulp, cos %.3g ulp\n", worst_s, worst_c);
  EXPECT_LE(worst_s, 4.0) << "seed " << rng.seed();
  EXPECT_LE(worst_c, 4.0) << "seed " << rng.seed();
}

TEST(TrigKernels, sinc_cos_pairs_are_within_four_ulp_on_the_half_circle) {
  // sinc_cos(x) = {sin x / x, cos x} in one pair, and the two-argument form lane by lane: the same
  // values bit for bit, within 4 ulp of long-double sin(x)/x and cos x (cos in ulps of 1/2 as above).
  test::Random rng;
  const std::size_t n = test::Random::count(200000);
  double worst_s = 0.0, worst_c = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = i < 4 ? std::array<double, 4>{0.0, 1e-300, pi / 2, -pi / 2}[i]
                           : (i % 2 == 0 ? rng.uniform(-pi / 2, pi / 2) : std::pow(10.0, rng.uniform(-9.0, 0.0)));
    const double other = rng.uniform(-pi / 2, pi / 2);
    const simd::Pair one = kernel::sinc_cos(x);
    simd::Pair sinc, cos;
    kernel::sinc_cos(simd::pair(x, other), sinc, cos);
    ASSERT_EQ(one[0], sinc[0]) << x;
    ASSERT_EQ(one[1], cos[0]) << x;
    const simd::Pair again = kernel::sinc_cos(other);
    ASSERT_EQ(again[0], sinc[1]) << other;
    ASSERT_EQ(again[1], cos[1]) << other;
    const long double lx = x;
    const long double want_s = x == 0.0 ? 1.0L : std::sin(lx) / lx;
    worst_s = std::max(worst_s, ulps(one[0], want_s));
    worst_c = std::max(worst_c, ulps(one[1] + 0.5, std::cos(lx) + 0.5L) / 2.0);
  }
  EXPECT_EQ(kernel::sinc_cos(0.0)[0], 1.0);
  EXPECT_EQ(kernel::sinc_cos(0.0)[1], 1.0);
  std::printf("worst: sinc %.3g ulp, cos %.3g ulp\n", worst_s, worst_c);
  EXPECT_LE(worst_s, 4.0) << "seed " << rng.seed();
  EXPECT_LE(worst_c, 4.0) << "seed " << rng.seed();
}

TEST(TrigKernels, asin_ratio_is_within_four_ulp_up_to_a_sine_of_one_half) {
  // asin(sqrt z) / sqrt z on [0, 1/4], uniform and log-uniform z, the ends, scalar and pair.
  test::Random rng;
  const std::size_t n = test::Random::count(200000);
  double worst = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = i < 3 ? std::array<double, 3>{0.0, 1e-300, 0.25}[i]
                           : (i % 2 == 0 ? rng.uniform(0.0, 0.25) : 0.25 * std::pow(10.0, rng.uniform(-16.0, 0.0)));
    const double got = kernel::asin_ratio(z);
    const long double lz = z;
    const long double want = z == 0.0 ? 1.0L : std::asin(std::sqrt(lz)) / std::sqrt(lz);
    worst = std::max(worst, ulps(got, want));
    const simd::Pair two = kernel::asin_ratio(simd::pair(z, 0.25 - z));
    ASSERT_EQ(two[0], got) << z;
    ASSERT_EQ(two[1], kernel::asin_ratio(0.25 - z)) << z;
  }
  std::printf("worst: %.3g ulp\n", worst);
  EXPECT_LE(worst, 4.0) << "seed " << rng.seed();
}

TEST(TrigKernels, atan_unit_is_within_four_ulp_on_zero_to_one) {
  test::Random rng;
  const std::size_t n = test::Random::count(200000);
  // The reduction edges tan(pi/24), tan(pi/8), tan(5 pi/24) and the ends, then uniform and
  // log-uniform arguments (small ones must keep their relative accuracy).
  const std::array<double, 8> fixed{
      0.0, 1e-300, 1e-8, 0.13165249758739583, 0.41421356237309515, 0.7673269879789604, 1.0, std::nextafter(1.0, 0.0)};
  double worst = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t =
        i < fixed.size() ? fixed[i] : (i % 2 == 0 ? rng.uniform(0.0, 1.0) : std::pow(10.0, rng.uniform(-12.0, 0.0)));
    worst = std::max(worst, ulps(kernel::atan_unit(t), std::atan(static_cast<long double>(t))));
  }
  std::printf("worst: %.3g ulp\n", worst);
  EXPECT_LE(worst, 4.0) << "seed " << rng.seed();
}

TEST(TrigKernels, atan2_is_within_four_ulp_in_every_quadrant) {
  test::Random rng;
  const std::size_t n = test::Random::count(200000);
  double worst = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double scale = std::pow(10.0, rng.uniform(-8.0, 3.0));
    const double y = scale * rng.uniform(-1.0, 1.0), x = (i % 3 == 0 ? scale : 1.0) * rng.uniform(-1.0, 1.0);
    const double got = kernel::atan2(y, x);
    const long double want = std::atan2(static_cast<long double>(y), static_cast<long double>(x));
    worst = std::max(worst, ulps(got, want));
    ASSERT_LE(std::abs(got), pi) << y << " " << x;
  }
  std::printf("worst: %.3g ulp\n", worst);
  EXPECT_LE(worst, 4.0) << "seed " << rng.seed();
}

TEST(TrigKernels, atan2_matches_libm_at_signed_zeros_and_on_the_axes) {
  const double z = 0.0, nz = -0.0;
  const std::array<std::array<double, 2>, 12> cases{{{z, z},
                                                     {nz, z},
                                                     {z, nz},
                                                     {nz, nz},
                                                     {1.0, z},
                                                     {1.0, nz},
                                                     {-1.0, z},
                                                     {-1.0, nz},
                                                     {z, 1.0},
                                                     {nz, 1.0},
                                                     {z, -1.0},
                                                     {nz, -1.0}}};
  for (const auto& [y, x] : cases) {
    const double got = kernel::atan2(y, x), want = std::atan2(y, x);
    EXPECT_EQ(got, want) << y << " " << x;
    EXPECT_EQ(std::signbit(got), std::signbit(want)) << y << " " << x;
  }
  // The diagonals: exactly pi/4 multiples to the ulp.
  EXPECT_LE(ulps(kernel::atan2(1.0, 1.0), std::atan2(1.0L, 1.0L)), 1.0);
  EXPECT_LE(ulps(kernel::atan2(-1.0, -1.0), std::atan2(-1.0L, -1.0L)), 1.0);
}

TEST(TrigKernels, atan2_of_two_pairs_and_of_two_norms_equal_the_scalar_calls_bit_for_bit) {
  // The two-lane atan2 (the Euler decomposition's) is the scalar kernel's arithmetic lane by lane:
  // the same bits over every quadrant and scale, at the reduction edges, on the axes and at the
  // signed zeros (every pair of the special values, in both lanes).
  const std::array<double, 12> special{
      0.0,    -0.0,   1.0, -1.0, 0.13165249758739583, 0.41421356237309515, 0.76732698797896040, -0.76732698797896040,
      1e-300, -1e300, 2.5, -3.0};
  test::Random rng;
  const std::size_t n = test::Random::count(100000);
  const std::size_t m = special.size();
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  for (std::size_t i = 0; i < n + m * m; ++i) {
    double y0, x0, y1, x1;
    if (i < m * m) {
      y0 = special[i / m], x0 = special[i % m], y1 = x0, x1 = y0;
    } else {
      const double scale = std::pow(10.0, rng.uniform(-8.0, 3.0));
      y0 = scale * rng.uniform(-1.0, 1.0), x0 = rng.uniform(-1.0, 1.0);
      y1 = rng.uniform(-1.0, 1.0), x1 = scale * rng.uniform(-1.0, 1.0);
    }
    const simd::Pair got = kernel::atan2(simd::pair(y0, y1), simd::pair(x0, x1));
    ASSERT_EQ(bits(got[0]), bits(kernel::atan2(y0, x0))) << y0 << " " << x0 << " seed " << rng.seed();
    ASSERT_EQ(bits(got[1]), bits(kernel::atan2(y1, x1))) << y1 << " " << x1 << " seed " << rng.seed();
    // The form for two norms (y, x >= +0) is atan2 there, bit for bit.
    const double ay = std::abs(y0), ax = std::abs(x0);
    ASSERT_EQ(bits(kernel::atan2_nonnegative(ay, ax)), bits(kernel::atan2(ay, ax))) << ay << " " << ax;
  }
}

}  // namespace
}  // namespace rotrax
