// Joint rate limits in the timing (issue 12 item 4). Private to src/plan.
//
// A mount's joints are the angles of its axis chain (JointMapping::chain(), rotating axes A, B, C;
// a 2-joint mount completes it with the remaining axis and drops the third angle). With the
// chain's Jacobian J(e) (columns c0 = e_A, c1 = R_A(e1) e_B, c2 = R_A(e1) R_B(e2) e_C,
// euler_rate_jacobian) omega = J de, and differentiating the columns (c0 is fixed, c1 turns with
// de1 c0, c2 with de1 c0 + de2 c1):
//   de  = J^-1 omega,
//   dde = J^-1 (alpha - de1 de2 (c0 x c1) - de3 (de1 c0 + de2 c1) x c2),
// for any parameter (plan seconds, or the geometry's nominal seconds). Joint i moves at sign_i de_i.
// Certified bounds of both over a piece of path: joint_bounds.hpp (the same map in interval
// arithmetic, from enclosures of c2, omega and alpha) and joint_certify.cpp (the pieces).
// Their use in the timing, per method:
//   - bezier (time warp, time_warp.hpp; x = (dtau/dt)^2 linear in tau on a grid interval,
//     k = d2tau/dt2): joint velocity v_g sqrt(x), acceleration a_g x + v_g k (v_g, a_g: de, dde per
//     nominal second), so |v| <= V is v_g^2 x <= V^2 and |acc| <= A two lines in x, imposed at
//     collocation points of every grid interval slightly below the limits; then every grid
//     interval is certified (warped_joint_ratio), and one that is not gets its lines tightened by
//     the certified bound and the map is planned again;
//   - slerp, c2 (whole segments, or the whole plan): scaling time by s divides its joint rates by s and
//     their accelerations by s^2 (both terms of dde are quadratic in the rates), so the certified
//     ratio max(|v| / V, sqrt(|acc| / A)) is what a segment's time, or c2's whole plan, is
//     multiplied by (plan.cpp, plan_p2p.cpp).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "joint_bounds.hpp"
#include "rotrax/control/mount.hpp"
#include "rotrax/math/euler.hpp"
#include "rotrax/plan/time_warp.hpp"

namespace rotrax {

class Trajectory;

// The rate limits of a mount's joints (0: none) and its chain.
struct JointRateLimits {
  EulerConvention chain{};
  std::size_t joints = 0;
  std::array<double, 3> velocity{}, acceleration{};
  std::array<std::string, 3> name;
};
// nullopt when no joint has a velocity or acceleration limit.
[[nodiscard]] std::optional<JointRateLimits> joint_rate_limits(const Mount& mount);

// de and dde of the chain at orientation q with angular velocity omega and acceleration alpha (see
// the top). false within kGimbalLockMargin of the chain's singularity (sine: its singularity sine).
struct ChainRates {
  Eigen::Vector3d rate = Eigen::Vector3d::Zero(), accel = Eigen::Vector3d::Zero();
  double sine = 1.0;
};
[[nodiscard]] bool chain_rates(EulerConvention chain, const Eigen::Quaterniond& q, const Eigen::Vector3d& omega,
                               const Eigen::Vector3d& alpha, ChainRates& out) noexcept;

// The certified ratio max over joints of |rate| / V and sqrt(|acceleration| / A) on segment n of an
// unwarped trajectory (any method), and on grid interval i of time map m over geometry g (an
// unwarped bezier, or a warped trajectory: its geometry), joint_bounds::certify_ratio's contract
// (u: the segment's or grid interval's own parameter).
[[nodiscard]] joint_bounds::RatioResult segment_joint_ratio(const Trajectory& tr, std::size_t n,
                                                            const JointRateLimits& joints,
                                                            const joint_bounds::RatioQuery& query);
[[nodiscard]] joint_bounds::RatioResult warped_joint_ratio(const Trajectory& g, const TimeMap& m, std::size_t i,
                                                           const JointRateLimits& joints,
                                                           const joint_bounds::RatioQuery& query);

// What the timing scales segment n of tr by for its joints: the certified ratio (<= 1: within
// the limits, to 1e-3 where it binds). Throws PlanError naming the segment when the path comes
// within kGimbalLockMargin of the chain's singularity (no timing bounds the joint rates there),
// or when the bound cannot be certified.
[[nodiscard]] double joint_scale(const Trajectory& tr, std::size_t n, const JointRateLimits& joints);

// Whether trajectory tr (not warped) keeps the joints' rate limits on every segment (certified).
// Throws as joint_scale.
[[nodiscard]] bool joints_within(const Trajectory& tr, const JointRateLimits& joints);

// Given times with enforce: error: the first segment of tr (not warped) whose joints are not
// certified within their max_velocity / max_acceleration (to 1e-9), with the joint and the rate
// that is largest where the certified search attained its peak (value: |rate| or |acceleration|
// there, limit: that joint's) and the ratio's certified bound max(|v| / V, sqrt(|acc| / A));
// nullopt when every segment is within. Throws as joint_scale near the singularity.
struct JointBreach {
  std::size_t segment = 0, joint = 0;
  bool acceleration = false;
  double t = 0.0, value = 0.0, limit = 0.0, bound = 0.0;
};
[[nodiscard]] std::optional<JointBreach> joint_breach(const Trajectory& tr, const JointRateLimits& joints);

// The time map of bezier geometry g under the angular limits (plan_time_map's w, a, max_rate, k)
// and the joints' rate limits, certified on every grid interval to the limits. nullopt when
// plan_time_map has none. Throws PlanError naming the segment when the path comes within
// kGimbalLockMargin of the chain's singularity or the certificate does not pass after the
// tightening rounds.
[[nodiscard]] std::optional<TimeMap> plan_joint_time_map(const Trajectory& g, double w, double a, double max_rate,
                                                         std::size_t k, const JointRateLimits& joints);

}  // namespace rotrax
