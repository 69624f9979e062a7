// Benchmarks of the Modbus path against the simulated gimbal: the round trip of one control cycle
// on TCP loopback (FC16 + FC03, and one FC23) with p50 / p99 / max; the highest control rate the
// loop sustains with no overrun for 3 axes; an RTU cycle over a pseudo-terminal beside the wire
// time the rate check computes for 115200 baud (a pty carries bytes at memory speed, so the
// measured time is the software cost, the computed one what a real line adds). Baseline in the
// same run: the register codec alone (encode + decode of one cycle).
#include <algorithm>
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "gimbal.hpp"
#include "rotrax/control/clock.hpp"
#include "rotrax/control/loop.hpp"
#include "rotrax/modbus/backend.hpp"

namespace {

using namespace rotrax;
using namespace rotrax::modbus;

sim::GimbalOptions gimbal_options(bool rtu) {
  sim::GimbalOptions o;
  o.port = 0;
  o.rtu = rtu;
  return o;
}

ModbusConfig config_for(const sim::ModbusGimbal& g, bool rtu, bool fc23) {
  ModbusConfig c;
  if (rtu) {
    c.transport = Transport::rtu;
    c.device = g.pty_path();
  } else {
    c.port = g.port();
  }
  c.write_and_read = fc23;
  c.response_timeout_s = 0.5;
  c.watchdog_ms = 5000;
  return c;
}

hal::BackendSetup three_axes(double period_s) {
  hal::BackendSetup s;
  s.axis_names = {"pan", "tilt", "roll"};
  s.period_s = period_s;
  return s;
}

void report_percentiles(benchmark::State& state, std::vector<double>& us) {
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  auto at = [&](double p) {
    return us[std::min(us.size() - 1, static_cast<std::size_t>(p * static_cast<double>(us.size())))];
  };
  state.counters["p50_us"] = at(0.50);
  state.counters["p99_us"] = at(0.99);
  state.counters["max_us"] = us.back();
}

// Baseline: one cycle's encoding and decoding, no I/O.
void BM_ModbusCodecCycle(benchmark::State& state) {
  const std::vector<AxisScaling> axes(3);
  const RegisterCodec codec(RegisterMap{}, axes, WordOrder::high_first);
  Command cmd;
  std::array<std::uint16_t, 32> tx{}, rx{};
  for (auto _ : state) {
    cmd.sequence = static_cast<std::uint16_t>(cmd.sequence + 1);
    cmd.position[0] += 1e-4;
    benchmark::DoNotOptimize(codec.encode(cmd, tx));
    DeviceState st = codec.decode(rx);
    benchmark::DoNotOptimize(st);
  }
}
BENCHMARK(BM_ModbusCodecCycle);

// One control cycle (read + write) against the gimbal: arg 0 = TCP FC16+FC03, 1 = TCP FC23,
// 2 = RTU on a pty with FC16+FC03.
void BM_ModbusCycle(benchmark::State& state) {
  const bool rtu = state.range(0) == 2;
  const bool fc23 = state.range(0) == 1;
  sim::ModbusGimbal g(gimbal_options(rtu));
  g.start();
  ModbusBackend b(config_for(g, rtu, fc23));
  b.configure(three_axes(0.02));
  b.activate();
  Setpoint sp;
  sp.joint_count = 3;
  hal::Feedback fb;
  std::vector<double> us;
  us.reserve(1 << 20);
  std::size_t errors = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const hal::CycleTime time{std::chrono::duration_cast<std::chrono::nanoseconds>(t0.time_since_epoch()).count(),
                              1'000'000};
    errors += b.read(time, fb) != hal::Status::ok;
    sp.joint_pos[0] = 1e-3 * static_cast<double>(us.size() % 100);
    errors += b.write(time, sp) != hal::Status::ok;
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  b.deactivate();
  report_percentiles(state, us);
  state.counters["errors"] = static_cast<double>(errors);
  if (rtu) {
    ModbusConfig c = config_for(g, true, false);
    state.counters["rtu_wire_115200_us"] = rtu_cycle_time(c, 3) * 1e6;
  }
}
BENCHMARK(BM_ModbusCycle)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

// A hold-still plan of `duration` seconds, for the rate sweep.
class Still final : public SetpointSource {
 public:
  [[nodiscard]] double duration() const noexcept override { return 1.0; }
  [[nodiscard]] Setpoint at(double t, const Setpoint*) const noexcept override {
    Setpoint sp;
    sp.t = t;
    sp.joint_count = 3;
    return sp;
  }
};

// The control loop at arg Hz for 1 s over TCP loopback (FC16 + FC03, 3 axes): overruns and
// skipped ticks in the counters (the highest rate with overruns = 0 is the sustained one).
void BM_ModbusLoopRate(benchmark::State& state) {
  const double rate = static_cast<double>(state.range(0));
  for (auto _ : state) {
    sim::ModbusGimbal g(gimbal_options(false));
    g.start();
    ModbusConfig c = config_for(g, false, state.range(1) == 1);
    c.response_timeout_s = 0.0;  // from the cycle budget, as in a real run
    ModbusBackend b(c);
    const Still plan;
    MonotonicClock clock;
    LoopSetup s;
    s.axis_names = {"pan", "tilt", "roll"};
    s.rate_hz = rate;
    s.controller.goal_time = 0.0;
    ControlLoop loop(plan, b, clock, s);
    const RunReport r = loop.run();
    state.counters["completed"] = r.outcome == Outcome::completed ? 1 : 0;
    state.counters["refused"] = r.outcome == Outcome::refused ? 1 : 0;
    state.counters["cycles"] = static_cast<double>(r.stats.cycles);
    state.counters["overruns"] = static_cast<double>(r.stats.overruns);
    state.counters["skipped"] = static_cast<double>(r.stats.skipped_ticks);
    state.counters["wake_p99_us"] = static_cast<double>(r.stats.wake_latency.percentile_ns(0.99)) * 1e-3;
    for (const auto& [name, value] : r.counters) {
      if (name == "timeouts") state.counters["timeouts"] = value;
    }
  }
}
BENCHMARK(BM_ModbusLoopRate)
    ->ArgsProduct({{100, 250, 500, 1000, 2000, 4000}, {0, 1}})
    ->ArgNames({"hz", "fc23"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
