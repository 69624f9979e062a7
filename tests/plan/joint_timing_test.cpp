// Joint rate limits in the timing (issue 12 item 4): a pan-tilt path passing within 0.5 degrees of
// the zenith is slowed there, so every joint's rate and acceleration stay within the mount's
// limits at every tick, with no tick clamped for gimbal lock, for every method (bezier: the time
// warp; point-to-point slerp: each segment's trapezoid scaled; c2: its segments stretched); a path
// through the singularity is refused with the reason; position limits stay a refusal.
// Independent of the planner's joint formulas: rates are the sampler's (JointMapping), the
// accelerations central differences of them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <numbers>
#include <string>

#include "../math/test_support.hpp"
#include "rotrax/control/sampler.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax::test {
namespace {

using std::numbers::pi;
constexpr double kDeg = pi / 180.0;
constexpr double kV = 3.0, kA = 20.0;  // joint limits [rad/s], [rad/s^2]

Mount pan_tilt(double max_velocity, double max_acceleration) {
  Mount m;
  m.joints = {
      JointSpec{.name = "pan", .axis = Axis::Z, .max_velocity = max_velocity, .max_acceleration = max_acceleration},
      JointSpec{.name = "tilt", .axis = Axis::Y, .max_velocity = max_velocity, .max_acceleration = max_acceleration}};
  return m;
}

// The line of sight (body x) on the great circle cos(s) e_y + sin(s) (sin d, 0, cos d), which passes
// d [rad] from the zenith at s = 90 degrees; the head's orientation Rz(pan) Ry(tilt), no roll.
PlanRequest zenith_pass(double d, Method method = Method::bezier) {
  PlanRequest r;
  r.method = method;
  r.ends = Ends::rest;
  r.limits.max_angular_velocity = 2.0;
  r.limits.max_angular_acceleration = 8.0;
  for (int deg = 30; deg <= 150; deg += 10) {
    const double s = deg * kDeg;
    const Eigen::Vector3d los =
        std::cos(s) * Eigen::Vector3d::UnitY() + std::sin(s) * Eigen::Vector3d(std::sin(d), 0.0, std::cos(d));
    const double pan = std::atan2(los.y(), los.x()), tilt = -std::asin(std::clamp(los.z(), -1.0, 1.0));
    Waypoint w;
    w.q = Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY());
    r.waypoints.push_back(w);
  }
  return r;
}

constexpr Method kMethods[] = {Method::bezier, Method::slerp, Method::c2};
const char* name(Method m) { return m == Method::bezier ? "bezier" : m == Method::slerp ? "slerp" : "c2"; }

struct JointPeaks {
  double vel = 0.0, acc = 0.0;  // max over joints and ticks of |v| / V and |acc| / A
  double t_vel = 0.0, t_acc = 0.0;
};

// Every tick at 1 kHz: the sampler's joint rates, and their central differences over +-1e-5 s.
JointPeaks every_tick(const Sampler& s) {
  JointPeaks p;
  SampleCursor c(s);
  constexpr double h = 1e-5;
  while (!c.done()) {
    const Setpoint* prev = c.previous();
    const Setpoint before = prev != nullptr ? *prev : s.tick(0, nullptr);
    const Setpoint sp = c.next();
    const Setpoint lo = s.at(sp.t - h, &before), hi = s.at(sp.t + h, &before);
    const double dt = std::min(sp.t + h, s.trajectory().duration()) - std::max(sp.t - h, 0.0);
    for (std::size_t i = 0; i < sp.joint_count; ++i) {
      if (const double v = std::abs(sp.joint_vel[i]) / kV; v > p.vel) {
        p.vel = v;
        p.t_vel = sp.t;
      }
      if (const double a = std::abs(hi.joint_vel[i] - lo.joint_vel[i]) / dt / kA; a > p.acc) {
        p.acc = a;
        p.t_acc = sp.t;
      }
    }
  }
  return p;
}

