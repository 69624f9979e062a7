// TOPP-RA's passes for the bezier warp (src/plan/time_warp.cpp, which states the model). Private
// to src/plan.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "huge_buffer.hpp"
#include "warp_detail.hpp"

namespace rotrax::warp {

// The cone |alpha_g,e x_e + omega_g,e k| <= c at both ends e of a grid interval as quadratics in
// (p, y) = (x_l, x_r): A y^2 + 2 B p y + C p^2 <= c^2, left end {A, B, C}, then right end.
using Cone = std::array<double, 6>;

// Which grid points' values moved in the last passes (backward: up, forward: x).
struct Moved {
  Buf<char> up, x;
};

// TOPP-RA's passes into x (m + 1 grid points): backward the largest controllable x (up), forward
// the largest reachable, under the caps, interval i's cones at c[i] (none at infinity) and the
// extra lines. Incremental when dirty is given (per interval: its c or a cap at its ends changed
// since the last call on the same up and x): a step whose inputs did not move gives the same value
// (each step is a function of its interval's data and its neighbour's value only), so it is
// skipped; mv says what moved. false when x is not finite.
bool passes(const Buf<Cone>& cones, const Buf<double>& cap, const Buf<double>& c, const ExtraLines* extra,
            const Buf<char>* dirty, Buf<double>& up, Buf<double>& x, Moved& mv);

}  // namespace rotrax::warp
