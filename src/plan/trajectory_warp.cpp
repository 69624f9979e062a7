// The time-warped bezier trajectory (rotrax/plan/time_warp.hpp): construction from a geometry and a
// time map, and the lookup of plan time on the map. The geometry's evaluation is trajectory.cpp's.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rotrax/plan/trajectory.hpp"

namespace rotrax {

Trajectory::Trajectory(const Trajectory& geometry, TimeMap map) : Trajectory(geometry) {
  const std::size_t k = map.per_segment, n_seg = segment_count();
  if (method_ != Method::bezier || geometry.warped() || k == 0 || map.t.size() != n_seg * k + 1 ||
      map.rate.size() != map.t.size() || map.t[0] != 0.0) {
    throw std::invalid_argument("a time map needs an unwarped bezier geometry and K >= 1 grid points per segment");
  }
  for (std::size_t i = 0; i + 1 < map.t.size(); ++i) {
    if (!(map.t[i + 1] > map.t[i]) || !std::isfinite(map.t[i + 1]) || !(map.rate[i] >= 0.0) ||
        !(map.rate[i + 1] >= 0.0) || !(map.rate[i] + map.rate[i + 1] > 0.0)) {
      throw std::invalid_argument("a time map needs increasing finite times and rates >= 0");
    }
  }
  nominal_ = times_;
  for (std::size_t n = 0; n <= n_seg; ++n) times_[n] = map.t[n * k];
  tmap_ = std::move(map);
}

std::size_t Trajectory::grid_at(std::size_t n, double t) const noexcept {
  const std::size_t k = tmap_.per_segment;
  const auto first = tmap_.t.begin() + static_cast<std::ptrdiff_t>(n * k);
  const auto it = std::upper_bound(first + 1, first + static_cast<std::ptrdiff_t>(k), t);
  return static_cast<std::size_t>(it - tmap_.t.begin()) - 1;
}

// Grid interval i (segment n = i / K, interval j = i % K): the geometry parameter at plan time t.
double Trajectory::geometry_u(std::size_t i, double t) const noexcept {
  const std::size_t k = tmap_.per_segment, n = i / k, j = i % k;
  const double h = nominal_[n + 1] - nominal_[n];
  if (t >= tmap_.t[i + 1]) return static_cast<double>(j + 1) / static_cast<double>(k);  // exact at the ends
  if (!(t > tmap_.t[i])) return static_cast<double>(j) / static_cast<double>(k);
  const WarpPoint w = rotrax::warp_at(tmap_, i, t);
  return std::clamp((static_cast<double>(j) + w.dtau * static_cast<double>(k) / h) / static_cast<double>(k), 0.0, 1.0);
}

State Trajectory::warped_state(std::size_t n, double t, Frame frame) const noexcept {
  const std::size_t i = grid_at(n, t);
  const WarpPoint w = rotrax::warp_at(tmap_, i, t);
  State st = eval(n, geometry_u(i, t), frame);
  // omega = omega_g r, alpha = alpha_g r^2 + omega_g d2tau/dt2 (time_warp.hpp); the same in the body frame.
  st.alpha = (w.rate * w.rate) * st.alpha + w.accel * st.omega;
  st.omega = w.rate * st.omega;
  return st;
}

}  // namespace rotrax
