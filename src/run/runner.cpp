// The library runner (see runner.hpp): the wiring that used to live in `rotrax run`.
#include "rotrax/run/runner.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>

#include "rotrax/control/clock.hpp"
#include "rotrax/control/sampler.hpp"
#include "rotrax/control/sampler_source.hpp"
#include "rotrax/plan/bounds.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {

// Simulated time for RunnerOptions::sim_time: time moves only by sleeping, which jumps to the
// deadline at once after handing the records of the cycle just run to the log sink (on the loop's
// thread: no deadline is real here, and no drain thread can fall behind a loop that runs flat out).
class Runner::SimulatedClock final : public Clock {
 public:
  explicit SimulatedClock(std::function<void()> between_cycles) : between_cycles_(std::move(between_cycles)) {}
  [[nodiscard]] std::int64_t now_ns() noexcept override { return now_; }
  void sleep_until(std::int64_t deadline_ns) noexcept override {
    if (between_cycles_ && !failed_) {
      try {
        between_cycles_();
      } catch (...) {
        failed_ = true;  // reported by log_failed()
      }
    }
    now_ = std::max(now_, deadline_ns);
  }
  [[nodiscard]] bool failed() const noexcept { return failed_; }

 private:
  std::function<void()> between_cycles_;
  std::int64_t now_ = 0;
  bool failed_ = false;
};

namespace {

std::unique_ptr<SetpointSource> planned_source(const JobConfig& job) {
  Sampler sampler(plan(job.plan), SamplerOptions{job.rate_hz, job.euler, job.mount});
  if (job.mount) validate_joints(sampler);
  return std::make_unique<SamplerSource>(std::move(sampler));
}

}  // namespace

void Runner::validate(const JobConfig& job, const RunnerOptions& o) {
  if (!(o.speed >= bounds::kMinSpeed && o.speed <= bounds::kMaxSpeed)) {
    throw std::invalid_argument("speed: expected a factor in [" + std::to_string(bounds::kMinSpeed) + ", " +
                                std::to_string(bounds::kMaxSpeed) + "] (README \"Bounds\"), got " +
                                std::to_string(o.speed));
  }
  if (o.sim_time && job.backend_type != "sim") {
    throw std::invalid_argument("--sim-time: only the sim backend can run on simulated time; the backend of " +
                                job.path.string() + " is '" + job.backend_type + "', which runs on the real clock");
  }
}

Runner::Runner(JobConfig job, RunnerOptions options) : Runner(std::move(job), nullptr, std::move(options)) {}

Runner::Runner(JobConfig job, std::unique_ptr<SetpointSource> source, RunnerOptions options)
    : job_(std::move(job)), options_(std::move(options)), axes_(streamed_axis_names(job_)) {
  validate(job_, options_);
  source_ = source ? std::move(source) : planned_source(job_);
  if (!job_.make_backend) throw std::invalid_argument("the job has no backend");
  backend_ = job_.make_backend();
  if (options_.log) ring_ = std::make_unique<LogRing>(options_.log_records);
  if (options_.sim_time) {
    clock_ = std::make_unique<SimulatedClock>([this] {
      LogRecord r;
      while (ring_ && ring_->pop(r)) options_.log(r);
    });
  } else {
    clock_ = std::make_unique<MonotonicClock>();
  }
  LoopSetup setup;
  setup.stream = job_.stream;
  setup.axis_names = axes_;
  setup.euler = job_.euler;
  setup.rate_hz = job_.rate_hz;
  setup.speed = options_.speed;
  setup.controller = job_.controller;
  setup.log = ring_.get();
  setup.stop_requests = options_.stop_requests != nullptr ? options_.stop_requests : &own_stop_;
  setup.input = options_.input;
  // Speed changes and the decelerating stop follow the path within the plan's limits (the
  // acceleration limit falls back to controller.stop.deceleration, the jerk limit to none).
  setup.stop_along_path = true;
  setup.path_limits = PathLimits{job_.plan.limits.max_angular_velocity, job_.plan.limits.max_angular_acceleration,
                                 job_.plan.limits.max_angular_jerk};
  if (job_.online) {  // what a target stream may do: its limits hold for its speed changes and stops
    setup.path_limits = PathLimits{job_.online->max_angular_velocity, job_.online->max_angular_acceleration,
                                   job_.online->max_angular_jerk};
  }
  if (options_.path_limits) setup.path_limits = *options_.path_limits;
  // A decelerating stop never commands a joint beyond its position limits.
  if (job_.stream == hal::CommandKind::joints && job_.mount) {
    for (std::size_t i = 0; i < job_.mount->joints.size() && i < kMaxAxes; ++i) {
      setup.stop_min[i] = job_.mount->joints[i].min;
      setup.stop_max[i] = job_.mount->joints[i].max;
    }
  }
  loop_ = std::make_unique<ControlLoop>(*source_, *backend_, *clock_, std::move(setup));
}

std::unique_ptr<Runner> Runner::load(const std::filesystem::path& path, RunnerOptions options,
                                     const JobOverrides& overrides) {
  return std::make_unique<Runner>(load_job(path, overrides), std::move(options));
}

Runner::~Runner() = default;

double Runner::duration() const noexcept { return source_->duration(); }
const LoopProgress& Runner::progress() const noexcept { return loop_->progress(); }
const RealtimeResult& Runner::realtime() const noexcept { return loop_->realtime(); }

bool Runner::log_failed() const noexcept {
  const auto* sim = dynamic_cast<const SimulatedClock*>(clock_.get());
  return sim != nullptr && sim->failed();
}

RunReport Runner::run(const ProgressCallback& on_progress, std::chrono::milliseconds every) {
  if (ran_) throw std::logic_error("Runner::run: a runner runs once");
  ran_ = true;
  std::atomic<bool> done{false};
  std::optional<LogDrain> drain;
  if (ring_ && !options_.sim_time) drain.emplace(*ring_, options_.log);
  std::thread watcher;
  if (on_progress) {
    watcher = std::thread([&] {
      const LoopProgress& p = loop_->progress();
      while (!p.running.load(std::memory_order_acquire) && !done.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      const double duration = source_->duration();
      while (!done.load()) {
        on_progress(RunProgress{p.cycle.load(std::memory_order_relaxed), p.plan_time.load(std::memory_order_relaxed),
                                duration, p.error.load(std::memory_order_relaxed),
                                p.overruns.load(std::memory_order_relaxed)});
        std::this_thread::sleep_for(every);
      }
    });
  }
  const RunReport report = loop_->run();
  done.store(true);
  if (watcher.joinable()) watcher.join();
  if (drain) drain->stop();
  if (ring_) {
    LogRecord rest;
    while (ring_->pop(rest)) options_.log(rest);
  }
  return report;
}

}  // namespace rotrax
