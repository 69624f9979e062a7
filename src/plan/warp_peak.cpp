// The certified peaks of a time-warped bezier segment (warp_detail.hpp, certified_warped_peak):
// the branch and bound of peaks.hpp per grid interval of the time map, on the geometry's
// enclosure chained through the map. Used by rotrax check and the certified-peaks line; the
// planner certifies its maps itself (time_warp.cpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "rotrax/plan/peaks.hpp"
#include "rotrax/plan/trajectory.hpp"
#include "warp_detail.hpp"

namespace rotrax {

namespace {

Interval widened(double lo, double hi) noexcept {
  return {interval_detail::down(interval_detail::down(lo)), interval_detail::up(interval_detail::up(hi))};
}
IVec3 times(const IVec3& v, Interval s) noexcept { return {{v.c[0] * s, v.c[1] * s, v.c[2] * s}}; }
IVec3 plus(const IVec3& a, const IVec3& b) noexcept { return {{a.c[0] + b.c[0], a.c[1] + b.c[1], a.c[2] + b.c[2]}}; }

}  // namespace

// Grid interval i of segment n, parameter v in [0, 1] over its plan time T: t = t_i + v T. On a box
// of v the nominal time since the grid point, d tau = r_i dt + acc dt^2 / 2, is monotone (r >= 0),
// so its range is spanned by the box's ends; the rate r_i + acc dt likewise. Then (time_warp.hpp)
//   omega = omega_g r,                 d omega/dv = T (alpha_g r^2 + omega_g acc)
//   alpha = alpha_g r^2 + omega_g acc, d alpha/dv = T ((d alpha_g/du) / h r^3 + 3 alpha_g r acc)
// in interval arithmetic on the geometry's enclosure over the u range (d/dtau = (1/h) d/du).
PeakResult warped_interval_peak(const Trajectory& g, const TimeMap& m, std::size_t i, Rate rate,
                                const PeakQuery& query) {
  const std::size_t k = m.per_segment, n = i / k, j = i % k;
  const double h = g.nominal_duration(n);
  const double span = m.t[i + 1] - m.t[i], r0 = m.rate[i];
  const double acc = (m.rate[i + 1] - m.rate[i]) / span;
  const Interval acc_i = widened(acc, acc), u_base = point(static_cast<double>(j) / static_cast<double>(k));
  auto enclose = [&](double v0, double v1) {
    NormEnclosure r;
    const double d0 = v0 * span, d1 = v1 * span;
    const double tau0 = r0 * d0 + 0.5 * acc * d0 * d0, tau1 = r0 * d1 + 0.5 * acc * d1 * d1;
    const Interval u = u_base + widened(tau0 / h, tau1 / h);
    const SegmentEnclosure e = enclose_segment(g, n, std::max(0.0, u.lo), std::min(1.0, u.hi));
    const Interval rr = widened(std::min(r0 + acc * d0, r0 + acc * d1), std::max(r0 + acc * d0, r0 + acc * d1));
    const Interval r2 = rr * rr, tt = point(span);
    const IVec3 alpha = plus(times(e.alpha, r2), times(e.omega, acc_i));
    if (rate == Rate::omega) {
      r.v = times(e.omega, rr);
      r.dv = times(alpha, tt);
    } else {
      r.v = alpha;
      const IVec3 da = plus(times(e.dalpha, (1.0 / h) * (r2 * rr)), times(e.alpha, 3.0 * (rr * acc_i)));
      r.dv = times(da, tt);
    }
    r.ok = e.ok;
    return r;
  };
  return certify_peak(enclose, query);
}

PeakResult certified_warped_peak(const Trajectory& tr, std::size_t n, Rate rate, const PeakQuery& query) {
  PeakResult out;
  if (rate == Rate::jerk) {
    out.upper = std::numeric_limits<double>::infinity();
    return out;
  }
  const TimeMap& m = tr.time_map();
  const std::size_t k = m.per_segment;
  const double t_n = m.t[n * k], t_span = m.t[(n + 1) * k] - t_n;
  out.converged = true;
  for (std::size_t j = 0; j < k; ++j) {
    const std::size_t i = n * k + j;
    const PeakResult p = warped_interval_peak(tr, m, i, rate, query);
    out.converged = out.converged && p.converged;
    out.upper = std::max(out.upper, p.upper);
    if (p.lower > out.lower) {
      out.lower = p.lower;
      out.u = (m.t[i] + p.u * (m.t[i + 1] - m.t[i]) - t_n) / t_span;
    }
    if (std::isfinite(query.limit) && p.lower > query.limit) return out;
  }
  return out;
}

}  // namespace rotrax
