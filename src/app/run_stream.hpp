// The target stream of `rotrax run --targets SOURCE` (issue 14), as `rotrax run` wires it: the
// reader, the loop input, and with `online.follow` the target follower (the run's setpoint source)
// and, with `online.allow_plan`, the store `plan,` lines are loaded into; then the stream's figures
// for the summary and the report.
#pragma once

#include <memory>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "rotrax/config/job.hpp"
#include "rotrax/stream/plan_store.hpp"
#include "rotrax/stream/stream_input.hpp"
#include "rotrax/stream/target_follower.hpp"
#include "rotrax/stream/target_reader.hpp"

namespace rotrax::app {

// What the summary and the report count (null pointers: no stream, or no follower).
struct TargetFigures {
  const stream::ReaderCounts* reader = nullptr;
  const stream::StreamCounts* input = nullptr;
  const stream::FollowCounts* follow = nullptr;
  const stream::PlanCounts* plans = nullptr;
};

// Declared in this order so the store outlives the reader (which loads into it) and both outlive
// the follower's use of them.
struct RunStream {
  std::unique_ptr<stream::PlanStore> plans;
  std::unique_ptr<stream::TargetReader> reader;
  std::unique_ptr<stream::StreamInput> input;
  stream::TargetFollower* follower = nullptr;  // owned by `source` until the runner takes it
  std::unique_ptr<SetpointSource> source;      // the follower; null when the job's plan is run

  // Valid after the reader has stopped.
  [[nodiscard]] TargetFigures figures() const;
};

// Opens SOURCE (binds a UDP socket) and builds the follower (planning and checking the job's plan,
// which it runs first). Throws std::exception naming what was refused; nothing runs yet.
[[nodiscard]] RunStream open_run_stream(const JobConfig& job, const std::string& source, bool sim_time);

[[nodiscard]] nlohmann::json targets_json(const TargetFigures& t);  // null without a stream
void print_targets(std::ostream& out, const TargetFigures& t);      // nothing without a stream

}  // namespace rotrax::app
