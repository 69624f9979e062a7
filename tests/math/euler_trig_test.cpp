// The sines and cosines that to_euler(q, c, trig) and nearest_equivalent(..., trig) return with
// the angles (rotrax/math/euler.hpp): the same angles bit for bit as the plain calls, and sines
// and cosines that agree with std::sin / std::cos of those angles, over all 24 conventions, at
// random rotations (ROTRAX_TEST_SEED / ROTRAX_TEST_COUNT), near gimbal lock and at it.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "rotrax/math/euler.hpp"
#include "test_support.hpp"

namespace rotrax {
namespace {

constexpr double pi = std::numbers::pi;

double trig_error(const EulerAngles& e, const EulerTrig& t) {
  double worst = 0.0;
  for (int n = 0; n < 3; ++n) {
    worst = std::max(worst, std::abs(t.s[n] - std::sin(e.angles[n])));
    worst = std::max(worst, std::abs(t.c[n] - std::cos(e.angles[n])));
  }
  return worst;
}

class EulerTrigAll : public ::testing::TestWithParam<EulerConvention> {};

TEST_P(EulerTrigAll, sines_and_cosines_agree_with_the_angles_and_the_angles_are_unchanged) {
  const EulerConvention c = GetParam();
  test::Random rng;
  const std::size_t n = test::Random::count(2000);
  // The middle angle's singular values: Tait-Bryan +-pi/2, proper 0 and pi.
  const double singular[2] = {c.proper() ? 0.0 : -pi / 2, c.proper() ? pi : pi / 2};
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Quaterniond q = rng.rotation();
    if (k % 4 == 1) {
      // Near lock (1e-3 .. 1e-7 rad from a singular value) and exactly at it.
      const double dist = k % 8 == 1 ? 0.0 : std::pow(10.0, rng.uniform(-7.0, -3.0));
      const double mid = singular[k % 16 < 8 ? 0 : 1] + (c.proper() == (k % 16 < 8) ? dist : -dist);
      q = from_euler(Eigen::Vector3d(rng.uniform(-3, 3), mid, rng.uniform(-3, 3)), c);
    }
    EulerTrig t;
    const EulerAngles e = to_euler(q, c, t);
    const EulerAngles plain = to_euler(q, c);
    ASSERT_EQ(e.angles, plain.angles) << k;
    ASSERT_EQ(e.gimbal_lock, plain.gimbal_lock) << k;
    worst = std::max(worst, trig_error(e, t));
    ASSERT_LT(trig_error(e, t), 2e-15) << "seed " << rng.seed() << " sample " << k;
    // The equivalent nearest to a previous triple anywhere (both branches, whole turns).
    const Eigen::Vector3d previous(rng.uniform(-9, 9), rng.uniform(-4, 4), rng.uniform(-9, 9));
    EulerTrig tn;
    const EulerAngles en = nearest_equivalent(q, e, t, c, previous, tn);
    const EulerAngles plain_n = nearest_equivalent(q, plain, c, previous);
    ASSERT_EQ(en.angles, plain_n.angles) << k;
    ASSERT_LT(trig_error(en, tn), 2e-15) << "seed " << rng.seed() << " sample " << k;
  }
  std::printf("%s: worst |trig - std::sin/cos(angle)| %.3g\n", c.name().c_str(), worst);
}

INSTANTIATE_TEST_SUITE_P(All24, EulerTrigAll, ::testing::ValuesIn(EulerConvention::all()), [](const auto& param_info) {
  const EulerConvention& c = param_info.param;
  return c.name() + (c.frame == AxesFrame::Static ? "_static" : "_rotating");
});

}  // namespace
}  // namespace rotrax
