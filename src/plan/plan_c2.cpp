// c2 timing under limits (plan_c2.hpp): plan.cpp's stretching rounds for c2, on one c2::Builder.
// Certified by the cheap bounds of c2_bounds.hpp on the segments handed out: a round's estimate
// only decides how far to stretch, never that a plan is within its limits.
#include "plan_c2.hpp"

#include <algorithm>
#include <cmath>

#include "huge_pages.hpp"
#include "rotrax/plan/c2_bounds.hpp"

namespace rotrax {
namespace {

// c2: per-segment stretching rounds before the uniform scaling (stretch()). Measured on the
// 100 000-waypoint bench walk (w = 2, a = 8, rest ends): the worst ratio after 0, 1, 2 rounds is
// 1.369, 1.024, 1.006 with derived times and 12.0, 1.16, 1.003 with given times 0.05 s apart, so
// after 2 rounds the uniform scaling costs under 1 % of duration, and 4 to 7 rounds were needed to
// converge without it.
constexpr int kC2Rounds = 2;
constexpr double kAccept = 1.0 + 1e-9;  // the contract: every limit holds to limit * (1 + 1e-9)

c2::EndRule rule(Ends ends) {
  return ends == Ends::rest ? c2::EndRule::rest : ends == Ends::natural ? c2::EndRule::natural : c2::EndRule::chord;
}

// Trajectory's own preparation of the waypoints: normalized, sign-aligned (on huge pages).
std::vector<Eigen::Quaterniond> aligned(const std::vector<Eigen::Quaterniond>& q) {
  std::vector<Eigen::Quaterniond> a = plan_detail::big_vector<Eigen::Quaterniond>(q.size());
  for (const auto& x : q) a.push_back(x.normalized());
  for (std::size_t i = 1; i < a.size(); ++i) {
    if (a[i - 1].dot(a[i]) < 0.0) a[i].coeffs() = -a[i].coeffs();
  }
  return a;
}

// A copy of q for the trajectory (on huge pages).
std::vector<Eigen::Quaterniond> copy(const std::vector<Eigen::Quaterniond>& q) {
  std::vector<Eigen::Quaterniond> c = plan_detail::big_vector<Eigen::Quaterniond>(q.size());
  c.insert(c.end(), q.begin(), q.end());
  return c;
}

// Trajectory's shift of the times to start at 0.
std::vector<double> from_zero(std::vector<double> t) {
  const double t0 = t.front();
  for (double& x : t) x -= t0;
  return t;
}

// The ratio of a segment's certified bounds to the limits (> 1: too fast; plan.cpp's ratio()).
double ratio(const c2::RateBounds& b, const Limits& l) {
  double r = 0.0;
  if (l.max_angular_velocity > 0.0) r = std::max(r, b.omega / l.max_angular_velocity);
  if (l.max_angular_acceleration > 0.0) r = std::max(r, std::sqrt(b.alpha / l.max_angular_acceleration));
  if (l.max_angular_jerk > 0.0) r = std::max(r, std::cbrt(b.jerk / l.max_angular_jerk));
  return r;
}

}  // namespace

C2Timing::C2Timing(const std::vector<Eigen::Quaterniond>& q, Ends ends)
    : q_(aligned(q)), ends_(ends), builder_(q_, rule(ends)) {}

Trajectory C2Timing::at(const std::vector<double>& t) {
  std::vector<double> times = from_zero(t);
  builder_.solve(times);
  return solved(std::move(times));
}

Trajectory C2Timing::solved(std::vector<double> times) const {
  return Trajectory(copy(q_), std::move(times), ends_, builder_.segments());
}

// Each round: ratios r_n of the segments' bounds; the segments with r_n > 1 stretched by
// r_n * 1.01. The rounds before the last only solve the spline (no segments built: the bounds of
// each segment in its own axes, the same to rounding, decide the stretching); one within the
// limits, and the last, build the segments and certify them, the last followed by the exact
// uniform scaling: c2's bounds are S_k / h^k with S_k independent of h, so scaling every h by k
// divides each segment's ratio by k exactly (Trajectory::scale_times: the same spline in u; 1e-12
// over the worst ratio for the times' rounding). (A looser rate tolerance for the rounds before
// the last saved no iteration: 2 Newton steps and 1 chord step at 1e-7 as at 1e-13, measured on
// the bench walks.)
Trajectory C2Timing::stretch(std::vector<double> t, const Limits& l, const std::optional<JointRateLimits>& joints,
                             std::optional<Trajectory> first) {
  t = from_zero(std::move(t));
  const std::size_t n_seg = q_.size() - 1;
  std::vector<double> h(n_seg), r(n_seg);
  for (std::size_t n = 0; n < n_seg; ++n) h[n] = t[n + 1] - t[n];
  for (int round = 0;; ++round) {
    std::optional<Trajectory> tr;
    if (round == 0 && first) {
      tr = std::move(first);
    } else if (round >= kC2Rounds) {
      tr = at(t);
    } else {
      builder_.solve(t);
    }
    const auto ratios = [&] {
      double worst = 0.0;
      for (std::size_t n = 0; n < n_seg; ++n) {
        r[n] = ratio(c2::rate_bounds(tr ? tr->c2_segment(n) : builder_.local_segment(n)), l);
        worst = std::max(worst, r[n]);
      }
      return worst;
    };
    double worst = ratios();
    if (!tr && worst <= kAccept) {  // within: certify it on the segments handed out
      tr = solved(t);
      worst = ratios();
    }
    if (tr && worst > kAccept && round >= kC2Rounds) {
      tr->scale_times(worst * (1.0 + 1e-12));
      worst = 1.0;
    }
    if (tr && worst <= kAccept) {
      if (!joints) return std::move(*tr);
      double worst_joint = 0.0;
      for (std::size_t n = 0; n < n_seg; ++n) worst_joint = std::max(worst_joint, joint_scale(*tr, n, *joints));
      if (worst_joint > 1.0) tr->scale_times(worst_joint * (1.0 + 1e-12));
      return std::move(*tr);
    }
    for (std::size_t n = 0; n < n_seg; ++n) {
      if (r[n] > 1.0) h[n] *= r[n] * 1.01;
    }
    for (std::size_t n = 0; n < n_seg; ++n) t[n + 1] = t[n] + h[n];
  }
}

}  // namespace rotrax
