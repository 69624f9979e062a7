// The cyclic calls of CanBackend (read, write) do not allocate, with three drives streaming on
// the in-process bus (whose delivery and the simulated drives are allocation-free after warm-up).
#include <atomic>
#include <cstdlib>
#include <new>

#include "can_fixture.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace rotrax::can::testing {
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
  const long before = g_allocations.load();
  ASSERT_GT(before, 0) << "the counting operator new is not in use";
  for (int k = 0; k < 500; ++k) {
    sp.joint_pos = {0.001 * k, -0.001 * k, 0.0};
    ASSERT_EQ(cycle(*b, sp, fb), hal::Status::ok);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  b->deactivate();
}

}  // namespace
}  // namespace rotrax::can::testing
