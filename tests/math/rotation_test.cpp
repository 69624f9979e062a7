// Tests of quaternion <-> matrix / rotvec / axis-angle, log/exp, canonical sign, angular distance.
// Expected values come from closed forms written here (Rodrigues' formula, half-angle
// quaternions) and from scipy's rows in tests/data/euler24.csv, never from rotrax itself.
#include "rotrax/math/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace rotrax {
namespace {

constexpr double pi = std::numbers::pi;

// Rodrigues: R = I + sin(t) K + (1 - cos(t)) K^2, K the cross-product matrix of unit n.
Eigen::Matrix3d rodrigues(const Eigen::Vector3d& n, double t) {
  Eigen::Matrix3d k;
  k << 0, -n.z(), n.y(), n.z(), 0, -n.x(), -n.y(), n.x(), 0;
  return Eigen::Matrix3d::Identity() + std::sin(t) * k + (1.0 - std::cos(t)) * k * k;
}

// (cos(t/2), sin(t/2) n) for unit n.
Eigen::Quaterniond half_angle(const Eigen::Vector3d& n, double t) {
  const double s = std::sin(0.5 * t);
  return {std::cos(0.5 * t), s * n.x(), s * n.y(), s * n.z()};
}

// |q . p| = 1 means the same rotation; returns 1 - |q . p| scaled to a component-sized error.
double sign_free_error(const Eigen::Quaterniond& q, const Eigen::Quaterniond& p) {
  return std::min((q.coeffs() - p.coeffs()).cwiseAbs().maxCoeff(), (q.coeffs() + p.coeffs()).cwiseAbs().maxCoeff());
}

// sinc against long double sinl(x) / x (64-bit mantissa: exact to double precision away from 0),
// on both sides of the series threshold 1e-4, at 0, tiny, negative and large arguments.
TEST(Rotation, sinc_is_accurate_and_even_through_its_series_threshold) {
  EXPECT_EQ(sinc(0.0), 1.0);
  EXPECT_EQ(sinc(-0.0), 1.0);
  EXPECT_EQ(sinc(1e-300), 1.0);
  for (double x : {1e-12, 1e-8, 5e-5, 9.9999999e-5, 1e-4, 1.0000001e-4, 2e-4, 1e-2, 0.5, 1.0, pi / 2, 3.0, pi, 10.0}) {
    SCOPED_TRACE(x);
    const long double lx = x;
    const double reference = static_cast<double>(std::sin(lx) / lx);
    EXPECT_NEAR(sinc(x), reference, 2.5e-16 * std::max(1.0, std::abs(reference)));
    EXPECT_EQ(sinc(-x), sinc(x));
  }
  EXPECT_NEAR(sinc(pi), 0.0, 1e-16);
}

TEST(Rotation, matrix_and_quaternion_agree_with_every_scipy_row) {
  const test::CsvTable t(test::data_path("euler24.csv"));
  ASSERT_EQ(t.size(), 1488U);
  for (std::size_t i = 0; i < t.size(); ++i) {
    SCOPED_TRACE("euler24.csv data row " + std::to_string(i + 1));
    const Eigen::Quaterniond q = t.quat(i, "q");
    Eigen::Matrix3d r;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        r(a, b) = t.number(i, std::string("r") + std::to_string(a) + std::to_string(b));
      }
    }
    EXPECT_LT((to_matrix(q) - r).cwiseAbs().maxCoeff(), 2e-15);
    const Eigen::Quaterniond back = from_matrix(r);
    EXPECT_LT(sign_free_error(back, q), 2e-15);
    EXPECT_GE(back.w(), 0.0);
    EXPECT_NEAR(back.norm(), 1.0, 1e-15);
  }
}

// Each pi or near-pi rotation about a coordinate axis makes a different diagonal sum the
// largest in Shepperd's test; the identity-like ones take the trace branch.
struct BranchCase {
  const char* name;
  Eigen::Vector3d axis;
  double angle;  // [rad]
};

class FromMatrixBranch : public ::testing::TestWithParam<BranchCase> {};

TEST_P(FromMatrixBranch, recovers_the_half_angle_quaternion) {
  const BranchCase& c = GetParam();
  const Eigen::Vector3d n = c.axis.normalized();
  const Eigen::Quaterniond expected = half_angle(n, c.angle);
  const Eigen::Quaterniond got = from_matrix(rodrigues(n, c.angle));
  EXPECT_LT(sign_free_error(got, expected), 4e-16) << got.coeffs().transpose();
  EXPECT_TRUE(got.w() > 0.0 || (got.w() == 0.0 && canonical(got).coeffs() == got.coeffs()));
}

