// Point-to-point slerp timing (plan_p2p.hpp): the least trapezoid per segment, given times
// checked against it, and the segments scaled in time for the mount's joints.
#include "plan_p2p.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "rotrax/math/rotation.hpp"

namespace rotrax {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string prefix(const Waypoint& w) { return w.origin.empty() ? std::string() : w.origin + ": "; }

// Point-to-point slerp (slerp with an acceleration limit): the least rest-to-rest time of an arc
// theta [rad] under w and a, the trapezoid theta/w + w/a, or the triangle 2 sqrt(theta/a) when it
// never reaches w (theta < w^2/a) or there is no velocity limit.
double p2p_time(double theta, const Limits& l) {
  const double w = l.max_angular_velocity, a = l.max_angular_acceleration;
  if (w > 0.0 && theta >= w * w / a) return theta / w + w / a;
  return 2.0 * std::sqrt(theta / a);
}

}  // namespace

// Point-to-point slerp timing: derived durations are the least ones; given ones are kept when the
// arc fits (or stretched to the least under enforce: stretch), else an error naming the segment.
// The peaks are exact (trajectory.hpp): the cruise speed and the acceleration.
// With joint rate limits (derived times, or enforce: stretch), every segment whose certified joint
// ratio s (joint_timing.hpp) exceeds 1 is scaled in time by s: duration h s, acceleration a / s^2.
// That is the same arc at 1/s the speed (omega / s, alpha / s^2), so its joint rates fall by s and
// their accelerations by s^2 (dde is alpha's image plus a quadratic form in the rates): every ratio
// by s, and the certified bound s of the sup makes the new sup at most 1. The angular peaks only fall.
Trajectory plan_p2p(const std::vector<Eigen::Quaterniond>& q, const std::vector<double>* given,
                    const std::vector<Waypoint>& wp, const Limits& l, const std::optional<JointRateLimits>& joints) {
  const std::size_t segments = q.size() - 1;
  // From 0 (the trajectory starts at 0 whatever the first given time): an offset would round the
  // sum again when the trajectory shifts it back, and undo the nudge below.
  std::vector<double> t(q.size(), 0.0), h_of(segments);
  for (std::size_t n = 0; n < segments; ++n) {
    const double theta = angular_distance(q[n], q[n + 1]);
    const double least = p2p_time(theta, l) * (1.0 + 1e-12);
    double h = given ? (*given)[n + 1] - (*given)[n] : least;
    if (given && h < least) {
      if (l.enforce == Limits::Enforce::stretch) {
        h = least;
      } else {
        // The peak this duration needs: the triangle's acceleration 4 theta / h^2 beyond a, or with
        // a the cruise speed beyond w.
        const double a_need = 4.0 * theta / (h * h);
        const double a = l.max_angular_acceleration;
        const std::string what =
            a_need > a ? "point-to-point slerp needs a certified peak angular acceleration " + num(a_need) +
                             " rad/s^2 at t = " + num((*given)[n]) +
                             " s, beyond limits.max_angular_acceleration = " + num(a) + " rad/s^2"
                       : "point-to-point slerp needs a certified peak angular velocity " +
                             num(2.0 * theta / (h + std::sqrt(std::max(0.0, h * h - 4.0 * theta / a)))) +
                             " rad/s at t = " + num((*given)[n] + 0.5 * h) +
                             " s, beyond limits.max_angular_velocity = " + num(l.max_angular_velocity) + " rad/s";
        throw PlanError(prefix(wp[n]) + "segment " + std::to_string(n) + " (waypoints " + std::to_string(n) + " -> " +
                        std::to_string(n + 1) + ", t = " + num((*given)[n]) + " .. " + num((*given)[n + 1]) +
                        " s): " + what + "; give it at least " + num(least) + " s or set limits.enforce: stretch");
      }
    }
    h_of[n] = h;
  }
  // The sum rounds (ulp(t) / h grows along a long plan): nudge up until every segment keeps h.
  const auto times = [&] {
    for (std::size_t n = 0; n < segments; ++n) {
      t[n + 1] = t[n] + h_of[n];
      while (t[n + 1] - t[n] < h_of[n]) t[n + 1] = std::nextafter(t[n + 1], std::numeric_limits<double>::infinity());
    }
    return t;
  };
  std::vector<double> acc(segments, l.max_angular_acceleration);
  Trajectory tr(Method::slerp, q, times(), acc);
  if (!joints || (given && l.enforce != Limits::Enforce::stretch)) return tr;
  bool scaled = false;
  for (std::size_t n = 0; n < segments; ++n) {
    if (const double s = joint_scale(tr, n, *joints); s > 1.0) {
      h_of[n] *= s;
      acc[n] /= s * s;
      scaled = true;
    }
  }
  return scaled ? Trajectory(Method::slerp, q, times(), acc) : tr;
}

}  // namespace rotrax
