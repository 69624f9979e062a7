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

// The geometry at a grid point, as the cones and the certificate use it (time_warp.cpp): |omega_g|^2,
// alpha_g . omega_g, |alpha_g|^2 and |omega_g| (32 bytes instead of the two vectors' 48).
struct Node {
  double oo = 0.0, ao = 0.0, aa = 0.0, omn = 0.0;
};

// The grid: K + 1 nodes per segment (alpha_g jumps at the knots), nominal durations h, D = 1 / K.
struct Grid {
  const Node* nodes = nullptr;
  const double* h = nullptr;
  std::size_t k = 1;
  double d = 1.0;

  // Interval i's cones, from its end nodes (s = 1 / (2 h D), so k = s (y - p)): with
  // |P p + Y y|^2, left end P = alpha_l - s omega_l, Y = s omega_l; right end P = -s omega_r,
  // Y = alpha_r + s omega_r, expanded in the nodes' dot products (C >= 0 clamps their rounding).
  [[nodiscard]] Cone cone(std::size_t i) const noexcept {
    const std::size_t n = i / k;
    const Node& l = nodes[n * (k + 1) + i % k];
    const Node& r = (&l)[1];
    const double s = 1.0 / (2.0 * h[n] * d), s2 = s * s;
    const double la = s2 * l.oo, lb = s * l.ao - la, lc = l.aa - 2.0 * s * l.ao + la;
    const double rc = s2 * r.oo, rb = -s * r.ao - rc, ra = r.aa + 2.0 * s * r.ao + rc;
    return {la, lb, lc > 0.0 ? lc : 0.0, ra > 0.0 ? ra : 0.0, rb, rc};
  }
};

// Which grid points' values moved in the last passes (backward: up, forward: x).
struct Moved {
  Buf<char> up, x;
};

// TOPP-RA's passes into x (m + 1 grid points): backward the largest controllable x (up), forward
// the largest reachable, under the caps, interval i's cones (grid.cone(i)) at c[i] (none at infinity) and the
// extra lines. Incremental when dirty is given (per interval: its c or a cap at its ends changed
// since the last call on the same up and x): a step whose inputs did not move gives the same value
// (each step is a function of its interval's data and its neighbour's value only), so it is
// skipped; mv says what moved. false when x is not finite.
bool passes(const Grid& grid, const Buf<double>& cap, const Buf<double>& c, const ExtraLines* extra,
            const Buf<char>* dirty, Buf<double>& up, Buf<double>& x, Moved& mv);

}  // namespace rotrax::warp
