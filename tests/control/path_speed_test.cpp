// Speed scaling and the stop along the path (issue 14; issue 16.6): plan time advances at a rate s
// that changes, and falls to 0 for a stop, within the acceleration and jerk limits while the
// commanded orientation stays on the plan's curve. The plan here is a great circle swept at a
// constant 1 rad/s (one slerp segment): its curve is known in closed form, so the deviation of each
// commanded orientation from it is measured directly, and the minimal stopping time for the limits
// is the 1-D jerk-limited one (time_scale.hpp).
#include "rotrax/control/time_scale.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <vector>

#include "../math/test_support.hpp"
#include "backend/sim_backend.hpp"
#include "rotrax/control/loop.hpp"
#include "rotrax/control/sampler_source.hpp"
#include "rotrax/math/rotation.hpp"
#include "test_sources.hpp"

namespace rotrax {
namespace {

using test::WatchBackend;

constexpr double kRate = 1000.0;
constexpr double kA = 2.0;   // [rad/s^2]
constexpr double kJ = 10.0;  // [rad/s^3]

// 3 rad about a tilted axis in 3 s: |omega| = 1 rad/s, alpha = jerk = 0 along it.
struct Sweep {
  Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  double angle = 3.0, duration = 3.0;
  Eigen::Quaterniond end() const { return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)); }
  SamplerSource source() const {
    return SamplerSource(Sampler(Trajectory(Method::slerp, {Eigen::Quaterniond::Identity(), end()}, {0.0, duration}),
                                 SamplerOptions{kRate, EulerConvention{}, std::nullopt}));
  }
  // [rad] distance of q from the great circle exp(phi axis), and the angle phi along it.
  double deviation(const Eigen::Quaterniond& q, double* phi = nullptr) const {
    const Eigen::Vector3d v = to_rotvec(q);
    if (phi != nullptr) *phi = v.dot(axis);
    return (v - v.dot(axis) * axis).norm();
  }
};

LoopSetup euler_setup() {
  LoopSetup s;
  s.stream = hal::CommandKind::euler;
  s.axis_names = {"e1", "e2", "e3"};
  s.rate_hz = kRate;
  s.controller.path_tolerance = per_axis(0.0);
  s.controller.goal_time = 5.0;
  s.stop_along_path = true;
  s.path_limits = PathLimits{0.0, kA, kJ};
  return s;
}

// Speed requests at given loop times.
class SpeedSchedule final : public LoopInput {
 public:
  struct Step {
    double time, speed;
  };
  explicit SpeedSchedule(std::vector<Step> steps) : steps_(std::move(steps)) {}
  LoopCommand poll(double time, const Setpoint&) noexcept override {
    LoopCommand c;
    if (next_ < steps_.size() && time >= steps_[next_].time) c.speed = steps_[next_++].speed;
    return c;
  }

 private:
  std::vector<Step> steps_;
  std::size_t next_ = 0;
};

// Everything written, checked against the path and the limits at every tick.
struct Written {
  std::vector<Setpoint> sp;
  double max_deviation = 0.0, max_alpha = 0.0, max_jerk = 0.0;
  double max_fd_alpha = 0.0, max_fd_jerk = 0.0;  // finite differences of omega and alpha per tick
  double max_phi = -1.0;
  void add(const Sweep& sweep, const Setpoint& s) {
    double phi = 0.0;
    max_deviation = std::max(max_deviation, sweep.deviation(s.q, &phi));
    max_phi = std::max(max_phi, phi);
    max_alpha = std::max(max_alpha, s.alpha.norm());
    max_jerk = std::max(max_jerk, s.jerk.norm());
    // The plan itself ends moving (a slerp at constant speed): past its end the command holds, a
    // step the plan defines; the differences are checked along the path.
    if (!sp.empty() && s.t < sweep.duration) {
      max_fd_alpha = std::max(max_fd_alpha, (s.omega - sp.back().omega).norm() * kRate);
      max_fd_jerk = std::max(max_fd_jerk, (s.alpha - sp.back().alpha).norm() * kRate);
    }
    sp.push_back(s);
  }
};

constexpr std::size_t kNoStop = static_cast<std::size_t>(-1);

