// The planner's Sampler as the control loop's SetpointSource.
#pragma once

#include <cstddef>
#include <vector>

#include "rotrax/control/loop.hpp"
#include "rotrax/control/sampler.hpp"

namespace rotrax {

// Holds its own Sampler (a copy shares the trajectory), so it is safe to hold.
// rate_bounds: certified upper bounds of |omega|, |alpha| and |jerk| per segment, found once at
// construction (rotrax/plan/peaks.hpp: certified_peak, whose upper bound holds whether or not it
// converged; here to 5 % relative, which is all a speed change needs; a time-warped segment from
// its geometry's certified peaks and its time map, sampler_source.cpp) and kept in a segment tree
// of maxima, so a query over any stretch of plan time costs O(log N) and allocates nothing.
// Memory: 2 x 24 bytes per segment. Construction costs what the certification of the plan costs
// (it runs before the loop starts, never in it).
class SamplerSource final : public SetpointSource {
 public:
  explicit SamplerSource(Sampler sampler);
  [[nodiscard]] double duration() const noexcept override { return sampler_.tick_time(sampler_.tick_count() - 1); }
  [[nodiscard]] Setpoint at(double t, const Setpoint* previous) const noexcept override {
    return sampler_.at(t, previous);
  }
  [[nodiscard]] bool rate_bounds(double t0, double t1, RateBounds& out) const noexcept override;
  [[nodiscard]] const Sampler& sampler() const noexcept { return sampler_; }

 private:
  Sampler sampler_;
  std::size_t leaves_ = 0;        // a power of two >= the segment count
  std::vector<RateBounds> tree_;  // tree_[leaves_ + n]: segment n; tree_[i]: max of its two children
};

}  // namespace rotrax
