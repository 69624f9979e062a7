// Following a 50 Hz target stream in a 1 kHz loop on the sim backend (issue 14): a subject sweeping
// about a fixed axis at a constant 1 rad/s, one target every 20 ms (its orientation then, with its
// angular velocity as the feed-forward). After the first second the commanded |omega| never drops
// below 0.8 rad/s (no stop-and-go between targets) and the command lags the subject by at most two
// target periods (lag = the angle between command and subject / 1 rad/s); a stop then is
// certified along the followed path, within the limits, in at most 1.1 x the minimal time.
// Manual clock: no real time passes, so nothing here depends on the machine.
#include "rotrax/stream/target_follower.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <vector>

#include "../control/test_sources.hpp"
#include "../math/test_support.hpp"
#include "backend/sim_backend.hpp"
#include "rotrax/control/loop.hpp"
#include "rotrax/math/rotation.hpp"

namespace rotrax::stream {
namespace {

constexpr double kRate = 1000.0;
constexpr double kTargetPeriod = 0.02;  // 50 Hz

const Eigen::Vector3d kAxis = Eigen::Vector3d(0.2, 0.1, 1.0).normalized();
Eigen::Quaterniond subject(double t) { return from_rotvec(kAxis * t); }  // 1 rad/s

// |alpha| and |jerk| of the path's setpoint sp played at the rate p of a stop (time_scale.hpp's chain rule).
struct Commanded {
  double alpha, jerk;
};
Commanded commanded(const Setpoint& sp, const ScaleProfile::Point& p) {
  return {(sp.alpha * (p.s * p.s) + sp.omega * p.ds).norm(),
          (sp.jerk * (p.s * p.s * p.s) + sp.alpha * (3.0 * p.s * p.ds) + sp.omega * p.dds).norm()};
}

// Hands the subject's orientation to the follower every 20 ms of loop time.
class SubjectStream final : public LoopInput {
 public:
  explicit SubjectStream(TargetFollower& f) : follower_(f) {}
  LoopCommand poll(double time, const Setpoint& due) noexcept override {
    if (time + 1e-9 >= next_) {
      TargetLine line;
      line.kind = LineKind::orientation;
      line.q = subject(time);
      line.omega = kAxis;
      if (follower_.target(line, time, due)) ++accepted;
      next_ += kTargetPeriod;
    }
    return {};
  }
  void scale_changing(bool changing) noexcept override { follower_.scale_changing(changing); }  // as StreamInput
  int accepted = 0;

