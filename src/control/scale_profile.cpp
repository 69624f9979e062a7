// ScaleProfile (rotrax/control/time_scale.hpp): the profile of the rate s of plan time in closed
// form, from its pieces of constant s'' (a time-optimal change, a braking in phases, or given
// pieces), evaluated at any time with the plan time it covers.
#include <algorithm>
#include <cmath>

#include "rotrax/control/time_scale.hpp"

namespace rotrax {

ScaleProfile::ScaleProfile(double s0, double ds0, double s1, double d_max, double j_max) noexcept : s1_(s1) {
  if (!(std::isfinite(s0) && std::isfinite(ds0) && std::isfinite(s1) && std::isfinite(d_max) && d_max > 0.0 &&
        std::isfinite(j_max) && j_max > 0.0)) {
    s1_ = std::isfinite(s1) ? s1 : (std::isfinite(s0) ? s0 : 0.0);
    phase_[0] = phase_[1] = phase_[2] = phase_[3] = {s1_, 0.0, 0.0};
    return;
  }
  const double jm = j_max;
  const double delta = s1 - s0;
  // Mirror so that the target lies at or beyond where braking at once would come to rest.
  const double braking = ds0 * std::abs(ds0) / (2.0 * jm);
  const double sg = delta - braking >= 0.0 ? 1.0 : -1.0;
  const double dist = sg * delta;  // >= the mirrored braking distance
  const double v0 = sg * ds0;
  double v = d_max;
  if (v0 <= d_max) {
    const double cruise = dist - (d_max * d_max - v0 * v0) / (2.0 * jm) - d_max * d_max / (2.0 * jm);
    if (cruise < 0.0) v = std::sqrt(std::max(0.0, (2.0 * jm * dist + v0 * v0) / 2.0));
  }
  const double t1 = std::abs(v - v0) / jm;
  const double d1 = 0.5 * (v0 + v) * t1;
  const double d3 = v * v / (2.0 * jm);
  const double tc = v > 0.0 ? std::max(0.0, dist - d1 - d3) / v : 0.0;
  const double t3 = v / jm;
  dds_[0] = sg * (v >= v0 ? jm : -jm);
  dds_[1] = 0.0;
  dds_[2] = -sg * jm;
  const double h[3] = {t1, tc, t3};
  phase_[0] = {s0, ds0, 0.0};
  double t = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Start& p = phase_[i];
    const double a = dds_[i];
    const double hi = h[i];
    phase_[i + 1] = {p.s + p.ds * hi + 0.5 * a * hi * hi, p.ds + a * hi,
                     p.integral + p.s * hi + 0.5 * p.ds * hi * hi + a * hi * hi * hi / 6.0};
    t += hi;
    end_[i] = t;
  }
}

ScaleProfile::ScaleProfile(const BrakeSchedule& brake) noexcept : s1_(0.0) {
  const int n = brake.phases;
  bool ok =
      n >= 1 && n <= BrakeSchedule::kMaxPhases && std::isfinite(brake.s[0]) && brake.s[0] > 0.0 && brake.s[n] == 0.0;
  for (int i = 0; ok && i < n; ++i) {
    ok = std::isfinite(brake.rate[i]) && brake.rate[i] > 0.0 && brake.s[i + 1] <= brake.s[i] && brake.s[i + 1] >= 0.0;
  }
  if (!ok) {
    for (Start& p : phase_) p = {0.0, 0.0, 0.0};
    return;
  }
  count_ = n;
  double t = 0.0, integral = 0.0;
  for (int i = 0; i < n; ++i) {
    const double s0 = brake.s[i], b = brake.rate[i], h = (s0 - brake.s[i + 1]) / b;
    phase_[i] = {s0, -b, integral};
    dds_[i] = 0.0;
    integral += s0 * h - 0.5 * b * h * h;
    t += h;
    end_[i] = t;
  }
  phase_[n] = {0.0, 0.0, integral};
}

ScaleProfile::ScaleProfile(double s0, double ds0, const ProfilePieces& pieces, double s1) noexcept : s1_(s1) {
  const int n = pieces.count;
  bool ok = n >= 1 && n <= kMaxPieces && std::isfinite(s0) && std::isfinite(ds0) && std::isfinite(s1);
  for (int i = 0; ok && i < n; ++i) {
    ok = std::isfinite(pieces.dds[i]) && std::isfinite(pieces.duration[i]) && pieces.duration[i] >= 0.0;
  }
  if (!ok) {
    s1_ = std::isfinite(s1) ? s1 : 0.0;
    for (Start& p : phase_) p = {s1_, 0.0, 0.0};
    return;
  }
  count_ = n;
  phase_[0] = {s0, ds0, 0.0};
  double t = 0.0;
  for (int i = 0; i < n; ++i) {
    const Start& p = phase_[i];
    const double a = pieces.dds[i], h = pieces.duration[i];
    dds_[i] = a;
    phase_[i + 1] = {p.s + p.ds * h + 0.5 * a * h * h, p.ds + a * h,
                     p.integral + p.s * h + 0.5 * p.ds * h * h + a * h * h * h / 6.0};
    t += h;
    end_[i] = t;
  }
}

ScaleProfile::Point ScaleProfile::at(double t) const noexcept {
  if (!(t > 0.0)) return {phase_[0].s, phase_[0].ds, dds_[0], 0.0};
  const double end = end_[count_ - 1];
  if (t >= end) return {s1_, 0.0, 0.0, phase_[count_].integral + s1_ * (t - end)};
  int i = 0;
  while (i < count_ - 1 && t >= end_[i]) ++i;
  const double h = t - (i == 0 ? 0.0 : end_[i - 1]);
  const Start& p = phase_[i];
  const double a = dds_[i];
  return {p.s + p.ds * h + 0.5 * a * h * h, p.ds + a * h, a,
          p.integral + p.s * h + 0.5 * p.ds * h * h + a * h * h * h / 6.0};
}

// The smallest (sign -1) or largest (+1) s of the profile: s is quadratic in each phase, so its
// extremes lie at the phase ends or where s' = p.ds + a h is zero inside a phase.
double ScaleProfile::extreme(double sign) const noexcept {
  double e = std::max(sign * phase_[0].s, sign * phase_[count_].s);
  for (int i = 0; i < count_; ++i) {
    const Start& p = phase_[i];
    e = std::max(e, sign * phase_[i + 1].s);
    const double a = dds_[i];
    const double len = end_[i] - (i == 0 ? 0.0 : end_[i - 1]);
    if (a != 0.0) {
      const double h = -p.ds / a;
      if (h > 0.0 && h < len) e = std::max(e, sign * (p.s + p.ds * h + 0.5 * a * h * h));
    }
  }
  return sign * e;
}

}  // namespace rotrax
