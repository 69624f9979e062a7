// The planner's Sampler as the control loop's SetpointSource.
#pragma once

#include <cstddef>
#include <vector>

#include "rotrax/control/loop.hpp"
#include "rotrax/control/sampler.hpp"

namespace rotrax {

// Holds its own Sampler (a copy shares the trajectory), so it is safe to hold.
// rate_bounds: certified upper bounds of |omega|, |alpha| and |jerk| per segment, found once at
// construction and kept in a segment tree of maxima, so a query over any stretch of plan time costs
// O(log N) and allocates nothing; |omega| on the window's share of its first and last segment is
// bounded from its values at that share's ends and the segment's |alpha| bound (two evaluations
// each), so a short window is bounded by its own speed. Per segment (sampler_source.cpp): the values at 33 grid points
// (unwarped) or at the time map's grid points (time-warped, taken as the warped vectors) plus a
// Lipschitz remainder from one interval enclosure per eighth of the segment (peaks.hpp); where that
// is more than 10 % above the grid values, the eighth's branch-and-bound certificate to 5 % caps it;
// a segment without enclosures, and slerp, by certified_peak. c2's jerk by certified_peak; bezier's
// and slerp's jerk is unbounded at their waypoints (+infinity). Memory: 2 x 24 bytes per leaf of a
// power-of-two tree, up to 96 bytes per segment. Construction runs before the loop starts, never in
// it (measured: about the cost of planning the path, BM_source_bounds).
class SamplerSource final : public SetpointSource {
 public:
  explicit SamplerSource(Sampler sampler);
  [[nodiscard]] double duration() const noexcept override { return sampler_.tick_time(sampler_.tick_count() - 1); }
  [[nodiscard]] Setpoint at(double t, const Setpoint* previous) const noexcept override {
    return sampler_.at(t, previous);
  }
  [[nodiscard]] bool rate_bounds(double t0, double t1, RateBounds& out) const noexcept override;
  // bezier (time-warped or not) and c2 (sampler_brake.cpp); slerp: false.
  [[nodiscard]] bool brake_schedule(double tau0, double s0, double a_max, double d_lo, double d_cap,
                                    BrakeSchedule& out) const noexcept override;
  [[nodiscard]] bool brake_box(double tau0, double t1, double s0, double a_max, double d_lo, double d_cap,
                               double& d) const noexcept override;
  // c2 on given times (sampler_jerk_stop.cpp); other methods: false.
  [[nodiscard]] bool jerk_stop(double tau0, double s0, double a_max, double j_max, double t_max,
                               ProfilePieces& out) const noexcept override;
  // jerk_stop's proof alone, for the tests: the certified bounds [rad/s^2], [rad/s^3] of |alpha|
  // and |jerk| over every instant of the stop `pieces` from (s0, s' = 0) at plan time tau0; false
  // where the proof does not apply (not c2, s' > 0 somewhere, past the plan's end).
  [[nodiscard]] bool jerk_stop_bounds(double tau0, double s0, const ProfilePieces& pieces, double& alpha,
                                      double& jerk) const noexcept;
  [[nodiscard]] const Sampler& sampler() const noexcept { return sampler_; }
  // Segment n's own bounds (n < the trajectory's segment count), over the whole segment.
  [[nodiscard]] const RateBounds& segment_bound(std::size_t n) const noexcept { return tree_[leaves_ + n]; }

 private:
  Sampler sampler_;
  std::size_t leaves_ = 0;        // a power of two >= the segment count
  std::vector<RateBounds> tree_;  // tree_[leaves_ + n]: segment n; tree_[i]: max of its two children
};

}  // namespace rotrax
