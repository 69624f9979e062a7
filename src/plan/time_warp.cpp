// The time map of a bezier geometry under |omega| <= w and |alpha| <= a (time_warp.hpp), and the
// certified peaks of a warped segment.
//
// Bounds per grid interval i (segment n, u in [u_j, u_j + D], D = 1/K): W_i >= sup |omega_g| and
// A_i >= sup |alpha_g| there, from the geometry's values at the grid points plus a remainder that
// bounds what happens between them, with derivative bounds from one interval enclosure of the
// segment (peaks.hpp, enclose_segment; split in halves when a box has no enclosure):
//   |g(u)| <= max(|g_j|, |g_j+1|) + D^2/8 sup |g''|   (linear interpolation error, Peano kernel)
//   |g(u)| <= (|g_j| + |g_j+1|)/2 + D/2 sup |g'|      (Lipschitz)
// with g = omega_g (g' = d omega/du, g'' = h d alpha/du) or alpha_g (g' = d alpha/du), and the
// enclosure's own direct bound. Point values are floating-point evaluations of the closed forms
// (trajectory.cpp: a few hundred operations, each correctly rounded), covered by a relative margin
// of 1e-12 of the segment's enclosed magnitude.
// With x = (dtau/dt)^2 at the grid points and x linear in tau on an interval, k = d2tau/dt2 is
// constant there and alpha = alpha_g x + omega_g k. Per interval:
//   |omega| <= W_i sqrt(max(x_i, x_i+1));
//   |alpha(u)| <= (|g_j| + |g_j+1|)/2 + (D/2) sup |g'|, g = alpha_g x + omega_g k (Lipschitz), with
//   |g_e| <= |tan_e x_e + |omega_e| k| + nor_e x_e at both ends (alpha_g split along omega_g and
//   across it, so the warp may cancel the geometry's tangential acceleration) and
//   |g'| <= G max(x) + (2 h A + Gw) |k| (G, Gw the enclosed sup |d alpha_g/du|, |d omega_g/du|).
// Every term is a maximum of linear functions of (x_i, x_i+1), so each interval is 16 linear
// inequalities. TOPP-RA's two passes (Pham and Pham 2018): backward, the largest x_i from which
// some x_i+1 stays controllable (bisection: the feasible x_i are an interval containing 0);
// forward, the largest x_i+1 reachable from x_i (closed form). Greedy maximal x is time optimal
// for this discretisation. O(N K). The result is verified against the same bounds with the rates
// and d2tau/dt2 exactly as warp_at evaluates them; a plan that fails it is not used.
// Measured (issue 12 note): the bounds are conservative (the ends' split and the remainders), so
// durations are about those of per-segment stretching, not time optimal.
#include "warp_detail.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rotrax/plan/peaks.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPoint = 1e-12;      // relative margin on floating-point point values
constexpr double kAim = 1.0 - 1e-10;  // the passes aim this far below the limits
// Enclosures per segment to start with (more where one has none): the remainders scale with
// the derivative bounds, which are tighter on shorter boxes.
constexpr std::size_t kGroups0 = 8;

// A grid point: |omega_g|, and alpha_g split along omega_g (tan) and across it (nor).
struct Node {
  double w = 0.0, tan = 0.0, nor = 0.0;
};
// A grid interval: W >= sup |omega_g|, A >= sup |alpha_g|, G >= sup |d alpha_g/du|,
// Gw >= sup |d omega_g/du| there; h the nominal segment duration, d = 1/K.
struct Cell {
  double w = 0.0, a = 0.0, g = 0.0, gw = 0.0, h = 1.0, d = 1.0;
};