 private:
  TargetFollower& follower_;
  double next_ = 0.0;
};

// The loop of these runs: Euler stream at 1 kHz, the stop along the path within the online limits,
// `input` polled every cycle, stop requests from `requests` (nullptr: none).
LoopSetup follow_setup(const OnlineConfig& config, LoopInput& input, std::atomic<int>* requests) {
  LoopSetup setup;
  setup.stream = hal::CommandKind::euler;
  setup.axis_names = {"e1", "e2", "e3"};
  setup.rate_hz = kRate;
  setup.controller.path_tolerance = per_axis(0.0);
  setup.stop_requests = requests;
  setup.input = &input;
  setup.stop_along_path = true;
  setup.path_limits = PathLimits{config.max_angular_velocity, config.max_angular_acceleration, config.max_angular_jerk};
  return setup;
}

TEST(Follow, a_50_hz_stream_at_1_rad_s_is_followed_without_stop_and_go_lagging_at_most_two_periods) {
  OnlineConfig config;
  config.max_angular_velocity = 3.0;
  config.max_angular_acceleration = 20.0;
  config.max_angular_jerk = 400.0;
  TargetFollower follower(config, SamplerOptions{kRate, EulerConvention{}, std::nullopt}, subject(0.0));
  sim::SimBackend sim;
  test::WatchBackend watch(sim);
  ManualClock clock;
  std::atomic<int> requests{0};
  double min_omega = 1e9, max_lag = 0.0, max_alpha = 0.0, max_jerk = 0.0, stop_alpha = 0.0, stop_jerk = 0.0;
  watch.on_write = [&](std::size_t n, const Setpoint& sp) {
    const double t = static_cast<double>(n + 1) / kRate;  // write n carries tick n + 1
    if (t >= 1.0 && t < 5.0) {
      min_omega = std::min(min_omega, sp.omega.norm());
      max_lag = std::max(max_lag, angular_distance(sp.q, subject(t)) / 1.0);
    }
    if (n <= 5000) {  // while following
      max_alpha = std::max(max_alpha, sp.alpha.norm());
      max_jerk = std::max(max_jerk, sp.jerk.norm());
    } else {  // the stop
      stop_alpha = std::max(stop_alpha, sp.alpha.norm());
      stop_jerk = std::max(stop_jerk, sp.jerk.norm());
    }
    if (n == 5000) requests = 1;
  };
  SubjectStream stream(follower);
  const LoopSetup setup = follow_setup(config, stream, &requests);
  ControlLoop loop(follower, watch, clock, setup);
  const RunReport r = loop.run();
  EXPECT_EQ(r.reason, StopReason::signal) << r.message;
  EXPECT_GE(stream.accepted, 250);
  EXPECT_EQ(follower.counts().replans, static_cast<std::uint64_t>(stream.accepted));
  EXPECT_GE(min_omega, 0.8);
  EXPECT_LE(max_lag, 2.0 * kTargetPeriod);
  EXPECT_LE(max_alpha, config.max_angular_acceleration * (1 + 1e-6));
  EXPECT_LE(max_jerk, config.max_angular_jerk * (1 + 1e-6));
  // The stop (a signal at 5 s): along the followed path, certified, within the limits at every
  // tick. The target's correction in force uses the whole jerk limit along the path; the stop
  // brakes at once with the directions of the path's own jerk (TargetFollower::jerk_stop; it
  // coasted to the correction's end before, 1.12 x): at most 1.1 x the minimal (measured 1.052).
  EXPECT_TRUE(r.stop_certified);
  EXPECT_FALSE(r.stop_saturated);
  EXPECT_LE(stop_alpha, config.max_angular_acceleration * (1 + 1e-9));
  EXPECT_LE(stop_jerk, config.max_angular_jerk * (1 + 1e-9));
  EXPECT_LE(r.stop_ramp_time, 1.1 * r.stop_minimal_time);
  EXPECT_GE(r.stop_ramp_time, r.stop_minimal_time * (1.0 - 1e-9));  // a lower bound
  std::printf(
      "stop while following: %.4f s = %.3f x the minimal %.4f s (coast %.4f s), peak |alpha| %.3f, |jerk| %.1f\n",
      r.stop_ramp_time, r.stop_ramp_time / r.stop_minimal_time, r.stop_minimal_time, r.stop_coast_time, stop_alpha,
      stop_jerk);
}

// The same stream with `speed` 0.3 at 2 s and 1 at 3 s, and a `stop` at 4 s. The stop is planned
// on the followed path's certified bounds (the generator's bounds over the window it covers; no
// target is taken during a stop) and keeps the limits at every tick. A speed change is planned
// again whenever a target replaces the path during it: while the rate changes, targets are
// followed within half the acceleration and jerk limits (TargetFollower::kChangeShare) and every
// change is planned on that envelope too, so each change and each replan of one is certified and
// the limits hold at every tick. (Before, the time-optimal paths left a change no room: it was
// floored and exceeded the jerk limit by 5 %.)
class SpeedStream final : public LoopInput {
 public:
  explicit SpeedStream(TargetFollower& f) : subject_(f) {}
  LoopCommand poll(double time, const Setpoint& due) noexcept override {
    const int before = subject_.accepted;
    LoopCommand c = subject_.poll(time, due);
    c.replanned = subject_.accepted != before;
    if (step_ < 3 && time + 1e-9 >= kTimes[step_]) {
      if (step_ == 2) {
        c.stop = true;
        c.reason = StopReason::stop_command;
      } else {
        c.speed = kSpeeds[step_];
      }
      ++step_;
    }
    return c;
  }
  void scale_changing(bool changing) noexcept override { subject_.scale_changing(changing); }
  static constexpr double kTimes[3] = {2.0, 3.0, 4.0};