TEST(JointTiming, a_zenith_pass_keeps_every_joint_within_its_rate_limits_at_every_tick) {
  for (const Method m : kMethods) {
    SCOPED_TRACE(name(m));
    PlanRequest r = zenith_pass(0.3 * kDeg, m);
    r.mount = pan_tilt(kV, kA);
    const Trajectory tr = plan(r);
    const Sampler s(tr, SamplerOptions{.rate_hz = 1000.0, .euler = EulerConvention::ZYX, .mount = r.mount});
    const SampleSurvey sv = survey(s);
    EXPECT_LT(sv.joint_singularity, 0.5 * kDeg);  // the path does pass within 0.5 degrees
    EXPECT_GT(sv.joint_singularity, 0.0);
    EXPECT_EQ(sv.gimbal_lock_ticks, 0u);
    EXPECT_NO_THROW(validate_joints(sv));
    const JointPeaks p = every_tick(s);
    EXPECT_LE(p.vel, 1.0 + 1e-9) << "joint velocity " << p.vel * kV << " rad/s at t = " << p.t_vel;
    EXPECT_LE(p.acc, 1.0 + 1e-6) << "joint acceleration " << p.acc * kA << " rad/s^2 at t = " << p.t_acc;
    // The limits are used: a joint comes close to one (the slow-down is not a blanket crawl).
    EXPECT_GT(std::max(p.vel, p.acc), 0.95);
    // The angular limits still hold (certified by the timing; sampled here).
    EXPECT_LE(sv.peak_omega, 2.0 * (1.0 + 1e-9));
    EXPECT_LE(sv.peak_alpha, 8.0 * (1.0 + 1e-9));
    std::printf("%s: zenith pass at %.3f deg: %.3f s, peak joint velocity %.4f x, acceleration %.4f x the limit\n",
                name(m), sv.joint_singularity / kDeg, tr.duration(), p.vel, p.acc);

    // Without the mount the same path breaks the joint limits near the zenith (so the test can fail;
    // point-to-point slerp rests at the waypoint by the zenith, c2 passes it a little farther out,
    // so they break them less).
    PlanRequest bare = zenith_pass(0.3 * kDeg, m);
    const Sampler fast(plan(bare), SamplerOptions{.rate_hz = 1000.0, .euler = EulerConvention::ZYX, .mount = r.mount});
    const JointPeaks q = every_tick(fast);
    EXPECT_GT(std::max(q.vel, q.acc), m == Method::bezier ? 3.0 : 1.5);
    EXPECT_THROW(validate_joints(fast), PlanError);
    EXPECT_LT(fast.trajectory().duration(), tr.duration());
  }
}

// slerp without an angular acceleration limit keeps constant speed per segment: its segments are
// stretched for the joints' velocity (their acceleration is unbounded at the waypoints, as alpha).
TEST(JointTiming, constant_speed_slerp_keeps_the_joint_velocity_at_every_tick) {
  PlanRequest r = zenith_pass(0.2 * kDeg, Method::slerp);
  r.limits.max_angular_acceleration = 0.0;
  r.mount = pan_tilt(kV, 0.0);
  const Trajectory tr = plan(r);
  EXPECT_FALSE(tr.point_to_point());
  const Sampler s(tr, SamplerOptions{.rate_hz = 1000.0, .euler = EulerConvention::ZYX, .mount = r.mount});
  EXPECT_EQ(survey(s).gimbal_lock_ticks, 0u);
  const JointPeaks p = every_tick(s);
  EXPECT_LE(p.vel, 1.0 + 1e-9) << "t = " << p.t_vel;
  EXPECT_GT(p.vel, 0.95);
  r.mount = std::nullopt;
  EXPECT_LT(plan(r).duration(), tr.duration());
}