// Runs the sweep on the sim backend on a manual clock, a stop requested at write `stop_write`
// (kNoStop: none) and `input` polled every cycle; every written setpoint goes into `w`.
RunReport run_sweep(const Sweep& sweep, Written& w, std::size_t stop_write, LoopInput* input = nullptr) {
  const SamplerSource source = sweep.source();
  sim::SimBackend sim;
  WatchBackend watch(sim);
  ManualClock clock;
  std::atomic<int> requests{0};
  watch.on_write = [&](std::size_t n, const Setpoint& sp) {
    if (n == stop_write) requests = 1;
    w.add(sweep, sp);
  };
  LoopSetup setup = euler_setup();
  setup.stop_requests = &requests;
  setup.input = input;
  ControlLoop loop(source, watch, clock, setup);
  return loop.run();
}

TEST(ScaleProfile, reaches_its_target_at_rest_within_the_bounds_in_the_optimal_time) {
  // From s = 1 at rest to 0 with |s'| <= 2, |s''| <= 10: 1 >= 2^2 / 10, so 1/2 + 2/10 = 0.7 s.
  const ScaleProfile p(1.0, 0.0, 0.0, 2.0, 10.0);
  EXPECT_NEAR(p.duration(), 0.7, 1e-12);
  double last_integral = 0.0;
  for (int i = 0; i <= 800; ++i) {
    const auto pt = p.at(i * 1e-3);
    EXPECT_LE(std::abs(pt.ds), 2.0 + 1e-12);
    EXPECT_LE(std::abs(pt.dds), 10.0);
    EXPECT_GE(pt.s, -1e-12);
    EXPECT_GE(pt.integral, last_integral - 1e-15);
    last_integral = pt.integral;
  }
  EXPECT_EQ(p.at(0.8).s, 0.0);
  EXPECT_EQ(p.at(0.8).ds, 0.0);
  // Area under s: the symmetric profile's mean is s0 / 2 over its 0.7 s.
  EXPECT_NEAR(p.at(0.8).integral, 0.35, 1e-12);
  // Short changes never reach the rate bound: 2 sqrt(0.1 / 10) = 0.2 s.
  EXPECT_NEAR(ScaleProfile(0.3, 0.0, 0.4, 2.0, 10.0).duration(), 0.2, 1e-12);
  // Starting with a rate that overshoots: it brakes, comes back, lands at rest on the target.
  const ScaleProfile back(0.5, 3.0, 0.6, 2.0, 10.0);
  EXPECT_NEAR(back.at(back.duration()).s, 0.6, 1e-12);
  EXPECT_NEAR(back.at(back.duration() - 1e-9).ds, 0.0, 1e-6);
}

// The minimal stop from a speed v and a rate of change a0 (time_scale.hpp) is a stop that can be
// driven: its bang-bang jerk profile (down to a_m, a hold at -A if needed, up to 0), integrated in
// closed form, comes to v = 0 with acceleration 0 at exactly that time, never beyond |a| <= A;
// and from a0 = 0 it is the textbook v / A + A / J or 2 sqrt(v / J).
TEST(MinimalStop, its_profile_ends_at_rest_in_that_time_within_the_limits) {
  test::Random rng;
  for (std::size_t i = 0; i < test::Random::count(2000); ++i) {
    const double A = std::pow(10.0, rng.uniform(-1.0, 2.0)), J = std::pow(10.0, rng.uniform(0.0, 3.0));
    const double v = std::pow(10.0, rng.uniform(-4.0, 1.0)), a0 = rng.uniform(-A, A);
    const double T = minimal_stop_time(v, a0, A, J);
    if (a0 < 0.0 && a0 * a0 / (2.0 * J) > v) {  // passes rest before alpha can reach 0
      EXPECT_NEAR(T, -a0 / J, 1e-12 * (1.0 - a0 / J));
      continue;
    }
    // The phases: jerk -J for t1, hold for t2, jerk +J for t3.
    const double am = std::max(-A, -std::sqrt(0.5 * a0 * a0 + J * v));
    const double t1 = (a0 - am) / J, t3 = -am / J, t2 = T - t1 - t3;
    ASSERT_GE(t2, -1e-9 * T) << "v " << v << " a0 " << a0;
    const double v1 = v + a0 * t1 - 0.5 * J * t1 * t1;
    const double v2 = v1 + am * std::max(t2, 0.0);
    const double v3 = v2 + am * t3 + 0.5 * J * t3 * t3;
    EXPECT_NEAR(v3, 0.0, 1e-9 * (v + A * T)) << "v " << v << " a0 " << a0 << " A " << A << " J " << J;
    EXPECT_GE(am, -A * (1.0 + 1e-15));
    EXPECT_LE(t2 > 1e-12 * T ? std::abs(am + A) : 0.0, 1e-9 * A);  // a hold only at -A
  }
  EXPECT_NEAR(minimal_stop_time(1.0, 0.0, 2.0, 10.0), 0.7, 1e-15);
  EXPECT_NEAR(minimal_stop_time(0.1, 0.0, 2.0, 10.0), 2.0 * std::sqrt(0.01), 1e-15);
  EXPECT_GT(minimal_stop_time(1.0, 1.0, 2.0, 10.0), 0.7);   // accelerating first: longer
  EXPECT_LT(minimal_stop_time(1.0, -1.0, 2.0, 10.0), 0.7);  // already braking: shorter
  EXPECT_EQ(minimal_stop_time(1.0, 5.0, 2.0, 0.0), 0.5);    // no jerk limit: v / A
}