 private:
  static constexpr double kSpeeds[2] = {0.3, 1.0};
  SubjectStream subject_;
  int step_ = 0;
};

// A stop at every tick of one target period (the correction after a target, then the steady
// motion): each certified along the followed path, within the limits at every tick, and against
// the minimal time for the limits from the commanded |omega| and its rate of change
// (minimal_stop_time, a lower bound for any stop).
TEST(Follow, a_stop_at_any_tick_of_a_target_period_is_certified_and_near_minimal) {
  OnlineConfig config;
  config.max_angular_velocity = 3.0;
  config.max_angular_acceleration = 20.0;
  config.max_angular_jerk = 400.0;
  const auto period = static_cast<std::size_t>(kTargetPeriod * kRate);
  std::vector<double> ratio;
  for (std::size_t k = 0; k < period; ++k) {
    TargetFollower follower(config, SamplerOptions{kRate, EulerConvention{}, std::nullopt}, subject(0.0));
    sim::SimBackend sim;
    test::WatchBackend watch(sim);
    ManualClock clock;
    std::atomic<int> requests{0};
    const std::size_t stop_write = 4000 + k;
    double stop_alpha = 0.0, stop_jerk = 0.0;
    watch.on_write = [&](std::size_t n, const Setpoint& sp) {
      if (n > stop_write) {
        stop_alpha = std::max(stop_alpha, sp.alpha.norm());
        stop_jerk = std::max(stop_jerk, sp.jerk.norm());
      }
      if (n == stop_write) requests = 1;
    };
    SubjectStream stream(follower);
    const LoopSetup setup = follow_setup(config, stream, &requests);
    ControlLoop loop(follower, watch, clock, setup);
    const RunReport r = loop.run();
    EXPECT_EQ(r.reason, StopReason::signal) << r.message;
    EXPECT_TRUE(r.stop_certified) << "stop at write " << stop_write;
    EXPECT_LE(stop_alpha, config.max_angular_acceleration * (1 + 1e-9));
    EXPECT_LE(stop_jerk, config.max_angular_jerk * (1 + 1e-9));
    EXPECT_GE(r.stop_ramp_time, r.stop_minimal_time * (1.0 - 1e-9));  // a lower bound
    ratio.push_back(r.stop_ramp_time / r.stop_minimal_time);
  }
  std::vector<double> sorted = ratio;
  std::sort(sorted.begin(), sorted.end());
  const auto within = std::count_if(ratio.begin(), ratio.end(), [](double x) { return x <= 1.1; });
  std::printf("stops at the %zu ticks of a target period: ratio median %.3f, worst %.3f, %ld within 1.1 x; per tick:",
              ratio.size(), sorted[sorted.size() / 2], sorted.back(), static_cast<long>(within));
  for (const double x : ratio) std::printf(" %.3f", x);
  std::printf("\n");
  // A target's correction uses the whole jerk limit along the path (+J, -J, +J): a stop during it
  // brakes at once in its first phase and where the path's jerk leaves room, and waits (coasts,
  // or brakes as little as the room allows) where it does not (TargetFollower::jerk_stop).
  // Measured 4 s in: median 1.053, worst 1.058, all 20 ticks within 1.1 x (the older norm-bound
  // stop coasted to the correction's end: 1.14 x at the period's first tick, median 1.08, 18 of 20
  // within 1.1 x). Stops after the correction are minimal.
  EXPECT_LE(sorted.front(), 1.01);
  EXPECT_LE(sorted[sorted.size() / 2], 1.1);
  EXPECT_LE(sorted.back(), 1.1);
}

// TargetFollower::jerk_stop alone, sampled densely (its proof, jerk_stop_proof.cpp, on the
// generator's pieces, follower_jerk_stop.cpp): a stream of a subject that wobbles about two axes
// while it sweeps, with the sweep's rate alone as the feed-forward (a curved followed path, its
// corrections across omega too; 20 ms targets at J = 100, 33 ms at J = 400), and two straight
// streams (20 ms, J = 400 and 2000), a stop planned
// at every 7th ms, each planned stop's commanded alpha = alpha_p s^2 + omega_p s' and jerk =
// jerk_p s^3 + 3 alpha_p s s' + omega_p s'' (the path's own values from at(), time_scale.hpp)
// sampled at 2000 instants and on both sides of every piece end, within the limits (to 1e-9; the
// first instant a nanosecond in: at tau0 itself a target's replan starts, and at() there may
// still give the previous piece's jerk, by the rounding of plan time). Mutant: the remainders of
// the path's Taylor parts dropped (jseg = snap = 0) exceeds J.
TEST(Follow, a_planned_stop_of_a_curved_followed_path_keeps_the_limits_at_every_instant) {
  struct Limits {
    double v, a, j, speed, period, wobble;
    int every, from;  // a stop at every `every`-th ms from `from` on
  };
  int stops = 0, samples = 0;
  double worst_alpha = 0.0, worst_jerk = 0.0;
  const int kSamples = static_cast<int>(test::sanitized(2000, 200));
  for (const Limits& l :
       {Limits{3.0, 10.0, 100.0, 0.5, 0.02, 1.0, 7, 300}, Limits{4.0, 40.0, 2000.0, 1.0, 0.033, 1.0, 7, 300},
        Limits{3.0, 10.0, 100.0, 2.0, 0.02, 0.0, 7, 300}, Limits{4.0, 40.0, 2000.0, 2.0, 0.033, 0.0, 7, 300}}) {
    OnlineConfig config;
    config.max_angular_velocity = l.v;
    config.max_angular_acceleration = l.a;
    config.max_angular_jerk = l.j;
    TargetFollower f(config, SamplerOptions{kRate, EulerConvention{}, std::nullopt}, subject(0.0));
    const auto wobbly = [&](double t) {
      return Eigen::Quaterniond(
          from_rotvec(l.wobble * Eigen::Vector3d(0.05 * std::sin(3.0 * t), 0.04 * std::cos(2.0 * t), 0.0)) *
          from_rotvec(kAxis * (l.speed * t)));
    };
    double next = 0.0;
    for (int n = 0; n < static_cast<int>(test::sanitized(2000, 600)); ++n) {
      const double t = n / kRate;
      if (t + 1e-9 >= next) {
        TargetLine line;
        line.kind = LineKind::orientation;
        line.q = wobbly(t);
        line.omega = kAxis * l.speed;  // the sweep's rate (not the wobble's: corrections across omega)
        (void)f.target(line, t, f.at(t, nullptr));
        next += l.period;
      }
      if (n < l.from || n % l.every != 0) continue;
      ProfilePieces pc;
      if (!f.jerk_stop(t, 1.0, l.a, l.j, 1.0, pc)) continue;
      ++stops;
      const ScaleProfile prof(1.0, 0.0, pc, 0.0);
      const auto check = [&](double u) {
        const ScaleProfile::Point p = prof.at(u);
        const auto [alpha, jerk] = commanded(f.at(t + p.integral, nullptr), p);
        worst_alpha = std::max(worst_alpha, alpha / l.a);
        worst_jerk = std::max(worst_jerk, jerk / l.j);
        ++samples;
        EXPECT_LE(alpha, l.a * (1 + 1e-9)) << "stop at " << t << " u " << u;
        EXPECT_LE(jerk, l.j * (1 + 1e-9)) << "stop at " << t << " u " << u;
      };
      const double T = prof.duration();
      for (int k = 0; k <= kSamples; ++k) check(std::max(1e-9, T * k / kSamples));
      double end = 0.0;
      for (int i = 0; i + 1 < pc.count; ++i) {
        end += pc.duration[i];
        check(end * (1 - 1e-12));
        check(end * (1 + 1e-12));
      }
    }
  }
  std::printf(
      "%d planned stops of a wobbling followed path, %d samples: |alpha| up to %.9f, |jerk| %.9f of the limit\n", stops,
      samples, worst_alpha, worst_jerk);
  // Planned stops: 398 in Release, 34 at the sanitizers' counts (session 10).
  EXPECT_GT(stops, static_cast<int>(test::sanitized(200, 20)));
  EXPECT_GT(worst_jerk, 0.99);  // the stops use the jerk limit
}

// The same check with the stream driven by the loop (its targets applied at the cycles the loop
// polls them, the stop planned from the state at write n's plan time n / rate): a straight
// stream at 2 rad/s with A = 10, J = 100, a stop planned at every 7th write from 0.3 s to 2 s, each
// sampled at 3000 instants and on both sides of every piece end (review10's harness, where the
// remainders of the path's Taylor parts dropped gave 1.0001 J at write 1748).
TEST(Follow, a_planned_stop_of_a_loop_driven_stream_keeps_the_limits_at_every_instant) {
  OnlineConfig config;
  config.max_angular_velocity = 3.0;
  config.max_angular_acceleration = 10.0;
  config.max_angular_jerk = 100.0;
  int stops = 0;
  double worst_jerk = 0.0;
  for (const double period : {0.02, 0.033}) {
    TargetFollower follower(config, SamplerOptions{kRate, EulerConvention{}, std::nullopt}, subject(0.0));
    sim::SimBackend sim;
    test::WatchBackend watch(sim);
    ManualClock clock;
    std::atomic<int> requests{0};
    const std::size_t last = test::sanitized(2005, 800);
    watch.on_write = [&](std::size_t n, const Setpoint&) {
      if (n == last) requests = 1;
      if (n < 300 || n % 7 != 5 || n >= last) return;
      const double tau0 = static_cast<double>(n) / kRate;
      ProfilePieces pc;
      if (!follower.jerk_stop(tau0, 1.0, config.max_angular_acceleration, config.max_angular_jerk, 5.0, pc)) return;
      ++stops;
      const ScaleProfile prof(1.0, 0.0, pc, 0.0);
      const auto check = [&](double u) {
        const ScaleProfile::Point p = prof.at(u);
        const auto [alpha, jerk] = commanded(follower.at(tau0 + p.integral, nullptr), p);
        worst_jerk = std::max(worst_jerk, jerk / config.max_angular_jerk);
        EXPECT_LE(alpha, config.max_angular_acceleration * (1 + 1e-9)) << "write " << n << " u " << u;
        EXPECT_LE(jerk, config.max_angular_jerk * (1 + 1e-9)) << "write " << n << " u " << u;
      };
      const double T = prof.duration();
      for (int k = 0; k <= 3000; ++k) check(std::max(1e-9, T * k / 3000.0));
      double end = 0.0;
      for (int i = 0; i + 1 < pc.count; ++i) {
        end += pc.duration[i];
        check(std::nextafter(end, 0.0));
        check(end);
      }
    };
    class Fast final : public LoopInput {
     public:
      Fast(TargetFollower& f, double period) : f_(f), period_(period) {}
      LoopCommand poll(double time, const Setpoint& due) noexcept override {
        if (time + 1e-9 >= next_) {
          TargetLine line;
          line.kind = LineKind::orientation;
          line.q = from_rotvec(kAxis * (2.0 * time));
          line.omega = 2.0 * kAxis;
          (void)f_.target(line, time, due);
          next_ += period_;
        }
        return {};
      }
      void scale_changing(bool changing) noexcept override { f_.scale_changing(changing); }

     private:
      TargetFollower& f_;
      double period_, next_ = 0.0;
    } stream(follower, period);
    const LoopSetup setup = follow_setup(config, stream, &requests);
    ControlLoop loop(follower, watch, clock, setup);
    (void)loop.run();
  }
  std::printf("%d planned stops of a loop-driven stream at 2 rad/s: |jerk| up to %.9f of the limit\n", stops,
              worst_jerk);
  // Planned stops: 240 in Release, 17 at the sanitizers' counts (session 10).
  EXPECT_GT(stops, static_cast<int>(test::sanitized(200, 10)));
}

TEST(Follow, speed_changes_and_a_stop_of_a_followed_stream_are_certified_and_keep_the_limits) {
  OnlineConfig config;
  config.max_angular_velocity = 3.0;
  config.max_angular_acceleration = 20.0;
  config.max_angular_jerk = 400.0;
  TargetFollower follower(config, SamplerOptions{kRate, EulerConvention{}, std::nullopt}, subject(0.0));
  sim::SimBackend sim;
  test::WatchBackend watch(sim);
  ManualClock clock;
  double change_alpha = 0.0, change_jerk = 0.0, stop_alpha = 0.0, stop_jerk = 0.0;
  watch.on_write = [&](std::size_t n, const Setpoint& sp) {
    const bool stopping = static_cast<double>(n + 1) / kRate > SpeedStream::kTimes[2] + 1e-9;
    (stopping ? stop_alpha : change_alpha) = std::max(stopping ? stop_alpha : change_alpha, sp.alpha.norm());
    (stopping ? stop_jerk : change_jerk) = std::max(stopping ? stop_jerk : change_jerk, sp.jerk.norm());
  };
  SpeedStream stream(follower);
  const LoopSetup setup = follow_setup(config, stream, nullptr);
  ControlLoop loop(follower, watch, clock, setup);
  const RunReport r = loop.run();
  EXPECT_EQ(r.reason, StopReason::stop_command) << r.message;
  EXPECT_TRUE(r.stop_certified);
  EXPECT_FALSE(r.stop_saturated);
  EXPECT_LE(stop_alpha, config.max_angular_acceleration * (1 + 1e-9));
  EXPECT_LE(stop_jerk, config.max_angular_jerk * (1 + 1e-9));
  // During a correction, as above (measured 1.075 x; the norm-bound stop took 1.385 x).
  EXPECT_LE(r.stop_ramp_time, 1.1 * r.stop_minimal_time);
  EXPECT_EQ(r.speed_changes, 2U);
  EXPECT_GT(r.speed_replans, 10U);  // targets arrive every 20 ms while s changes
  EXPECT_EQ(r.speed_changes_certified, 2U);
  EXPECT_EQ(r.speed_replans_uncertified, 0U);
  EXPECT_LE(change_alpha, config.max_angular_acceleration * (1 + 1e-9));
  EXPECT_LE(change_jerk, config.max_angular_jerk * (1 + 1e-9));
  std::printf(
      "followed stream: speed 1 -> 0.3 -> 1 peak |alpha| %.4f (limit %.1f), |jerk| %.2f (limit %.0f), "
      "%llu of 2 changes and %llu of %llu replanned changes certified (%llu targets beyond the reserve); the stop "
      "certified: %.4f s = %.3f x the minimal %.4f s, peak |alpha| %.4f, |jerk| %.2f\n",
      change_alpha, config.max_angular_acceleration, change_jerk, config.max_angular_jerk,
      static_cast<unsigned long long>(r.speed_changes_certified),
      static_cast<unsigned long long>(r.speed_replans - r.speed_replans_uncertified),
      static_cast<unsigned long long>(r.speed_replans),
      static_cast<unsigned long long>(follower.counts().beyond_reserve), r.stop_ramp_time,
      r.stop_ramp_time / r.stop_minimal_time, r.stop_minimal_time, stop_alpha, stop_jerk);
}

// While the rate changes, targets are planned within the reserved limits: from a state on a
// full-limit path (alpha above the reserved half) the generator says `recovering`, whose path may
// exceed them; it is taken and counted (beyond_reserve), and the loop plans the change again on
// that path's own bounds. Every other target's certificate is within the reserved limits. After
// the change the online limits apply again (the reserved ones are not carried over).
TEST(Follow, during_a_speed_change_targets_are_planned_within_the_reserved_limits_and_full_limits_return_after_it) {
  OnlineConfig config;
  config.max_angular_velocity = 3.0;
  config.max_angular_acceleration = 20.0;
  config.max_angular_jerk = 400.0;
  const double share = TargetFollower::kChangeShare;
  int within = 0, beyond = 0;
  for (int k = 1; k <= 40; ++k) {
    TargetFollower f(config, SamplerOptions{kRate, EulerConvention{}, std::nullopt}, subject(0.0));
    TargetLine far;
    far.kind = LineKind::orientation;
    far.q = from_rotvec(kAxis * 2.5);
    ASSERT_TRUE(f.target(far, 0.0, f.at(0.0, nullptr)));
    const double t = 0.005 * k;  // somewhere in its acceleration (|alpha| up to 20)
    f.scale_changing(true);
    TargetLine next = far;
    next.q = from_rotvec(Eigen::Vector3d(0.3, -0.2, 1.0).normalized() * 1.5);
    const auto before = f.counts().beyond_reserve;
    ASSERT_TRUE(f.target(next, t, f.at(t, nullptr))) << k;
    EXPECT_EQ(f.generator().limits().max_jerk, config.max_angular_jerk * share);
    const online::Generator::Certificate& c = f.generator().certificate();
    const bool in = c.alpha <= config.max_angular_acceleration * share * (1 + 1e-9) &&
                    c.jerk <= config.max_angular_jerk * share * (1 + 1e-9) &&
                    c.omega <= config.max_angular_velocity * (1 + 1e-9);
    EXPECT_EQ(f.counts().beyond_reserve, before + (in ? 0 : 1)) << k;  // counted exactly when beyond
    ++(in ? within : beyond);
    // The change is over: the next target is planned within the online limits.
    f.scale_changing(false);
    const double t2 = t + 0.5;
    ASSERT_TRUE(f.target(far, t2, f.at(t2, nullptr)));
    EXPECT_EQ(f.generator().limits().max_jerk, config.max_angular_jerk) << k;
    EXPECT_EQ(f.generator().limits().max_acceleration, config.max_angular_acceleration) << k;
  }
  std::printf("during a change: %d targets planned within the reserved limits, %d beyond them\n", within, beyond);
  EXPECT_GT(within, 0);
  EXPECT_GT(beyond, 0);  // the starts above the reserved alpha are there
}

}  // namespace
}  // namespace rotrax::stream
