// The proof of a stop with a jerk limit along a path in pieces (control_detail::jerk_stop,
// sampler_jerk_stop.cpp; a c2 plan's pieces: build_path): the path in short pieces of plan time
// with certified Taylor remainders,
// and the certified bounds of the commanded |alpha| and |jerk| over a stop's profile (derivation
// in jerk_stop_proof.cpp). Private to src/control.
#pragma once

#include <cstddef>

#include "rotrax/control/jerk_stop_path.hpp"
#include "rotrax/control/time_scale.hpp"

namespace rotrax {

class Trajectory;

namespace control_detail {

constexpr std::size_t kMaxSegments = 16;
constexpr std::size_t kBoxes = 4;      // enclosures of d jerk/dtau per segment, at most
constexpr std::size_t kMaxBoxes = 16;  // enclosures of d jerk/dtau in all, at most
static_assert(kMaxBoxes >= kMaxSegments);

// The pieces of plan time [tau0, t_end]; false: more than kMaxSegments segments, no enclosure, or a
// bound that is not finite. Each segment's share takes up to kBoxes enclosures (boxes of at most
// 1/16 of the segment), kMaxBoxes in all (a segment takes fewer where the later ones need theirs). segments: each segment's certified bounds (SamplerSource's).
[[nodiscard]] bool build_path(const Trajectory& tr, const RateBounds* segments, double tau0, double t_end,
                              Path& path) noexcept;

struct Excess {
  double alpha = 0.0, jerk = 0.0;  // the largest bound / limit
  double coast = 0.0;              // the same over the stop's coast (s <= 1, s' = 0 exactly): the
                                   // path's own certified bounds there (jerk_stop_proof.cpp)
  bool ok = false;                 // on the path, s' <= 0, within the pieces, at rest at its end
  std::size_t pairs = 0;           // (interval, piece of plan time) pairs bounded: the proof's work
};

// The certified bounds of |alpha| / a_max and |jerk| / j_max over every instant of the stop `prof`
// (pieces `pc` from (s0, 0)) from plan time tau0, on `path` (built from tau0 on).
[[nodiscard]] Excess certify(const Path& path, const ScaleProfile& prof, const ProfilePieces& pc, double tau0,
                             double a_max, double j_max) noexcept;

// A part [ua, ub] of an interval of a profile piece (u: time since the piece's start) and its ends'
// states.
struct Span {
  double ua, ub;
  ScaleProfile::Point a, b;
};

// The part of the interval [ua, ub] of a profile piece (start state p0, constant s'' = c; the
// interval's ends' states pa, pb; s' <= 0 at both) outside of which the plan time
// tau0 + integral lies below lo or above hi (certify, per piece of plan time; derivation in
// jerk_stop_proof.cpp).
[[nodiscard]] Span restrict(const ScaleProfile::Point& p0, double c, double tau0, double ua, double ub,
                            const ScaleProfile::Point& pa, const ScaleProfile::Point& pb, double lo,
                            double hi) noexcept;

}  // namespace control_detail
}  // namespace rotrax
