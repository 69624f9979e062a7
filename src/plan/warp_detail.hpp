// Time warping for plan() and the certified peaks (src/plan/time_warp.cpp). Private to src/plan.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "rotrax/plan/peaks.hpp"
#include "rotrax/plan/time_warp.hpp"

namespace rotrax {

// A linear constraint cp x_i + cy x_i+1 <= rhs on a grid interval's squared rates x = (d tau/dt)^2
// at its two ends (x linear in tau on the interval, d2tau/dt2 = (x_i+1 - x_i) / (2 h / K)).
struct WarpLine {
  double cp = 0.0, cy = 0.0, rhs = 0.0;
};
// More constraints per grid interval: interval i's are lines[first[i] .. first[i+1]) (first has
// N K + 1 entries). The joints' limits at collocation points (joint_timing.hpp).
struct ExtraLines {
  std::vector<WarpLine> lines;
  std::vector<std::size_t> first;
};

// The time map of bezier geometry g (unwarped) under |omega| <= w and |alpha| <= a (0: no limit),
// never faster than max_rate (1 keeps given times as the fastest; infinity: derived), K grid
// intervals per segment, under the extra lines too when given (not verified here: their caller
// checks them); nullopt when a segment has no enclosure (then plan() stretches instead).
// Certified: with the map, |omega| <= w and |alpha| <= a at every instant (the bounds at the top
// of time_warp.cpp), which the result was verified against.
[[nodiscard]] std::optional<TimeMap> plan_time_map(const Trajectory& g, double w, double a, double max_rate,
                                                   std::size_t k, const ExtraLines* extra = nullptr);

// Magnitude bounds of a bezier geometry on [u0, u1] of segment n (fourth-order interval jets,
// peaks.cpp): sup |omega_g|, |alpha_g|, |d alpha_g/du|, |d2 alpha_g/du2| (per nominal second,
// u the segment parameter); ok = false where the enclosure has none (then split the box).
struct GeometryBounds {
  double omega = 0.0, alpha = 0.0, dalpha = 0.0, ddalpha = 0.0;
  bool ok = true;
};
[[nodiscard]] GeometryBounds enclose_geometry(const Trajectory& tr, std::size_t n, double u0, double u1) noexcept;

// The certified peak of |omega| or |alpha| on grid interval i of time map m over geometry g (an
// unwarped bezier, or a warped trajectory: its geometry is enclosed), peaks.hpp's contract with the
// interval's own parameter in PeakResult::u.
[[nodiscard]] PeakResult warped_interval_peak(const Trajectory& g, const TimeMap& m, std::size_t i, Rate rate,
                                              const PeakQuery& query);

// certified_peak for a warped segment (peaks.hpp's contract): branch and bound per grid interval.
[[nodiscard]] PeakResult certified_warped_peak(const Trajectory& tr, std::size_t n, Rate rate, const PeakQuery& query);

}  // namespace rotrax
