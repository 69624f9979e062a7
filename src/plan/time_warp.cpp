// The model, the certificate and the rounds of the warp (its passes, TOPP-RA's steps: warp_passes.cpp).
// The time map of a bezier geometry under |omega| <= w and |alpha| <= a (time_warp.hpp): planned
// on exact point constraints at the grid points, then certified per grid interval by a bound that
// cannot miss a maximum, tightened and re-planned only where that certificate fails.
//
// Model (time_warp.hpp): on grid interval i (segment n, u in [u_l, u_r], D = u_r - u_l = 1/K,
// nominal duration h) the squared rate x = (dtau/dt)^2 is linear in u, from x_l to x_r, and
// k = d2tau/dt2 = (x_r - x_l) / (2 h D) is constant, so
//   omega(u) = omega_g(u) sqrt(x(u)),   alpha(u) = g(u) = alpha_g(u) x(u) + omega_g(u) k.
// Planning (TOPP-RA, Pham and Pham, IEEE T-RO 2018: backward pass of the largest controllable x,
// forward pass of the largest reachable x; greedy maximal x is time optimal for the
// discretisation): |omega_g| x <= w^2 at every grid point (W_i^2 x <= w^2 on an interval whose
// velocity certificate failed), and at both ends of every interval the exact second-order cone
// |alpha_g,e x_e + omega_g,e k| <= c_i: for a fixed x_l a quadratic inequality in x_r (an interval,
// closed form); the backward step's largest x_l is a cone's tangent or the cones' crossing.
// c_i starts 1 % below the limit a and only goes down.
// Certificate per interval (with the rates and d2tau/dt2 exactly as warp_at evaluates them): the
// linear interpolant L of g between its end values has |L| <= max(|g_l|, |g_r|) (a norm is convex),
// and per component the interpolation error is (u - u_l)(u_r - u)/2 g_c''(xi) (Peano kernel), so
//   sup |alpha| <= max(|g_l|, |g_r|) + (D^2/8) sup |g''|,
//   g'' = (d2 alpha_g/du2) x + 2 (d alpha_g/du) x' + (d2 omega_g/du2) k,  x' = (x_r - x_l)/D, x'' = 0,
// with d2 omega_g/du2 = h d alpha_g/du (world frame, omega_g' = h alpha_g) and the magnitudes from
// fourth-order interval enclosures of the geometry over a box containing the interval
// (enclose_geometry, warp_detail.hpp; Minkowski's inequality joins the terms' component bounds).
// The remainder is O(D^2), so the plan sits within a fraction of a percent of the limit. The same
// for omega_g: W_i = the least of sup |omega_g| on the box, max(|omega_g,l|, |omega_g,r|) +
// (D^2/8) h sup |d alpha_g/du| and the Lipschitz bound (|omega_l| + |omega_r|)/2 + (D/2) h sup |alpha_g|;
// |omega| <= W_i sqrt(max(x_l, x_r)).
// Where such a bound is loose (its remainder over 5 % of a limit) the segment gets 4 x finer
// enclosures, and at one box per interval the branch and bound of peaks.hpp decides on that
// interval through the map (warped_interval_peak, rare). An interval whose certificate exceeds the
// limit (1 + 1e-11) gets c_i lowered below its end values by 1.25 x the excess over the limit
// (certified or attained), or an x cap where the remainder dominates, or W_i's cap for velocity;
// the passes run again (x only goes down); at most kRounds rounds, else nullopt (plan() then
// stretches). Point values are floating-point evaluations of the closed forms (a few hundred
// correctly rounded operations), covered by a relative margin of 1e-12 of the enclosed
// magnitudes. O(N K) per round; enclosures: kGroups0 per segment, more only where needed.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "rotrax/plan/peaks.hpp"
#include "rotrax/plan/trajectory.hpp"
#include "warp_detail.hpp"
#include "warp_passes.hpp"

