// Certified peaks of the online generator's motion; the derivation is in bound.hpp.
#include "bound.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "profile.hpp"

namespace rotrax::online::detail {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRefine = 1.0 + 1e-10;  // a piece within limit * kRefine is not refined

struct Iv {
  double lo = 0.0, hi = 0.0;
};
inline Iv mul(Iv a, Iv b) noexcept {
  const double p1 = a.lo * b.lo, p2 = a.lo * b.hi, p3 = a.hi * b.lo, p4 = a.hi * b.hi;
  return {std::min(std::min(p1, p2), std::min(p3, p4)), std::max(std::max(p1, p2), std::max(p3, p4))};
}
inline Iv sub(Iv a, Iv b) noexcept { return {a.lo - b.hi, a.hi - b.lo}; }
inline double mag(Iv a) noexcept { return std::max(std::abs(a.lo), std::abs(a.hi)); }
inline double mig(Iv a) noexcept { return a.lo > 0.0 ? a.lo : (a.hi < 0.0 ? -a.hi : 0.0); }
inline void include(Iv& r, double x) noexcept {
  r.lo = std::min(r.lo, x);
  r.hi = std::max(r.hi, x);
}

using Iv3 = std::array<Iv, 3>;
inline double norm_hi(const Iv3& x) noexcept {
  return std::sqrt(mag(x[0]) * mag(x[0]) + mag(x[1]) * mag(x[1]) + mag(x[2]) * mag(x[2]));
}
inline double norm_lo(const Iv3& x) noexcept {
  return std::sqrt(mig(x[0]) * mig(x[0]) + mig(x[1]) * mig(x[1]) + mig(x[2]) * mig(x[2]));
}
inline Iv3 cross(const Iv3& a, const Iv3& b) noexcept {
  return {sub(mul(a[1], b[2]), mul(a[2], b[1])), sub(mul(a[2], b[0]), mul(a[0], b[2])),
          sub(mul(a[0], b[1]), mul(a[1], b[0]))};
}

// Ranges over tau in [0, h] of p + v tau + a tau^2/2 + z tau^3/6 and of its derivatives.
struct Ranges {
  Iv p, v, w, z;
};
Ranges ranges(double p, double v, double a, double z, double h) noexcept {
  const auto pos = [&](double t) { return p + t * (v + t * (0.5 * a + t * z / 6.0)); };
  const auto vel = [&](double t) { return v + t * (a + 0.5 * t * z); };
  Ranges r;
  r.z = {z, z};
  r.w = {std::min(a, a + z * h), std::max(a, a + z * h)};
  r.v = {v, v};
  include(r.v, vel(h));
  r.p = {p, p};
  include(r.p, pos(h));
  if (z != 0.0) {
    const double tc = -a / z;  // extremum of v
    if (tc > 0.0 && tc < h) include(r.v, vel(tc));
    // roots of v(t) = z t^2/2 + a t + v: extrema of p
    const double disc = a * a - 2.0 * z * v;
    if (disc >= 0.0) {
      const double sq = std::sqrt(disc);
      const double q = -(a + std::copysign(sq, a));
      const double t1 = q != 0.0 ? 2.0 * v / q : 0.0;  // = q / (z/2) / ... (stable pair)
      const double t2 = q / z;
      for (double t : {t1, t2}) {
        if (t > 0.0 && t < h) include(r.p, pos(t));
      }
    }
  } else if (a != 0.0) {
    const double tc = -v / a;
    if (tc > 0.0 && tc < h) include(r.p, pos(tc));
  }
  return r;
}

// Bounds of a, b, |A1|, |B1|, |A2|, |B2| for theta in [lo, hi] (bound.hpp): the first series terms on
// [0, pi], the closed forms with |sin|, |cos| <= 1 (decreasing in theta) on [pi, inf).
struct Coefficients {
  double a, b, A1, B1, A2, B2;
};
Coefficients coefficient_bounds(double lo, double hi) noexcept {
  const auto closed = [](double t) {
    const double t2 = t * t, t4 = t2 * t2;
    return Coefficients{2.0 / t2,
                        (t + 1.0) / (t2 * t),
                        (t + 4.0) / t4,
                        (3.0 + 3.0 * t) / (t4 * t),
                        (t2 + 5.0 * t + 16.0) / (t4 * t2),
                        (t2 + 15.0 * t + 15.0) / (t4 * t2 * t)};
  };
  constexpr Coefficients series{0.5, 1.0 / 6.0, 1.0 / 12.0, 1.0 / 60.0, 1.0 / 90.0, 1.0 / 630.0};
  if (hi <= kPi) return series;
  const Coefficients c = closed(std::max(lo, kPi));
  if (lo >= kPi) {
    return {std::min(c.a, series.a), std::min(c.b, series.b), c.A1, c.B1, c.A2, c.B2};
  }
  return {series.a,
          series.b,
          std::max(c.A1, series.A1),
          std::max(c.B1, series.B1),
          std::max(c.A2, series.A2),
          std::max(c.B2, series.B2)};
}

Peaks bound_of(const Iv3& r, const Iv3& v, const Iv3& w, const Iv3& z) noexcept {
  const double theta = norm_hi(r);
  if (!std::isfinite(theta)) return {INFINITY, INFINITY, INFINITY};
  const double theta_lo = norm_lo(r);
  const Coefficients k = coefficient_bounds(theta_lo, theta);
  const double V = norm_hi(v), W = norm_hi(w), Z = norm_hi(z);
  const Iv3 rv = cross(r, v);
  const double rho = norm_hi(rv), rho_lo = norm_lo(rv), rho_w = norm_hi(cross(r, w)), mu = norm_hi(cross(v, w));
  const double k1 = k.A1 * theta + k.B1 * theta * theta + k.b;
  const double eps = k.a + k.b * theta;
  Peaks b;
  // |omega|: sigma_max >= sigma over the piece.
  double omega2 = V * V;
  if (rho_lo > 0.0 && theta > 0.0) {
    const double sigma = theta_lo <= kPi ? (theta_lo > 1e-4 ? 2.0 * std::sin(0.5 * theta_lo) / theta_lo : 1.0)
                                         : std::min(1.0, 2.0 / theta_lo);
    const double perp = rho_lo / theta;
    omega2 = std::max(0.0, V * V - (1.0 - sigma * sigma) * perp * perp);
  }
  b.omega = std::sqrt(omega2);
  b.alpha = W + rho * V * k1;
  const double bd = k.B1 * theta * V;  // |b'|
  const double app = k.A2 * theta * theta * V * V + k.A1 * (V * V + theta * W);
  const double bpp = k.B2 * theta * theta * V * V + k.B1 * (V * V + theta * W);
  // The world-frame jerk J_l z + 2 J_l' w + J_l'' v, its v x w terms collected (bound.hpp).
  b.jerk = Z + eps * mu + 2.0 * rho_w * V * k1 + (app + bpp * theta + 2.0 * bd * V + k.b * W) * rho;
  return b;
}

Peaks piece(const std::array<Profile, 3>& axes, double t0, double t1) noexcept {
  const double h = t1 - t0, mid = 0.5 * (t0 + t1);
  Iv3 r, v, w, z;
  for (int i = 0; i < 3; ++i) {
    const Sample s0 = sample(axes[i], t0);
    const double jerk = sample(axes[i], mid).j;
    const Ranges g = ranges(s0.p, s0.v, s0.a, jerk, h);
    r[i] = g.p;
    v[i] = g.v;
    w[i] = g.w;
    z[i] = g.z;
  }
  return bound_of(r, v, w, z);
}

// False when a piece at the full depth is over the limit (then `out` holds that piece's bound):
// the certificate has failed and the rest is not looked at.
bool refine(const std::array<Profile, 3>& axes, double t0, double t1, const Peaks& limit, int depth,
            Peaks& out) noexcept {
  const Peaks b = piece(axes, t0, t1);
  const bool over = b.omega > limit.omega * kRefine || b.alpha > limit.alpha * kRefine || b.jerk > limit.jerk * kRefine;
  if (over && depth < 2 && std::isfinite(b.jerk) && t1 - t0 > 1e-12) {
    const double m = 0.5 * (t0 + t1);
    return refine(axes, t0, m, limit, depth + 1, out) && refine(axes, m, t1, limit, depth + 1, out);
  }
  out.omega = std::max(out.omega, b.omega);
  out.alpha = std::max(out.alpha, b.alpha);
  out.jerk = std::max(out.jerk, b.jerk);
  return !over;
}

}  // namespace

