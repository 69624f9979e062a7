// Per-cycle CPU time of the CAN backend (write: encode + send RPDO1 per drive + SYNC; read:
// receive + decode TPDO1 per drive, heartbeat and fault checks) for 1, 3 and 6 CiA 402 drives on
// the in-process bus. The drives are brought up by the simulated drive, then replaced by a
// minimal responder (one TPDO1 per drive per SYNC, a heartbeat every 100 SYNCs) so that the time
// is the backend's and the bus's, not the servo model's. Baseline in the same run: the bus alone
// carrying the same frames (send and receive, no CANopen encoding or state).
#include <array>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include "rotrax/can/can_backend.hpp"
#include "rotrax/can/canopen.hpp"
#include "rotrax/can/virtual_bus.hpp"
#include "sim_drive.hpp"

namespace {

using namespace rotrax;
using namespace rotrax::can;

constexpr std::int64_t kPeriodNs = 1'000'000;

// Answers each SYNC with an operation-enabled TPDO1 per node at the last target it was sent.
class Responder final : public VirtualNode {
 public:
  explicit Responder(std::vector<std::uint8_t> nodes) : nodes_(std::move(nodes)) {}
  void on_frame(const Frame& f, VirtualBus& bus) override {
    if (canopen::is_sync(f)) {
      for (std::size_t i = 0; i < nodes_.size(); ++i)
        bus.send_from(this, canopen::tpdo1(nodes_[i], {0x0627, target_[i]}));
      if (++syncs_ % 100 == 0) {
        for (std::uint8_t n : nodes_) bus.send_from(this, canopen::heartbeat(n, canopen::NmtState::operational));
      }
      return;
    }
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      if (const auto c = canopen::decode_rpdo1(f, nodes_[i])) target_[i] = c->target;
    }
  }
  [[nodiscard]] std::int64_t next_event_ns() const noexcept override {
    return std::numeric_limits<std::int64_t>::max();
  }
  void on_time(std::int64_t, VirtualBus&) override {}

 private:
  std::vector<std::uint8_t> nodes_;
  std::array<std::int32_t, kMaxAxes> target_{};
  std::uint64_t syncs_ = 0;
};

void BM_can_backend_cycle(benchmark::State& state) {
  const auto drives = static_cast<std::uint8_t>(state.range(0));
  VirtualBus bus("vbus0");
  CanConfig c;
  c.interface = "vbus0";
  c.bus_load_ceiling = 1.0;
  c.bitrate = 1e7;  // CPU time only: no bus-load refusal for 6 drives at 1 kHz
  std::vector<std::unique_ptr<sim::VirtualSimDrive>> sims;
  hal::BackendSetup setup;
  std::vector<std::uint8_t> nodes;
  for (std::uint8_t n = 1; n <= drives; ++n) {
    CanJoint j;
    j.name = "j";
    j.name += std::to_string(n);  // (not "j" + ...: GCC 12 warns falsely on that, -Wrestrict)
    j.node = n;
    c.joints.push_back(j);
    setup.axis_names.push_back(j.name);
    nodes.push_back(n);
    sim::SimDriveOptions o;
    o.node = n;
    sims.push_back(std::make_unique<sim::VirtualSimDrive>(bus, o));
  }
  CanBackend backend(c, [&](const std::string&, std::span<const RxFilter>) -> std::unique_ptr<Transport> {
    std::error_code ec;
    return bus.open_port(ec);
  });
  backend.configure(setup);
  backend.activate();
  sims.clear();  // detach the simulated drives: the responder takes over
  Responder responder(nodes);
  bus.attach(responder);
  Setpoint sp;
  sp.joint_count = drives;
  hal::Feedback fb;
  std::uint64_t k = 0;
  for (auto _ : state) {
    for (std::uint8_t i = 0; i < drives; ++i) sp.joint_pos[i] = 1e-4 * static_cast<double>(k % 1000);
    const hal::CycleTime time{bus.now_ns(), kPeriodNs};
    benchmark::DoNotOptimize(backend.read(time, fb));
    benchmark::DoNotOptimize(backend.write(time, sp));
    bus.advance_to(bus.now_ns() + kPeriodNs);  // no node timers: just moves the clock
    ++k;
  }
  if (backend.fault() != CanFault::none) state.SkipWithError(backend.fault_message().c_str());
  state.counters["drives"] = drives;
  bus.detach(responder);
}
BENCHMARK(BM_can_backend_cycle)->Arg(1)->Arg(3)->Arg(6);

// Baseline: the same frames through the bus with no backend (drives RPDO1 + SYNC out, drives
// TPDO1 back, all received).
void BM_can_virtual_bus_only(benchmark::State& state) {
  const auto drives = static_cast<std::uint8_t>(state.range(0));
  VirtualBus bus("vbus0");
  std::error_code ec;
  auto port = bus.open_port(ec);
  std::vector<std::uint8_t> nodes;
  for (std::uint8_t n = 1; n <= drives; ++n) nodes.push_back(n);
  Responder responder(nodes);
  bus.attach(responder);
  Frame rx;
  for (auto _ : state) {
    for (std::uint8_t n = 1; n <= drives; ++n) benchmark::DoNotOptimize(port->send(canopen::rpdo1(n, {0x000F, 0})));
    benchmark::DoNotOptimize(port->send(canopen::sync()));
    while (!port->receive(rx)) benchmark::DoNotOptimize(rx);
  }
  bus.detach(responder);
}
BENCHMARK(BM_can_virtual_bus_only)->Arg(1)->Arg(3)->Arg(6);

}  // namespace
