// Control-loop compute time per cycle on a manual clock (no sleeping): a planned pan-tilt sweep
// sampled through the Sampler and mount, streamed to the simulated backend, with the per-cycle log.
// Baselines in the same run: the sampler alone and the sim backend's read + write alone.
#include <benchmark/benchmark.h>

#include <array>
#include <memory>

#include "backend/sim_backend.hpp"
#include "rotrax/control/loop.hpp"
#include "rotrax/control/sampler.hpp"
#include "rotrax/control/sampler_source.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {
namespace {

struct Fixture {
  Fixture() : trajectory(make_plan()), sampler(trajectory, options()), source(sampler) {}

  static Trajectory make_plan() {
    PlanRequest request;
    const EulerConvention zyx{};
    for (const auto& [t, yaw, pitch] :
         {std::array<double, 3>{0.0, 0.0, 0.0}, {0.4, 0.6, -0.2}, {0.7, 0.6, 0.3}, {1.0, -0.4, 0.3}}) {
      request.waypoints.push_back(Waypoint{t, from_euler(Eigen::Vector3d(yaw, pitch, 0.0), zyx), ""});
    }
    return plan(request);
  }
  static SamplerOptions options() {
    Mount mount;
    mount.joints = {JointSpec{.name = "pan", .axis = Axis::Z}, JointSpec{.name = "tilt", .axis = Axis::Y}};
    return SamplerOptions{1000.0, EulerConvention{}, mount};
  }
  static LoopSetup setup() {
    LoopSetup s;
    s.stream = hal::CommandKind::joints;
    s.axis_names = {"pan", "tilt"};
    s.rate_hz = 1000.0;
    s.controller.goal_tolerance = per_axis(1.0);  // end at the plan's end: time the motion cycles
    return s;
  }

  Trajectory trajectory;
  Sampler sampler;
  SamplerSource source;
};

void BM_loop_cycle(benchmark::State& state) {
  const Fixture f;
  LogRing ring(2048);
  std::uint64_t cycles = 0;
  for (auto _ : state) {
    state.PauseTiming();
    sim::SimBackend sim;
    ManualClock clock;
    LoopSetup setup = Fixture::setup();
    setup.log = &ring;
    auto loop = std::make_unique<ControlLoop>(f.source, sim, clock, setup);
    state.ResumeTiming();
    const RunReport r = loop->run();
    state.PauseTiming();
    cycles += r.stats.cycles;
    LogRecord rec;
    while (ring.pop(rec)) {
    }
    loop.reset();
    state.ResumeTiming();
  }
  state.counters["cycle"] =
      benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_loop_cycle)->Unit(benchmark::kMillisecond);

void BM_sampler_at(benchmark::State& state) {
  const Fixture f;
  Setpoint previous = f.sampler.at(0.0, nullptr);
  std::size_t k = 0;
  for (auto _ : state) {
    const Setpoint sp = f.sampler.at(static_cast<double>(k % 1000) * 1e-3, &previous);
    benchmark::DoNotOptimize(sp);
    previous = sp;
    ++k;
  }
}
BENCHMARK(BM_sampler_at);

void BM_sim_read_write(benchmark::State& state) {
  sim::SimBackend sim;
  sim.configure(hal::BackendSetup{hal::CommandKind::joints, {"pan", "tilt"}, 1e-3});
  sim.activate();
  hal::Feedback fb;
  Setpoint sp;
  sp.joint_count = 2;
  hal::CycleTime time{0, 1'000'000};
  for (auto _ : state) {
    benchmark::DoNotOptimize(sim.read(time, fb));
    benchmark::DoNotOptimize(sim.write(time, sp));
    time.now_ns += time.period_ns;
  }
  sim.deactivate();
}
BENCHMARK(BM_sim_read_write);

// What a run pays before the loop for certified speed changes (SamplerSource's per-segment
// bounds), against planning the same path (derived times, both limits) in the same run. A random
// walk of 0.26 rad steps, as in issue 12.
PlanRequest walk_request(std::size_t n, Method method) {
  PlanRequest r;
  r.method = method;
  r.ends = Ends::rest;
  r.limits.max_angular_velocity = 2.0;
  r.limits.max_angular_acceleration = 8.0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  std::uint64_t x = 12345;
  auto next = [&x] {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(x >> 11) / 9007199254740992.0 * 2.0 - 1.0;
  };
  for (std::size_t i = 0; i < n; ++i) {
    r.waypoints.push_back(Waypoint{std::nullopt, q, ""});
    const Eigen::Vector3d axis = Eigen::Vector3d(next(), next(), next()).normalized();
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(0.26, axis));
  }
  return r;
}

void BM_plan_walk(benchmark::State& state, Method method) {
  const PlanRequest r = walk_request(static_cast<std::size_t>(state.range(0)), method);
  for (auto _ : state) benchmark::DoNotOptimize(plan(r).duration());
}
BENCHMARK_CAPTURE(BM_plan_walk, bezier, Method::bezier)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_plan_walk, c2, Method::c2)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_source_bounds(benchmark::State& state, Method method) {
  const Trajectory tr = plan(walk_request(static_cast<std::size_t>(state.range(0)), method));
  for (auto _ : state) {
    const SamplerSource source(Sampler(tr, SamplerOptions{1000.0, EulerConvention{}, std::nullopt}));
    benchmark::DoNotOptimize(&source);
  }
}
BENCHMARK_CAPTURE(BM_source_bounds, bezier, Method::bezier)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_source_bounds, c2, Method::c2)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rotrax