// v is monotone within a phase or has its extremum where a = 0; a is piecewise linear, j piecewise
// constant: the phase ends within the window, the window's ends and those extrema decide.
Peaks profile_peaks(const Profile& p, double t0, double t1) noexcept {
  const Sample s0 = sample(p, t0);
  Peaks out{std::abs(s0.v), std::abs(s0.a), std::abs(s0.j)};
  double a = t0;
  for (int k = 0; k <= p.n && a <= t1; ++k) {
    if (k < p.n && !(p.t[k + 1] > t0)) continue;
    const double b = k < p.n ? std::min(p.t[k + 1], t1) : t1;  // k == n: the motion at v[n] after the end
    const Sample sb = sample(p, b);
    out.omega = std::max(out.omega, std::abs(sb.v));
    if (k < p.n) {
      out.alpha = std::max(out.alpha, std::abs(sb.a));
      if (b > a) out.jerk = std::max(out.jerk, std::abs(p.j[k]));
      if (p.j[k] != 0.0) {
        const double tc = p.t[k] - p.a[k] / p.j[k];  // a = 0 there: the extremum of v
        if (tc > a && tc < b) out.omega = std::max(out.omega, std::abs(sample(p, tc).v));
      }
    }
    a = b;
    if (a >= t1) break;
  }
  return out;
}

