// The path a stop with a jerk limit is planned and proved on (SetpointSource::jerk_stop; the plan
// in src/control/sampler_jerk_stop.cpp, the proof in src/control/jerk_stop_proof.cpp): plan time
// cut into short pieces, each with the path's omega, alpha and jerk at its middle and the bounds its
// Taylor remainders take. Any source whose motion has a certified |jerk| and |d jerk/dtau| per
// piece can be stopped this way (a c2 plan: SamplerSource; a followed target stream:
// stream::TargetFollower, from the online generator's pieces).
#pragma once

#include <array>
#include <cstddef>

#include <Eigen/Core>

#include "rotrax/control/time_scale.hpp"

namespace rotrax::control_detail {

constexpr std::size_t kMaxPieces = 256;  // pieces of plan time
constexpr double kPart = 5e-4;           // [s] of plan time per piece, at most (unless the stretch needs more)

// A piece of plan time [lo, hi] on which the path is smooth (no jump of its jerk inside): the path's
// values at its middle m and the bounds its Taylor remainders take (jerk_stop_proof.cpp).
struct Piece {
  Eigen::Vector3d w, a, j;  // omega_p, alpha_p, jerk_p at m
  double lo = 0.0, hi = 0.0, m = 0.0;
  double jseg = 0.0, snap = 0.0;        // bounds of |d alpha_p/dtau| and |d jerk_p/dtau| over the piece
  double own_alpha = 0.0;               // the path's own certified |alpha_p| bound over the piece (a coast:
                                        // jerk_stop_proof.cpp; its |jerk_p| bound is jseg)
  double ew = 0.0, ea = 0.0, ej = 0.0;  // rounding of the point values
};

struct Path {
  std::array<Piece, kMaxPieces> piece;
  std::size_t count = 0;
  double end = 0.0;  // the plan time the pieces cover up to
  double pad = 0.0;  // [s] of plan time
  // > 0: the path's jerk jumps by up to 2 J at its pieces' ends (a followed target's bang-bang
  // correction); the plan then crosses every jump of more than jump x J between two of its own
  // pieces, may brake less where the path's jerk leaves no room, and may coast at its start
  // (sampler_jerk_stop.cpp). 0: a smooth path (c2), planned as before.
  double jump = 0.0;
};

// What a stop is planned on: build fills `path` with pieces covering plan time [tau0, t_end] (at
// most kMaxPieces; path.end = t_end, path.pad the rounding of plan times), false where it cannot.
// end: the plan time the source's path ends at (a stop must end before it). No allocation, noexcept.
struct PathSource {
  const void* self = nullptr;
  bool (*build)(const void* self, double tau0, double t_end, Path& path) noexcept = nullptr;
  double end = 0.0;
};

// SetpointSource::jerk_stop on the path `src` gives (sampler_jerk_stop.cpp: the window of plan
// time sized by the stop's own need, the plan, its kappa search and the proof at the full limits).
// w0 = |omega_p| and a0 = omega_p . alpha_p / |omega_p| at tau0 (at rate 1; they size the window).
[[nodiscard]] bool jerk_stop(const PathSource& src, double tau0, double s0, double w0, double a0, double a_max,
                             double j_max, double t_max, ProfilePieces& out) noexcept;

}  // namespace rotrax::control_detail
