// The inline trigonometric kernels (rotrax/math/trig_kernels.hpp) against long-double libm
// (64-bit mantissa, so its own error is far below a double ulp): error in ulps of the double
// result, over random arguments (ROTRAX_TEST_SEED / ROTRAX_TEST_COUNT), the reduction edges,
// and the signed zeros and axes where atan2 has defined values.
#include "rotrax/math/trig_kernels.hpp"

#include <cmath>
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

}  // namespace
}  // namespace rotrax
