// `rotrax check CONFIG.yaml`: validates a job and prints what sampling it at its rate shows:
// duration, segments, peak omega and alpha against the limits, joint ranges against their
// limits, gimbal-lock proximity. Exit status 0 when the job would run, 2 otherwise.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numbers>
#include <string>

#include "commands.hpp"
#include "rotrax/config/job.hpp"
#include "rotrax/control/sampler.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/peaks.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax::app {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string deg(double rad) { return num(rad * 180.0 / std::numbers::pi) + " deg"; }

// "limit L unit, margin M%" or "no limit".
std::string against(double peak, double limit, const char* unit) {
  if (!(limit > 0.0)) return "no limit";
  return "limit " + num(limit) + " " + unit + ", margin " + num(100.0 * (limit - peak) / limit) + "%";
}

// "limits [min, max], margins a / b rad", with "none" for a side without a limit.
std::string limits(const JointSurvey& j) {
  constexpr double kNone = 1e299;  // JointSpec's defaults are +-1e300
  const std::string lo = j.limit_min > -kNone ? num(j.limit_min) : "none";
  const std::string hi = j.limit_max < kNone ? num(j.limit_max) : "none";
  const std::string mlo = j.limit_min > -kNone ? num(j.min_pos - j.limit_min) : "-";
  const std::string mhi = j.limit_max < kNone ? num(j.limit_max - j.max_pos) : "-";
  return "limits [" + lo + ", " + hi + "], margins " + mlo + " / " + mhi + " rad";
}

// The bezier / c2 end rule, for the line on the end velocities.
std::string ends(const Trajectory& tr) {
  if (tr.method() == Method::c2) {
    switch (tr.ends()) {
      case Ends::rest: return " (ends: rest)";
      case Ends::natural: return " (ends: natural)";
      default: return " (ends: scipy; trajectory.ends: rest starts and stops at rest)";
    }
  }
  if (tr.method() != Method::bezier) return "";
  return tr.ends() == Ends::rest ? " (ends: rest)" : " (ends: lecture; trajectory.ends: rest starts and stops at rest)";
}

// The rest-to-rest bang-bang time over the total geodesic length L (DESIGN.md, "Facts for timing"):
// a lower bound for any path through the waypoints in order, under |omega| <= w and |alpha| <= a
// (0: no limit). L/w + w/a, or 2 sqrt(L/a) when L < w^2/a or there is no velocity limit; L/w
// without an acceleration limit.
double lower_bound(const Trajectory& tr, double w, double a) {
  double length = 0.0;
  for (std::size_t n = 0; n + 1 < tr.waypoints().size(); ++n) {
    length += angular_distance(tr.waypoints()[n], tr.waypoints()[n + 1]);
  }
  if (!(a > 0.0)) return length / w;
  if (w > 0.0 && length >= w * w / a) return length / w + w / a;
  return 2.0 * std::sqrt(length / a);
}

// "duration D s = R x the lower bound B s; a limit is within 10 % for P % of the time": P is the
// share of ticks where max(|omega| / w, |alpha| / a) >= 0.9 (alpha not for plain slerp, whose
// acceleration is not limited). Empty without limits.
std::string timing_line(const JobConfig& job, const Trajectory& tr) {
  const Limits& l = job.plan.limits;
  const double w = l.max_angular_velocity;
  const double a = tr.method() == Method::slerp && !tr.point_to_point() ? 0.0 : l.max_angular_acceleration;
  if (!(w > 0.0) && !(a > 0.0)) return "";
  const double bound = lower_bound(tr, w, a);
  const auto ticks = static_cast<std::size_t>(std::ceil(tr.duration() * job.rate_hz));
  std::size_t near = 0;
  for (std::size_t k = 0; k < ticks; ++k) {
    const State st = tr.at(static_cast<double>(k) / job.rate_hz);
    double r = 0.0;
    if (w > 0.0) r = std::max(r, st.omega.norm() / w);
    if (a > 0.0) r = std::max(r, st.alpha.norm() / a);
    near += r >= 0.9 ? 1 : 0;
  }
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "duration %.2f s = %.2f x the lower bound %.2f s; a limit is within 10 %% for %.0f %% of the time\n",
                tr.duration(), bound > 0.0 ? tr.duration() / bound : 0.0, bound,
                ticks > 0 ? 100.0 * static_cast<double>(near) / static_cast<double>(ticks) : 0.0);
  return buf;
}

// The certified peaks over every segment (rotrax/plan/peaks.hpp): bounds at every instant.
std::string certified_line(const Trajectory& tr) {
  double w = 0.0, a = 0.0, j = 0.0;
  for (std::size_t n = 0; n < tr.segment_count(); ++n) {
    w = std::max(w, certified_peak(tr, n, Rate::omega).upper);
    if (tr.method() != Method::slerp || tr.point_to_point()) a = std::max(a, certified_peak(tr, n, Rate::alpha).upper);
    if (tr.method() == Method::c2) j = std::max(j, certified_peak(tr, n, Rate::jerk).upper);
  }
  std::string line = "certified peaks (every instant, to 1e-9): angular velocity " + num(w) + " rad/s";
  if (tr.method() != Method::slerp || tr.point_to_point()) line += ", angular acceleration " + num(a) + " rad/s^2";
  if (tr.method() == Method::c2) line += ", angular jerk " + num(j) + " rad/s^3";
  return line + "\n";
}

