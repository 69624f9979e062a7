// The target stream as the control loop's LoopInput: each cycle it takes every line that is due
// from the reader's queue (a line with @T when the loop time reaches T, one without at once) and
// turns it into what the loop does: `speed,F` a change of the rate of plan time along the path,
// `stop` a controlled stop; orientation targets and `plan,` lines go to a TargetSink when there is
// one (the target follower), else they are refused and counted. A source silent for longer than
// `timeout` (loop time since the last line took effect; 0 = off) brings a controlled stop, unless
// it has ended (end of file). Lock-free and allocation-free per cycle.
// Simulated time: the loop does not wait for real time, so it waits for the reader instead, until
// every line up to the loop time is in the queue: the reader has ended, is idle (standard input with
// nothing more written), has queued a line with a later @T, or the queue is full (at most 10 s of
// wall time per cycle, counted in sim_waits_capped). A UDP stream on simulated time therefore needs
// @T on its lines and ends with `stop`.
#pragma once

#include <cstdint>

#include "rotrax/control/loop.hpp"
#include "rotrax/stream/target_reader.hpp"

namespace rotrax::stream {

// Receives the orientation and plan lines (the follower, on the loop's thread). Returns false for
// a target it refuses (counted).
class TargetSink {
 public:
  virtual ~TargetSink() = default;
  [[nodiscard]] virtual bool target(const TargetLine& line, double time, const Setpoint& due) noexcept = 0;
  // The last target is reached at plan time tau (then a stream that has ended finishes the run).
  [[nodiscard]] virtual bool finished(double /*tau*/) const noexcept { return false; }
  // Whether the loop is changing the rate of plan time (LoopInput::scale_changing).
  virtual void scale_changing(bool /*changing*/) noexcept {}
};

struct StreamCounts {
  std::uint64_t received = 0;  // valid lines taken from the queue
  std::uint64_t applied = 0;   // of those, acted on
  std::uint64_t refused = 0;   // of those, not acted on (no follower, outside the limits, plan not allowed)
  std::uint64_t sim_waits_capped = 0;
};

class StreamInput final : public LoopInput {
 public:
  StreamInput(TargetReader& reader, double timeout, bool sim_time, TargetSink* sink = nullptr) noexcept
      : reader_(reader), timeout_(timeout), sim_time_(sim_time), sink_(sink) {}
  [[nodiscard]] LoopCommand poll(double time, const Setpoint& due) noexcept override;
  void scale_changing(bool changing) noexcept override {
    if (sink_ != nullptr) sink_->scale_changing(changing);
  }
  [[nodiscard]] const StreamCounts& counts() const noexcept { return counts_; }

 private:
  void wait_for_reader(double time) noexcept;
  TargetReader& reader_;
  double timeout_;
  bool sim_time_;
  TargetSink* sink_;
  double last_line_time_ = 0.0;  // [s] loop time the last line took effect
  StreamCounts counts_;
};

}  // namespace rotrax::stream
