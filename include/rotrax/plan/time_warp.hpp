// Time warping inside segments (issue 12 item 2): a time map from the plan's time t to the nominal
// time tau of a fixed geometric curve (the bezier spline built with nominal durations), so the
// timing can follow the limits inside a segment instead of scaling whole segments.
//
// Representation: every segment n (nominal duration h_n) is cut into K equal grid intervals of
// nominal length h_n / K. At every grid point i the map has a rate r_i = d tau / dt >= 0; inside a
// grid interval the rate is linear in t, so d2 tau / dt2 is constant there and the interval lasts
// T_i = 2 (h_n / K) / (r_i + r_{i+1}) (the nominal length covered by the mean rate). With x = r^2
// this is x linear in tau, dx/dtau = 2 d2tau/dt2: the discretisation of time-optimal path
// parameterization (TOPP) used by Pham and Pham, "A New Approach to Time-Optimal Path
// Parameterization based on Reachability Analysis", IEEE T-RO 2018 (TOPP-RA).
// The curve's derivatives chain through the map (omega_g, alpha_g the geometry's world-frame
// angular velocity and acceleration per nominal second):
//   omega(t) = omega_g(tau) r,   alpha(t) = alpha_g(tau) r^2 + omega_g(tau) d2tau/dt2.
// r is continuous at every grid point, so omega is continuous wherever omega_g is (bezier: C1).
// Evaluation is closed form and allocation free (warp_at).
#pragma once

#include <cstddef>
#include <vector>

namespace rotrax {

struct TimeMap {
  std::size_t per_segment = 0;  // K grid intervals per segment (0: no map)
  std::vector<double> t;        // plan time of every grid point [s], N K + 1 of them, t[0] = 0, increasing
  std::vector<double> rate;     // d tau / dt at every grid point, >= 0, not both zero on an interval
};

// Where plan time t [s] (inside grid interval i, t[i] <= t <= t[i+1]) falls on the geometry: the
// nominal time since the grid point tau_i [s], the rate d tau/dt and d2 tau/dt2 [1/s].
struct WarpPoint {
  double dtau = 0.0, rate = 0.0, accel = 0.0;
};
[[nodiscard]] inline WarpPoint warp_at(const TimeMap& m, std::size_t i, double t) noexcept {
  const double span = m.t[i + 1] - m.t[i];
  const double dt = t - m.t[i];
  const double accel = span > 0.0 ? (m.rate[i + 1] - m.rate[i]) / span : 0.0;
  return {m.rate[i] * dt + 0.5 * accel * dt * dt, m.rate[i] + accel * dt, accel};
}

}  // namespace rotrax
