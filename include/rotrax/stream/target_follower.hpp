// Following a stream of orientation targets and plans (issue 14): a SetpointSource whose motion
// is a sequence of pieces, each replacing the last from the commanded state:
//  - a target: the online generator's trajectory (rotrax/online/generator.hpp), replanned from the
//    state in force each time a target takes effect;
//  - a plan (the job's own at the start, or a `plan,FILE` line's, loaded off the loop by a
//    PlanStore): the generator first brings the state in force to the plan's first state (q and
//    omega, alpha 0) within the online limits, then the plan runs as planned, then a second
//    generator piece brings its end to rest at its last waypoint.
// Plan time is the loop's (TimeScale): a replan at plan time tau0 starts the new piece there, so
// the hand-off is the generator's (the state replanned from is the old piece's at tau0: |dq| ~1e-15
// rad, |d omega| ~1e-14 rad/s, |d alpha| ~1e-12 rad/s^2). At the junction from the approach to the
// plan, q and omega meet to the generator's precision and alpha steps from 0 to the plan's first
// alpha (0 for c2 with ends rest or natural), as when the plan starts a job.
// Setpoints are built like the planned path's (to_setpoint), so the loop streams them the same way.
// The motion is open-ended: duration() is bounds::kMaxDuration; finished() says when the last
// piece is over. A target whose joints leave the mount's position limits is refused or clamped
// (OnlineConfig), a target or plan the generator cannot certify is refused (the motion goes on),
// and all of it is counted. Everything here runs on the loop's thread; no allocation after
// construction.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "rotrax/control/joint_mapping.hpp"
#include "rotrax/control/loop.hpp"
#include "rotrax/control/sampler.hpp"
#include "rotrax/control/sampler_source.hpp"
#include "rotrax/online/generator.hpp"
#include "rotrax/stream/online_config.hpp"
#include "rotrax/stream/plan_store.hpp"
#include "rotrax/stream/stream_input.hpp"

namespace rotrax::stream {

struct FollowCounts {
  std::uint64_t replans = 0;
  std::uint64_t refused_limits = 0;  // outside the joint limits, refused
  std::uint64_t clamped = 0;         // outside the joint limits, clamped into them
  std::uint64_t failed = 0;          // the generator refused the input (invalid_input)
  std::uint64_t uncertified = 0;     // targets the generator could not certify within the limits (refused:
                                     // the previous trajectory goes on)
  std::uint64_t plans = 0;           // plans spliced in (`plan,` lines)
  std::uint64_t beyond_reserve = 0;  // targets and plans taken while the rate changed whose path is not
                                     // within the reserved limits (TargetFollower::kChangeShare)
  std::uint64_t plans_refused = 0;   // `plan,` lines refused: not loaded, or no certified approach
  std::int64_t peak_replan_ns = 0;   // [ns] the longest update() (steady clock)
};

class TargetFollower final : public SetpointSource, public TargetSink {
 public:
  // Holds `start` until the first target. `plans`: where `plan,` lines were loaded (nullptr: they
  // are refused); not owned. Throws std::invalid_argument for bad limits.
  TargetFollower(const OnlineConfig& config, const SamplerOptions& options, const Eigen::Quaterniond& start,
                 const PlanStore* plans = nullptr);
  // Runs `initial` (the job's plan) from its start, then brings it to rest at its end, until the
  // first target. Throws std::invalid_argument when that stop cannot be certified.
  TargetFollower(const OnlineConfig& config, const SamplerOptions& options, Sampler initial,
                 const PlanStore* plans = nullptr);