INSTANTIATE_TEST_SUITE_P(AllFourTraceBranches, FromMatrixBranch,
                         ::testing::Values(BranchCase{"identity", {1, 0, 0}, 0.0}, BranchCase{"small", {1, 2, 3}, 1e-9},
                                           BranchCase{"half_turn_generic", {1, -2, 0.5}, 1.0},
                                           BranchCase{"pi_about_x", {1, 0, 0}, pi},
                                           BranchCase{"pi_about_y", {0, 1, 0}, pi},
                                           BranchCase{"pi_about_z", {0, 0, 1}, pi},
                                           BranchCase{"near_pi_about_x", {1, 1e-3, -2e-3}, pi - 1e-6},
                                           BranchCase{"near_pi_about_y", {2e-3, 1, 1e-3}, pi - 1e-6},
                                           BranchCase{"near_pi_about_z", {-1e-3, 2e-3, 1}, pi - 1e-6},
                                           BranchCase{"pi_about_diagonal", {1, 1, 1}, pi},
                                           BranchCase{"w_near_zero_negative_z", {0.3, -0.2, -1}, pi - 1e-12}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(Rotation, from_matrix_is_canonical_for_random_rotations) {
  test::Random rng;
  SCOPED_TRACE("seed " + std::to_string(rng.seed()));
  for (std::size_t i = 0; i < test::Random::count(500); ++i) {
    const Eigen::Vector3d n = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    const double angle = rng.uniform(0.0, pi);
    const Eigen::Quaterniond got = from_matrix(rodrigues(n, angle));
    EXPECT_LT(sign_free_error(got, half_angle(n, angle)), 1e-15);
    EXPECT_GE(got.w(), 0.0);
  }
}

TEST(Rotation, rotation_matrix_error_detects_non_rotations) {
  EXPECT_LT(rotation_matrix_error(rodrigues(Eigen::Vector3d(0.6, 0.0, 0.8), 2.0)), 1e-15);
  EXPECT_NEAR(rotation_matrix_error(1.001 * Eigen::Matrix3d::Identity()), 0.003003001, 1e-12);
  Eigen::Matrix3d reflection = Eigen::Matrix3d::Identity();
  reflection(2, 2) = -1.0;
  EXPECT_DOUBLE_EQ(rotation_matrix_error(reflection), 2.0);
}

TEST(Rotation, to_matrix_normalizes_its_input) {
  const Eigen::Quaterniond q = half_angle(Eigen::Vector3d(0, 0, 1), 0.5);
  const Eigen::Quaterniond scaled(3.0 * q.w(), 3.0 * q.x(), 3.0 * q.y(), 3.0 * q.z());
  EXPECT_LT((to_matrix(scaled) - rodrigues(Eigen::Vector3d(0, 0, 1), 0.5)).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Rotation, rotvec_matches_the_half_angle_formula_from_tiny_to_pi) {
  const Eigen::Vector3d n = Eigen::Vector3d(1, -2, 2) / 3.0;
  for (const double angle : {0.0, 1e-300, 1e-12, 1e-9, 1e-6, 0.3, 2.0, pi - 1e-9, pi}) {
    SCOPED_TRACE(angle);
    const Eigen::Quaterniond q = from_rotvec(angle * n);
    EXPECT_LT((q.coeffs() - half_angle(n, angle).coeffs()).cwiseAbs().maxCoeff(), 4e-16);
    const Eigen::Vector3d back = to_rotvec(half_angle(n, angle));
    EXPECT_LE((back - angle * n).norm(), 4e-16 * std::max(1.0, angle));
    // relative accuracy at tiny angles
    if (angle > 0.0) {
      EXPECT_NEAR(std::hypot(back.x(), back.y(), back.z()) / angle, 1.0, 1e-15);
    }
  }
}

TEST(Rotation, to_rotvec_takes_the_shortest_arc_for_negative_w) {
  const Eigen::Vector3d n(0, 1, 0);
  const Eigen::Quaterniond q = half_angle(n, 1.5);
  const Eigen::Quaterniond neg(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_LT((to_rotvec(neg) - 1.5 * n).norm(), 1e-15);
  // 3.5 rad about n is 2 pi - 3.5 about -n
  EXPECT_LT((to_rotvec(half_angle(n, 3.5)) + (2 * pi - 3.5) * n).norm(), 1e-15);
}

TEST(Rotation, axis_angle_round_trips_and_normalizes_the_axis) {
  const AxisAngle aa{Eigen::Vector3d(0, 3, 4), 1.25};
  const Eigen::Quaterniond q = from_axis_angle(aa);
  EXPECT_LT((q.coeffs() - half_angle(Eigen::Vector3d(0, 0.6, 0.8), 1.25).coeffs()).cwiseAbs().maxCoeff(), 2e-16);
  const AxisAngle back = to_axis_angle(q);
  EXPECT_NEAR(back.angle, 1.25, 1e-15);
  EXPECT_LT((back.axis - Eigen::Vector3d(0, 0.6, 0.8)).norm(), 1e-15);
  const AxisAngle zero = to_axis_angle(Eigen::Quaterniond::Identity());
  EXPECT_EQ(zero.angle, 0.0);
  EXPECT_EQ(zero.axis, Eigen::Vector3d::UnitX());
  EXPECT_EQ(from_axis_angle(AxisAngle{Eigen::Vector3d::Zero(), 1.0}).coeffs(), Eigen::Quaterniond::Identity().coeffs());
}

TEST(Rotation, exp_inverts_log_for_both_signs) {
  test::Random rng;
  SCOPED_TRACE("seed " + std::to_string(rng.seed()));
  for (std::size_t i = 0; i < test::Random::count(500); ++i) {
    const Eigen::Quaterniond q = rng.rotation();  // either sign
    const Eigen::Vector3d l = log(q);
    EXPECT_LE(l.norm(), pi);
    EXPECT_LT((exp(l).coeffs() - q.coeffs()).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(Rotation, log_is_finite_and_exact_at_singular_points) {
  EXPECT_EQ(log(Eigen::Quaterniond::Identity()), Eigen::Vector3d::Zero());
  const Eigen::Vector3d minus_one = log(Eigen::Quaterniond(-1, 0, 0, 0));
  EXPECT_DOUBLE_EQ(minus_one.norm(), pi);
  EXPECT_LT((exp(minus_one).coeffs() - Eigen::Quaterniond(-1, 0, 0, 0).coeffs()).cwiseAbs().maxCoeff(), 2e-16);
  // w ~ -1: half angle near pi, axis kept
  const Eigen::Quaterniond near_minus_one(-std::cos(1e-9), std::sin(1e-9), 0, 0);
  EXPECT_NEAR(log(near_minus_one).x(), pi - 1e-9, 1e-15);
  // w ~ 0: half angle pi/2
  const Eigen::Quaterniond w_zero(0, 0, 0.6, 0.8);
  EXPECT_LT((log(w_zero) - 0.5 * pi * Eigen::Vector3d(0, 0.6, 0.8)).norm(), 1e-15);
  // tiny: log is the vector part to relative accuracy
  const Eigen::Quaterniond tiny(std::cos(1e-10), 0, 0, std::sin(1e-10));
  EXPECT_NEAR(log(tiny).z() / 1e-10, 1.0, 1e-15);
  EXPECT_EQ(exp(Eigen::Vector3d::Zero()).coeffs(), Eigen::Quaterniond::Identity().coeffs());
}

TEST(Rotation, canonical_makes_w_positive_or_the_first_nonzero_component_positive) {
  EXPECT_EQ(canonical(Eigen::Quaterniond(-0.6, 0.8, 0, 0)).coeffs(), Eigen::Quaterniond(0.6, -0.8, 0, 0).coeffs());
  EXPECT_EQ(canonical(Eigen::Quaterniond(0.6, 0.8, 0, 0)).coeffs(), Eigen::Quaterniond(0.6, 0.8, 0, 0).coeffs());
  EXPECT_EQ(canonical(Eigen::Quaterniond(0, -1, 0, 0)).coeffs(), Eigen::Quaterniond(0, 1, 0, 0).coeffs());
  EXPECT_EQ(canonical(Eigen::Quaterniond(0, 0, -0.6, 0.8)).coeffs(), Eigen::Quaterniond(0, 0, 0.6, -0.8).coeffs());
  EXPECT_EQ(canonical(Eigen::Quaterniond(0, 0, 0, -1)).coeffs(), Eigen::Quaterniond(0, 0, 0, 1).coeffs());
}

TEST(Rotation, angular_distance_is_accurate_near_zero_and_near_pi) {
  const Eigen::Vector3d n = Eigen::Vector3d(2, -1, 2) / 3.0;
  const Eigen::Quaterniond a = half_angle(Eigen::Vector3d(0, 1, 0), 0.7);
  for (const double angle : {0.0, 1e-12, 1e-9, 1e-4, 1.0, 3.0, pi - 1e-9, pi}) {
    SCOPED_TRACE(angle);
    const Eigen::Quaterniond b = a * half_angle(n, angle);
    EXPECT_NEAR(angular_distance(a, b), angle, 1e-15);
    const Eigen::Quaterniond minus_b(-b.w(), -b.x(), -b.y(), -b.z());
    EXPECT_NEAR(angular_distance(a, minus_b), angle, 1e-15);
  }
  // beyond pi the shorter way round is reported
  EXPECT_NEAR(angular_distance(a, a * half_angle(n, 4.0)), 2 * pi - 4.0, 1e-15);
}

}  // namespace
}  // namespace rotrax
