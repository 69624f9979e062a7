// c2 under limits (plan.cpp): the stretching rounds on one c2::Builder, so that the spline is
// solved again at each round's durations without recomputing the chords' geometry or
// allocating, the rounds before the last only to an estimate's tolerance, and the last exactly.
// Private to src/plan.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "joint_timing.hpp"
#include "rotrax/plan/c2_spline.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {

class C2Timing {
 public:
  // q: the plan's unit waypoints (normalized and sign-aligned here, as Trajectory does).
  C2Timing(const std::vector<Eigen::Quaterniond>& q, Ends ends);
  C2Timing(const C2Timing&) = delete;  // the builder points at q_
  C2Timing& operator=(const C2Timing&) = delete;

  // The spline at knot times t (shifted to start at 0): Trajectory(Method::c2, q, t, ends), the
  // same bits, without building it twice.
  [[nodiscard]] Trajectory at(const std::vector<double>& t);

  // Stretches the durations until every segment's certified bounds (c2_bounds.hpp) are within
  // limit * (1 + 1e-9), then scales the whole plan for the joints (plan.cpp's stretch(), whose
  // comment has the rules). t: the knot times to start from; first: at(t) when the caller has it
  // already (round 0 uses it).
  [[nodiscard]] Trajectory stretch(std::vector<double> t, const Limits& l, const std::optional<JointRateLimits>& joints,
                                   std::optional<Trajectory> first = std::nullopt);

 private:
  // The trajectory of the last solve, at its times (from 0).
  [[nodiscard]] Trajectory solved(std::vector<double> times) const;

  std::vector<Eigen::Quaterniond> q_;
  Ends ends_;
  c2::Builder builder_;
};

}  // namespace rotrax