  [[nodiscard]] double duration() const noexcept override;
  [[nodiscard]] Setpoint at(double t, const Setpoint* previous) const noexcept override;
  // The current pieces' certified peaks over [t0, t1]: online::Generator::bounds on the generator
  // pieces (its proofs on the parts of its trajectory in the window, and the target's own rate
  // after it), SamplerSource::rate_bounds on a plan piece (found off the loop when it was loaded),
  // the largest over the pieces the window meets. A
  // followed target replaces the path ahead: the loop then plans a change in progress again
  // (LoopCommand::replanned), so every change is planned on the bounds of the path it runs on.
  [[nodiscard]] bool rate_bounds(double t0, double t1, RateBounds& out) const noexcept override;
  // The end of the generator piece in force (after it: the target's own motion, or the plan), the
  // plan's end, or the end of the way to rest after it.
  [[nodiscard]] double next_piece(double t) const noexcept override;
  // A stop with a jerk limit along the followed path, planned and proved with the directions of the
  // path's own omega, alpha and jerk (control_detail::jerk_stop on the pieces of the generator
  // piece in force: follower_jerk_stop.cpp); on a plan piece, the plan's own (SamplerSource).
  [[nodiscard]] bool jerk_stop(double tau0, double s0, double a_max, double j_max, double t_max,
                               ProfilePieces& out) const noexcept override;
  [[nodiscard]] bool target(const TargetLine& line, double time, const Setpoint& due) noexcept override;
  // While the loop changes the rate of plan time, targets are followed within kChangeShare of the
  // acceleration and jerk limits: the rest is the change's (a time-optimal path toward each target
  // would leave it none, and every target replans the change on the new path's bounds). A target
  // or plan whose path cannot stay within them (a start above them: `recovering`) is still taken
  // and counted (beyond_reserve); the loop plans the change again on that path's own bounds, and
  // says whether that replan is certified (RunReport::speed_replans_uncertified).
  void scale_changing(bool changing) noexcept override { changing_ = changing; }
  // The reserved limits: the paths of targets followed during a change, except beyond_reserve.
  [[nodiscard]] bool replan_envelope(RateBounds& out) const noexcept override;
  static constexpr double kChangeShare = 0.5;
  // The last target is reached at plan time tau (the generator's trajectory has ended there).
  [[nodiscard]] bool finished(double tau) const noexcept override;

  [[nodiscard]] const FollowCounts& counts() const noexcept { return counts_; }
  // The plan piece in force: plan time [s] its t = 0 runs at and its end; nullopt for a target piece.
  struct PlanWindow {
    double start = 0.0, end = 0.0;
  };
  [[nodiscard]] std::optional<PlanWindow> plan_window() const noexcept {
    if (plan_ == nullptr) return std::nullopt;
    return PlanWindow{plan_start_, plan_end_};
  }
  [[nodiscard]] const online::Generator& generator() const noexcept { return pieces_[active_]; }

 private:
  // The target's orientation inside the joint limits: false when refused.
  bool within_limits(Eigen::Quaterniond& q, const Setpoint& due) noexcept;
  // The commanded state at plan time t (world frame).
  [[nodiscard]] State state(double t) const noexcept;
  bool follow(const TargetLine& line, const Setpoint& due) noexcept;
  bool splice(const SamplerSource& plan, double tau) noexcept;

  OnlineConfig config_;
  SamplerOptions options_;
  std::optional<JointMapping> joints_;
  // The target piece, or a plan piece's approach: planned within the online limits ([0]) or, while
  // the rate changes, within the reserved ones ([1]); active_ holds the piece in force.
  std::array<online::Generator, 2> pieces_;
  int active_ = 0;
  bool changing_ = false;                 // the loop is changing the rate of plan time
  online::Generator tail_;                // a plan piece's way to rest after its end
  double origin_ = 0.0;                   // [s] plan time of the last update of the piece in force
  const SamplerSource* plan_ = nullptr;   // the plan piece's plan; nullptr: a target piece
  double plan_start_ = 0.0;               // [s] plan time its t = 0 runs at
  double plan_end_ = 0.0;                 // [s] plan time of its end, where tail_ starts
  std::optional<SamplerSource> initial_;  // the job's plan, when it started the run
  const PlanStore* plans_ = nullptr;
  FollowCounts counts_;
};

}  // namespace rotrax::stream
