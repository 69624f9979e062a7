// Fixed-rate sampling of a trajectory into setpoints: t_k = k / rate_hz (no accumulated drift),
// the last tick lands exactly on the trajectory's duration. Euler angles are unwrapped against
// the previous setpoint (SampleCursor threads it); joints come from the mount.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rotrax/control/joint_mapping.hpp"
#include "rotrax/control/mount.hpp"
#include "rotrax/hal/command.hpp"
#include "rotrax/math/euler.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {

struct SamplerOptions {
  double rate_hz = 1000.0;     // [Hz]
  EulerConvention euler{};     // convention of Setpoint::euler
  std::optional<Mount> mount;  // joints in Setpoint::joint_pos / joint_vel
};

// Invariant: owns its trajectory (shared and immutable), so a sampler is safe to hold and to copy:
// `Sampler s(plan(request), {})` keeps the planned trajectory alive, and copies share it.
class Sampler {
 public:
  // Takes the trajectory (a temporary moves in, an lvalue is copied) or shares one. Throws
  // std::invalid_argument for a null trajectory, a rate that is not finite and > 0 or a mount
  // JointMapping refuses.
  Sampler(Trajectory trajectory, SamplerOptions options);
  Sampler(std::shared_ptr<const Trajectory> trajectory, SamplerOptions options);

  // Ticks 0 .. tick_count()-1: all k with k / rate_hz < duration, then one tick at the duration.
  [[nodiscard]] std::size_t tick_count() const noexcept { return ticks_ + 1; }
  // k / rate_hz [s]; the last tick (and any k beyond it) is exactly the duration.
  [[nodiscard]] double tick_time(std::size_t k) const noexcept;

  // The setpoint at time t [s] (clamped to [0, duration]). With `previous` (the setpoint before,
  // usually the previous tick) Euler angles and joints are the equivalents nearest to it (no
  // 2 pi jumps, multi-turn continuity); without it, principal ranges (joints shifted by whole
  // turns into their limits where possible). Never NaN or infinite; near gimbal lock the rates
  // are clamped and `gimbal_lock` is set. No allocation.
  [[nodiscard]] Setpoint at(double t, const Setpoint* previous) const noexcept;
  // at(tick_time(k), previous).
  [[nodiscard]] Setpoint tick(std::size_t k, const Setpoint* previous) const noexcept {
    return at(tick_time(k), previous);
  }

  [[nodiscard]] const Trajectory& trajectory() const noexcept { return *trajectory_; }
  [[nodiscard]] const std::shared_ptr<const Trajectory>& shared_trajectory() const noexcept { return trajectory_; }
  [[nodiscard]] const SamplerOptions& options() const noexcept { return options_; }
  // The mount's mapping, if there is a mount.
  [[nodiscard]] const std::optional<JointMapping>& joints() const noexcept { return joints_; }

 private:
  std::shared_ptr<const Trajectory> trajectory_;  // never null
  SamplerOptions options_;
  std::optional<JointMapping> joints_;
  std::size_t ticks_ = 0;  // number of ticks strictly before the duration
};

// The setpoint of state `s` at time t [s]: what Sampler::at does with its trajectory's state (sign
// continuity, Euler angles nearest `previous`, Euler rates, joints from `joints` when not null). Also
// used by sources that are not a planned trajectory (the target follower). No allocation.
[[nodiscard]] Setpoint to_setpoint(double t, const State& s, EulerConvention euler, const JointMapping* joints,
                                   const Setpoint* previous) noexcept;

// Walks a sampler's ticks in order and threads `previous` (Euler and joint continuity) for the
// caller. Points to the sampler, which must outlive it: a temporary sampler does not compile.
// No allocation.
class SampleCursor {
 public:
  explicit SampleCursor(const Sampler& sampler) noexcept : sampler_(&sampler) {}
  explicit SampleCursor(const Sampler&&) = delete;

  // True once every tick was returned by next().
  [[nodiscard]] bool done() const noexcept { return next_ >= sampler_->tick_count(); }
  // The tick next() returns.
  [[nodiscard]] std::size_t index() const noexcept { return next_; }
  // Tick index(), continuous with the setpoint returned before (the last tick again once done).
  [[nodiscard]] Setpoint next() noexcept;
  // The setpoint at any time t [s], continuous with the one returned before; next() goes on from
  // where it was.
  [[nodiscard]] Setpoint at(double t) noexcept;
  // The setpoint returned last, or nullptr before the first.
  [[nodiscard]] const Setpoint* previous() const noexcept { return started_ ? &previous_ : nullptr; }
  // Back to tick 0, no previous setpoint.
  void reset() noexcept {
    next_ = 0;
    started_ = false;
  }

 private:
  const Sampler* sampler_;
  std::size_t next_ = 0;
  Setpoint previous_{};
  bool started_ = false;
};

// Per-joint extremes over all ticks.
struct JointSurvey {
  std::string name;
  double min_pos = 0.0, t_min = 0.0;                         // [rad], [s]
  double max_pos = 0.0, t_max = 0.0;                         // [rad], [s]
  double peak_vel = 0.0, t_peak_vel = 0.0;                   // |velocity| [rad/s], [s] (outside gimbal lock)
  double peak_command_vel = 0.0, t_peak_command_vel = 0.0;   // |velocity| over every tick, gimbal lock included
  double limit_min = 0.0, limit_max = 0.0, limit_vel = 0.0;  // from the mount (0 vel = none)
};

// What sampling every tick shows: the figures `rotrax check` prints and validate_joints() uses.
struct SampleSurvey {
  double duration = 0.0;  // [s]
  std::size_t ticks = 0;
  double peak_omega = 0.0, t_peak_omega = 0.0;  // [rad/s], [s]
  double omega_start = 0.0, omega_end = 0.0;    // |omega| at the first and last tick [rad/s]
  double peak_alpha = 0.0, t_peak_alpha = 0.0;  // [rad/s^2], [s]
  double peak_jerk = 0.0, t_peak_jerk = 0.0;    // [rad/s^3], [s] (method c2; else 0)
  // Closest approach to a singularity of the Euler convention / the joint chain (the middle angle's
  // distance from its singular value) [rad], and when.
  double euler_singularity = 0.0, t_euler_singularity = 0.0;
  double joint_singularity = 0.0, t_joint_singularity = 0.0;
  std::size_t gimbal_lock_ticks = 0;                // ticks with Setpoint::gimbal_lock
  double first_gimbal_lock_t = -1.0;                // [s], -1: none
  double max_residual = 0.0, t_max_residual = 0.0;  // 2-axis mounts: dropped rotation [rad]
  std::size_t non_finite_ticks = 0;                 // ticks with a NaN or infinite figure in the setpoint
  double first_non_finite_t = -1.0;                 // [s], -1: none
  std::vector<JointSurvey> joints;
};

// Samples every tick (each against the previous one). Allocates only the result.
[[nodiscard]] SampleSurvey survey(const Sampler& sampler);

// Refuses a plan that would leave a joint's position limits, or its velocity limit outside gimbal
// lock, or command a joint faster than bounds::kMaxJointVelocity at any tick, or has a non-finite
// figure at any tick: throws PlanError naming the joint, the time and the value. Call before
// anything runs.
void validate_joints(const Sampler& sampler);
void validate_joints(const SampleSurvey& survey);

}  // namespace rotrax
