// Uses the installed public API of rotrax::core, rotrax::can and rotrax::modbus.
#include <cmath>
#include <cstdio>
#include <numbers>

#include <rotrax/can/bus_load.hpp>
#include <rotrax/math/rotation.hpp>
#include <rotrax/math/slerp.hpp>
#include <rotrax/modbus/register_map.hpp>

int main() {
  // A quarter turn about z, halfway by slerp, is an eighth turn.
  const Eigen::Quaterniond a = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond b = rotrax::from_rotvec(Eigen::Vector3d(0.0, 0.0, std::numbers::pi / 2));
  const double angle = rotrax::angular_distance(a, rotrax::slerp(a, b, 0.5));
  // 1000 standard 8-byte frames per second, at worst 135 bit each with stuffing, on 1 Mbit/s.
  const auto load = rotrax::can::estimate_bus_load({{"RPDO1", 8, false, 1000.0}}, 1e6);
  // 0.25 rad at 1e4 counts per rad is 2500 counts.
  bool saturated = false;
  const auto counts = rotrax::modbus::to_counts(0.25, 1e4, saturated);
  std::printf("angle %.17g, bus load %.3f, counts %d\n", angle, load.fraction, static_cast<int>(counts));
  return (std::abs(angle - std::numbers::pi / 4) < 1e-15 && std::abs(load.fraction - 0.135) < 1e-12 && counts == 2500 &&
          !saturated)
             ? 0
             : 1;
}