// Closer passes, other limits: each joint's velocity or acceleration limit decides somewhere.
TEST(JointTiming, closer_passes_and_other_limits_hold_at_every_tick) {
  struct Case {
    double d_deg, v, a;
  };
  const Case cases[] = {Case{0.1, 3.0, 20.0}, Case{0.45, 1.0, 0.0}, Case{0.2, 0.0, 5.0}, Case{0.06, 5.0, 50.0}};
  // Under ASan (about 10 x slower) the first and the last case only: the CI's time is bounded.
#if defined(__SANITIZE_ADDRESS__)
  const std::size_t step = 3;
#else
  const std::size_t step = 1;
#endif
  for (const Method m : kMethods) {
    for (std::size_t k = 0; k < std::size(cases); k += step) {
      const Case c = cases[k];
      SCOPED_TRACE(name(m));
      PlanRequest r = zenith_pass(c.d_deg * kDeg, m);
      r.mount = pan_tilt(c.v, c.a);
      if (m == Method::c2 && c.d_deg < 0.08) {
        // c2's path leaves the waypoints' great circle between them (a global spline): at 0.06
        // degrees it comes within 1e-3 rad of the zenith, which is refused.
        EXPECT_THROW(
            {
              try {
                (void)plan(r);
              } catch (const PlanError& e) {
                EXPECT_THAT(e.what(), ::testing::HasSubstr("singularity"));
                throw;
              }
            },
            PlanError);
        continue;
      }
      const Trajectory tr = plan(r);
      const Sampler s(tr, SamplerOptions{.rate_hz = 1000.0, .euler = EulerConvention::ZYX, .mount = r.mount});
      EXPECT_EQ(survey(s).gimbal_lock_ticks, 0u) << c.d_deg;
      SampleCursor cur(s);
      double vel = 0.0, acc = 0.0;
      constexpr double h = 1e-5;
      while (!cur.done()) {
        const Setpoint before = cur.previous() != nullptr ? *cur.previous() : s.tick(0, nullptr);
        const Setpoint sp = cur.next();
        const Setpoint lo = s.at(sp.t - h, &before), hi = s.at(sp.t + h, &before);
        const double dt = std::min(sp.t + h, tr.duration()) - std::max(sp.t - h, 0.0);
        for (std::size_t i = 0; i < sp.joint_count; ++i) {
          vel = std::max(vel, std::abs(sp.joint_vel[i]));
          acc = std::max(acc, std::abs(hi.joint_vel[i] - lo.joint_vel[i]) / dt);
        }
      }
      if (c.v > 0.0) {
        EXPECT_LE(vel, c.v * (1.0 + 1e-9)) << c.d_deg;
      }
      if (c.a > 0.0) {
        EXPECT_LE(acc, c.a * (1.0 + 1e-6)) << c.d_deg;
      }
      std::printf("%s: pass at %.2f deg, limits %.3g rad/s %.3g rad/s^2: %.3f s, peaks %.4f rad/s %.4f rad/s^2\n",
                  name(m), c.d_deg, c.v, c.a, tr.duration(), vel, acc);
    }
  }
}

