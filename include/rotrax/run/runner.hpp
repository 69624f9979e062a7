// Running a job as a library call: one object that takes a loaded job (or loads one), builds and
// owns everything a run needs (trajectory, sampler, setpoint source, backend, loop, log ring,
// clock) and runs it, with a progress callback, stop requests, the report and an optional
// per-cycle log. `rotrax run` is a thin user of it; an embedder (a ROS node, a Python binding, the
// online-motion work) uses it the same way.
//
// Seam for other setpoint sources: the constructor that takes a SetpointSource runs that source
// instead of the job's planned trajectory (the job still gives the backend, rate, controller and
// axes). Everything that can be refused is refused in the constructor (nothing is activated then);
// run() never throws for the motion itself: the report says how and why it ended.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rotrax/config/job.hpp"
#include "rotrax/control/log_ring.hpp"
#include "rotrax/control/loop.hpp"
#include "rotrax/control/run_report.hpp"
#include "rotrax/plan/bounds.hpp"

namespace rotrax {

struct RunnerOptions {
  double speed = 1.0;     // plan time per loop time, in [bounds::kMinSpeed, bounds::kMaxSpeed]
  bool sim_time = false;  // simulated time (sim backend only): sleeps jump to their deadlines at once
  // Stop requests polled by the loop (>= 1 controlled stop, >= 2 at once), e.g. the SIGINT/SIGTERM
  // counter; nullptr: the runner's own, raised by request_stop().
  const std::atomic<int>* stop_requests = nullptr;
  // Per-cycle log sink, called off the real-time path (by a drain thread, or between cycles on
  // simulated time); empty: no log.
  std::function<void(const LogRecord&)> log = nullptr;
  std::size_t log_records = 4096;  // ring capacity: 4 s at 1 kHz between drains (every 5 ms)
  // Speed changes and stops while running (the target stream), polled by the loop; not owned.
  LoopInput* input = nullptr;
  // The limits speed changes and the stop along the path keep; absent: the job's `online:` limits,
  // else the plan's `limits:`.
  std::optional<PathLimits> path_limits = std::nullopt;
};

// A snapshot of the running loop for a progress display.
struct RunProgress {
  std::uint64_t cycle = 0;
  double plan_time = 0.0;  // [s] commanded
  double duration = 0.0;   // [s] of the plan
  double error = 0.0;      // [rad] largest |error| over the axes, last cycle
  std::uint64_t overruns = 0;
};

class Runner {
 public:
  static constexpr double kMaxSpeed = bounds::kMaxSpeed;

  // Plans the job, checks the joints, builds and configures the backend. Throws (std::exception
  // with a message naming what was refused); nothing is activated then.
  Runner(JobConfig job, RunnerOptions options = {});
  // The same with another setpoint source (its axes are the job's streamed axes).
  Runner(JobConfig job, std::unique_ptr<SetpointSource> source, RunnerOptions options = {});
  // Refuses options the job cannot run with (speed out of range, simulated time on a real
  // backend): std::invalid_argument. The constructors call it first.
  static void validate(const JobConfig& job, const RunnerOptions& options);
  // Loads the job file first (ConfigError); `overrides` replace what the file says.
  static std::unique_ptr<Runner> load(const std::filesystem::path& path, RunnerOptions options = {},
                                      const JobOverrides& overrides = {});
  ~Runner();
  Runner(const Runner&) = delete;
  Runner& operator=(const Runner&) = delete;

  using ProgressCallback = std::function<void(const RunProgress&)>;
  // Runs the loop on this thread to its end. `on_progress` (optional) is called from a watcher
  // thread every `every` while the loop runs, after the real-time setup (realtime() is valid then).
  // Every log record is handed to the sink before run() returns. Once per Runner.
  [[nodiscard]] RunReport run(const ProgressCallback& on_progress = {},
                              std::chrono::milliseconds every = std::chrono::milliseconds(100));
  // A controlled stop (a second call: at once), from any thread. Only with the runner's own
  // stop counter (RunnerOptions::stop_requests == nullptr).
  void request_stop() noexcept { own_stop_.fetch_add(1); }

  [[nodiscard]] const JobConfig& job() const noexcept { return job_; }
  [[nodiscard]] const std::vector<std::string>& axes() const noexcept { return axes_; }
  [[nodiscard]] double duration() const noexcept;  // [s] of the setpoint source
  [[nodiscard]] const LoopProgress& progress() const noexcept;
  [[nodiscard]] const RealtimeResult& realtime() const noexcept;
  // The log sink threw on simulated time (later records were not logged).
  [[nodiscard]] bool log_failed() const noexcept;

 private:
  class SimulatedClock;
  JobConfig job_;
  RunnerOptions options_;
  std::vector<std::string> axes_;
  std::unique_ptr<SetpointSource> source_;
  std::unique_ptr<hal::Backend> backend_;
  std::unique_ptr<LogRing> ring_;
  std::unique_ptr<Clock> clock_;
  std::unique_ptr<ControlLoop> loop_;
  std::atomic<int> own_stop_{0};
  bool ran_ = false;
};

}  // namespace rotrax
