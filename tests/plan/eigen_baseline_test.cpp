// The benchmark's baseline (six Eigen slerps per sample) and the trajectory agree to 1e-12, so the
// timing comparison in bench_plan.cpp compares equal work.
#include <gtest/gtest.h>

#include "eigen_decasteljau.hpp"
#include "reference_data.hpp"

namespace rotrax {
namespace {

TEST(EigenBaseline, six_eigen_slerps_agree_with_the_trajectory_to_1e_12) {
  for (int seq = 0; seq < 3; ++seq) {
    const auto q = test::reference_waypoints(seq);
    std::vector<double> t(q.size());
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = 0.7 * static_cast<double>(i) + 0.1 * static_cast<double>(i % 3);
    const Trajectory tr(Method::bezier, q, t);
    double worst = 0.0;
    for (int k = 0; k <= 2000; ++k) {
      const double x = tr.duration() * k / 2000.0;
      worst = std::max(worst, test::sign_free_distance(test::eigen_orientation(tr, x), tr.orientation(x)));
      worst = std::max(worst, test::sign_free_distance(test::eigen_orientation(tr, x), tr.at(x).q));
    }
    EXPECT_LT(worst, 1e-12) << seq;
  }
}

}  // namespace
}  // namespace rotrax