TEST(JointTiming, given_times_are_stretched_for_the_joints_only_with_enforce_stretch) {
  for (const Method m : kMethods) {
    SCOPED_TRACE(name(m));
    PlanRequest r = zenith_pass(0.3 * kDeg, m);
    for (std::size_t i = 0; i < r.waypoints.size(); ++i) r.waypoints[i].t = 0.5 * static_cast<double>(i);
    r.mount = pan_tilt(kV, kA);
    r.limits.enforce = Limits::Enforce::stretch;
    const Trajectory tr = plan(r);
    const Sampler s(tr, SamplerOptions{.rate_hz = 1000.0, .euler = EulerConvention::ZYX, .mount = r.mount});
    EXPECT_EQ(survey(s).gimbal_lock_ticks, 0u);
    const JointPeaks p = every_tick(s);
    EXPECT_LE(p.vel, 1.0 + 1e-9) << "t = " << p.t_vel;
    EXPECT_LE(p.acc, 1.0 + 1e-6) << "t = " << p.t_acc;
    EXPECT_GE(tr.duration(), 6.0);  // never faster than given
    // Without angular limits the joints alone stretch the given times.
    r.limits.max_angular_velocity = r.limits.max_angular_acceleration = 0.0;
    const Trajectory joints_only = plan(r);
    EXPECT_GT(joints_only.duration(), 6.0);
    const JointPeaks pj = every_tick(
        Sampler(joints_only, SamplerOptions{.rate_hz = 1000.0, .euler = EulerConvention::ZYX, .mount = r.mount}));
    EXPECT_LE(pj.vel, 1.0 + 1e-9) << "t = " << pj.t_vel;
    // (slerp without an angular acceleration limit keeps constant speed: its joint acceleration,
    // as alpha, is unbounded at the waypoints.)
    if (m != Method::slerp) {
      EXPECT_LE(pj.acc, 1.0 + 1e-6) << "t = " << pj.t_acc;
    }
    // enforce: error keeps the given times, and plan() refuses them, naming the segment, the joint,
    // the time and the certified peak.
    r.limits.enforce = Limits::Enforce::error;
    try {
      (void)plan(r);
      ADD_FAILURE() << "given times beyond the joint limits were accepted with enforce: error";
    } catch (const PlanError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("segment "));
      EXPECT_THAT(e.what(), ::testing::HasSubstr("reaches a certified peak"));
      EXPECT_THAT(e.what(), ::testing::ContainsRegex("joint '(pan|tilt)'"));
      EXPECT_THAT(e.what(), ::testing::HasSubstr("limits.enforce: stretch"));
      std::printf("%s: %s\n", name(m), e.what());
    }
  }
}

// enforce: error with given times: the joint limits are certified between the ticks and include
// max_acceleration. A pass whose joint velocity stays within max_velocity but whose acceleration
// does not is refused naming the acceleration; the same times with room for it are accepted.
// Then seeded random given-time passes (bezier, c2 and constant-speed slerp, no angular limits:
// the given times are the trajectory): every accepted plan keeps both limits at every tick
// (independent: the sampler's joint rates and their central differences), and every refused one
// breaks a limit at a tick or comes within 0.1 % of one (the certified peak may lie between ticks).
TEST(JointTiming, given_times_with_enforce_error_are_certified_for_joint_velocity_and_acceleration) {
  PlanRequest r = zenith_pass(0.3 * kDeg, Method::bezier);
  r.limits.max_angular_velocity = r.limits.max_angular_acceleration = 0.0;
  for (std::size_t i = 0; i < r.waypoints.size(); ++i) r.waypoints[i].t = 2.0 * static_cast<double>(i);
  const Sampler bare(plan(r),
                     SamplerOptions{.rate_hz = 1000.0, .euler = EulerConvention::ZYX, .mount = pan_tilt(0.0, 0.0)});
  const JointPeaks p0 = every_tick(bare);
  // A velocity limit with room, an acceleration limit below the pass's peak.
  r.mount = pan_tilt(1.5 * p0.vel * kV, 0.5 * p0.acc * kA);
  try {
    (void)plan(r);
    ADD_FAILURE() << "accepted: peak joint acceleration " << p0.acc * kA << " above " << 0.5 * p0.acc * kA;
  } catch (const PlanError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("certified peak acceleration"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("max_acceleration"));
    std::printf("%s\n", e.what());
  }
  r.mount = pan_tilt(1.5 * p0.vel * kV, 1.5 * p0.acc * kA);
  EXPECT_NO_THROW((void)plan(r));

  Random rnd;
  const auto count = static_cast<std::size_t>(env_or("ROTRAX_TEST_COUNT", sanitized(60, 8)));
  std::size_t accepted = 0, refused = 0;
  for (std::size_t c = 0; c < count; ++c) {
    const Method m = kMethods[c % 3];
    PlanRequest q = zenith_pass(rnd.uniform(0.2, 10.0) * kDeg, m);
    q.limits = Limits{};
    const double step = std::exp(rnd.uniform(std::log(0.1), std::log(4.0)));
    for (std::size_t i = 0; i < q.waypoints.size(); ++i) q.waypoints[i].t = step * static_cast<double>(i);
    q.mount = pan_tilt(kV, m == Method::slerp ? 0.0 : kA);  // slerp: its joint acceleration steps at waypoints
    const bool check_acc = m != Method::slerp;
    try {
      const Trajectory tr = plan(q);
      ++accepted;
      const JointPeaks p =
          every_tick(Sampler(tr, SamplerOptions{.rate_hz = 1000.0, .euler = EulerConvention::ZYX, .mount = q.mount}));
      EXPECT_LE(p.vel, 1.0 + 1e-9) << "case " << c << " seed " << rnd.seed() << " t = " << p.t_vel;
      if (check_acc) {
        EXPECT_LE(p.acc, 1.0 + 1e-6) << "case " << c << " seed " << rnd.seed() << " t = " << p.t_acc;
      }
    } catch (const PlanError& e) {
      ++refused;
      EXPECT_THAT(e.what(), ::testing::HasSubstr("certified peak")) << e.what();
      PlanRequest unchecked = q;
      unchecked.mount = std::nullopt;
      const JointPeaks p = every_tick(
          Sampler(plan(unchecked), SamplerOptions{.rate_hz = 1000.0, .euler = EulerConvention::ZYX, .mount = q.mount}));
      EXPECT_GT(std::max(p.vel, check_acc ? p.acc : 0.0), 0.999)
          << "case " << c << " seed " << rnd.seed() << ": refused, but every tick is within the limits: " << e.what();
    }
  }
  std::printf("%zu given-time passes: %zu accepted, %zu refused\n", count, accepted, refused);
  EXPECT_GT(accepted, count / 10);
  EXPECT_GT(refused, count / 10);
}

