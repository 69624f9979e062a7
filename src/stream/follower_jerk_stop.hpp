// The path TargetFollower::jerk_stop plans and proves a stop on (follower_jerk_stop.cpp), for tests
// of its Taylor data. Private to src/stream.
#pragma once

#include "rotrax/control/jerk_stop_path.hpp"
#include "rotrax/online/generator.hpp"

namespace rotrax::stream::stream_detail {

// The pieces of plan time [tau0, t_end] of the generator `g` whose t = 0 runs at plan time `origin`
// (the generator piece in force: plan time tau is g's tau - origin), as TargetFollower::jerk_stop
// builds them: each piece's omega, alpha and jerk at its middle and the bounds of its Taylor
// remainders (Piece::jseg, snap: Generator::jerk_box and bounds). false where it cannot (more
// switches or pieces than the path holds, no enclosure). No allocation.
[[nodiscard]] bool generator_path(const online::Generator& g, double origin, double tau0, double t_end,
                                  control_detail::Path& path) noexcept;

}  // namespace rotrax::stream::stream_detail
