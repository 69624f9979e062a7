// Joint mapping: the closed-form Euler-rate solve against the rate Jacobian in all 24 conventions,
// the nearest equivalent triple from a decomposition already made (bit for bit to_euler's), and
// solve() with a shared decomposition.
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "rotrax/control/joint_mapping.hpp"
#include "rotrax/math/euler.hpp"

namespace rotrax {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kSamples = 200;  // per convention; raise to search harder (seed 5)

Eigen::Quaterniond random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q;
}

TEST(EulerRates, closed_form_solves_the_rate_jacobian_in_every_convention) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-2.0 * kPi, 2.0 * kPi), rate(-3.0, 3.0);
  for (const EulerConvention& c : EulerConvention::all()) {
    for (int k = 0; k < kSamples; ++k) {
      const Eigen::Vector3d a(angle(rng), angle(rng), angle(rng));
      const double sine = singularity_sine(a[1], c);
      if (sine < 0.01) continue;  // the damped branch: tested below
      const Eigen::Vector3d omega(rate(rng), rate(rng), rate(rng));
      Eigen::Vector3d rates;
      EXPECT_FALSE(euler_rates(a, c, omega, rates)) << c.name();
      const Eigen::Matrix3d j = euler_rate_jacobian(a, c);
      // |J^-1| ~ 1 / sine: the solve is exact to rounding scaled by it.
      EXPECT_LT((j * rates - omega).norm(), 1e-14 * omega.norm() / sine) << c.name() << " " << k;
      EXPECT_LT((rates - j.inverse() * omega).norm(), 1e-13 * omega.norm() / (sine * sine)) << c.name() << " " << k;
    }
  }
}

TEST(EulerRates, rates_are_damped_and_finite_at_gimbal_lock) {
  for (const EulerConvention& c : EulerConvention::all()) {
    const double singular = c.proper() ? 0.0 : 0.5 * kPi;
    for (double off : {0.0, 1e-9, 5e-4}) {
      const Eigen::Vector3d a(0.3, singular + off, -1.1);
      Eigen::Vector3d rates;
      EXPECT_TRUE(euler_rates(a, c, Eigen::Vector3d(0.5, -0.2, 0.9), rates)) << c.name() << " " << off;
      EXPECT_TRUE(rates.allFinite()) << c.name();
      EXPECT_LT(rates.norm(), 0.5 / kGimbalLockMargin * 1.2) << c.name();
    }
  }
}

TEST(NearestEquivalent, equals_to_euler_with_previous_bit_for_bit) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> prev(-12.0, 12.0);
  for (const EulerConvention& c : EulerConvention::all()) {
    const double singular = c.proper() ? 0.0 : 0.5 * kPi;
    for (int k = 0; k < kSamples; ++k) {
      // Every eighth sample at gimbal lock (the middle angle at its singular value).
      const Eigen::Quaterniond q =
          k % 8 == 0 ? from_euler(Eigen::Vector3d(prev(rng), singular, prev(rng)), c) : random_rotation(rng);
      const Eigen::Vector3d p(prev(rng), prev(rng), prev(rng));
      const EulerAngles expected = to_euler(q, c, p);
      const EulerAngles got = nearest_equivalent(q, to_euler(q, c), c, p);
      EXPECT_EQ(got.gimbal_lock, expected.gimbal_lock) << c.name() << " " << k;
      for (int i = 0; i < 3; ++i) EXPECT_EQ(got.angles[i], expected.angles[i]) << c.name() << " " << k << " " << i;
    }
  }
}

TEST(JointMappingSolve, shared_decomposition_gives_the_same_solution) {
  Mount m;
  m.joints.push_back({"pan", Axis::Z, -1e9, 1e9, 0.0, 1.0, 0.2});
  m.joints.push_back({"tilt", Axis::Y, -1e9, 1e9, 0.0, -1.0, 0.0});
  const JointMapping jm(m);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> prev(-9.0, 9.0), rate(-2.0, 2.0);
  for (int k = 0; k < kSamples; ++k) {
    const Eigen::Quaterniond q = random_rotation(rng);
    const Eigen::Vector3d omega(rate(rng), rate(rng), rate(rng));
    const double p[2] = {prev(rng), prev(rng)};
    for (const double* previous : {static_cast<const double*>(nullptr), static_cast<const double*>(p)}) {
      const JointSolution a = jm.solve(q, omega, previous);
      const JointSolution b = jm.solve(q, to_euler(q, jm.chain()), omega, previous);
      for (int i = 0; i < 2; ++i) {
        EXPECT_EQ(a.pos[i], b.pos[i]) << k;
        EXPECT_EQ(a.vel[i], b.vel[i]) << k;
      }
      EXPECT_EQ(a.gimbal_lock, b.gimbal_lock);
      EXPECT_EQ(a.singularity, b.singularity);
      EXPECT_EQ(a.residual, b.residual);
    }
  }
}

}  // namespace
}  // namespace rotrax
