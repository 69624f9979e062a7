// Spline sampling and planning benchmarks: ns per sample for bezier, slerp and c2 (orientation only,
// full State, full Setpoint with Euler and joints) against a baseline of six Eigen slerps per
// sample; planning time against the number of waypoints (reported complexity should be O(N)).
#include <optional>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "../plan/eigen_decasteljau.hpp"
#include "rotrax/control/sampler.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/plan.hpp"

namespace {

using namespace rotrax;

// A random walk of n waypoints (steps up to ~60 deg), one per second, seed 11.
std::vector<Eigen::Quaterniond> walk(std::size_t n) {
  std::mt19937 rng(11);
  std::normal_distribution<double> d(0.0, 0.5);
  std::vector<Eigen::Quaterniond> q{Eigen::Quaterniond::Identity()};
  while (q.size() < n) q.push_back(q.back() * from_rotvec(Eigen::Vector3d(d(rng), d(rng), d(rng))));
  return q;
}

std::vector<double> seconds(std::size_t n) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i);
  return t;
}

const Trajectory& trajectory(Method m) {
  static const Trajectory bezier(Method::bezier, walk(16), seconds(16));
  static const Trajectory slerp(Method::slerp, walk(16), seconds(16));
  static const Trajectory c2(Method::c2, walk(16), seconds(16), Ends::rest);
  return m == Method::bezier ? bezier : m == Method::c2 ? c2 : slerp;
}

// 1000 Hz ticks over the whole trajectory, cycled.
struct Ticks {
  explicit Ticks(double duration) {
    for (double t = 0.0; t < duration; t += 1e-3) times.push_back(t);
  }
  double next() {
    const double t = times[i];
    i = i + 1 == times.size() ? 0 : i + 1;
    return t;
  }
  std::vector<double> times;
  std::size_t i = 0;
};

void BM_EigenBaseline_Orientation(benchmark::State& state) {
  const Trajectory& tr = trajectory(Method::bezier);
  Ticks ticks(tr.duration());
  for (auto _ : state) benchmark::DoNotOptimize(test::eigen_orientation(tr, ticks.next()));
}
BENCHMARK(BM_EigenBaseline_Orientation);

void BM_Orientation(benchmark::State& state, Method method) {
  const Trajectory& tr = trajectory(method);
  Ticks ticks(tr.duration());
  for (auto _ : state) benchmark::DoNotOptimize(tr.orientation(ticks.next()));
}
BENCHMARK_CAPTURE(BM_Orientation, bezier, Method::bezier);
BENCHMARK_CAPTURE(BM_Orientation, slerp, Method::slerp);
BENCHMARK_CAPTURE(BM_Orientation, c2, Method::c2);

void BM_State(benchmark::State& state, Method method) {
  const Trajectory& tr = trajectory(method);
  Ticks ticks(tr.duration());
  for (auto _ : state) benchmark::DoNotOptimize(tr.at(ticks.next()));
}
BENCHMARK_CAPTURE(BM_State, bezier, Method::bezier);
BENCHMARK_CAPTURE(BM_State, slerp, Method::slerp);
BENCHMARK_CAPTURE(BM_State, c2, Method::c2);

// The full setpoint: q, omega, alpha, ZYX Euler unwrapped, pan-tilt joints with rates.
void BM_Setpoint(benchmark::State& state, Method method) {
  const Trajectory& tr = trajectory(method);
  Mount m;
  m.joints.push_back({"pan", Axis::Z, -1e9, 1e9, 0.0, 1.0, 0.0});
  m.joints.push_back({"tilt", Axis::Y, -1e9, 1e9, 0.0, -1.0, 0.0});
  const Sampler s(tr, SamplerOptions{1000.0, EulerConvention{}, m});
  Setpoint prev = s.at(0.0, nullptr);
  std::size_t k = 0;
  for (auto _ : state) {
    prev = s.tick(k, &prev);
    k = k + 1 == s.tick_count() ? 0 : k + 1;
    benchmark::DoNotOptimize(prev);
  }
}
BENCHMARK_CAPTURE(BM_Setpoint, bezier, Method::bezier);
BENCHMARK_CAPTURE(BM_Setpoint, slerp, Method::slerp);
BENCHMARK_CAPTURE(BM_Setpoint, c2, Method::c2);

