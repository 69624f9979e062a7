// Certified peaks (rotrax/plan/peaks.hpp): the upper bound is never below a dense sampling, the
// bounds meet to 1e-9 relative, and the early exit decides a limit correctly.
#include "rotrax/plan/peaks.hpp"

#include <chrono>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "../math/test_support.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {
namespace {

Trajectory random_trajectory(test::Random& rnd, Method m, Ends ends, std::size_t n, double step) {
  std::vector<Eigen::Quaterniond> q{rnd.rotation()};
  std::vector<double> t{0.0};
  for (std::size_t i = 1; i < n; ++i) {
    const Eigen::Vector3d axis =
        Eigen::Vector3d(rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(-1, 1)).normalized();
    q.push_back(q.back() * from_rotvec(axis * rnd.uniform(0.0, step)));
    t.push_back(t.back() + rnd.uniform(0.05, 2.0));
  }
  return Trajectory(m, q, t, ends);
}

// max over u of |rate| by 2000 samples, then a ternary-search refinement around the best sample.
double sampled_peak(const Trajectory& tr, std::size_t n, Rate r) {
  auto f = [&](double u) {
    const State s = tr.segment_state(n, u);
    return r == Rate::omega ? s.omega.norm() : r == Rate::alpha ? s.alpha.norm() : s.jerk.norm();
  };
  constexpr int kN = 2000;
  int best = 0;
  double fb = -1.0;
  for (int k = 0; k <= kN; ++k) {
    const double v = f(static_cast<double>(k) / kN);
    if (v > fb) fb = v, best = k;
  }
  double lo = std::max(0.0, (best - 1.0) / kN), hi = std::min(1.0, (best + 1.0) / kN);
  for (int it = 0; it < 100; ++it) {
    const double a = lo + (hi - lo) / 3, b = hi - (hi - lo) / 3;
    if (f(a) < f(b))
      lo = a;
    else
      hi = b;
  }
  return std::max({fb, f(lo), f(hi)});
}

TEST(CertifiedPeaks, upper_bound_holds_and_meets_the_lower_bound) {
  test::Random rnd;
  const std::size_t count = test::Random::count(40);
  for (std::size_t c = 0; c < count; ++c) {
    const Method m = c % 3 == 0 ? Method::slerp : Method::bezier;
    const Trajectory tr = random_trajectory(rnd, m, c % 2 ? Ends::rest : Ends::lecture, 6, c % 5 == 0 ? 2.5 : 0.6);
    for (std::size_t n = 0; n < tr.segment_count(); ++n) {
      for (Rate r : {Rate::omega, Rate::alpha}) {
        const PeakResult p = certified_peak(tr, n, r);
        const double s = sampled_peak(tr, n, r);
        ASSERT_TRUE(p.converged) << p.lower << " " << p.upper << " rate " << (r == Rate::omega) << " seed "
                                 << rnd.seed() << " case " << c << " segment " << n;
        EXPECT_GE(p.upper, s * (1.0 - 1e-14) - 1e-13) << "seed " << rnd.seed() << " case " << c << " segment " << n;
        EXPECT_LE(p.upper, p.lower * (1.0 + 1e-9) + 1e-300);
        EXPECT_LE(p.lower, s * (1.0 + 1e-12) + 1e-15) << c << " " << n;
      }
    }
  }
}

// c2 (every end rule, tiny to large steps): omega, alpha and the jerk certified, the jerk on
// fourth-order jets; the same checks against 2000 samples plus refinement.
TEST(CertifiedPeaks, c2_jerk_upper_bound_holds_and_meets_the_lower_bound) {
  test::Random rnd;
  const std::size_t count = test::Random::count(15);
  const Ends ends[] = {Ends::rest, Ends::natural, Ends::scipy};
  const double steps[] = {1e-6, 0.3, 1.2, 2.0};
  for (std::size_t c = 0; c < count; ++c) {
    const Trajectory tr = random_trajectory(rnd, Method::c2, ends[c % 3], 2 + c % 5, steps[c % 4]);
    for (std::size_t n = 0; n < tr.segment_count(); ++n) {
      for (Rate r : {Rate::omega, Rate::alpha, Rate::jerk}) {
        PeakQuery q;
        q.abs_tol = 1e-9;  // a peak this small counts as zero (alpha of a single natural segment)
        const PeakResult p = certified_peak(tr, n, r, q);
        const double s = sampled_peak(tr, n, r);
        const auto where = [&] {
          return "rate " + std::to_string(static_cast<int>(r)) + " seed " + std::to_string(rnd.seed()) + " case " +
                 std::to_string(c) + " segment " + std::to_string(n);
        };
        ASSERT_TRUE(p.converged) << p.lower << " " << p.upper << " " << where();
        EXPECT_GE(p.upper, s * (1.0 - 1e-13) - 1e-12) << where();
        EXPECT_LE(p.upper, p.lower * (1.0 + 1e-9) + 1e-9) << where();
        EXPECT_LE(p.lower, s * (1.0 + 1e-12) + 1e-12) << where();
      }
    }
  }
}

TEST(CertifiedPeaks, bezier_and_slerp_jerk_is_unbounded) {
  test::Random rnd;
  for (Method m : {Method::bezier, Method::slerp}) {
    const Trajectory tr = random_trajectory(rnd, m, Ends::rest, 4, 0.5);
    EXPECT_TRUE(std::isinf(certified_peak(tr, 1, Rate::jerk).upper));
  }
}

TEST(CertifiedPeaks, decide_mode_stops_on_the_right_side_of_a_limit) {
  test::Random rnd;
  const Trajectory tr = random_trajectory(rnd, Method::bezier, Ends::rest, 5, 0.8);
  for (std::size_t n = 0; n < tr.segment_count(); ++n) {
    const PeakResult exact = certified_peak(tr, n, Rate::alpha);
    PeakQuery above;
    above.limit = exact.upper * 1.01;
    EXPECT_LE(certified_peak(tr, n, Rate::alpha, above).upper, above.limit);
    PeakQuery below;
    below.limit = exact.lower * 0.99;
    EXPECT_GT(certified_peak(tr, n, Rate::alpha, below).lower, below.limit);
  }
}

TEST(CertifiedPeaks, holds_have_zero_peaks) {
  const Eigen::Quaterniond a = from_rotvec(Eigen::Vector3d(0.1, 0.2, 0.3));
  const Eigen::Quaterniond b = from_rotvec(Eigen::Vector3d(0.5, 0.2, 0.3));
  const Trajectory tr(Method::bezier, {a, b, b, a}, {0.0, 1.0, 2.0, 3.0});
  PeakQuery q;
  q.abs_tol = 1e-12;
  const PeakResult p = certified_peak(tr, 1, Rate::omega, q);
  EXPECT_TRUE(p.converged);
  EXPECT_LT(p.upper, 1e-12);
}

}  // namespace
}  // namespace rotrax
