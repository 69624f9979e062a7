// Motion quality on real data: the root orientation of CMU 131_04-dance.amc (tests/data/mocap/),
// every 20th frame as a waypoint, and the angular error of the spline against the captured
// frames in between. c2 must follow the motion at least as well as bezier.
#include <cstdio>

#include <gtest/gtest.h>

#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/amc.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {
namespace {

constexpr std::size_t kEvery = 20;

struct Errors {
  double mean = 0.0, max = 0.0;  // [rad]
  std::size_t frames = 0;
};

Errors errors(const std::vector<Waypoint>& frames, Method m, Ends e) {
  std::vector<Eigen::Quaterniond> q;
  std::vector<double> t;
  for (std::size_t i = 0; i < frames.size(); i += kEvery) {
    q.push_back(frames[i].q);
    t.push_back(*frames[i].t);
  }
  const Trajectory tr(m, q, t, e);
  Errors r;
  double sum = 0.0;
  const std::size_t last = (frames.size() - 1) / kEvery * kEvery;
  for (std::size_t i = 0; i <= last; ++i) {
    if (i % kEvery == 0) continue;
    const double d = angular_distance(tr.orientation(*frames[i].t - t[0]), frames[i].q);
    sum += d;
    r.max = std::max(r.max, d);
    ++r.frames;
  }
  r.mean = sum / static_cast<double>(r.frames);
  return r;
}

TEST(C2Mocap, c2_follows_the_dance_at_least_as_well_as_bezier) {
  const auto frames = read_amc_waypoints(std::string(ROTRAX_TEST_DATA_DIR) + "/mocap/131_04-dance.amc", AmcSelection{});
  ASSERT_GT(frames.size(), 10 * kEvery);
  const Errors bezier = errors(frames, Method::bezier, Ends::lecture);
  const Errors c2 = errors(frames, Method::c2, Ends::scipy);
  const Errors c2_natural = errors(frames, Method::c2, Ends::natural);
  const Errors slerp = errors(frames, Method::slerp, Ends::lecture);
  std::printf(
      "131_04-dance root, every %zu-th of %zu frames as waypoints, error on the %zu frames between:\n"
      "  bezier  mean %.6f rad max %.6f rad\n  c2      mean %.6f rad max %.6f rad (ends: scipy)\n"
      "  c2      mean %.6f rad max %.6f rad (ends: natural)\n  slerp   mean %.6f rad max %.6f rad\n",
      kEvery, frames.size(), bezier.frames, bezier.mean, bezier.max, c2.mean, c2.max, c2_natural.mean, c2_natural.max,
      slerp.mean, slerp.max);
  EXPECT_LE(c2.mean, bezier.mean);
  EXPECT_LE(c2_natural.mean, bezier.mean);
}

}  // namespace
}  // namespace rotrax