// A path that uses its whole acceleration and jerk budget (a time-optimal plan): no room is left
// for a change of s, but a stop must still end; the bounds are floored and flagged.
class SaturatedSource final : public SetpointSource {
 public:
  [[nodiscard]] double duration() const noexcept override { return 100.0; }
  [[nodiscard]] Setpoint at(double t, const Setpoint*) const noexcept override {
    Setpoint sp;
    sp.t = t;
    sp.omega = Eigen::Vector3d(0, 0, 1.0);
    sp.alpha = Eigen::Vector3d(kA, 0, 0);
    sp.jerk = Eigen::Vector3d(0, kJ, 0);
    return sp;
  }
};

TEST(ScaleBounds, a_path_at_its_limits_still_gets_a_finite_stop_and_says_so) {
  const SaturatedSource source;
  const ScaleBounds b = scale_bounds(source, 1.0, 1.0, 0.0, 0.0, kA, kJ, kRate);
  EXPECT_TRUE(b.saturated);
  EXPECT_FALSE(b.certified);  // sampled (no rate_bounds), and floored
  EXPECT_GE(b.d_max, 0.05 * 0.97 * kA - 1e-12);
  EXPECT_GT(b.j_max, 0.0);
  const ScaleProfile stop(1.0, 0.0, 0.0, b.d_max, b.j_max);
  EXPECT_LT(stop.duration(), 60.0);
  // With room (the sweep's alpha = jerk = 0) nothing is floored.
  const Sweep sweep;
  const SamplerSource free_path = sweep.source();
  const ScaleBounds f = scale_bounds(free_path, 1.0, 1.0, 0.0, 0.0, kA, kJ, kRate);
  EXPECT_FALSE(f.saturated);
  EXPECT_TRUE(f.certified);  // a planned path's peaks are certified: no margin for samples
  EXPECT_NEAR(f.d_max, kA, 1e-9);
  EXPECT_NEAR(f.j_max, kJ, 1e-9);
}

TEST(PathSpeed, speed_one_to_point_three_to_one_stays_on_the_path_within_the_limits) {
  const Sweep sweep;
  Written w;
  SpeedSchedule speeds({{0.5, 0.3}, {1.5, 1.0}});
  const RunReport r = run_sweep(sweep, w, kNoStop, &speeds);
  ASSERT_EQ(r.outcome, Outcome::completed) << r.message;
  EXPECT_EQ(r.speed_changes, 2U);
  EXPECT_EQ(r.speed_changes_certified, 2U);  // a planned path: certified bounds for both
  EXPECT_LE(w.max_deviation, 1e-9);
  EXPECT_LE(w.max_alpha, kA * (1 + 1e-9));
  EXPECT_LE(w.max_jerk, kJ * (1 + 1e-9));
  EXPECT_LE(w.max_fd_alpha, kA * (1 + 1e-9));
  EXPECT_LE(w.max_fd_jerk, kJ * (1 + 1e-9));
  EXPECT_GT(w.max_alpha, 0.5 * kA);  // the changes used the room they had
  // The motion ran at 0.3 rad/s for a while, and back at 1 rad/s before the end.
  int slow = 0;
  bool fast_again = false;
  for (const Setpoint& sp : w.sp) {
    if (std::abs(sp.omega.norm() - 0.3) < 1e-9) ++slow;
    if (slow > 0 && std::abs(sp.omega.norm() - 1.0) < 1e-9) fast_again = true;
  }
  EXPECT_GT(slow, 300);  // of the 1 s between the two requests
  EXPECT_TRUE(fast_again);
  EXPECT_NEAR(w.max_phi, sweep.angle, 1e-9);  // it still reached the end of the path
  EXPECT_DOUBLE_EQ(r.final_speed, 0.0);       // at the end: held
}

