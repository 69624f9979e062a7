// The Modbus backend's cyclic calls allocate nothing: operator new is counted per thread while
// read() / write() run against the simulated gimbal (whose own thread is not counted).

#include <gtest/gtest.h>

#include "../support/alloc_counter.hpp"
#include "gimbal_fixture.hpp"

namespace rotrax::modbus {
namespace {

using namespace rotrax::modbus::test;

std::size_t cyclic_allocations(bool rtu, bool fc23, hal::CommandKind stream) {
  sim::ModbusGimbal g(rtu ? rtu_gimbal() : tcp_gimbal());
  g.start();
  ModbusConfig c = config_for(g, rtu);
  c.write_and_read = fc23;
  ModbusBackend b(c);
  hal::BackendSetup s = joints_setup(3, 0.02);
  s.stream = stream;
  b.configure(s);
  b.activate();
  hal::Feedback fb;
  Setpoint sp = joints({0.1, 0.2, 0.3});
  sp.euler = Eigen::Vector3d(0.1, 0.2, 0.3);
  const std::size_t before = rotrax::test::thread_allocations();
  for (int i = 0; i < 200; ++i) {
    sp.joint_pos[0] += 1e-4;
    sp.euler.x() += 1e-4;
    EXPECT_EQ(b.read(rotrax::test::monotonic_now(), fb), hal::Status::ok);
    EXPECT_EQ(b.write(rotrax::test::monotonic_now(), sp), hal::Status::ok);
  }
  b.stop();
  const std::size_t during = rotrax::test::thread_allocations() - before;
  b.deactivate();
  return during;
}

TEST(BackendAllocations, tcp_cycles_do_not_allocate) {
  EXPECT_EQ(cyclic_allocations(false, false, hal::CommandKind::joints), 0u);
  EXPECT_EQ(cyclic_allocations(false, true, hal::CommandKind::euler), 0u);
}

TEST(BackendAllocations, rtu_cycles_do_not_allocate) {
  EXPECT_EQ(cyclic_allocations(true, false, hal::CommandKind::joints), 0u);
}

TEST(BackendAllocations, the_counter_sees_allocations) {
  const std::size_t before = rotrax::test::thread_allocations();
  int* volatile p = new int(3);  // volatile: the pair is not elided
  delete p;
  EXPECT_EQ(rotrax::test::thread_allocations() - before, 1u);
}

}  // namespace
}  // namespace rotrax::modbus
