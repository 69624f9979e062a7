// Joint mapping: the closed-form Euler-rate solve against the rate Jacobian in all 24 conventions,
// the nearest equivalent triple from a decomposition already made (bit for bit to_euler's), and
// solve() with a shared decomposition, and to_setpoint's shared Euler/joint path against the
// separate computations.
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "rotrax/control/joint_mapping.hpp"
#include "rotrax/control/sampler.hpp"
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

// One triple of nearest_equivalents is bit for bit nearest_equivalent's from the same previous
// triple p (angles, sines and cosines, gimbal lock); returns the latter.
EulerAngles expect_same_as_one_call(const Eigen::Quaterniond& q, const EulerAngles& principal, const EulerTrig& trig,
                                    const EulerConvention& c, const Eigen::Vector3d& p, const NearestTriple& got,
                                    int k) {
  EulerTrig want_trig;
  const EulerAngles want = nearest_equivalent(q, principal, trig, c, p, want_trig);
  EXPECT_EQ(got.angles.gimbal_lock, want.gimbal_lock) << c.name() << " " << k;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(got.angles.angles[i], want.angles[i]) << c.name() << " " << k << " " << i;
    EXPECT_EQ(got.trig.s[i], want_trig.s[i]) << c.name() << " " << k << " " << i;
    EXPECT_EQ(got.trig.c[i], want_trig.c[i]) << c.name() << " " << k << " " << i;
  }
  return want;
}

TEST(NearestEquivalent, two_previous_triples_at_once_equal_two_calls_bit_for_bit) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> prev(-12.0, 12.0), coin(0.0, 1.0);
  for (const EulerConvention& c : EulerConvention::all()) {
    const double singular = c.proper() ? 0.0 : 0.5 * kPi;
    for (int k = 0; k < kSamples; ++k) {
      const Eigen::Quaterniond q =
          k % 8 == 0 ? from_euler(Eigen::Vector3d(prev(rng), singular, prev(rng)), c) : random_rotation(rng);
      EulerTrig trig;
      const EulerAngles principal = to_euler(q, c, trig);
      // b shares some of a's previous values (bit for bit) and differs in the others.
      const Eigen::Vector3d pa(prev(rng), prev(rng), prev(rng));
      Eigen::Vector3d pb = pa;
      for (int i = 0; i < 3; ++i) {
        if (coin(rng) < 0.5) pb[i] = coin(rng) < 0.5 ? 0.0 : prev(rng);
      }
      NearestTriple a, b;
      nearest_equivalents(q, principal, trig, c, pa, pb, a, b);
      for (const auto& [got, p] : {std::pair{a, pa}, std::pair{b, pb}}) {
        const EulerAngles want = expect_same_as_one_call(q, principal, trig, c, p, got, k);
        // `second`: the other triple of the same rotation, half a turn away in a1 (mod 2 pi).
        const double d = std::remainder(got.angles.angles[0] - principal.angles[0], 2.0 * kPi);
        if (!want.gimbal_lock) {
          EXPECT_NEAR(std::abs(d), got.second ? kPi : 0.0, 1e-9) << c.name() << " " << k;
        }
      }
    }
  }
}

// nearest_equivalents decides most calls from the first triple alone (a bound on the second
// triple's distance, src/math/euler_nearest.hpp) and leaves the rest to the full comparison: the
// same bits as nearest_equivalent either way. Here the previous triples sit near the midpoint of
// the rotation's two triples (where the bound must give way), at the bound itself (a dropped third
// angle about pi from its previous value), and many turns away (around the 2^20 turns up to which
// the bound is used and past the 2^31 turns where rounding goes out of line).
TEST(NearestEquivalent, two_previous_triples_at_once_equal_two_calls_near_the_bound_and_far_away) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  constexpr std::array<double, 5> kTurns{0.0, 3.0, 0x1p20 - 2.0, 0x1p20 + 5.0, 0x1p31 + 7.0};
  int second = 0;
  for (const EulerConvention& c : EulerConvention::all()) {
    for (int k = 0; k < kSamples; ++k) {
      const Eigen::Quaterniond q = random_rotation(rng);
      EulerTrig trig;
      const EulerAngles principal = to_euler(q, c, trig);
      const Eigen::Vector3d& a = principal.angles;
      const Eigen::Vector3d other(a[0] + kPi, c.proper() ? -a[1] : kPi - a[1], a[2] + kPi);
      const double turns = kTurns[static_cast<std::size_t>(k) % kTurns.size()];
      const double spread = std::pow(10.0, -13.0 + 6.0 * (1.0 + unit(rng)));  // 1e-13 .. 1e-1 [rad]
      Eigen::Vector3d pa = 0.5 * (a + other), pb = a;
      pb[2] += kPi - std::pow(10.0, -6.0 + 2.0 * (1.0 + unit(rng)));  // 1e-6 .. 1e-2 short of pi
      for (int i = 0; i < 3; ++i) {
        pa[i] += spread * unit(rng) + 2.0 * kPi * std::round(turns * unit(rng));
        pb[i] += 2.0 * kPi * std::round(turns * unit(rng));
      }
      NearestTriple ga, gb;
      nearest_equivalents(q, principal, trig, c, pa, pb, ga, gb);
      for (const auto& [got, p] : {std::pair{ga, pa}, std::pair{gb, pb}}) {
        (void)expect_same_as_one_call(q, principal, trig, c, p, got, k);
        second += got.second ? 1 : 0;
      }
    }
  }
  // The midpoints are decided both ways: the full comparison ran (the bound never picks the second).
  std::printf("second triple taken %d times\n", second);
  EXPECT_GT(second, EulerConvention::all().size() * kSamples / 8);
}