TEST(PathSpeed, a_stop_request_stops_on_the_path_within_the_limits_in_near_minimal_time) {
  const Sweep sweep;
  Written w;
  const std::size_t stop_write = 1000;
  const RunReport r = run_sweep(sweep, w, stop_write);
  EXPECT_EQ(r.reason, StopReason::signal);
  EXPECT_EQ(r.action, StopAction::decelerated);
  EXPECT_LE(w.max_deviation, 1e-9);
  EXPECT_LE(w.max_alpha, kA * (1 + 1e-9));
  EXPECT_LE(w.max_jerk, kJ * (1 + 1e-9));
  EXPECT_LE(w.max_fd_alpha, kA * (1 + 1e-9));
  EXPECT_LE(w.max_fd_jerk, kJ * (1 + 1e-9));
  // Measured: ticks from the last full-speed setpoint written to the first one at rest.
  std::size_t rest = stop_write;
  while (rest < w.sp.size() && w.sp[rest].omega.norm() > 0.0) ++rest;
  ASSERT_LT(rest, w.sp.size());
  const double measured = static_cast<double>(rest - stop_write) / kRate;
  const double minimal = minimal_stop_time(1.0, kA, kJ);  // 0.7 s
  EXPECT_NEAR(r.stop_minimal_time, minimal, 1e-9);
  EXPECT_LE(measured, 1.1 * minimal);
  EXPECT_GE(measured, minimal - 2.0 / kRate);  // no stop within the limits is faster
  EXPECT_LE(r.stop_ramp_time, 1.1 * minimal);
  EXPECT_TRUE(r.stop_certified);
  EXPECT_FALSE(r.stop_saturated);
  std::printf("stop along the path: %.3f s, %.4f x the minimal %.3f s (certified bounds)\n", measured,
              measured / minimal, minimal);
  // Rests where it stopped: the last command is the last one on the path, with zero velocity.
  EXPECT_EQ(w.sp.back().omega.norm(), 0.0);
  EXPECT_EQ(w.sp.back().euler_vel.norm(), 0.0);
  EXPECT_LT(w.max_phi, sweep.angle - 0.1);
}

TEST(PathSpeed, a_stop_that_would_run_past_the_plans_end_holds_the_end_point) {
  // At 2.8 rad of 3 the stop needs 0.35 rad of path: it meets the end (issue 16.6) and holds it.
  const Sweep sweep;
  Written w;
  const RunReport r = run_sweep(sweep, w, 2800);
  EXPECT_EQ(r.action, StopAction::decelerated);
  EXPECT_LE(w.max_deviation, 1e-9);
  EXPECT_LE(w.max_phi, sweep.angle + 1e-12);  // never beyond the end
  EXPECT_NEAR(w.max_phi, sweep.angle, 1e-9);
  EXPECT_EQ(w.sp.back().omega.norm(), 0.0);
  EXPECT_EQ(w.sp.back().t, sweep.duration);
}

TEST(PathSpeed, a_stop_after_the_end_holds_without_moving) {
  const Sweep sweep;
  Written w;
  // at the write carrying the end (tick 3000)
  const RunReport r = run_sweep(sweep, w, 2999);
  EXPECT_EQ(r.action, StopAction::held);
  EXPECT_NEAR(w.max_phi, sweep.angle, 1e-9);
  EXPECT_LE(w.max_phi, sweep.angle + 1e-12);
}

TEST(PathSpeed, speed_zero_pauses_on_the_path_and_a_stop_then_holds_there) {
  const Sweep sweep;
  Written w;
  SpeedSchedule speeds({{0.2, 0.0}});
  const RunReport r = run_sweep(sweep, w, 2500, &speeds);
  EXPECT_EQ(r.reason, StopReason::signal);
  EXPECT_LE(w.max_deviation, 1e-9);
  EXPECT_LE(w.max_alpha, kA * (1 + 1e-9));
  EXPECT_LE(w.max_jerk, kJ * (1 + 1e-9));
  // Paused after about 0.2 rad plus the braking: far from the end, at rest, for good.
  EXPECT_LT(w.max_phi, 1.0);
  EXPECT_EQ(w.sp[2400].omega.norm(), 0.0);
  EXPECT_EQ(w.sp[2400].t, w.sp.back().t);
}

}  // namespace
}  // namespace rotrax