TEST(JointTiming, a_path_through_the_singularity_is_refused_with_the_reason) {
  for (const Method m : kMethods) {
    SCOPED_TRACE(name(m));
    // The line of sight over the zenith in the x-z plane: tilt through -90 degrees.
    PlanRequest r = zenith_pass(0.3 * kDeg, m);
    r.waypoints.clear();
    for (int deg = -30; deg >= -150; deg -= 30) {
      Waypoint w;
      w.q = Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitY());
      r.waypoints.push_back(w);
    }
    r.mount = pan_tilt(kV, 0.0);
    try {
      (void)plan(r);
      ADD_FAILURE() << "a path through the zenith was planned";
    } catch (const PlanError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("singularity"));
      EXPECT_THAT(e.what(), ::testing::HasSubstr("joint 'tilt'"));
      EXPECT_THAT(e.what(), ::testing::HasSubstr("segment "));
      std::printf("%s: %s\n", name(m), e.what());
    }
    // Without joint rate limits nothing changes: planned, rates damped and flagged near the zenith.
    r.mount = pan_tilt(0.0, 0.0);
    EXPECT_NO_THROW((void)plan(r));
  }
}

TEST(JointTiming, position_limits_stay_a_refusal) {
  PlanRequest r = zenith_pass(0.3 * kDeg);
  r.mount = pan_tilt(kV, kA);
  r.mount->joints[1].min = -1.0;  // tilt reaches -89.7 degrees
  const Sampler s(plan(r), SamplerOptions{.rate_hz = 1000.0, .euler = EulerConvention::ZYX, .mount = r.mount});
  try {
    validate_joints(s);
    FAIL() << "a path beyond a position limit passed";
  } catch (const PlanError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("joint 'tilt' would leave its limits"));
  }
}

}  // namespace
}  // namespace rotrax::test