// Bounds of the K grid intervals of segment n into cells[0..K) and nodes[0..K].
bool segment_bounds(const Trajectory& g, std::size_t n, std::size_t k, std::vector<double>& wv, std::vector<double>& av,
                    Cell* cells, Node* nodes) {
  const double h = g.nominal_duration(n), d = 1.0 / static_cast<double>(k);
  wv.resize(k + 1);
  av.resize(k + 1);
  for (std::size_t j = 0; j <= k; ++j) {
    const State s = g.geometry_state(n, static_cast<double>(j) * d);
    wv[j] = s.omega.norm();
    av[j] = s.alpha.norm();
    Node& nd = nodes[j];
    nd.w = wv[j];
    if (wv[j] > 0.0) {
      nd.tan = s.alpha.dot(s.omega) / wv[j];
      nd.nor = (s.alpha - (nd.tan / wv[j]) * s.omega).norm();
    } else {
      nd.tan = 0.0;
      nd.nor = av[j];
    }
  }
  // Enclosure groups: 1 box, else 2, 4, ... up to one box per grid interval.
  for (std::size_t groups = std::min<std::size_t>(k, kGroups0); groups <= k; groups *= 2) {
    const std::size_t per = k / groups;
    bool ok = true;
    for (std::size_t gi = 0; gi < groups && ok; ++gi) {
      const double u0 = static_cast<double>(gi * per) * d, u1 = static_cast<double>((gi + 1) * per) * d;
      const SegmentEnclosure e = enclose_segment(g, n, u0, gi + 1 == groups ? 1.0 : u1);
      if (!e.ok) {
        ok = false;
        break;
      }
      using interval_detail::norm_upper;
      const double dw = norm_upper(e.omega), da = norm_upper(e.alpha);
      const double g1w = norm_upper(e.domega), g1a = norm_upper(e.dalpha), g2w = h * g1a;
      if (!std::isfinite(dw + da + g1w + g1a)) {
        ok = false;
        break;
      }
      const double mw = kPoint * dw + 1e-300, ma = kPoint * da + 1e-300;
      for (std::size_t j = gi * per; j < (gi + 1) * per; ++j) {
        const double quad = std::max(wv[j], wv[j + 1]) + d * d / 8.0 * g2w;
        const double lip = 0.5 * (wv[j] + wv[j + 1]) + 0.5 * d * g1w;
        Cell& c = cells[j];
        c.w = std::min(dw, std::min(quad, lip) * (1.0 + 4e-16) + mw);
        c.a = std::min(da, (0.5 * (av[j] + av[j + 1]) + 0.5 * d * g1a) * (1.0 + 4e-16) + ma);
        // The remainder also covers the point values' rounding (ma, mw per unit of x and k).
        c.g = g1a * (1.0 + 4e-16) + 2.0 * ma / d;
        c.gw = g1w * (1.0 + 4e-16) + 2.0 * mw / d;
        c.h = h;
        c.d = d;
      }
    }
    if (ok) return true;
    if (per == 1) break;
  }
  return false;
}

// The acceleration constraint of a cell between x_l = p and x_r = y (k = (y - p) / (2 h d)):
// at both ends |tan x_e + w_e k| + nor x_e, plus the remainder (d/2) (G max(p, y) + (2 h A + Gw) |k|),
// at most a. Every term is a maximum of linear functions of (p, y), so the constraint is the
// 16 linear inequalities cp p + cy y <= a below (both ends, both signs of the three |.| / max).
void append_lines(const Cell& c, const Node& l, const Node& r, double a, std::vector<WarpLine>& out) {
  const double sc = 1.0 / (2.0 * c.h * c.d), rem_max = 0.5 * c.d * c.g;
  const double rem_k = 0.5 * c.d * (2.0 * c.h * c.a + c.gw) * sc;  // per unit |y - p|
  for (int e = 0; e < 2; ++e) {
    const Node& nd = e == 0 ? l : r;
    for (int s1 = -1; s1 <= 1; s1 += 2) {
      for (int s3 = 0; s3 < 2; ++s3) {
        for (int s4 = -1; s4 <= 1; s4 += 2) {
          double cp = 0.0, cy = 0.0;
          // s1 (tan x_e + w_e sc (y - p)) + nor x_e
          (e == 0 ? cp : cy) += s1 * nd.tan + nd.nor;
          cy += s1 * nd.w * sc;
          cp -= s1 * nd.w * sc;
          (s3 == 0 ? cp : cy) += rem_max;
          cy += s4 * rem_k;
          cp -= s4 * rem_k;
          out.push_back({cp, cy, a});
        }
      }
    }
  }
}

