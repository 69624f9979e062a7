// The target stream as LoopInput (rotrax/stream/stream_input.hpp).
#include "rotrax/stream/stream_input.hpp"

#include <unistd.h>

#include <chrono>

namespace rotrax::stream {

namespace {
constexpr int kWaitStepUs = 50;
constexpr auto kWaitCap = std::chrono::seconds(10);  // of wall time per cycle
}  // namespace

void StreamInput::wait_for_reader(double time) noexcept {
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    const ReaderState s = reader_.state();
    if (s == ReaderState::ended || s == ReaderState::idle) return;
    if (reader_.horizon() > time) return;
    auto& q = reader_.queue();
    if (q.size() >= q.capacity()) return;
    if (std::chrono::steady_clock::now() - start > kWaitCap) {
      ++counts_.sim_waits_capped;
      return;
    }
    ::usleep(kWaitStepUs);
  }
}

LoopCommand StreamInput::poll(double time, const Setpoint& due) noexcept {
  if (sim_time_) wait_for_reader(time);
  LoopCommand command;
  auto& q = reader_.queue();
  for (const TargetLine* line = q.front(); line != nullptr; line = q.front()) {
    if (line->has_time && line->time > time) break;
    const TargetLine l = *line;
    q.pop_front();
    ++counts_.received;
    last_line_time_ = time;
    bool applied = true;
    switch (l.kind) {
      case LineKind::speed: command.speed = l.speed; break;
      case LineKind::stop:
        command.stop = true;
        command.reason = StopReason::stop_command;
        break;
      case LineKind::orientation:
      case LineKind::plan:
        applied = sink_ != nullptr && sink_->target(l, time, due);
        command.replanned = command.replanned || applied;
        break;
      case LineKind::ignored: applied = false; break;
    }
    ++(applied ? counts_.applied : counts_.refused);
    if (command.stop) return command;
  }
  if (sink_ != nullptr && reader_.state() == ReaderState::ended && q.front() == nullptr && sink_->finished(due.t)) {
    command.finish = true;  // the stream is over and its last target reached: the run can complete
  }
  if (timeout_ > 0.0 && reader_.state() != ReaderState::ended && time - last_line_time_ > timeout_) {
    command.stop = true;
    command.reason = StopReason::target_timeout;
  }
  return command;
}

}  // namespace rotrax::stream
