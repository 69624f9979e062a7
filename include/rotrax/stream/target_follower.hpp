// Following a stream of orientation targets (issue 14): a SetpointSource whose plan is the online
// generator's current trajectory (rotrax/online/generator.hpp), replanned from the commanded state
// each time a target takes effect, and the TargetSink that receives those targets from the stream.
// Plan time is the loop's (TimeScale): a replan at plan time tau0 makes at(tau) = generator(tau -
// tau0), so the hand-off is the generator's (the state replanned from is the old trajectory's at
// tau0). Its setpoints are built like the planned path's (Euler angles nearest the previous, Euler
// rates, joints from the mount), so the loop streams them the same way. The plan is open-ended:
// duration() is bounds::kMaxDuration; finished() says when the last target is reached.
// A target whose joints leave the mount's position limits is refused or clamped (OnlineConfig), and
// counted. Everything here runs on the loop's thread; no allocation after construction.
#pragma once

#include <cstdint>
#include <optional>

#include "rotrax/control/joint_mapping.hpp"
#include "rotrax/control/loop.hpp"
#include "rotrax/control/sampler.hpp"
#include "rotrax/online/generator.hpp"
#include "rotrax/stream/online_config.hpp"
#include "rotrax/stream/stream_input.hpp"

namespace rotrax::stream {

struct FollowCounts {
  std::uint64_t replans = 0;
  std::uint64_t refused_limits = 0;  // outside the joint limits, refused
  std::uint64_t clamped = 0;         // outside the joint limits, clamped into them
  std::uint64_t failed = 0;          // the generator refused the input (invalid_input)
  std::uint64_t uncertified = 0;     // replans the generator could not certify (followed anyway)
  std::int64_t peak_replan_ns = 0;   // [ns] the longest update() (steady clock)
};

class TargetFollower final : public SetpointSource, public TargetSink {
 public:
  // Holds `start` until the first target. Throws std::invalid_argument for bad limits.
  TargetFollower(const OnlineConfig& config, const SamplerOptions& options, const Eigen::Quaterniond& start);

  [[nodiscard]] double duration() const noexcept override;
  [[nodiscard]] Setpoint at(double t, const Setpoint* previous) const noexcept override;
  [[nodiscard]] bool target(const TargetLine& line, double time, const Setpoint& due) noexcept override;
  // The last target is reached at plan time tau (the generator's trajectory has ended there).
  [[nodiscard]] bool finished(double tau) const noexcept override;

  [[nodiscard]] const FollowCounts& counts() const noexcept { return counts_; }
  [[nodiscard]] const online::Generator& generator() const noexcept { return generator_; }

 private:
  // The target's orientation inside the joint limits: false when refused.
  bool within_limits(Eigen::Quaterniond& q, const Setpoint& due) noexcept;

  OnlineConfig config_;
  SamplerOptions options_;
  std::optional<JointMapping> joints_;
  online::Generator generator_;
  double origin_ = 0.0;  // [s] plan time of the last update
  FollowCounts counts_;
};

}  // namespace rotrax::stream