// The feasible y for a given p under lines [b, e): [lo, hi] (empty when lo > hi).
void y_range(const WarpLine* b, const WarpLine* e, double p, double& lo, double& hi) {
  lo = 0.0;
  hi = kInf;
  for (const WarpLine* ln = b; ln != e; ++ln) {
    const double rest = ln->rhs - ln->cp * p;
    if (ln->cy > 0.0) {
      hi = std::min(hi, rest / ln->cy);
    } else if (ln->cy < 0.0) {
      lo = std::max(lo, rest / ln->cy);
    } else if (rest < 0.0) {
      hi = -1.0;
    }
  }
}

}  // namespace

std::optional<TimeMap> plan_time_map(const Trajectory& g, double w, double a, double max_rate, std::size_t k,
                                     const ExtraLines* extra) {
  const std::size_t n_seg = g.segment_count(), m = n_seg * k;
  std::vector<Cell> cells(m);
  // Each cell's two end nodes from its own segment (alpha_g jumps at a knot; omega_g does not).
  std::vector<Node> left(m), right(m), seg_nodes(k + 1);
  std::vector<double> wv, av;
  for (std::size_t n = 0; n < n_seg; ++n) {
    if (!segment_bounds(g, n, k, wv, av, &cells[n * k], seg_nodes.data())) return std::nullopt;
    for (std::size_t j = 0; j < k; ++j) {
      left[n * k + j] = seg_nodes[j];
      right[n * k + j] = seg_nodes[j + 1];
    }
  }
  const double wl = w * kAim, al = a * kAim;
  // Point caps: the rate cap, and the velocity limit of both cells at the point.
  std::vector<double> cap(m + 1, max_rate * max_rate), up(m + 1), x(m + 1);
  for (std::size_t i = 0; i < m; ++i) {
    if (w > 0.0 && cells[i].w > 0.0) {
      const double c = (wl / cells[i].w) * (wl / cells[i].w);
      cap[i] = std::min(cap[i], c);
      cap[i + 1] = std::min(cap[i + 1], c);
    }
  }
  // Every cell's lines: the acceleration limit's 16, then the extra ones (the joints').
  std::vector<WarpLine> ln;
  std::vector<std::size_t> first(m + 1, 0);
  const bool any_extra = extra != nullptr && !extra->lines.empty();
  if (a > 0.0 || any_extra) {
    ln.reserve((a > 0.0 ? 16 * m : 0) + (any_extra ? extra->lines.size() : 0));
    for (std::size_t i = 0; i < m; ++i) {
      first[i] = ln.size();
      if (a > 0.0) append_lines(cells[i], left[i], right[i], al, ln);
      if (any_extra)
        ln.insert(ln.end(), extra->lines.begin() + static_cast<std::ptrdiff_t>(extra->first[i]),
                  extra->lines.begin() + static_cast<std::ptrdiff_t>(extra->first[i + 1]));
    }
    first[m] = ln.size();
  }
  const bool lined = !ln.empty();
  auto range = [&](std::size_t i, double p, double& lo, double& hi) {
    y_range(ln.data() + first[i], ln.data() + first[i + 1], p, lo, hi);
  };
  // Backward: up[i] = the largest x_i from which some x_i+1 in [0, up[i+1]] is feasible. The
  // feasible x_i form an interval containing 0 (x = 0 on the cell is feasible): bisection.
  up[m] = cap[m];
  for (std::size_t i = m; i-- > 0;) {
    up[i] = cap[i];
    if (!lined) continue;
    auto feasible = [&](double p) {
      double lo, hi;
      range(i, p, lo, hi);
      return lo <= std::min(hi, up[i + 1]);
    };
    if (!std::isfinite(up[i]) || !feasible(up[i])) {
      double lo = 0.0, hi = std::isfinite(up[i]) ? up[i] : 1.0;
      while (std::isinf(up[i]) && feasible(hi)) hi *= 4.0;
      for (int it = 0; it < 60 && hi - lo > 1e-13 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (feasible(mid) ? lo : hi) = mid;
      }
      up[i] = lo;
    }
  }
  // Forward: the largest reachable x_i+1.
  x[0] = up[0];
  for (std::size_t i = 0; i < m; ++i) {
    x[i + 1] = up[i + 1];
    if (lined) {
      double lo, hi;
      range(i, x[i], lo, hi);
      x[i + 1] = std::max(lo, std::min(x[i + 1], hi));
    }
    if (!std::isfinite(x[i + 1])) return std::nullopt;
  }
  TimeMap map;
  map.per_segment = k;
  map.t.assign(m + 1, 0.0);
  map.rate.resize(m + 1);
  for (std::size_t i = 0; i <= m; ++i) map.rate[i] = std::sqrt(std::max(0.0, x[i]));
  for (std::size_t i = 0; i < m; ++i) {
    const double sum = map.rate[i] + map.rate[i + 1];
    if (!(sum > 0.0) || !std::isfinite(sum)) return std::nullopt;
    map.t[i + 1] = map.t[i] + 2.0 * cells[i].h * cells[i].d / sum;
  }
  // Verification with the rates and d2tau/dt2 exactly as warp_at computes them: the same bounds
  // in terms of k = d2tau/dt2 (x' = dx/du = 2 h k).
  for (std::size_t i = 0; i < m; ++i) {
    const Cell& c = cells[i];
    const double r = std::max(map.rate[i], map.rate[i + 1]);
    const double kk = (map.rate[i + 1] - map.rate[i]) / (map.t[i + 1] - map.t[i]);
    if (!std::isfinite(map.t[i + 1])) return std::nullopt;
    if (w > 0.0 && !(c.w * r <= w * (1.0 + 1e-11))) return std::nullopt;
    if (a <= 0.0) continue;
    const double rem = 0.5 * c.d * (c.g * r * r + (2.0 * c.h * c.a + c.gw) * std::abs(kk));
    for (int e = 0; e < 2; ++e) {
      const Node& nd = e == 0 ? left[i] : right[i];
      const double xe = e == 0 ? x[i] : x[i + 1];
      const double xr = map.rate[i + e] * map.rate[i + e];
      const double v = std::abs(nd.tan * xr + nd.w * kk) + nd.nor * xr + rem;
      if (!(v <= a * (1.0 + 1e-11)) || !(std::abs(xr - xe) <= 1e-9 * (xe + 1e-300) + 1e-300)) return std::nullopt;
    }
  }
  return map;
}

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
PeakResult certified_warped_peak(const Trajectory& tr, std::size_t n, Rate rate, const PeakQuery& query) {
  PeakResult out;
  if (rate == Rate::jerk) {
    out.upper = kInf;
    return out;
  }
  const TimeMap& m = tr.time_map();
  const std::size_t k = m.per_segment;
  const double h = tr.nominal_duration(n), t_n = m.t[n * k], t_span = m.t[(n + 1) * k] - t_n;
  out.converged = true;
  for (std::size_t j = 0; j < k; ++j) {
    const std::size_t i = n * k + j;
    const double span = m.t[i + 1] - m.t[i], r0 = m.rate[i];
    const double acc = (m.rate[i + 1] - m.rate[i]) / span;
    const Interval acc_i = widened(acc, acc), u_base = point(static_cast<double>(j) / static_cast<double>(k));
    auto enclose = [&](double v0, double v1) {
      NormEnclosure r;
      const double d0 = v0 * span, d1 = v1 * span;
      const double tau0 = r0 * d0 + 0.5 * acc * d0 * d0, tau1 = r0 * d1 + 0.5 * acc * d1 * d1;
      const Interval u = u_base + widened(tau0 / h, tau1 / h);
      const SegmentEnclosure e = enclose_segment(tr, n, std::max(0.0, u.lo), std::min(1.0, u.hi));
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
    const PeakResult p = certify_peak(enclose, query);
    out.converged = out.converged && p.converged;
    out.upper = std::max(out.upper, p.upper);
    if (p.lower > out.lower) {
      out.lower = p.lower;
      out.u = (m.t[i] + p.u * span - t_n) / t_span;
    }
    if (std::isfinite(query.limit) && p.lower > query.limit) return out;
  }
  return out;
}

}  // namespace rotrax