const char* method_name(Method m) {
  switch (m) {
    case Method::bezier: return "bezier";
    case Method::c2: return "c2";
    default: return "slerp";
  }
}

void print(std::ostream& out, const JobConfig& job, const Trajectory& tr, const SampleSurvey& s) {
  const Limits& l = job.plan.limits;
  out << "config: " << job.path.string() << '\n';
  out << "method: " << method_name(tr.method()) << ", waypoints " << tr.waypoints().size() << ", segments "
      << tr.segment_count() << '\n';
  out << "duration: " << num(s.duration) << " s, rate " << num(job.rate_hz) << " Hz, " << s.ticks << " ticks\n";
  out << "peak angular velocity: " << num(s.peak_omega) << " rad/s at t = " << num(s.t_peak_omega) << " s ("
      << against(s.peak_omega, l.max_angular_velocity, "rad/s") << ")\n";
  out << "angular velocity at the start: " << num(s.omega_start) << " rad/s, at the end: " << num(s.omega_end)
      << " rad/s" << ends(tr) << '\n';
  out << "peak angular acceleration: " << num(s.peak_alpha) << " rad/s^2 at t = " << num(s.t_peak_alpha) << " s ("
      << (tr.method() == Method::slerp && !tr.point_to_point()
              ? std::string("slerp: unbounded at waypoints, zero between")
              : against(s.peak_alpha, l.max_angular_acceleration, "rad/s^2"))
      << ")\n";
  out << certified_line(tr) << timing_line(job, tr);
  if (tr.method() == Method::c2) {
    out << "peak angular jerk: " << num(s.peak_jerk) << " rad/s^3 at t = " << num(s.t_peak_jerk) << " s ("
        << against(s.peak_jerk, l.max_angular_jerk, "rad/s^3") << ")\n";
  } else {
    out << "peak angular jerk: unbounded (" << method_name(tr.method())
        << " is not C2: the angular acceleration jumps at waypoints; method: c2 bounds it)\n";
  }
  out << "euler " << job.euler.name() << ": closest to gimbal lock " << num(s.euler_singularity) << " rad ("
      << deg(s.euler_singularity) << ") at t = " << num(s.t_euler_singularity) << " s\n";
  if (!s.joints.empty()) {
    out << "joints (" << s.joints.size() << "-axis mount): closest to gimbal lock " << num(s.joint_singularity)
        << " rad (" << deg(s.joint_singularity) << ") at t = " << num(s.t_joint_singularity) << " s\n";
    for (const JointSurvey& j : s.joints) {
      out << "  " << j.name << ": range [" << num(j.min_pos) << ", " << num(j.max_pos) << "] rad (t = " << num(j.t_min)
          << ", " << num(j.t_max) << " s), " << limits(j) << "; peak velocity " << num(j.peak_vel)
          << " rad/s at t = " << num(j.t_peak_vel) << " s (" << against(j.peak_vel, j.limit_vel, "rad/s") << ")\n";
    }
    if (s.joints.size() == 2) {
      out << "  pan-tilt residual (dropped rotation about the third axis): max " << num(s.max_residual) << " rad ("
          << deg(s.max_residual) << ") at t = " << num(s.t_max_residual) << " s\n";
    }
  }
  if (s.gimbal_lock_ticks > 0) {
    out << "gimbal lock: " << s.gimbal_lock_ticks
        << " ticks flagged (rates damped and clamped), first at t = " << num(s.first_gimbal_lock_t) << " s\n";
  } else {
    out << "gimbal lock: no tick within " << num(kGimbalLockMargin) << " rad of a singularity\n";
  }
}

int run_check(const std::string& config) {
  try {
    const JobConfig job = load_job(config);
    const Trajectory tr = plan(job.plan);
    SamplerOptions so;
    so.rate_hz = job.rate_hz;
    so.euler = job.euler;
    so.mount = job.mount;
    const Sampler sampler(tr, so);
    const SampleSurvey s = survey(sampler);
    print(std::cout, job, tr, s);
    try {
      validate_joints(s);
      // What configure() would refuse at this rate (RTU link capacity, CAN bus load, axes),
      // checked without opening the device: check refuses what run would refuse.
      const std::unique_ptr<hal::Backend> backend = job.make_backend();
      backend->validate(hal::BackendSetup{job.stream, streamed_axis_names(job), 1.0 / job.rate_hz});
    } catch (const std::exception& e) {
      std::cout << "result: refused\n" << std::flush;
      std::cerr << "rotrax check: " << e.what() << '\n';
      return 2;
    }
    std::cout << "result: ok\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "rotrax check: " << e.what() << '\n';
    return 2;
  }
}

}  // namespace

void add_check_command(CLI::App& app, int& exit_code) {
  auto config = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("check", "Validate a job and print its peaks, margins and joint ranges");
  cmd->add_option("config", *config, "job file (YAML)")->required();
  cmd->callback([config, &exit_code] { exit_code = run_check(*config); });
}

}  // namespace rotrax::app
