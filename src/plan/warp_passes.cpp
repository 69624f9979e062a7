// TOPP-RA's passes of the bezier warp (warp_passes.hpp): the cones' feasible sets in closed form,
// the backward step (tangent, crossing or bisection) and the forward step.
#include "warp_passes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rotrax::warp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The y with A y^2 + 2 B p y + C p^2 <= c^2, intersected into [lo, hi].
void cone_range(double a2, double b, double cc, double p, double c, double& lo, double& hi) noexcept {
  const double bb = b * p, c0 = cc * p * p - c * c;
  if (!(a2 > 1e-300)) {
    if (c0 > 0.0) hi = -1.0;
    return;
  }
  const double disc = bb * bb - a2 * c0;
  if (disc < 0.0) {
    hi = -1.0;
    return;
  }
  const double sq = std::sqrt(disc), qq = bb >= 0.0 ? -(bb + sq) : -(bb - sq);
  double r1 = qq / a2, r2 = qq != 0.0 ? c0 / qq : 0.0;
  if (r1 > r2) std::swap(r1, r2);
  lo = std::max(lo, r1);
  hi = std::min(hi, r2);
}

// The largest p with (C - B^2 / A) p^2 <= c^2 (infinity when unbounded).
double cone_top(double a2, double b, double cc, double c) noexcept {
  const double den = a2 > 1e-300 ? cc - b * b / a2 : cc;
  return den > 0.0 ? c / std::sqrt(den) : kInf;
}

// The feasible x_r for x_l = p on interval i: [lo, hi] (empty when lo > hi).
void y_range(const Cone& q, const Buf<double>& c, const ExtraLines* extra, std::size_t i, double p, double& lo,
             double& hi) noexcept {
  lo = 0.0;
  hi = kInf;
  if (c[i] < kInf) {
    cone_range(q[0], q[1], q[2], p, c[i], lo, hi);
    cone_range(q[3], q[4], q[5], p, c[i], lo, hi);
  }
  if (extra == nullptr || extra->lines.empty()) return;
  for (std::size_t l = extra->first[i]; l < extra->first[i + 1]; ++l) {
    const WarpLine& ln = extra->lines[l];
    const double rest = ln.rhs - ln.cp * p;
    if (ln.cy > 0.0) {
      hi = std::min(hi, rest / ln.cy);
    } else if (ln.cy < 0.0) {
      lo = std::max(lo, rest / ln.cy);
    } else if (rest < 0.0) {
      hi = -1.0;
    }
  }
}

// Both cones' largest x_l over x_r in [0, u] (TOPP-RA's backward step without extra lines), in
// closed form but for the cones' crossing: for a fixed x_r = y each cone's x_l form an interval
// with top P_e(y), concave in y (the top of a convex set); the largest x_l is the maximum of
// min(P_l, P_r) over [0, u]: at a cone's own tangent (P_e's peak) where the other cone is looser,
// else where P_l = P_r (Illinois iteration, Dowell and Jarratt 1971), clamped to [0, u] (a concave
// function's maximum over an interval). false where a cone is degenerate (the caller bisects).
// tops: the cones' own largest x_l, cone_top (c / sqrt(C - B^2 / A), P_e's peak value).
bool backward_max(const Cone& q, double c, double u, const double (&tops)[2], double& out) noexcept {
  const double* e[2] = {&q[0], &q[3]};
  double ys[2];
  for (int k = 0; k < 2; ++k) {
    const double a2 = e[k][0], b = e[k][1], cc = e[k][2];
    if (!(a2 > 1e-300) || !(cc > 1e-300)) return false;
    const double den = cc - b * b / a2;
    if (!(den > 1e-12 * cc)) return false;
    ys[k] = -b * tops[k] / a2;  // the tangent's x_r
  }
  auto top = [&](int k, double y) {
    const double a2 = e[k][0], b = e[k][1], cc = e[k][2];
    const double disc = (b * y) * (b * y) - cc * (a2 * y * y - c * c);
    return disc < 0.0 ? -kInf : (-b * y + std::sqrt(disc)) / cc;
  };
  auto f = [&](double y) { return std::min(top(0, y), top(1, y)); };
  // At a tangent inside [0, u] where the other cone is looser, the answer is that cone's top there
  // (the values just computed, not evaluated again).
  auto tangent = [&](double y, double own, double other) {
    out = y >= 0.0 && y <= u ? std::min(own, other) : f(std::clamp(y, 0.0, u));
    return std::isfinite(out) && out >= 0.0;
  };
  double y;
  const double t00 = top(0, ys[0]), t10 = top(1, ys[0]);
  if (t00 <= t10) return tangent(ys[0], t00, t10);
  const double t11 = top(1, ys[1]), t01 = top(0, ys[1]);
  if (t11 <= t01) return tangent(ys[1], t11, t01);
  {
    // P_l - P_r changes sign between the tangents: the crossing.
    double y0 = ys[0], y1 = ys[1], g0 = t00 - t10, g1 = t01 - t11;
    // A tangent outside the other cone's domain (its top there -infinity; the sign of g still
    // says which cone binds): bisect on the sign until both ends are finite. Where the sign
    // changes at the end of a cone's domain instead of at a crossing, the finite end converges to
    // that end from inside: a candidate (below the bound: the caller accepts it only where it
    // checks, else bisects as for a degenerate cone). NaN: neither cone there.
    for (int it = 0; it < 48 && !(std::isfinite(g0) && std::isfinite(g1)); ++it) {
      const double mid = 0.5 * (y0 + y1), g = top(0, mid) - top(1, mid);
      if (std::isnan(g)) return false;
      if ((g > 0.0) == (g0 > 0.0)) {
        y0 = mid, g0 = g;
      } else {
        y1 = mid, g1 = g;
      }
      if (std::abs(y1 - y0) <= 1e-12 * (std::abs(y0) + std::abs(y1))) break;
    }
    if (!std::isfinite(g0) || !std::isfinite(g1)) {
      if (!std::isfinite(g0) && !std::isfinite(g1)) return false;
      out = f(std::clamp(std::isfinite(g0) ? y0 : y1, 0.0, u));
      return std::isfinite(out) && out >= 0.0;
    }
    int side = 0;
    y = y0;
    for (int it = 0; it < 40 && std::abs(y1 - y0) > 1e-10 * (std::abs(y0) + std::abs(y1)); ++it) {
      y = (y0 * g1 - y1 * g0) / (g1 - g0);
      const double g = top(0, y) - top(1, y);
      if (!std::isfinite(g)) return false;
      if ((g > 0.0) == (g0 > 0.0)) {
        y0 = y, g0 = g;
        if (side == -1) g1 *= 0.5;
        side = -1;
      } else {
        y1 = y, g1 = g;
        if (side == 1) g0 *= 0.5;
        side = 1;
      }
      if (g == 0.0) break;
    }
  }
  out = f(std::clamp(y, 0.0, u));
  return std::isfinite(out) && out >= 0.0;
}

