// The cyclic calls of CanBackend (read, write) do not allocate, with three drives streaming on
// the in-process bus (whose delivery and the simulated drives are allocation-free after warm-up).

#include "../support/alloc_counter.hpp"
#include "can_fixture.hpp"

namespace rotrax::can::test {
namespace {

TEST_F(CanBusTest, read_and_write_do_not_allocate) {
  add_drive(1);
  add_drive(2);
  add_drive(3);
  CanConfig c = config_for({joint("a", 1), joint("b", 2), joint("c", 3)});
  c.bus_load_ceiling = 1.0;
  auto b = make_backend(c, {"a", "b", "c"});
  b->activate();
  hal::Feedback fb;
  Setpoint sp;
  sp.joint_count = 3;
  for (int k = 0; k < 50; ++k) ASSERT_EQ(cycle(*b, sp, fb), hal::Status::ok);  // warm-up
  const std::size_t before = rotrax::test::allocations();
  ASSERT_GT(before, 0u) << "the counting operator new is not in use";
  for (int k = 0; k < 500; ++k) {
    sp.joint_pos = {0.001 * k, -0.001 * k, 0.0};
    ASSERT_EQ(cycle(*b, sp, fb), hal::Status::ok);
  }
  EXPECT_EQ(rotrax::test::allocations() - before, 0u);
  b->deactivate();
}

}  // namespace
}  // namespace rotrax::can::test
