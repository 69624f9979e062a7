// The De Casteljau kernel (rotrax/plan/decasteljau.hpp) alone, against the plain six
// Eigen::Quaterniond::slerp evaluation (eigen_decasteljau.hpp) on random control polygons whose
// steps range from 1e-10 to 1.4 rad/2, with random signs (so consecutive points are often
// near-antipodal as quaternions: the same rotation), at 1e-12; its derivatives against central
// differences. Seed and count: ROTRAX_TEST_SEED / ROTRAX_TEST_COUNT.
#include "rotrax/plan/decasteljau.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "../math/test_support.hpp"
#include "eigen_decasteljau.hpp"
#include "rotrax/math/rotation.hpp"

namespace rotrax {
namespace {

// Distance between two quaternions as rotations (sign free) [in quaternion components].
double sign_free_distance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
}

// A random polygon: each step a random axis times a half angle log-uniform in [1e-10, 1.4]
// (or exactly 0, a hold, one time in ten), each point with a random sign.
bezier::Polygon random_polygon(test::Random& rng) {
  std::array<Eigen::Quaterniond, 4> p;
  p[0] = rng.rotation();
  for (int i = 1; i < 4; ++i) {
    const Eigen::Vector3d axis =
        Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    const double half = rng.uniform(0.0, 1.0) < 0.1 ? 0.0 : std::pow(10.0, rng.uniform(-10.0, std::log10(1.4)));
    p[i] = p[i - 1] * rotrax::exp(half * axis);
    if (rng.uniform(0.0, 1.0) < 0.5) p[i].coeffs() = -p[i].coeffs();
  }
  return bezier::polygon(p[0], p[1], p[2], p[3]);
}

TEST(DeCasteljau, agrees_with_six_eigen_slerps_on_random_polygons) {
  test::Random rng;
  const std::size_t n = test::Random::count(20000);
  double worst = 0.0, worst_norm = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const bezier::Polygon s = random_polygon(rng);
    for (double u : {0.0, 1e-9, 0.25, 0.5, rng.uniform(0.0, 1.0), 1.0 - 1e-9, 1.0}) {
      const Eigen::Quaterniond got = bezier::decasteljau(s, u);
      const Eigen::Quaterniond want = test::eigen_decasteljau(s.p[0], s.p[1], s.p[2], s.p[3], u);
      const double d = sign_free_distance(got, want);
      worst = std::max(worst, d);
      worst_norm = std::max(worst_norm, std::abs(got.norm() - 1.0));
      ASSERT_LT(d, 1e-12) << "seed " << rng.seed() << " polygon " << k << " u " << u;
    }
    EXPECT_LT(sign_free_distance(bezier::decasteljau(s, 0.0), s.p[0]), 1e-15);
    EXPECT_LT(sign_free_distance(bezier::decasteljau(s, 1.0), s.p[3]), 1e-14);
  }
  std::printf("%zu polygons: worst difference to the six Eigen slerps %.3g, worst |norm - 1| %.3g\n", n, worst,
              worst_norm);
  EXPECT_LT(worst_norm, 1e-14);
}

TEST(DeCasteljau, agrees_with_eigen_at_identical_and_antipodal_points) {
  const Eigen::Quaterniond a = Eigen::Quaterniond(0.3, -0.5, 0.1, 0.8).normalized();
  const Eigen::Quaterniond b = a * rotrax::exp(Eigen::Vector3d(0.4, -0.2, 0.1));
  const Eigen::Quaterniond minus_a(-a.coeffs()), minus_b(-b.coeffs());
  // All four equal, equal up to sign, one step then a hold, and an antipodal repeat.
  const std::array<std::array<Eigen::Quaterniond, 4>, 4> cases{
      {{a, a, a, a}, {a, minus_a, a, minus_a}, {a, b, b, b}, {a, minus_a, b, minus_b}}};
  for (const auto& p : cases) {
    const bezier::Polygon s = bezier::polygon(p[0], p[1], p[2], p[3]);
    for (double u = 0.0; u <= 1.0; u += 0.125) {
      EXPECT_LT(sign_free_distance(bezier::decasteljau(s, u), test::eigen_decasteljau(p[0], p[1], p[2], p[3], u)),
                1e-13)
          << u;
    }
  }
}