// TOPP-RA's backward step on interval i: the largest x_l <= cap_i with a feasible x_r <= next.
double back_step(const Cone& q, double cap_i, const Buf<double>& c, const ExtraLines* extra, std::size_t i,
                 double next) noexcept {
  double top = cap_i;
  auto feasible = [&](double p) {
    double lo, hi;
    y_range(q, c, extra, i, p, lo, hi);
    return lo <= std::min(hi, next);
  };
  // An upper bound of the largest x_l: each cone's own largest x_l over all x_r (the tangent,
  // (C - B^2/A) x_l^2 <= c^2); a feasible one: the largest x_l with x_r = next (both cones).
  double tops[2] = {kInf, kInf};
  if (c[i] < kInf) {
    tops[0] = cone_top(q[0], q[1], q[2], c[i]);
    tops[1] = cone_top(q[3], q[4], q[5], c[i]);
    top = std::min({top, tops[0], tops[1]});
  }
  if (std::isfinite(top) && feasible(top)) return top;
  double best = 0.0;
  if (c[i] < kInf && (extra == nullptr || extra->first[i] == extra->first[i + 1]) && std::isfinite(next) &&
      backward_max(q, c[i], next, tops, best)) {
    // The closed form is exact up to rounding: accept it (or a hair below) once it checks.
    for (const double shrink : {1.0, 1.0 - 1e-12, 1.0 - 1e-9, 1.0 - 1e-7}) {
      if (best * shrink <= top && feasible(best * shrink)) return best * shrink;
    }
  }
  double lo = 0.0, hi = std::isfinite(top) ? top : 1.0;
  if (c[i] < kInf && std::isfinite(next)) {
    double pl = 0.0, ph = hi;
    cone_range(q[2], q[1], q[0], next, c[i], pl, ph);
    cone_range(q[5], q[4], q[3], next, c[i], pl, ph);
    if (pl <= ph && feasible(ph)) lo = ph;
  }
  while (std::isinf(top) && feasible(hi) && hi < 1e300) hi *= 4.0;
  // The feasible x_l form an interval containing 0 (x = 0 on the interval is feasible): bisection
  // to 1e-6 of the bound (a slower plan by at most that, never an unsafe one: the certificate decides).
  for (int it = 0; it < 60 && hi - lo > 1e-6 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (feasible(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

bool passes(const Grid& grid, const Buf<double>& cap, const Buf<double>& c, const ExtraLines* extra,
            const Buf<char>* dirty, Buf<double>& up, Buf<double>& x, Moved& mv) {
  const std::size_t m = cap.size() - 1;
  const bool all = dirty == nullptr;
  mv.up[m] = all || up[m] != cap[m];
  up[m] = cap[m];
  for (std::size_t i = m; i-- > 0;) {
    if (!all && !mv.up[i + 1] && !(*dirty)[i]) {
      mv.up[i] = 0;
      continue;
    }
    const double v = back_step(grid.cone(i), cap[i], c, extra, i, up[i + 1]);
    mv.up[i] = all || v != up[i];
    up[i] = v;
  }
  mv.x[0] = all || x[0] != up[0];
  x[0] = up[0];
  for (std::size_t i = 0; i < m; ++i) {
    if (!all && !mv.x[i] && !mv.up[i + 1] && !(*dirty)[i]) {
      mv.x[i + 1] = 0;
      continue;
    }
    double lo, hi;
    y_range(grid.cone(i), c, extra, i, x[i], lo, hi);
    const double v = std::max(lo, std::min(up[i + 1], hi));
    if (!std::isfinite(v)) return false;
    mv.x[i + 1] = all || v != x[i + 1];
    x[i + 1] = v;
  }
  return std::isfinite(x[0]);
}

}  // namespace rotrax::warp
