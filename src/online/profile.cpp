// 1-D jerk-limited profiles; the derivation is in profile.hpp, the code follows it.
#include "profile.hpp"

#include <algorithm>
#include <cmath>

namespace rotrax::online::detail {
namespace {

struct Phase {
  double t = 0.0, j = 0.0;
};

// Up to three phases from (v0, a0) to (v1, 0).
struct Change {
  std::array<Phase, 3> ph{};
};

Change velocity_change(double v0, double a0, double v1, double A, double J) noexcept {
  const double v_stop = v0 + a0 * std::abs(a0) / (2.0 * J);
  const double s = v1 >= v_stop ? 1.0 : -1.0;
  const double w0 = s * v0, b0 = s * a0, w1 = s * v1;
  double ap = std::sqrt(std::max(0.0, J * (w1 - w0) + 0.5 * b0 * b0));
  double hold = 0.0;
  if (ap > A) {
    ap = A;
    const double dv1 = ap >= b0 ? (ap * ap - b0 * b0) / (2.0 * J) : (b0 * b0 - ap * ap) / (2.0 * J);
    hold = std::max(0.0, (w1 - w0 - dv1 - A * A / (2.0 * J)) / A);
  }
  Change c;
  c.ph[0] = {std::abs(ap - b0) / J, s * (ap >= b0 ? J : -J)};
  c.ph[1] = {hold, 0.0};
  c.ph[2] = {ap / J, -s * J};
  return c;
}

struct Candidate {
  Change first, second;
  double distance = 0.0, time = 0.0;
};

Candidate evaluate(const Request& r, double vc) noexcept {
  Candidate c;
  c.first = velocity_change(r.v0, r.a0, vc, r.A, r.J);
  c.second = velocity_change(vc, 0.0, r.vT, r.A, r.J);
  Kinematics k{0.0, r.v0, r.a0};
  for (const Phase& ph : c.first.ph) {
    k = advance(k, ph.j, ph.t);
    c.time += ph.t;
  }
  k.a = 0.0;  // exactly 0 at vc by construction
  for (const Phase& ph : c.second.ph) {
    k = advance(k, ph.j, ph.t);
    c.time += ph.t;
  }
  c.distance = k.p;
  return c;
}

void build(const Request& r, const Candidate& c, double vc, double cruise, Profile& out) noexcept {
  std::array<Phase, 7> ph{c.first.ph[0],  c.first.ph[1],  c.first.ph[2], Phase{cruise, 0.0},
                          c.second.ph[0], c.second.ph[1], c.second.ph[2]};
  const double drift = out.drift;
  out = Profile{};
  out.drift = drift;
  Kinematics k{r.p0, r.v0, r.a0};
  double t = 0.0;
  int n = 0;
  for (int i = 0; i < 7; ++i) {
    if (!(ph[i].t > 0.0)) continue;
    out.t[n] = t;
    out.p[n] = k.p;
    out.v[n] = k.v;
    out.a[n] = k.a;
    out.j[n] = ph[i].j;
    k = advance(k, ph[i].j, ph[i].t);
    if (i == 2) {
      k.a = 0.0;  // the end of the first change: a = 0, v = vc (removes rounding drift)
      k.v = vc;
    }
    t += ph[i].t;
    ++n;
  }
  out.n = n;
  out.t[n] = t;
  out.p[n] = k.p;
  out.v[n] = r.vT;  // the end state is the target's rate and a = 0 by construction
  out.a[n] = 0.0;
}

}  // namespace

bool plan_profile(const Request& r, Profile& out) noexcept {
  const double dist = r.pT - r.p0;
  const auto f = [&](double vc) { return evaluate(r, vc).distance - dist; };
  const double f_hi = f(r.vhi);
  if (f_hi <= 0.0) {
    build(r, evaluate(r, r.vhi), r.vhi, -f_hi / r.vhi, out);
  } else if (const double f_lo = f(r.vlo); f_lo >= 0.0) {
    build(r, evaluate(r, r.vlo), r.vlo, -f_lo / r.vlo, out);
  } else if (r.v0 == 0.0 && r.a0 == 0.0 && r.vT == 0.0) {
    // Rest to rest without a cruise: the peak velocity of the double S in closed form (profile.hpp).
    const double d = std::abs(dist);
    const double vp = d >= 2.0 * r.A * r.A * r.A / (r.J * r.J)
                          ? 0.5 * r.A * (std::sqrt(r.A * r.A / (r.J * r.J) + 4.0 * d / r.A) - r.A / r.J)
                          : std::cbrt(0.25 * d * d * r.J);
    const double vc = std::clamp(std::copysign(vp, dist), r.vlo, r.vhi);
    build(r, evaluate(r, vc), vc, 0.0, out);
  } else {
    // Grid: the ends, the kinks and their thirds, 0 and uniform points (12 in all), sorted.
    const double v_stop = r.v0 + r.a0 * std::abs(r.a0) / (2.0 * r.J);
    constexpr int kGrid = 12;
    std::array<double, kGrid> g{r.vlo, r.vhi, v_stop, r.vT, v_stop / 3.0, r.vT / 3.0, 0.0};
    for (int i = 7; i < kGrid; ++i) g[i] = r.vlo + (r.vhi - r.vlo) * (i - 6) / 6.0;
    for (double& x : g) x = std::clamp(x, r.vlo, r.vhi);
    std::sort(g.begin(), g.end());
    std::array<double, kGrid> fg{};
    for (int i = 0; i < kGrid; ++i) fg[i] = i == 0 ? f_lo : (i == kGrid - 1 ? f_hi : f(g[i]));
    double best_time = INFINITY, best_vc = 0.0;
    // A root to 1e-14 of the distances is enough (the generator checks the end to 1e-12 of them).
    const double ftol = 1e-14 * (1.0 + std::abs(r.p0) + std::abs(r.pT));
    for (int i = 0; i + 1 < kGrid; ++i) {
      double x0 = g[i], x1 = g[i + 1], f0 = fg[i], f1 = fg[i + 1];
      if (f0 == 0.0) {
        x1 = x0;
        f1 = f0;
      } else if (!(f0 < 0.0 && f1 >= 0.0) && !(f0 > 0.0 && f1 <= 0.0)) {
        continue;
      }
      // Illinois (modified regula falsi) with a bisection whenever two steps did not halve the
      // bracket; at most 100 steps, until the bracket is a few ulp wide.
      int side = 0;
      double width = std::abs(x1 - x0);
      for (int it = 0; it < 100 && std::abs(f1) > ftol && std::abs(f0) > ftol; ++it) {
        const double lo = std::min(x0, x1), hi = std::max(x0, x1);
        if (hi - lo <= 4e-16 * std::max(std::abs(lo), std::abs(hi))) break;
        double x = (x0 * f1 - x1 * f0) / (f1 - f0);
        const bool bisect = it % 2 == 1 && std::abs(x1 - x0) > 0.5 * width;
        if (it % 2 == 1) width = std::abs(x1 - x0);
        if (bisect || !(x > lo && x < hi)) x = 0.5 * (lo + hi);
        const double fx = f(x);
        if (fx == 0.0) {
          x1 = x;
          f1 = 0.0;
          break;
        }
        if ((fx < 0.0) == (f1 < 0.0)) {
          x1 = x;
          f1 = fx;
          if (side == -1) f0 *= 0.5;
          side = -1;
        } else {
          x0 = x;
          f0 = fx;
          if (side == 1) f1 *= 0.5;
          side = 1;
        }
      }
      const double root = std::abs(f1) <= std::abs(f0) ? x1 : x0;
      const double time = evaluate(r, root).time;
      if (time < best_time) {
        best_time = time;
        best_vc = root;
      }
    }
    build(r, evaluate(r, best_vc), best_vc, 0.0, out);
  }
  return std::isfinite(out.t[out.n]) && std::isfinite(out.p[out.n]);
}

bool plan_cruise_profile(const Request& r, double vc, Profile& out) noexcept {
  const Candidate c = evaluate(r, vc);
  const double cruise = (r.pT - r.p0 - c.distance) / vc;
  if (!(cruise >= 0.0) || !std::isfinite(cruise)) return false;
  build(r, c, vc, cruise, out);
  return std::isfinite(out.t[out.n]) && std::isfinite(out.p[out.n]);
}

double rest_to_rest_time(double d, double V, double A, double J) noexcept {
  // Acceleration to vp and back to rest takes T_a(vp) = vp / A + A / J (vp >= A^2 / J) or
  // 2 sqrt(vp / J), over vp T_a(vp); the cruise at V covers the rest (profile.hpp).
  const auto accel = [&](double vp) { return vp >= A * A / J ? vp / A + A / J : 2.0 * std::sqrt(vp / J); };
  if (d <= 0.0) return 0.0;
  if (d >= V * accel(V)) return d / V + accel(V);
  const double vp = d >= 2.0 * A * A * A / (J * J) ? 0.5 * A * (std::sqrt(A * A / (J * J) + 4.0 * d / A) - A / J)
                                                   : std::cbrt(0.25 * d * d * J);
  return 2.0 * accel(vp);
}

void plan_velocity_change(double v0, double a0, double v1, double A, double J, Profile& out) noexcept {
  const Change c = velocity_change(v0, a0, v1, A, J);
  out = Profile{};
  Kinematics k{0.0, v0, a0};
  double t = 0.0;
  int n = 0;
  for (const Phase& ph : c.ph) {
    if (!(ph.t > 0.0)) continue;
    out.t[n] = t;
    out.p[n] = k.p;
    out.v[n] = k.v;
    out.a[n] = k.a;
    out.j[n] = ph.j;
    k = advance(k, ph.j, ph.t);
    t += ph.t;
    ++n;
  }
  out.n = n;
  out.t[n] = t;
  out.p[n] = k.p;
  out.v[n] = v1;  // a = 0 at v1 by construction (removes rounding drift)
  out.a[n] = 0.0;
}

Sample sample(const Profile& pr, double t) noexcept {
  int i = 0;
  while (i < pr.n && t >= pr.t[i + 1]) ++i;
  if (i >= pr.n) {
    const double dt = t - pr.t[pr.n];
    return {pr.p[pr.n] + pr.v[pr.n] * dt + pr.drift * t, pr.v[pr.n] + pr.drift, 0.0, 0.0};
  }
  const Kinematics k = advance({pr.p[i], pr.v[i], pr.a[i]}, pr.j[i], t - pr.t[i]);
  return {k.p + pr.drift * t, k.v + pr.drift, k.a, pr.j[i]};
}

}  // namespace rotrax::online::detail
