// Tests of shortest-path slerp: scipy's rows in tests/data/slerp.csv, and properties (unit norm,
// angle linear in u, exact endpoints, tiny and near-antipodal inputs, extrapolation) against
// Shoemake's closed form sin((1-u) W)/sin W a + sin(u W)/sin W b', written out here.
#include "rotrax/math/slerp.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace rotrax {
namespace {

constexpr double pi = std::numbers::pi;

Eigen::Quaterniond half_angle(const Eigen::Vector3d& n, double t) {
  const double s = std::sin(0.5 * t);
  return {std::cos(0.5 * t), s * n.x(), s * n.y(), s * n.z()};
}

Eigen::Quaterniond negated(const Eigen::Quaterniond& q) { return Eigen::Quaterniond(-q.coeffs()); }

double max_abs_diff(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return (a.coeffs() - b.coeffs()).cwiseAbs().maxCoeff();
}

// Shoemake's formula on the shortest arc; W from acos is fine away from W ~ 0.
Eigen::Quaterniond shoemake(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double u) {
  const Eigen::Quaterniond bs = a.dot(b) < 0.0 ? negated(b) : b;
  const double w = std::acos(std::min(1.0, a.dot(bs)));
  const Eigen::Vector4d c =
      std::sin((1.0 - u) * w) / std::sin(w) * a.coeffs() + std::sin(u * w) / std::sin(w) * bs.coeffs();
  return Eigen::Quaterniond(c);
}

// Rotation angle between unit quaternions from the 4D chord, independent of rotrax.
double chord_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double c = std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
  return 4.0 * std::asin(0.5 * c);
}

TEST(Slerp, agrees_with_every_scipy_row) {
  const test::CsvTable t(test::data_path("slerp.csv"));
  ASSERT_EQ(t.size(), 212U);
  for (std::size_t i = 0; i < t.size(); ++i) {
    SCOPED_TRACE("slerp.csv data row " + std::to_string(i + 1) + " " + t.text(i, "case"));
    const Eigen::Quaterniond got = slerp(t.quat(i, "q0"), t.quat(i, "q1"), t.number(i, "u"));
    EXPECT_LT(max_abs_diff(got, t.quat(i, "scipy_q")), 1e-15);
    EXPECT_LT(max_abs_diff(got, t.quat(i, "short_q")), 1e-15);
  }
}

TEST(Slerp, endpoints_are_exact) {
  test::Random rng;
  SCOPED_TRACE("seed " + std::to_string(rng.seed()));
  for (std::size_t i = 0; i < test::Random::count(200); ++i) {
    const Eigen::Quaterniond a = rng.rotation();
    const Eigen::Quaterniond b = rng.rotation();
    const Eigen::Quaterniond bs = a.dot(b) < 0.0 ? negated(b) : b;
    EXPECT_EQ(slerp(a, b, 0.0).coeffs(), a.coeffs());
    EXPECT_EQ(slerp(a, b, 1.0).coeffs(), bs.coeffs());
  }
}

TEST(Slerp, result_has_unit_norm_and_angle_linear_in_u) {
  test::Random rng;
  SCOPED_TRACE("seed " + std::to_string(rng.seed()));
  for (std::size_t i = 0; i < test::Random::count(500); ++i) {
    const Eigen::Quaterniond a = rng.rotation();
    const Eigen::Quaterniond b = rng.rotation();
    const double total = chord_angle(a, b);
    const double u = rng.uniform(-1.0, 2.0);
    const Eigen::Quaterniond s = slerp(a, b, u);
    ASSERT_TRUE(s.coeffs().allFinite());
    EXPECT_NEAR(s.norm(), 1.0, 1e-15);
    const double expected = std::abs(u) * total;  // angle from a, as long as it stays <= pi
    if (expected <= pi - 1e-6) {
      EXPECT_NEAR(chord_angle(a, s), expected, 1e-13);
    }
  }
}

TEST(Slerp, extrapolation_matches_shoemakes_formula) {
  test::Random rng;
  SCOPED_TRACE("seed " + std::to_string(rng.seed()));
  for (std::size_t i = 0; i < test::Random::count(300); ++i) {
    const Eigen::Quaterniond a = rng.rotation();
    const Eigen::Quaterniond b = rng.rotation();
    for (const double u : {2.0, -1.0 / 3.0, 1.0 / 3.0, 0.5, 3.0}) {
      EXPECT_LT(max_abs_diff(slerp(a, b, u), shoemake(a, b, u)), 1e-13) << "u = " << u;
    }
  }
}

TEST(Slerp, tiny_angles_keep_full_relative_accuracy) {
  const Eigen::Quaterniond a = half_angle(Eigen::Vector3d(0, 0.6, 0.8), 1.1);
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 2) / 3.0;
  for (const double angle : {1e-9, 1e-12, 1e-15}) {
    const Eigen::Quaterniond b = a * half_angle(n, angle);
    for (const double u : {0.25, 0.5, 2.0, -1.0 / 3.0}) {
      SCOPED_TRACE("angle " + std::to_string(angle) + std::string(" u ") + std::to_string(u));
      // Expected: a times the exact relative rotation by u * angle (to the rounding of b).
      const Eigen::Quaterniond expected = a * half_angle(n, u * angle);
      const Eigen::Quaterniond got = slerp(a, b, u);
      EXPECT_LT(max_abs_diff(got, expected), 4e-16);
      EXPECT_NEAR(got.norm(), 1.0, 1e-15);
      // The same through the negated endpoint (shortest path).
      EXPECT_LT(max_abs_diff(slerp(a, negated(b), u), expected), 4e-16);
    }
  }
}

TEST(Slerp, near_antipodal_inputs_take_the_short_way) {
  const Eigen::Quaterniond a = half_angle(Eigen::Vector3d(1, 0, 0), 0.4);
  const Eigen::Vector3d n(0, 0, 1);
  for (const double angle : {1e-3, 1e-9, 0.0}) {
    const Eigen::Quaterniond b = negated(a * half_angle(n, angle));  // a . b ~ -1
    const Eigen::Quaterniond got = slerp(a, b, 0.5);
    EXPECT_LT(max_abs_diff(got, a * half_angle(n, 0.5 * angle)), 4e-16) << angle;
  }
}

TEST(Slerp, never_returns_nan_at_singular_inputs) {
  const Eigen::Quaterniond a = half_angle(Eigen::Vector3d(0, 1, 0), 2.0);
  const Eigen::Quaterniond pi_apart = a * half_angle(Eigen::Vector3d(1, 0, 0), pi);  // a . b = 0
  for (const Eigen::Quaterniond& b : {a, negated(a), pi_apart, negated(pi_apart)}) {
    for (const double u : {-1.0 / 3.0, 1e-300, 0.5, 2.0, 1e3}) {
      const Eigen::Quaterniond s = slerp(a, b, u);
      ASSERT_TRUE(s.coeffs().allFinite()) << u;
      EXPECT_NEAR(s.norm(), 1.0, 1e-15);
    }
  }
  // relative rotation of exactly pi: halfway is a quarter turn from both ends
  EXPECT_NEAR(chord_angle(a, slerp(a, pi_apart, 0.5)), 0.5 * pi, 1e-15);
}

}  // namespace
}  // namespace rotrax
