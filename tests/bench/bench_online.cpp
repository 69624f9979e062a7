// Benchmark of the online generator (issue 14): one replan (Generator::update; all cases, only
// the moving starts, only the moving starts within the limits, only from rest) and one sample
// (at) over 4096 seeded random cases (limits, states within them, targets; the property test's
// kind), each call timed on its own with steady_clock, p50 / p99 in ns; the baseline in the same
// run is one Eigen slerp plus one quaternion log (rotrax::log), timed the same way.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "rotrax/math/rotation.hpp"
#include "rotrax/online/generator.hpp"

namespace {

constexpr std::size_t kCases = 4096;

struct Case {
  rotrax::online::Limits limits;
  rotrax::State start;
  rotrax::online::Target target;
};

const std::vector<Case>& cases() {
  static const std::vector<Case> c = [] {
    std::vector<Case> out;
    std::mt19937_64 gen(14);
    std::normal_distribution<double> n;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto quat = [&] { return Eigen::Quaterniond(n(gen), n(gen), n(gen), n(gen)).normalized(); };
    const auto ball = [&](double r) -> Eigen::Vector3d {
      return Eigen::Vector3d(n(gen), n(gen), n(gen)).normalized() * r * std::cbrt(u(gen));
    };
    for (std::size_t i = 0; i < kCases; ++i) {
      Case k;
      const double V = 0.05 * std::pow(400.0, u(gen));
      const double A = V / (0.01 * std::pow(1000.0, u(gen)));
      k.limits = {V, A, A / (0.01 * std::pow(1000.0, u(gen)))};
      k.start.q = quat();
      if (u(gen) < 0.5) {
        k.start.omega = ball(V);
        k.start.alpha = ball(A);
      }
      k.target.q = quat();
      if (u(gen) < 0.4) k.target.omega = ball(V);
      out.push_back(k);
    }
    return out;
  }();
  return c;
}

template <class F>
void timed(benchmark::State& state, F&& f) {
  std::vector<double> ns;
  ns.reserve(1 << 20);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    f(i);
    const auto t1 = std::chrono::steady_clock::now();
    if (ns.size() < ns.capacity()) ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    i = (i + 1) % kCases;
  }
  std::sort(ns.begin(), ns.end());
  if (ns.empty()) return;
  state.counters["p50_ns"] = ns[ns.size() / 2];
  state.counters["p99_ns"] = ns[ns.size() * 99 / 100];
}

void online_replan(benchmark::State& state) {
  std::vector<rotrax::online::Generator> g;
  for (const Case& c : cases()) g.emplace_back(c.limits);
  timed(state, [&](std::size_t i) { benchmark::DoNotOptimize(g[i].update(cases()[i].start, cases()[i].target)); });
}

// Only the cases that start moving (omega and alpha random within the limits; the generator calls
// a third of them `recovering`: braking alpha at the jerk limit overshoots the velocity limit).
void online_replan_moving(benchmark::State& state) {
  std::vector<std::size_t> moving;
  for (std::size_t i = 0; i < kCases; ++i) {
    if (!cases()[i].start.omega.isZero(0.0)) moving.push_back(i);
  }
  std::vector<rotrax::online::Generator> g;
  for (const Case& c : cases()) g.emplace_back(c.limits);
  timed(state, [&](std::size_t i) {
    const std::size_t k = moving[i % moving.size()];
    benchmark::DoNotOptimize(g[k].update(cases()[k].start, cases()[k].target));
  });
}

// The moving starts within the limits only (not `recovering`: braking alpha at the jerk limit
// stays within the velocity limit), the class whose every start is certified.
void online_replan_moving_within_limits(benchmark::State& state) {
  std::vector<std::size_t> inside;
  for (std::size_t i = 0; i < kCases; ++i) {
    const Case& c = cases()[i];
    const double a = c.start.alpha.norm();
    const Eigen::Vector3d settled = c.start.omega + c.start.alpha * (a / (2.0 * c.limits.max_jerk));
    if (!c.start.omega.isZero(0.0) && settled.norm() <= c.limits.max_velocity) inside.push_back(i);
  }
  std::vector<rotrax::online::Generator> g;
  for (const Case& c : cases()) g.emplace_back(c.limits);
  timed(state, [&](std::size_t i) {
    const std::size_t k = inside[i % inside.size()];
    benchmark::DoNotOptimize(g[k].update(cases()[k].start, cases()[k].target));
  });
}

void online_replan_from_rest(benchmark::State& state) {
  std::vector<rotrax::online::Generator> g;
  for (const Case& c : cases()) g.emplace_back(c.limits);
  timed(state, [&](std::size_t i) {
    rotrax::State s;
    s.q = cases()[i].start.q;
    benchmark::DoNotOptimize(g[i].update(s, {cases()[i].target.q, Eigen::Vector3d::Zero()}));
  });
}

void online_sample(benchmark::State& state) {
  rotrax::online::Generator g({2.0, 4.0, 40.0});
  rotrax::State s;
  (void)g.update(s, {cases()[0].target.q, Eigen::Vector3d::Zero()});
  const double T = g.duration();
  timed(state, [&](std::size_t i) { benchmark::DoNotOptimize(g.at(T * static_cast<double>(i) / kCases)); });
}

void baseline_eigen_slerp_and_log(benchmark::State& state) {
  timed(state, [&](std::size_t i) {
    const Eigen::Quaterniond q = cases()[i].start.q.slerp(0.3, cases()[i].target.q);
    benchmark::DoNotOptimize(rotrax::log(q));
  });
}

BENCHMARK(baseline_eigen_slerp_and_log);
BENCHMARK(online_replan);
BENCHMARK(online_replan_moving);
BENCHMARK(online_replan_moving_within_limits);
BENCHMARK(online_replan_from_rest);
BENCHMARK(online_sample);

}  // namespace
