// Test fixture: a VirtualBus with simulated CiA 402 drives and a CanBackend on it, stepped on the
// bus's manual clock (nothing sleeps).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rotrax/can/can_backend.hpp"
#include "rotrax/can/virtual_bus.hpp"
#include "sim_drive.hpp"

namespace rotrax::can::test {

inline constexpr double kPeriod = 1e-3;  // [s]

inline CanJoint joint(std::string name, std::uint8_t node, double cpr = 4096.0) {
  CanJoint j;
  j.name = std::move(name);
  j.node = node;
  j.scale.counts_per_rev = cpr;
  return j;
}

inline CanConfig config_for(std::vector<CanJoint> joints) {
  CanConfig c;
  c.interface = "vbus0";
  c.joints = std::move(joints);
  return c;
}

class CanBusTest : public ::testing::Test {
 protected:
  VirtualBus bus{"vbus0"};
  std::vector<std::unique_ptr<sim::VirtualSimDrive>> drives;

  sim::VirtualSimDrive& add_drive(std::uint8_t node, double position = 0.0, sim::SimDriveOptions o = {}) {
    o.node = node;
    o.initial_position = position;
    drives.push_back(std::make_unique<sim::VirtualSimDrive>(bus, o));
    return *drives.back();
  }

  TransportFactory factory() {
    return [this](const std::string& iface, std::span<const RxFilter>) -> std::unique_ptr<Transport> {
      std::error_code ec;
      auto port = bus.open_port(ec);
      if (ec) throw CanError("CAN interface '" + iface + "': " + ec.message());
      return port;
    };
  }

  std::unique_ptr<CanBackend> make_backend(const CanConfig& c, std::vector<std::string> axes) {
    auto b = std::make_unique<CanBackend>(c, factory());
    hal::BackendSetup setup;
    setup.stream = hal::CommandKind::joints;
    setup.axis_names = std::move(axes);
    setup.period_s = kPeriod;
    b->configure(setup);
    return b;
  }

  // The bus time, as the loop would pass it to read() and write().
  hal::CycleTime now() const { return {bus.now_ns(), static_cast<std::int64_t>(kPeriod * 1e9)}; }

  // One control cycle: read, write `sp`, then let the bus time pass to the next tick.
  hal::Status cycle(CanBackend& b, const Setpoint& sp, hal::Feedback& fb) {
    const std::int64_t tick = bus.now_ns();
    const hal::Status r = b.read(now(), fb);
    const hal::Status w = b.write(now(), sp);
    bus.advance_to(tick + static_cast<std::int64_t>(kPeriod * 1e9));
    return r != hal::Status::ok && r != hal::Status::no_data ? r : w;
  }

  bool any_enabled() const {
    for (const auto& d : drives) {
      const auto s = d->drive().state();
      if (s == cia402::State::operation_enabled || s == cia402::State::switched_on) return true;
    }
    return false;
  }
};

}  // namespace rotrax::can::test
