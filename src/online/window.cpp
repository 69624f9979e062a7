// Certified peaks of the generator's planned motion over a window of its time (Generator::bounds;
// the proofs are those of the certificate: bound.hpp for the chart plan, stop.hpp for the settle
// and the brake, profile.hpp for the spin-up).
#include <algorithm>
#include <cmath>

#include "bound.hpp"
#include "rotrax/online/generator.hpp"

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

}  // namespace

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