// Planning with given times and a velocity limit to check (one pass over every segment).
void BM_Plan(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  PlanRequest r;
  const auto q = walk(n);
  for (std::size_t i = 0; i < n; ++i) r.waypoints.push_back(Waypoint{static_cast<double>(i), q[i], {}});
  r.limits.max_angular_velocity = 100.0;
  for (auto _ : state) benchmark::DoNotOptimize(plan(r).duration());
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_Plan)->RangeMultiplier(10)->Range(10, 100000)->Unit(benchmark::kMillisecond)->Complexity();

// Issue 12 item 5: planning with both limits (w = 2 rad/s, a = 8 rad/s^2, ends: rest), per method,
// on a random walk of steps of about 0.26 rad (the walk): derived times (the planner picks
// every duration), and given times 0.05 s apart with enforce: stretch (every segment too fast).
std::vector<Eigen::Quaterniond> small_walk(std::size_t n) {
  std::mt19937 rng(12);
  std::normal_distribution<double> d(0.0, 0.15);
  std::vector<Eigen::Quaterniond> q{Eigen::Quaterniond::Identity()};
  while (q.size() < n) q.push_back(q.back() * from_rotvec(Eigen::Vector3d(d(rng), d(rng), d(rng))));
  return q;
}

PlanRequest limited_request(std::size_t n, bool timed, Method m) {
  PlanRequest r;
  const auto q = small_walk(n);
  for (std::size_t i = 0; i < n; ++i) {
    Waypoint w{std::nullopt, q[i], {}};
    if (timed) w.t = 0.05 * static_cast<double>(i);
    r.waypoints.push_back(w);
  }
  r.method = m;
  r.ends = Ends::rest;
  r.limits.max_angular_velocity = 2.0;
  r.limits.max_angular_acceleration = 8.0;
  r.limits.enforce = Limits::Enforce::stretch;
  return r;
}

void BM_Plan_Derived(benchmark::State& state, Method m) {
  const PlanRequest r = limited_request(static_cast<std::size_t>(state.range(0)), false, m);
  for (auto _ : state) benchmark::DoNotOptimize(plan(r).duration());
  state.SetComplexityN(state.range(0));
}
BENCHMARK_CAPTURE(BM_Plan_Derived, slerp, Method::slerp)
    ->RangeMultiplier(10)
    ->Range(100, 100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK_CAPTURE(BM_Plan_Derived, bezier, Method::bezier)
    ->RangeMultiplier(10)
    ->Range(100, 100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK_CAPTURE(BM_Plan_Derived, c2, Method::c2)
    ->RangeMultiplier(10)
    ->Range(100, 100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

void BM_Plan_Stretch(benchmark::State& state, Method m) {
  const PlanRequest r = limited_request(static_cast<std::size_t>(state.range(0)), true, m);
  for (auto _ : state) benchmark::DoNotOptimize(plan(r).duration());
  state.SetComplexityN(state.range(0));
}
BENCHMARK_CAPTURE(BM_Plan_Stretch, slerp, Method::slerp)
    ->RangeMultiplier(10)
    ->Range(100, 100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK_CAPTURE(BM_Plan_Stretch, bezier, Method::bezier)
    ->RangeMultiplier(10)
    ->Range(100, 100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);
BENCHMARK_CAPTURE(BM_Plan_Stretch, c2, Method::c2)
    ->RangeMultiplier(10)
    ->Range(100, 100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

// Building the c2 spline with given times (the rate equations: block tridiagonal, iterated).
void BM_C2_Build(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto q = walk(n);
  const auto t = seconds(n);
  for (auto _ : state) benchmark::DoNotOptimize(Trajectory(Method::c2, q, t, Ends::scipy).duration());
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_C2_Build)
    ->RangeMultiplier(10)
    ->Range(10, 100000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

}  // namespace
