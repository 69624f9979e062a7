// Time warping for plan() and the certified peaks (src/plan/time_warp.cpp). Private to src/plan.
#pragma once

#include <cstddef>
#include <optional>

#include "rotrax/plan/peaks.hpp"
#include "rotrax/plan/time_warp.hpp"

namespace rotrax {

// The time map of bezier geometry g (unwarped) under |omega| <= w and |alpha| <= a (0: no limit),
// never faster than max_rate (1 keeps given times as the fastest; infinity: derived), K grid
// intervals per segment; nullopt when a segment has no enclosure (then plan() stretches instead).
// Certified: with the map, |omega| <= w and |alpha| <= a at every instant (the bounds at the top
// of time_warp.cpp), which the result was verified against.
[[nodiscard]] std::optional<TimeMap> plan_time_map(const Trajectory& g, double w, double a, double max_rate,
                                                   std::size_t k);

// certified_peak for a warped segment (peaks.hpp's contract): branch and bound per grid interval.
[[nodiscard]] PeakResult certified_warped_peak(const Trajectory& tr, std::size_t n, Rate rate, const PeakQuery& query);

}  // namespace rotrax
