// Shared by the control tests of speed changes and stops: random planned paths, and a dense
// sampling of a stop's commanded motion.
#pragma once

#include <algorithm>
#include <cmath>

#include "../math/test_support.hpp"
#include "rotrax/control/time_scale.hpp"
#include "rotrax/plan/plan.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax::test {

// A random plan: 2 to 12 waypoints, given times (or derived under random limits), any method.
inline Trajectory random_plan(Random& rng, int i) {
  PlanRequest r;
  const int kinds = 3;
  r.method = i % kinds == 0 ? Method::bezier : (i % kinds == 1 ? Method::slerp : Method::c2);
  r.ends = (i / kinds) % 2 == 0 ? Ends::rest : Ends::natural;
  if (r.method != Method::c2 && r.ends == Ends::natural) r.ends = Ends::lecture;
  const bool derived = (i / 6) % 2 == 1;
  const int n = 2 + static_cast<int>(rng.uniform(0.0, 11.0));
  Eigen::Quaterniond q = rng.rotation();
  double t = 0.0;
  for (int k = 0; k < n; ++k) {
    Waypoint w;
    w.q = q;
    if (!derived) w.t = t;
    r.waypoints.push_back(w);
    const Eigen::Vector3d step(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(rng.uniform(0.05, 1.2), step.normalized()));
    t += rng.uniform(0.2, 2.0);
  }
  if (derived) {
    r.limits.max_angular_velocity = rng.uniform(0.5, 3.0);
    r.limits.max_angular_acceleration = rng.uniform(1.0, 10.0);
    if (r.method == Method::c2) r.limits.max_angular_jerk = rng.uniform(5.0, 50.0);
  }
  return plan(r);
}

// The largest |alpha| and |jerk| of the commanded motion over a stop (profile `stop` from plan time
// tau0) at n + 1 instants of loop time and at both sides of every step of s' (`brake`'s phase ends), by the chain rule
// (time_scale.hpp); on_path: plan time never runs back, s never below 0, and the stop ends at rest
// (its state just before its end).
struct StopPeaks {
  double alpha = 0.0, jerk = 0.0;
  bool on_path = true;
};
inline StopPeaks sample_stop(const Trajectory& tr, double tau0, const ScaleProfile& stop, int n,
                             const BrakeSchedule& brake) {
  StopPeaks out;
  double last_tau = tau0;
  // In order of loop time (ordered: plan time must not fall); past the plan's end the loop holds
  // its end (TimeScale), so only instants before it are commanded along the path.
  const auto look = [&](double t, bool ordered) {
    const ScaleProfile::Point pt = stop.at(t);
    const double tau = tau0 + pt.integral;
    if (tau >= tr.duration()) return;
    const State st = tr.at(tau);
    out.alpha = std::max(out.alpha, (st.alpha * (pt.s * pt.s) + st.omega * pt.ds).norm());
    out.jerk = std::max(out.jerk,
                        (st.jerk * (pt.s * pt.s * pt.s) + st.alpha * (3.0 * pt.s * pt.ds) + st.omega * pt.dds).norm());
    out.on_path = out.on_path && pt.s >= -1e-12 && (!ordered || tau >= last_tau);
    if (ordered) last_tau = tau;
  };
  for (int q = 0; q <= n; ++q) look(stop.duration() * q / n, true);
  // Just before and at each instant where s' steps (the end of a braking's phase).
  double t = 0.0;
  for (int k = 0; k < brake.phases; ++k) {
    t += (brake.s[k] - brake.s[k + 1]) / brake.rate[k];
    look(std::nextafter(t, 0.0), false);
    look(t, false);
  }
  // At rest at its end: the motion's own state just before the end (at the end and past it the
  // profile is its target, s = 0 by construction): s within 1e-9 of its largest, and s' within
  // 1e-6 of its largest (the closed-form time-optimal change over 13 s ends at 2.5e-9 of it),
  // unless the stop is a braking in phases (no jerk limit: its last phase's s' steps to 0 at rest).
  double s_top = 0.0, d_top = 0.0;
  for (int q = 0; q <= n; ++q) {
    const ScaleProfile::Point pt = stop.at(stop.duration() * q / n);
    s_top = std::max(s_top, std::abs(pt.s));
    d_top = std::max(d_top, std::abs(pt.ds));
  }
  // Or, a stop that follows the plan to its end (scale_bounds): plan time passes the end, where
  // TimeScale holds the plan's end, which is at rest.
  const ScaleProfile::Point end = stop.at(std::nextafter(stop.duration(), 0.0));
  const State last = tr.at(tr.duration());
  const bool plan_end = tau0 + end.integral >= tr.duration() && last.omega.norm() <= 1e-9 && last.alpha.norm() <= 1e-9;
  out.on_path =
      out.on_path &&
      (plan_end || (std::abs(end.s) <= 1e-9 * s_top && (brake.phases > 0 || std::abs(end.ds) <= 1e-6 * d_top)));
  return out;
}

}  // namespace rotrax::test
