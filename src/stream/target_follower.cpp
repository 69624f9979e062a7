// Following orientation targets with the online generator (rotrax/stream/target_follower.hpp).
#include "rotrax/stream/target_follower.hpp"

#include <algorithm>
#include <chrono>

#include "rotrax/math/euler.hpp"
#include "rotrax/plan/bounds.hpp"

namespace rotrax::stream {

TargetFollower::TargetFollower(const OnlineConfig& config, const SamplerOptions& options,
                               const Eigen::Quaterniond& start)
    : config_(config),
      options_(options),
      generator_(online::Limits{config.max_angular_velocity, config.max_angular_acceleration, config.max_angular_jerk}) {
  if (options_.mount) joints_.emplace(*options_.mount);
  State rest;
  rest.q = start.normalized();
  (void)generator_.update(rest, online::Target{rest.q, Eigen::Vector3d::Zero()});
}

double TargetFollower::duration() const noexcept { return bounds::kMaxDuration; }

Setpoint TargetFollower::at(double t, const Setpoint* previous) const noexcept {
  return to_setpoint(t, generator_.at(t - origin_), options_.euler, joints_ ? &*joints_ : nullptr, previous);
}

bool TargetFollower::finished(double tau) const noexcept { return tau - origin_ >= generator_.duration(); }

// A joint chain's forward map (the inverse of JointMapping::solve): angle = (joint - offset) / sign
// per joint, the orientation from_euler of the angles in the chain's convention; a 2-joint mount's
// third angle is 0 (the rotation it drops).
bool TargetFollower::within_limits(Eigen::Quaterniond& q, const Setpoint& due) noexcept {
  if (!joints_) return true;
  const std::size_t n = joints_->size();
  const double* prev = due.joint_count == n ? due.joint_pos.data() : nullptr;
  const JointSolution sol = joints_->solve(q, Eigen::Vector3d::Zero(), prev);
  const Mount& m = joints_->mount();
  bool inside = true;
  Eigen::Vector3d angles = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const JointSpec& j = m.joints[i];
    const double clamped = std::clamp(sol.pos[i], j.min, j.max);
    inside = inside && clamped == sol.pos[i];
    angles[static_cast<Eigen::Index>(i)] = (clamped - j.offset) / j.sign;
  }
  if (inside) return true;
  if (config_.out_of_limits == OutOfLimits::refuse) {
    ++counts_.refused_limits;
    return false;
  }
  q = from_euler(angles, joints_->chain());
  ++counts_.clamped;
  return true;
}

bool TargetFollower::target(const TargetLine& line, double /*time*/, const Setpoint& due) noexcept {
  if (line.kind != LineKind::orientation) return false;  // plan splicing: not in this version
  online::Target goal{line.q, line.omega};
  if (!within_limits(goal.q, due)) return false;
  // The plan-time state in force: the current trajectory at the plan time of the command due.
  const State current = generator_.at(due.t - origin_);
  const auto t0 = std::chrono::steady_clock::now();
  const online::Result r = generator_.update(current, goal);
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
  counts_.peak_replan_ns = std::max<std::int64_t>(counts_.peak_replan_ns, ns);
  if (r == online::Result::invalid_input) {
    ++counts_.failed;
    return false;
  }
  if (r == online::Result::uncertified) ++counts_.uncertified;
  origin_ = due.t;
  ++counts_.replans;
  return true;
}

}  // namespace rotrax::stream