// to_setpoint with a mount whose chain is the Euler convention shares the decomposition, the
// nearest equivalents and the rates between Euler angles and joints: the same setpoint, bit for
// bit, as the separate calls (nearest_equivalent and euler_rates for the Euler stream,
// JointMapping::solve for the joints), along random walks that pass near and through gimbal lock
// (damped rates) and jump (the Euler stream and the joints then pick different triples).
TEST(JointMappingSolve, setpoint_with_the_chain_as_euler_convention_equals_the_separate_solves) {
  std::mt19937 rng(7);
  std::normal_distribution<double> step(0.0, 0.15);
  std::uniform_real_distribution<double> coin(0.0, 1.0), rate(-3.0, 3.0);
  int second_differs = 0, damped = 0;
  for (const EulerConvention& c : EulerConvention::all()) {
    if (c.frame != AxesFrame::Rotating) continue;
    for (int joints : {2, 3}) {
      if (joints == 2 && c.proper()) continue;  // a 2-joint chain is completed to Tait-Bryan
      Mount m;
      const char* names[3] = {"a", "b", "c"};
      for (int i = 0; i < joints; ++i) {
        // Offsets 0 and signs +-1 keep the joints' previous chain angles equal to the Euler ones
        // (shared work); the offset on the last joint makes them differ.
        m.joints.push_back({names[i], c.axes[static_cast<std::size_t>(i)], -1e9, 1e9, 0.0, i == 1 ? -1.0 : 1.0,
                            i == joints - 1 ? 0.3 : 0.0});
      }
      const JointMapping jm(m);
      ASSERT_EQ(jm.chain(), c);
      const double singular = c.proper() ? 0.0 : 0.5 * kPi;
      Eigen::Quaterniond q = random_rotation(rng);
      Setpoint prev;
      for (int k = 0; k < 400; ++k) {
        if (k % 25 == 0) {
          q = from_euler(Eigen::Vector3d(step(rng), singular + (k % 50 == 0 ? 0.0 : 1e-4 * step(rng)), step(rng)), c);
        } else if (k % 37 == 0) {
          q = random_rotation(rng);
        } else {
          q = q * from_euler(Eigen::Vector3d(step(rng), step(rng), step(rng)), c);
        }
        State st;
        st.q = q;
        st.omega = Eigen::Vector3d(rate(rng), rate(rng), rate(rng));
        const Setpoint* previous = k == 0 ? nullptr : &prev;
        const Setpoint sp = to_setpoint(1e-3 * k, st, c, &jm, previous);
        EulerTrig principal_trig, trig;
        const EulerAngles principal = to_euler(sp.q, c, principal_trig);
        EulerAngles e = principal;
        trig = principal_trig;
        if (previous != nullptr) e = nearest_equivalent(sp.q, principal, principal_trig, c, prev.euler, trig);
        Eigen::Vector3d rates;
        damped += euler_rates(e.angles, trig, c, st.omega, rates) ? 1 : 0;
        const JointSolution j = jm.solve(sp.q, st.omega, previous != nullptr ? prev.joint_pos.data() : nullptr);
        for (int i = 0; i < 3; ++i) {
          ASSERT_EQ(sp.euler[i], e.angles[i]) << c.name() << " " << joints << " " << k << " " << i;
          ASSERT_EQ(sp.euler_vel[i], rates[i]) << c.name() << " " << joints << " " << k << " " << i;
        }
        for (int i = 0; i < joints; ++i) {
          ASSERT_EQ(sp.joint_pos[i], j.pos[i]) << c.name() << " " << joints << " " << k << " " << i;
          ASSERT_EQ(sp.joint_vel[i], j.vel[i]) << c.name() << " " << joints << " " << k << " " << i;
        }
        ASSERT_EQ(sp.gimbal_lock, e.gimbal_lock || j.gimbal_lock) << c.name() << " " << k;
        // How often the joints took the other triple than the Euler stream (the negated middle rate).
        if (previous != nullptr && !e.gimbal_lock) {
          const double d =
              std::remainder(sp.euler[0] - (sp.joint_pos[0] - m.joints[0].offset) * m.joints[0].sign, 2.0 * kPi);
          second_differs += std::abs(d) > 1.0 ? 1 : 0;
        }
        prev = sp;
      }
    }
  }
  std::printf("shared setpoints: %d with the joints on the other triple, %d with damped rates\n", second_differs,
              damped);
  EXPECT_GT(second_differs, 0);
  EXPECT_GT(damped, 0);
}

}  // namespace
}  // namespace rotrax
