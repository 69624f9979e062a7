// Certified peaks of the generator's planned motion over a window of its time (Generator::bounds;
// the proofs are those of the certificate: bound.hpp for the chart plan, stop.hpp for the settle
// and the brake, profile.hpp for the spin-up).
#include <algorithm>
#include <cmath>

#include "bound.hpp"
#include "rotrax/online/generator.hpp"
#include "rotrax/plan/c2_jerk_enclosure.hpp"

namespace rotrax::online {
namespace {

void add(detail::Peaks& to, const detail::Peaks& p) noexcept {
  to.omega = std::max(to.omega, p.omega);
  to.alpha = std::max(to.alpha, p.alpha);
  to.jerk = std::max(to.jerk, p.jerk);
}

// The settle over [t0, t1] within [0, tau] (stop.hpp): alpha = (a - J t) u decreases in norm,
// |jerk| = J, and omega moves monotonically along one segment, so its norm (convex) peaks at an end.
detail::Peaks settle_peaks(const detail::Stop& s, double t0, double t1) noexcept {
  const auto omega = [&](double t) { return (s.w0 + (s.a * t - 0.5 * s.j * t * t) * s.u).norm(); };
  return {std::max(omega(t0), omega(t1)), std::max(s.a - s.j * t0, 0.0), s.j};
}

// The phase holding t of a profile (n past its end, where a = j = 0).
int phase_at(const detail::Profile& p, double t) noexcept {
  int i = 0;
  while (i < p.n && t >= p.t[i + 1]) ++i;
  return i;
}

// A profile's switches (its phase starts after the first, and its end) offset by `at`, inside
// (t0, t1), appended to out (false: more than max).
bool add_switches(const detail::Profile& p, double at, double t0, double t1, double* out, int& n, int max) noexcept {
  for (int k = 1; k <= p.n; ++k) {
    const double x = at + p.t[static_cast<std::size_t>(k)];
    if (!(x > t0 && x < t1)) continue;
    if (n == max) return false;
    out[n++] = x;
  }
  return true;
}

// |j| of a profile's phase at t (0 past its end).
double jerk_of(const detail::Profile& p, double t) noexcept {
  const int k = phase_at(p, t);
  return k < p.n ? std::abs(p.j[static_cast<std::size_t>(k)]) : 0.0;
}

}  // namespace

int Generator::switches(double t0, double t1, double* out, int max) const noexcept {
  max = std::min(max, kMaxSwitches);
  int n = 0;
  const auto add = [&](double x) {
    if (!(x > t0 && x < t1)) return true;
    if (n == max) return false;
    out[n++] = x;
    return true;
  };
  const detail::Stop& stop = stops_[stop_index_];
  const double chart_start = stop.duration, chart_end = chart_start + chart_duration_;
  bool ok = true;
  if (stop.duration > 0.0) {
    ok = ok && add(stop.tau) && add_switches(stop.brake, stop.tau, t0, t1, out, n, max) && add(chart_start);
  }
  for (const detail::Profile& p : axis_) ok = ok && add_switches(p, chart_start, t0, t1, out, n, max);
  if (stop.spin.n > 0) ok = ok && add(chart_end) && add_switches(stop.spin, chart_end, t0, t1, out, n, max);
  ok = ok && add(duration_);
  if (!ok) return -1;
  std::sort(out, out + n);
  return static_cast<int>(std::unique(out, out + n) - out);
}

bool Generator::jerk_box(double t0, double t1, double& jerk, double& snap) const noexcept {
  jerk = 0.0;
  snap = 0.0;
  if (!(t1 >= t0) || !std::isfinite(t0) || !std::isfinite(t1)) return false;
  const double t = 0.5 * (t0 + t1);  // the part holding the stretch (no switch inside it)
  if (t >= duration_) return true;   // the target's own motion: constant world omega
  const detail::Stop& stop = stops_[stop_index_];
  if (t < stop.duration) {  // the settle (world jerk -J u) or the brake (phi''' n, n fixed)
    jerk = t < stop.tau ? stop.j : jerk_of(stop.brake, t - stop.tau);
    return true;
  }
  const double tc = t - stop.duration;
  if (stop.spin.n > 0 && tc >= chart_duration_) {  // the spin-up about a fixed axis
    jerk = jerk_of(stop.spin, tc - chart_duration_);
    return true;
  }
  // The chart plan: each axis's phase holding the stretch (past its end: moving at its last rate).
  std::array<CubicAxis, 3> x{};
  for (std::size_t i = 0; i < 3; ++i) {
    const detail::Profile& p = axis_[i];
    const auto k = static_cast<std::size_t>(phase_at(p, tc));
    const bool inside = static_cast<int>(k) < p.n;
    x[i] = CubicAxis{p.t[k], p.p[k], p.v[k], inside ? p.a[k] : 0.0, inside ? p.j[k] : 0.0, p.drift};
  }
  const NormEnclosure e = enclose_chart_jerk(chart_q_, frame_, x, t0 - stop.duration, t1 - stop.duration);
  if (!e.ok) return false;
  jerk = interval_detail::norm_upper(e.v);
  snap = interval_detail::norm_upper(e.dv);
  return std::isfinite(jerk) && std::isfinite(snap);
}
Generator::Certificate Generator::bounds(double t0, double t1) const noexcept {
  if (!(t0 >= 0.0)) t0 = 0.0;
  if (!(t1 >= t0)) t1 = t0;
  const Certificate& c = certificate_;
  detail::Peaks in{};  // over the window within [0, duration()]
  const detail::Stop& stop = stops_[stop_index_];
  const double chart_start = stop.duration, chart_end = chart_start + chart_duration_;
  // The stop buffer's fields other than duration and spin are stale when no stop was planned.
  if (stop.duration > 0.0 && t0 < stop.tau) add(in, settle_peaks(stop, t0, std::min(t1, stop.tau)));
  // (t1 >= tau: an instant window at tau, or at 0 without a settle, is the brake's start.)
  if (stop.duration > 0.0 && t0 < stop.duration && t1 >= stop.tau) {
    add(in, detail::profile_peaks(stop.brake, std::max(t0 - stop.tau, 0.0), std::min(t1, stop.duration) - stop.tau));
  }
  if (t1 >= chart_start && t0 <= std::min(chart_end, duration_)) {
    const double a = std::max(t0 - chart_start, 0.0), b = std::min(t1, duration_) - chart_start;
    const detail::Peaks limit{c.omega, c.alpha, c.jerk};
    add(in, detail::certify_window(axis_, std::min(a, b), b, limit, false));
  }
  if (stop.spin.n > 0 && t1 >= chart_end && t0 <= duration_) {
    const double a = std::max(t0 - chart_end, 0.0), b = std::min(t1, duration_) - chart_end;
    add(in, detail::profile_peaks(stop.spin, std::min(a, b), b));
  }
  // The certificate bounds all of [0, duration()]: the least of the two is a bound too.
  Certificate out{std::min(in.omega, c.omega), std::min(in.alpha, c.alpha), std::min(in.jerk, c.jerk), c.attempts,
                  c.stopped};
  // After duration(): the target moving at its constant omega (no alpha, no jerk).
  if (t1 >= duration_) out.omega = std::max(out.omega, target_rate_.norm());
  return out;
}

}  // namespace rotrax::online