Peaks certify(const std::array<Profile, 3>& axes, double T, const Peaks& limit) noexcept {
  return certify_window(axes, 0.0, T, limit, true);
}

Peaks certify_window(const std::array<Profile, 3>& axes, double t0, double t1, const Peaks& limit,
                     bool stop_at_failure) noexcept {
  // A line through the target (axes 1 and 2 at rest at 0) is a rotation about the fixed axis of
  // axis 0: |omega|, |alpha|, |jerk| are |x0'|, |x0''|, |x0'''| exactly (bound.hpp).
  const auto still = [](const Profile& p) { return p.n == 0 && p.p[0] == 0.0 && p.v[0] == 0.0 && p.drift == 0.0; };
  if (still(axes[1]) && still(axes[2])) return profile_peaks(axes[0], t0, t1);
  // Merged phase switches of the three axes within (t0, t1) (at most 3 * 8 + 1 points).
  std::array<double, 3 * (Profile::kMaxPhases + 1) + 1> knots{};
  int n = 0;
  knots[n++] = t1;
  for (const Profile& pr : axes) {
    for (int k = 0; k <= pr.n; ++k) {
      if (pr.t[k] > t0 && pr.t[k] < t1) knots[n++] = pr.t[k];
    }
  }
  std::sort(knots.begin(), knots.begin() + n);
  Peaks out;
  double a = t0;
  for (int k = 0; k < n; ++k) {
    const double b = knots[k];
    if (b > a && !refine(axes, a, b, limit, 0, out) && stop_at_failure) return out;
    a = std::max(a, b);
  }
  if (t1 <= t0) out = piece(axes, t0, t0);
  return out;
}

Peaks curvature_at(const Eigen::Vector3d& x, const Eigen::Vector3d& v, const Eigen::Vector3d& a) noexcept {
  Iv3 r, dv, w, z;
  for (int i = 0; i < 3; ++i) {
    r[i] = {x(i), x(i)};
    dv[i] = {v(i), v(i)};
    w[i] = {a(i), a(i)};
    z[i] = {0.0, 0.0};
  }
  return bound_of(r, dv, w, z);
}

}  // namespace rotrax::online::detail