namespace rotrax {
namespace {

using V3 = Eigen::Vector3d;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPoint = 1e-12;      // relative margin on floating-point point values
constexpr double kAim = 1.0 - 1e-10;  // the passes aim this far below the limits
constexpr double kSlack = 1e-11;      // certified within limit * (1 + kSlack) (the contract: 1e-9)
constexpr std::size_t kGroups0 = 4;   // enclosures per segment to start with
constexpr int kRounds = 12;
// The cones start this far below the limit, room for most intervals' remainders (fewer rounds;
// 0.995 took about 15 % longer to plan on the bench's walk for 0.2 % shorter plans).
constexpr double kStart = 0.99;
constexpr double kRefine = 0.05;  // a remainder above this fraction of a: finer enclosures there

struct Warp {
  std::size_t k = 0, segments = 0;
  double d = 1.0;
  warp::Buf<warp::Node> nd;             // geometry at the grid points, K + 1 per segment (alpha jumps at knots)
  warp::Buf<double> h;                  // nominal segment durations
  warp::Buf<std::size_t> first, count;  // each segment's boxes: boxes[first .. first + count)
  warp::Buf<GeometryBounds> boxes;
  warp::Buf<double> vel;  // W_i per interval

  [[nodiscard]] std::size_t node(std::size_t i) const noexcept { return (i / k) * (k + 1) + i % k; }
  [[nodiscard]] const GeometryBounds& box(std::size_t i) const noexcept {
    const std::size_t n = i / k, per = k / count[n];
    return boxes[first[n] + (i % k) / per];
  }
};

// Enclosures of segment n in `count` boxes (doubling where a box has none, up to K).
bool enclose(const Trajectory& g, std::size_t n, std::size_t count, Warp& w) {
  for (; count <= w.k; count *= 2) {
    w.first[n] = w.boxes.size();
    w.count[n] = count;
    bool ok = true;
    for (std::size_t b = 0; b < count && ok; ++b) {
      const double u0 = static_cast<double>(b) / static_cast<double>(count);
      const double u1 = b + 1 == count ? 1.0 : static_cast<double>(b + 1) / static_cast<double>(count);
      w.boxes.push_back(enclose_geometry(g, n, u0, u1));
      ok = w.boxes.back().ok;
    }
    if (ok) return true;
    w.boxes.resize(w.first[n]);
  }
  return false;
}

// W_i >= sup |omega_g| on interval i (the bounds at the top).
void velocity_bounds(Warp& w, std::size_t n) {
  const double h = w.h[n], d = w.d;
  for (std::size_t j = 0; j < w.k; ++j) {
    const std::size_t i = n * w.k + j, b = w.node(i);
    const GeometryBounds& e = w.box(i);
    const double l = w.nd[b].omn, r = w.nd[b + 1].omn, mw = kPoint * e.omega + 1e-300;
    const double interp = std::max(l, r) + 2.0 * mw + d * d / 8.0 * h * e.dalpha;
    const double lip = 0.5 * (l + r) + 0.5 * d * h * e.alpha + mw;
    w.vel[i] = std::min(e.omega, std::min(interp, lip)) * (1.0 + 1e-15);
  }
}

// The working memory of plan_time_map, kept per thread between calls (fresh pages for its ~95 bytes
// per grid interval cost a good part of a plan's time in page faults, huge_buffer.hpp); released
// after a call that needed more than kKeep bytes of it.
struct Scratch {
  Warp wp;
  warp::Buf<double> c, cap, up, x, xcap, dt;
  warp::Buf<char> vtight, refine, dirty, passed;
  warp::Moved mv;
};
constexpr std::size_t kKeep = std::size_t{16} << 20;

struct ScratchLease {
  Scratch& s;
  std::size_t intervals;
  ~ScratchLease() {
    if (intervals * 100 > kKeep) s = Scratch{};
  }
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

}  // namespace

std::optional<TimeMap> plan_time_map(const Trajectory& g, double w, double a, double max_rate, std::size_t k,
                                     const ExtraLines* extra) {
  const std::size_t m = g.segment_count() * k;
  const ScratchLease lease{scratch(), m};
  Scratch& sc = lease.s;
  Warp& wp = sc.wp;
  wp.k = k;
  wp.segments = g.segment_count();
  wp.d = 1.0 / static_cast<double>(k);
  wp.nd.resize(wp.segments * (k + 1));
  wp.h.resize(wp.segments);
  wp.first.resize(wp.segments);
  wp.count.resize(wp.segments);
  wp.boxes.clear();
  wp.boxes.reserve(wp.segments * kGroups0);
  wp.vel.resize(m);
  for (std::size_t n = 0; n < wp.segments; ++n) {
    wp.h[n] = g.nominal_duration(n);
    const auto at = [&](std::size_t j) { return j == k ? 1.0 : static_cast<double>(j) * wp.d; };
    const auto put = [&](std::size_t j, const State& s) {
      wp.nd[n * (k + 1) + j] = {s.omega.squaredNorm(), s.alpha.dot(s.omega), s.alpha.squaredNorm(), s.omega.norm()};
    };
    std::size_t p = 0;
    for (; p + 1 <= k; p += 2) {  // two grid points at a time
      State s0, s1;
      g.geometry_states(n, at(p), at(p + 1), s0, s1);
      put(p, s0);
      put(p + 1, s1);
    }
    if (p == k) put(k, g.geometry_state(n, 1.0));
    if (!enclose(g, n, std::min(k, kGroups0), wp)) return std::nullopt;
    velocity_bounds(wp, n);
  }
  const warp::Grid grid{wp.nd.data(), wp.h.data(), k, wp.d};
  const double wl = w * kAim;
  warp::Buf<double>&c = sc.c, &cap = sc.cap, &up = sc.up, &x = sc.x;
  c.assign(m, a > 0.0 ? a * kAim * kStart : kInf);
  cap.resize(m + 1);
  up.resize(m + 1);
  x.resize(m + 1);
  warp::Buf<double>& xcap = sc.xcap;  // caps from the certificate (below)
  xcap.assign(m, kInf);
  warp::Buf<double>& dt = sc.dt;  // each interval's duration at its last certificate
  dt.assign(m, -1.0);
  warp::Buf<char>& vtight = sc.vtight;  // intervals capped by W_i
  vtight.assign(m, 0);
  warp::Buf<char>&refine = sc.refine, &dirty = sc.dirty, &passed = sc.passed;
  refine.assign(wp.segments, 0);
  dirty.assign(m, 0);
  passed.assign(m, 0);
  warp::Moved& mv = sc.mv;
  mv.up.assign(m + 1, 1);
  mv.x.assign(m + 1, 1);
  TimeMap map;
  map.per_segment = k;
  map.t.assign(m + 1, 0.0);
  map.rate.assign(m + 1, 0.0);
  for (int round = 0; round < kRounds; ++round) {
    // Point caps: the rate cap, the velocity limit at the grid point (|omega_g| x <= w^2 there), and
    // on intervals whose certificate failed, W_i's (certified) or the certificate's cap; from both
    // intervals at a point, in place (a changed cap makes both intervals dirty for the passes).
    for (std::size_t p = 0; p <= m; ++p) {
      double v = max_rate * max_rate;
      for (std::size_t i = p == 0 ? 0 : p - 1; i <= p && i < m; ++i) {
        if (w > 0.0) {
          // At a grid point where omega_g = 0 (a rest end) the interval's W_i caps x instead (else,
          // without an acceleration limit, nothing would bound x there).
          const double own = wp.nd[wp.node(i) + (i < p ? 1 : 0)].omn;
          const double nn = !vtight[i] && own > 0.0 ? own : wp.vel[i];
          if (nn > 0.0) v = std::min(v, (wl / nn) * (wl / nn));
        }
        v = std::min(v, xcap[i]);
      }
      if (round > 0 && v != cap[p]) {
        if (p > 0) dirty[p - 1] = 1;
        if (p < m) dirty[p] = 1;
      }
      cap[p] = v;
    }
    if (!warp::passes(grid, cap, c, extra, round == 0 ? nullptr : &dirty, up, x, mv)) return std::nullopt;
    std::fill(dirty.begin(), dirty.end(), 0);
    // The map: rates where x moved, times from the first moved point on.
    std::size_t from = m;
    for (std::size_t i = 0; i <= m; ++i) {
      if (!mv.x[i]) continue;
      map.rate[i] = std::sqrt(std::max(0.0, x[i]));
      from = std::min(from, i);
    }
    for (std::size_t i = from == 0 ? 0 : from - 1; i < m; ++i) {
      const double sum = map.rate[i] + map.rate[i + 1];
      if (!(sum > 0.0) || !std::isfinite(sum)) return std::nullopt;
      map.t[i + 1] = map.t[i] + 2.0 * wp.h[i / k] * wp.d / sum;
      if (!std::isfinite(map.t[i + 1])) return std::nullopt;
    }
    // The certificate of every interval (the top), with the rates as warp_at uses them; an interval
    // that passed with the same rates, duration and enclosure passes again (skipped).
    bool ok = true;
    for (std::size_t i = 0; i < m; ++i) {
      const double span = map.t[i + 1] - map.t[i];
      if (passed[i] && !mv.x[i] && !mv.x[i + 1] && span == dt[i]) continue;
      dt[i] = span;
      passed[i] = 1;
      const double rl = map.rate[i], rr = map.rate[i + 1], kk = (rr - rl) / span;
      if (w > 0.0 && !(wp.vel[i] * std::max(rl, rr) <= w * (1.0 + kSlack))) {
        const std::size_t b = wp.node(i), n = i / k;
        const bool loose = wp.vel[i] > 1.02 * std::max(wp.nd[b].omn, wp.nd[b + 1].omn);
        bool holds = false;
        if (loose && wp.count[n] == k) {  // the branch and bound decides (as for alpha below)
          PeakQuery pq;
          pq.limit = w * (1.0 + kSlack);
          pq.max_boxes = 4000;
          holds = warped_interval_peak(g, map, i, Rate::omega, pq).upper <= pq.limit;
        }
        if (!holds) {
          ok = false;
          passed[i] = 0;
          if (vtight[i] && !(loose && wp.count[n] < k)) return std::nullopt;  // W_i's cap failed: rounding
          if (loose && wp.count[n] < k) {
            refine[n] = 1;
          } else {
            vtight[i] = 1;
          }
        }
      }
      if (a <= 0.0) continue;
      const std::size_t b = wp.node(i);
      const GeometryBounds& e = wp.box(i);
      const double xl = rl * rl, xr = rr * rr, xm = std::max(xl, xr), h = wp.h[i / k];
      // |g_e|^2 = |alpha_g|^2 x_e^2 + 2 (alpha_g . omega_g) x_e k + |omega_g|^2 k^2 at both ends; its
      // rounding (the nodes' dot products and these sums, under 20 u (|alpha_g| x_e + |omega_g| |k|)^2)
      // is covered by 1e-14 of the enclosed magnitude squared, the point values by mg.
      const warp::Node &nl = wp.nd[b], &nr = wp.nd[b + 1];
      const double mag = e.alpha * xm + e.omega * std::abs(kk);
      const double mg = kPoint * mag + 1e-300;
      const double ql = (nl.aa * xl) * xl + 2.0 * (nl.ao * xl) * kk + (nl.oo * kk) * kk;
      const double qr = (nr.aa * xr) * xr + 2.0 * (nr.ao * xr) * kk + (nr.oo * kk) * kk;
      const double ends = std::sqrt(std::max({ql, qr, 0.0}) + 1e-14 * mag * mag);
      const double g2 = e.ddalpha * xm + 2.0 * e.dalpha * std::abs(xr - xl) / wp.d + h * e.dalpha * std::abs(kk);
      const double rem = wp.d * wp.d / 8.0 * g2;
      const double bound = (ends + 2.0 * mg + rem) * (1.0 + 1e-14);
      if (bound <= a * (1.0 + kSlack)) continue;
      const std::size_t n = i / k;
      double peak = bound;  // the best upper estimate of the interval's peak
      if (rem > kRefine * a && wp.count[n] == k) {
        // Fully refined and still loose (the enclosures wrap badly on some boxes): the branch and
        // bound of peaks.hpp on this interval through the map decides (rare).
        PeakQuery pq;
        pq.limit = a * (1.0 + kSlack);
        pq.max_boxes = 4000;
        const PeakResult p = warped_interval_peak(g, map, i, Rate::alpha, pq);
        if (p.upper <= pq.limit) continue;
        // Certified beyond (lower > limit): the attained value; else the budget ran out: the bound.
        peak = p.lower > pq.limit ? p.lower : std::min(bound, p.upper);
      }
      ok = false;
      passed[i] = 0;
      if ((rem > kRefine * a || round >= kRounds / 3) && wp.count[n] < k) {
        refine[n] = 1;
      } else {
        const double lower = std::min(c[i], ends) - 1.25 * (peak - a * kAim) - 1e-9 * a;
        dirty[i] = 1;
        if (lower > 0.5 * std::min(c[i], ends)) {
          c[i] = lower;
        } else {
          // The remainder dominates (small end values, large x: a rest end): cap x on the interval.
          c[i] = std::min(c[i], ends);
          xcap[i] = 0.7 * xm;
        }
      }
    }
    if (ok) return map;
    for (std::size_t n = 0; n < wp.segments; ++n) {
      if (!refine[n]) continue;
      refine[n] = 0;
      if (!enclose(g, n, std::min(k, 4 * wp.count[n]), wp)) return std::nullopt;
      velocity_bounds(wp, n);
      std::fill(passed.begin() + static_cast<std::ptrdiff_t>(n * k),
                passed.begin() + static_cast<std::ptrdiff_t>((n + 1) * k), 0);
    }
  }
  return std::nullopt;
}

}  // namespace rotrax
