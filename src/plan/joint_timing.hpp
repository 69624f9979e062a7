// Joint rate limits in the time warp (issue 12 item 4). Private to src/plan.
//
// A mount's joints are the angles of its axis chain (JointMapping::chain(), rotating axes A, B, C;
// a 2-joint mount completes it with the remaining axis and drops the third angle). With the
// chain's Jacobian J(e) (columns c0 = e_A, c1 = R_A(e1) e_B, c2 = R_A(e1) R_B(e2) e_C,
// euler_rate_jacobian) omega = J de, and differentiating the columns (c0 is fixed, c1 turns with
// de1 c0, c2 with de1 c0 + de2 c1):
//   de  = J^-1 omega,
//   dde = J^-1 (alpha - de1 de2 (c0 x c1) - de3 (de1 c0 + de2 c1) x c2),
// for any parameter (plan seconds, or the geometry's nominal seconds). Joint i moves at sign_i de_i.
// On the warp (time_warp.hpp, x = (dtau/dt)^2 linear in tau on a grid interval, k = d2tau/dt2):
//   joint velocity     v_g sqrt(x)          (v_g: de per nominal second)
//   joint acceleration a_g x + v_g k        (a_g: dde per nominal second^2)
// so |v| <= V is v_g^2 x <= V^2 and |acc| <= A is two lines in x, both linear in (x_i, x_i+1).
// They are imposed at collocation points of every grid interval. This is not a certificate: what
// is certified is the angular limits (time_warp.cpp); the joint limits are then checked by
// sampling the warped trajectory at points between the collocation points, and a grid interval
// where a sample exceeds a limit is tightened by the excess and the map replanned.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include <Eigen/Geometry>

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

// Whether trajectory tr (not warped) keeps the joints' rate limits at samples of K equal parts of
// every segment (more near the singularity), to within the check's slack. Throws PlanError as
// below when a sample is within kGimbalLockMargin of the singularity.
[[nodiscard]] bool joints_within(const Trajectory& tr, const JointRateLimits& joints, std::size_t k);

// The time map of bezier geometry g under the angular limits (plan_time_map's w, a, max_rate, k)
// and the joints' rate limits, checked at every grid interval's samples to limit * (1 + 1e-9).
// nullopt when plan_time_map has none. Throws PlanError naming the segment when the path comes
// within kGimbalLockMargin of the chain's singularity (no timing bounds the joint rates there) or
// the check does not pass after the tightening rounds.
[[nodiscard]] std::optional<TimeMap> plan_joint_time_map(const Trajectory& g, double w, double a, double max_rate,
                                                         std::size_t k, const JointRateLimits& joints);

}  // namespace rotrax