TEST(DeCasteljau, jet_is_the_point_and_its_derivatives) {
  test::Random rng;
  const std::size_t n = test::Random::count(2000);
  for (std::size_t k = 0; k < n; ++k) {
    const bezier::Polygon s = random_polygon(rng);
    const double u = rng.uniform(0.01, 0.99), du = 1e-5;
    const bezier::PointJet j = bezier::decasteljau_jet(s, u);
    const Eigen::Quaterniond q = bezier::decasteljau(s, u);
    ASSERT_LT((j.q.coeffs() - q.coeffs()).norm(), 1e-13) << k;
    // Central differences of the sign-aligned points (error O(du^2) |q'''|, rounding 1e-16 / du).
    Eigen::Quaterniond lo = bezier::decasteljau(s, u - du), hi = bezier::decasteljau(s, u + du);
    if (lo.dot(q) < 0.0) lo.coeffs() = -lo.coeffs();
    if (hi.dot(q) < 0.0) hi.coeffs() = -hi.coeffs();
    const Eigen::Vector4d d1 = (hi.coeffs() - lo.coeffs()) / (2.0 * du);
    const Eigen::Vector4d d2 = (hi.coeffs() - 2.0 * q.coeffs() + lo.coeffs()) / (du * du);
    const double scale = 1.0 + s.angle[0] + s.angle[1] + s.angle[2];
    ASSERT_LT((j.dq.coeffs() - d1).norm(), 1e-7 * scale * scale) << k;
    ASSERT_LT((j.ddq.coeffs() - d2).norm(), 1e-4 * scale * scale * scale) << k;
  }
}

// The paired evaluation (two parameters in the two lanes) against the one-point jet: the same bits,
// the ends' tangents and the small-angle fallback included.
TEST(DeCasteljau, paired_jet_is_the_one_point_jet) {
  test::Random rng;
  const std::size_t n = test::Random::count(5000);
  for (std::size_t k = 0; k < n; ++k) {
    const bezier::Polygon s = random_polygon(rng);
    const double us[][2] = {{0.0, 1.0 / 64.0}, {rng.uniform(0.0, 1.0), rng.uniform(0.0, 1.0)}, {63.0 / 64.0, 1.0}};
    for (const auto& u : us) {
      bezier::PointJet a, b;
      bezier::decasteljau_jet2(s, u[0], u[1], a, b);
      for (int i = 0; i < 2; ++i) {
        const bezier::PointJet want = bezier::decasteljau_jet(s, u[i]);
        const bezier::PointJet& got = i == 0 ? a : b;
        ASSERT_EQ(got.q.coeffs(), want.q.coeffs()) << "seed " << rng.seed() << " polygon " << k << " u " << u[i];
        ASSERT_EQ(got.dq.coeffs(), want.dq.coeffs()) << "seed " << rng.seed() << " polygon " << k << " u " << u[i];
        ASSERT_EQ(got.ddq.coeffs(), want.ddq.coeffs()) << "seed " << rng.seed() << " polygon " << k << " u " << u[i];
      }
    }
  }
}

TEST(DeCasteljau, geodesic_is_eigen_slerp_of_the_chord) {
  test::Random rng;
  for (int k = 0; k < 1000; ++k) {
    const bezier::Polygon s = random_polygon(rng);
    const double u = rng.uniform(0.0, 1.0);
    EXPECT_LT(sign_free_distance(bezier::geodesic(s.p[0], s.v[0], s.angle[0], u), s.p[0].slerp(u, s.p[1])), 1e-13);
  }
}

}  // namespace
}  // namespace rotrax
